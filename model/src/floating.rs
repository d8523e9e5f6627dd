//! The floating equilibrium of the body: where it rests at the surface with given tank water.
//!
//! At rest the restoring forces G vanish: the immersed buoyancy `B′(Z, θ)` equals the weight W
//! (G's force components) and the moment of weights less immersed buoyancies about the CB is 0.
//! At a fixed pitch B′ rises monotonically with the depth Z, from 0 out of the water to B under
//! it, so for `W < B` each pitch has one floating depth `Z(θ)`; along it the moment `m(θ)` is
//! continuous and 2π-periodic. A rest pose is stable where `m` rises through 0 (a nose-up
//! disturbance meets a nose-down moment). Of the stable poses the one nearest the static
//! pitch of the submerged vehicle is returned: the pose a vehicle trimmed in the water would
//! settle into when it rises to the surface.

use crate::surface;
use crate::vehicle::{Body, FloatError, MassProperties};
use std::f64::consts::PI;

impl Body {
    /// The vehicle floating at rest with water `vw`: the depth and pitch `(Z, θ)` [m, rad] at
    /// which the immersed buoyancy equals the weight and the restoring moment vanishes, a
    /// stable one (the moment rising through 0 with θ while Z keeps W = B′), the one nearest
    /// the static pitch where there are several ([`equilibrium`]; here, so that the body's
    /// room does not call back into this one).
    pub fn floating_equilibrium(&self, vw: [f64; 2]) -> Result<(f64, f64), FloatError> {
        equilibrium(self, vw)
    }
}

/// Pitch samples over a full turn when looking for the moment's zeros.
const SCAN: usize = 720;

/// The stable floating pose `(Z, θ)` of `body` with water `vw` (see the module's text).
pub fn equilibrium(body: &Body, vw: [f64; 2]) -> Result<(f64, f64), FloatError> {
    let mp = body.mass_properties(vw);
    let excess_n = mp.weight - body.buoyancy;
    if excess_n >= 0.0 || body.spheres.is_empty() {
        return Err(FloatError::Heavy {
            excess_n: excess_n.max(0.0),
        });
    }
    let moment = |theta: f64| pitch_moment(body, &mp, theta);
    let theta0 = body.static_pitch(vw);
    let mut best: Option<f64> = None;
    let mut consider = |theta: f64| {
        let d = angle_between(theta, theta0);
        if best.is_none_or(|b| d < angle_between(b, theta0)) {
            best = Some(theta);
        }
    };
    let step = 2.0 * PI / SCAN as f64;
    let mut a = -PI;
    let mut ma = moment(a);
    for k in 1..=SCAN {
        let b = -PI + step * k as f64;
        let mb = moment(b);
        if ma < 0.0 && mb >= 0.0 {
            consider(refine(&moment, a, b, ma, mb));
        } else if ma == 0.0 && mb > 0.0 && moment(a - step) < 0.0 {
            consider(a);
        }
        (a, ma) = (b, mb);
    }
    let theta = best.ok_or(FloatError::NoStablePose { excess_n })?;
    let theta = wrap(theta);
    Ok((floating_depth(body, &mp, theta), theta))
}

/// The restoring moment G₃ at pitch `theta`, at the depth that floats the weight there.
fn pitch_moment(body: &Body, mp: &MassProperties, theta: f64) -> f64 {
    let z = floating_depth(body, mp, theta);
    let (s, c) = theta.sin_cos();
    let im = surface::immersion(&body.spheres, body.buoyancy, z, s, c);
    body.restoring(mp, &im, s, c)[2]
}

