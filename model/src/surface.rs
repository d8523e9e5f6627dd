//! The free surface (flat, still water at Z = 0): each buoyant component is a sphere of its own
//! displaced volume whose immersed fraction is its spherical cap's, so that the vehicle floats,
//! dives from the surface and surfaces again under the same equations (docs/model.md, "The
//! free surface").
//!
//! A component of buoyancy `B_n > 0` is a sphere of volume `V_n = B_n / (ρ g)`, radius
//! `r_n = (3 V_n / 4π)^⅓`, centred at its position; with `s = clamp(Z_n / r_n, −1, 1)` (`Z_n` the
//! depth of its centre) its immersed fraction is `f(s) = (1 + s)² (2 − s) / 4` — 1 under water,
//! ½ half out, 0 out of it, continuous with its first derivative. Its buoyancy `f B_n` acts at
//! its position. The kinks of `f` (`s = ±1`) are where a sphere just wets or just dries: the
//! vehicle's systems locate them as events so that no integration step straddles one.

use std::f64::consts::PI;

/// Largest number of buoyant components (each has two kink event slots).
pub const MAX_SPHERES: usize = 16;

/// One buoyant component as a sphere, relative to the fully submerged CB.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// Buoyancy when fully submerged `B_n` [N].
    pub buoyancy: f64,
    /// Forward of the CB [m].
    pub x: f64,
    /// Below the CB [m].
    pub z: f64,
    /// Radius `r_n` [m].
    pub r: f64,
}

impl Sphere {
    /// The sphere of a component of buoyancy `buoyancy` [N] at `(x, z)` in water of density
    /// `rho` under gravity `g`.
    pub fn new(buoyancy: f64, x: f64, z: f64, rho: f64, g: f64) -> Self {
        let volume = buoyancy / (rho * g);
        Self {
            buoyancy,
            x,
            z,
            r: (3.0 * volume / (4.0 * PI)).cbrt(),
        }
    }

    /// Depth of its centre with the CB at `depth` and pitch `(sin θ, cos θ)` [m].
    #[inline]
    pub fn depth(&self, depth: f64, sin: f64, cos: f64) -> f64 {
        depth - self.x * sin + self.z * cos
    }
}

/// The immersed fraction `f(s)` of a sphere whose centre is `s` radii deep (clamped to ±1).
#[inline]
pub fn immersed_fraction(s: f64) -> f64 {
    let s = s.clamp(-1.0, 1.0);
    (1.0 + s) * (1.0 + s) * (2.0 - s) / 4.0
}

/// `df/ds` (0 outside `[−1, 1]`).
#[inline]
pub fn immersed_fraction_slope(s: f64) -> f64 {
    if s.abs() >= 1.0 {
        0.0
    } else {
        0.75 * (1.0 - s * s)
    }
}

/// `∫ f(s) ds` from fully out of the water: 0 below `s = −1`, `s` above `s = 1` (so that
/// `B_n r_n F(Z_n / r_n)` is the buoyancy's potential energy, `B_n Z_n` when submerged).
#[inline]
pub fn immersed_fraction_integral(s: f64) -> f64 {
    if s <= -1.0 {
        0.0
    } else if s >= 1.0 {
        s
    } else {
        (0.75 + 2.0 * s + 1.5 * s * s - 0.25 * s * s * s * s) / 4.0
    }
}

/// The buoyancy of the spheres at a pose: total, its moment, and the immersed fraction of the
/// whole.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Immersion {
    /// Whether every sphere is fully under water (then the rest is the submerged model's).
    pub submerged: bool,
    /// `B′ = Σ f_n B_n` [N].
    pub buoyancy: f64,
    /// `Σ f_n B_n (z_n sin θ + x_n cos θ)` [N m] (0 when submerged: the CB is the origin).
    pub moment: f64,
    /// `φ = B′ / B`, the fraction of the added mass and damping that acts.
    pub phi: f64,
}

/// The immersion of `spheres` (total buoyancy `total`, their sum) with the CB at `depth`, pitch `θ` given
/// as `(sin θ, cos θ)`.
#[inline]
pub fn immersion(spheres: &[Sphere], total: f64, depth: f64, sin: f64, cos: f64) -> Immersion {
    if spheres.iter().all(|s| s.depth(depth, sin, cos) >= s.r) {
        return Immersion {
            submerged: true,
            buoyancy: total,
            moment: 0.0,
            phi: 1.0,
        };
    }
    let (mut b, mut m) = (0.0, 0.0);
    for s in spheres {
        let fb = immersed_fraction(s.depth(depth, sin, cos) / s.r) * s.buoyancy;
        b += fb;
        m += fb * (s.z * sin + s.x * cos);
    }
    Immersion {
        submerged: false,
        buoyancy: b,
        moment: m,
        phi: if total > 0.0 { b / total } else { 0.0 },
    }
}

/// The derivatives of an [`Immersion`]'s buoyancy `B′` and moment with respect to the CB's
/// depth and the pitch (all zero when every sphere is under water: the submerged model's `B′`
/// and moment are constants there).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ImmersionSlopes {
    /// `∂B′/∂Z` [N/m].
    pub buoyancy_depth: f64,
    /// `∂B′/∂θ` [N/rad].
    pub buoyancy_pitch: f64,
    /// `∂(moment)/∂Z` [N].
    pub moment_depth: f64,
    /// `∂(moment)/∂θ` [N m/rad].
    pub moment_pitch: f64,
}

/// The immersion of [`immersion`] and its [`ImmersionSlopes`]: with `Z_n = Z − x_n sin θ +
/// z_n cos θ`, `∂f_n/∂Z = f′(Z_n/r_n)/r_n` and `∂Z_n/∂θ = −x_n cos θ − z_n sin θ`; the moment's
/// lever `z_n sin θ + x_n cos θ` turns with θ as well.
#[inline]
pub fn immersion_with_slopes(
    spheres: &[Sphere],
    total: f64,
    depth: f64,
    sin: f64,
    cos: f64,
) -> (Immersion, ImmersionSlopes) {
    let im = immersion(spheres, total, depth, sin, cos);
    let mut sl = ImmersionSlopes::default();
    if im.submerged {
        return (im, sl);
    }
    for s in spheres {
        let d = s.depth(depth, sin, cos) / s.r;
        let fb = immersed_fraction(d) * s.buoyancy;
        let dfb = immersed_fraction_slope(d) * s.buoyancy / s.r;
        let lever = s.z * sin + s.x * cos;
        let dz_dtheta = -s.x * cos - s.z * sin;
        sl.buoyancy_depth += dfb;
        sl.buoyancy_pitch += dfb * dz_dtheta;
        sl.moment_depth += dfb * lever;
        sl.moment_pitch += dfb * dz_dtheta * lever + fb * (s.z * cos - s.x * sin);
    }
    (im, sl)
}

/// The kink event functions of `spheres` into `g` (two a sphere: its top, `s = 1`, and its
/// bottom, `s = −1`), each positive on the side `wet` says the sphere is on and crossing zero
/// where it changes: `wet[n] = [top under water, bottom under water]`. Unused slots get 1.
pub fn kink_functions(
    spheres: &[Sphere],
    wet: &[[bool; 2]; MAX_SPHERES],
    depth: f64,
    sin: f64,
    cos: f64,
    g: &mut [f64],
) {
    g.fill(1.0);
    for (n, s) in spheres.iter().enumerate().take(MAX_SPHERES) {
        let d = s.depth(depth, sin, cos) / s.r;
        let top = d - 1.0;
        let bottom = d + 1.0;
        g[2 * n] = if wet[n][0] { top } else { -top };
        g[2 * n + 1] = if wet[n][1] { bottom } else { -bottom };
    }
}