/// The depth at which the immersed buoyancy equals the weight at pitch `theta` (bisection:
/// the buoyancy rises monotonically with depth, from 0 with every sphere out to B with every
/// one under).
fn floating_depth(body: &Body, mp: &MassProperties, theta: f64) -> f64 {
    let (s, c) = theta.sin_cos();
    // The depths at which each sphere's centre is at the surface: Z_n = Z − x s + z c = 0.
    let at_surface = |sp: &surface::Sphere| sp.x * s - sp.z * c;
    let mut lo = body
        .spheres
        .iter()
        .map(|sp| at_surface(sp) - sp.r)
        .fold(f64::INFINITY, f64::min);
    let mut hi = body
        .spheres
        .iter()
        .map(|sp| at_surface(sp) + sp.r)
        .fold(f64::NEG_INFINITY, f64::max);
    let excess =
        |z: f64| surface::immersion(&body.spheres, body.buoyancy, z, s, c).buoyancy - mp.weight;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if excess(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The zero of `f` in `[a, b]` where it rises from `fa < 0` to `fb ≥ 0` (Illinois, to the
/// last bit).
fn refine(f: &impl Fn(f64) -> f64, mut a: f64, mut b: f64, mut fa: f64, mut fb: f64) -> f64 {
    let mut side = 0i8;
    for _ in 0..200 {
        if b - a <= 4.0 * f64::EPSILON * b.abs().max(1.0) {
            break;
        }
        let mut x = (a * fb - b * fa) / (fb - fa);
        if !(x > a && x < b) {
            x = 0.5 * (a + b);
        }
        let fx = f(x);
        if fx < 0.0 {
            (a, fa) = (x, fx);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            (b, fb) = (x, fx);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    if fa.abs() < fb.abs() { a } else { b }
}

/// An angle in `(−π, π]`.
fn wrap(theta: f64) -> f64 {
    let t = (theta + PI).rem_euclid(2.0 * PI) - PI;
    if t <= -PI { t + 2.0 * PI } else { t }
}

/// The angular distance between two angles, in `[0, π]`.
fn angle_between(a: f64, b: f64) -> f64 {
    wrap(a - b).abs()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    fn body(p: &Params) -> Body {
        Body::from_params(p).unwrap()
    }

    /// The worked values of the model's description of the free surface (an independent
    /// implementation): notional vehicle, both tanks empty (1.962 N light): Z = 0.036254 m,
    /// θ = −2.55392°; demo platform, fills 0.6 fore / 0.2 aft: Z = 0.043891 m, θ = −10.00438°.
    #[test]
    fn the_worked_floating_poses() {
        let n = body(&Params::notional().unwrap());
        let (z, t) = n.floating_equilibrium([0.0, 0.0]).unwrap();
        assert!((z - 0.036_254).abs() < 1e-6, "Z = {z}");
        assert!(
            (t.to_degrees() - -2.553_92).abs() < 1e-5,
            "θ = {}",
            t.to_degrees()
        );
        let d = body(&Params::demo_platform().unwrap());
        let (z, t) = d
            .floating_equilibrium([0.6 * 250e-6, 0.2 * 250e-6])
            .unwrap();
        assert!((z - 0.043_891).abs() < 1e-6, "Z = {z}");
        assert!(
            (t.to_degrees() - -10.004_38).abs() < 1e-5,
            "θ = {}",
            t.to_degrees()
        );
    }

    /// Against a root found another way: Newton's method on both equations at once (central
    /// differences), from near the pose; and the pose is stable (a small pitch disturbance at
    /// the floating depth meets a restoring moment).
    #[test]
    fn the_pose_is_a_root_of_both_equations_and_stable() {
        let p = Params::demo_platform().unwrap();
        let d = body(&p);
        for vw in [
            [0.6 * 250e-6, 0.2 * 250e-6],
            [0.1e-6, 0.3e-6],
            [150e-6, 150e-6],
        ] {
            let (z, t) = d.floating_equilibrium(vw).unwrap();
            let mp = d.mass_properties(vw);
            let g = |z: f64, t: f64| {
                let (s, c) = t.sin_cos();
                let im = surface::immersion(&d.spheres, d.buoyancy, z, s, c);
                [mp.weight - im.buoyancy, d.restoring(&mp, &im, s, c)[2]]
            };
            let (mut zn, mut tn) = (z + 2e-3, t + 0.02);
            for _ in 0..30 {
                let f = g(zn, tn);
                let h = 1e-7;
                let fz = g(zn + h, tn);
                let fzm = g(zn - h, tn);
                let ft = g(zn, tn + h);
                let ftm = g(zn, tn - h);
                let j = [
                    [(fz[0] - fzm[0]) / (2.0 * h), (ft[0] - ftm[0]) / (2.0 * h)],
                    [(fz[1] - fzm[1]) / (2.0 * h), (ft[1] - ftm[1]) / (2.0 * h)],
                ];
                let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
                zn -= (j[1][1] * f[0] - j[0][1] * f[1]) / det;
                tn -= (-j[1][0] * f[0] + j[0][0] * f[1]) / det;
            }
            assert!((zn - z).abs() < 1e-9, "{vw:?}: Z {z} vs Newton {zn}");
            assert!((tn - t).abs() < 1e-8, "{vw:?}: θ {t} vs Newton {tn}");
            let m = |t: f64| pitch_moment(&d, &mp, t);
            assert!(m(t - 1e-3) < 0.0 && m(t + 1e-3) > 0.0, "{vw:?}: not stable");
        }
    }

    #[test]
    fn a_heavy_vehicle_has_no_floating_pose_and_says_by_how_much() {
        let d = body(&Params::demo_platform().unwrap());
        // Full tanks: 16.7 N of buoyancy against (1.3 + 0.5) 9.81 = 17.658 N.
        let e = d.floating_equilibrium([250e-6, 250e-6]).unwrap_err();
        let FloatError::Heavy { excess_n } = e else {
            panic!("{e:?}")
        };
        assert!((excess_n - (1.8 * 9.81 - 16.7)).abs() < 1e-9, "{excess_n}");
        assert!(e.to_string().contains("W - B = 0.958"), "{e}");
    }
}