/// Which sides of each sphere are under water at a pose (for a start, or after a jump).
pub fn wetness(spheres: &[Sphere], depth: f64, sin: f64, cos: f64) -> [[bool; 2]; MAX_SPHERES] {
    let mut wet = [[false; 2]; MAX_SPHERES];
    for (n, s) in spheres.iter().enumerate().take(MAX_SPHERES) {
        let d = s.depth(depth, sin, cos);
        wet[n] = [d > s.r, d > -s.r];
    }
    wet
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cap_fraction_is_the_spherical_caps_volume() {
        // A cap of height h = r (1 + s) of a sphere of radius r has volume π h² (3r − h)/3;
        // over the sphere's 4π r³/3 that is (1 + s)² (2 − s)/4.
        for s in [-1.0, -0.7, -0.2, 0.0, 0.35, 0.9, 1.0] {
            let h = 1.0 + s;
            let cap = PI * h * h * (3.0 - h) / 3.0 / (4.0 * PI / 3.0);
            assert!((immersed_fraction(s) - cap).abs() < 1e-15, "s = {s}");
        }
        assert_eq!(immersed_fraction(0.0), 0.5);
        assert_eq!(
            (immersed_fraction(-3.0), immersed_fraction(3.0)),
            (0.0, 1.0)
        );
    }

    #[test]
    fn slope_and_integral_are_the_fractions_derivative_and_antiderivative() {
        let h = 1e-6;
        for s in [-0.99, -0.5, 0.0, 0.3, 0.8] {
            let numeric = (immersed_fraction(s + h) - immersed_fraction(s - h)) / (2.0 * h);
            assert!(
                (immersed_fraction_slope(s) - numeric).abs() < 1e-8,
                "s = {s}"
            );
            let numeric =
                (immersed_fraction_integral(s + h) - immersed_fraction_integral(s - h)) / (2.0 * h);
            assert!((immersed_fraction(s) - numeric).abs() < 1e-8, "s = {s}");
        }
        // Continuous at both ends, C¹ (the slope vanishes there, as the fraction levels off).
        assert!(immersed_fraction_integral(-1.0).abs() < 1e-15);
        assert!((immersed_fraction_integral(1.0) - 1.0).abs() < 1e-15);
        assert_eq!(immersed_fraction_slope(1.0), 0.0);
    }

    #[test]
    fn a_sphere_of_the_demo_enclosure_has_its_radius() {
        // 10.5 N in water of 1000 kg/m³ under 9.81 m/s²: 1.0703 l, r = 63.5 mm.
        let s = Sphere::new(10.5, 0.0, 0.0, 1000.0, 9.81);
        assert!((s.r - 0.0635).abs() < 5e-5, "{}", s.r);
    }

    #[test]
    fn immersion_is_all_or_nothing_far_from_the_surface() {
        let spheres = [
            Sphere::new(4.0, 0.2, 0.0, 1000.0, 9.81),
            Sphere::new(6.0, -0.1, 0.0, 1000.0, 9.81),
        ];
        let deep = immersion(&spheres, 10.0, 5.0, 0.0, 1.0);
        assert!(deep.submerged && deep.phi == 1.0 && deep.buoyancy == 10.0);
        let out = immersion(&spheres, 10.0, -5.0, 0.0, 1.0);
        assert!(!out.submerged && out.phi == 0.0 && out.buoyancy == 0.0);
        // Centres exactly at the surface: half of each.
        let half = immersion(&spheres, 10.0, 0.0, 0.0, 1.0);
        assert!((half.buoyancy - 5.0).abs() < 1e-12 && (half.phi - 0.5).abs() < 1e-12);
        // The moment of the half buoyancies about the CB: 2 × 0.2 + 3 × (−0.1) = 0.1 N m.
        assert!((half.moment - 0.1).abs() < 1e-12, "{}", half.moment);
    }
}
