//! The longitudinal vehicle of docs/model.md §7 (thesis §6): 3 degrees of freedom, point masses and
//! buoyancies, water as point masses at the tanks, added mass of a prolate ellipsoid, crossflow
//! (strip) damping in closed form, restoring forces, kinematics.
//!
//! Body frame origin at the centre of buoyancy CB (fixed); x forward, z down; θ nose up > 0.
//! `ν = [u, w, q]`, `η = [X, Z, θ]` (Z is depth). Equation 32:
//! `M ν̇ + C(ν) ν + D(ν) + G(η) = 0` with `M = M_RB(Vw) + M_A`.

pub use crate::hull::{HULL_STATES, HullRun};
use crate::params::{Component, Params, Tank};
use crate::surface::{self, Immersion, MAX_SPHERES, Sphere};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;

mod floor;
mod slopes;
pub use floor::{ContactSlopes, FLOOR_PENETRATION_M, Floor};
pub use slopes::{AccelerationSlopes, strip_integrals_with_slopes};

/// Added mass of a prolate ellipsoid of length `l` and width `d` in water of density `rho`
/// (Fossen, after Lamb; docs/model.md §7.2, with `e = sqrt(1 − (b/a)²)`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AddedMass {
    /// X_u̇ [kg] (negative).
    pub x_udot: f64,
    /// Z_ẇ [kg] (negative).
    pub z_wdot: f64,
    /// M_q̇ [kg m²] (negative).
    pub m_qdot: f64,
}

impl AddedMass {
    /// The coefficients for a prolate ellipsoid, `l > d > 0`.
    pub fn prolate_ellipsoid(l: f64, d: f64, rho: f64) -> Self {
        let (a, b) = (l / 2.0, d / 2.0);
        let e = (1.0 - (b / a).powi(2)).sqrt();
        let log = ((1.0 + e) / (1.0 - e)).ln();
        let e2 = e * e;
        let e3 = e2 * e;
        let alpha0 = 2.0 * (1.0 - e2) / e3 * (0.5 * log - e);
        let beta0 = 1.0 / e2 - (1.0 - e2) / (2.0 * e3) * log;
        let m_f = 4.0 / 3.0 * PI * rho * a * b * b;
        let iy_f = m_f * (a * a + b * b) / 5.0;
        let k_prime =
            e2 * e2 * (beta0 - alpha0) / ((2.0 - e2) * (2.0 * e2 - (2.0 - e2) * (beta0 - alpha0)));
        Self {
            x_udot: -alpha0 / (2.0 - alpha0) * m_f,
            z_wdot: -beta0 / (2.0 - beta0) * m_f,
            m_qdot: -k_prime * iy_f,
        }
    }
}

/// A point mass and buoyancy relative to the CB.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Mass [kg].
    pub mass: f64,
    /// Buoyancy [N].
    pub buoyancy: f64,
    /// Forward of the CB [m].
    pub x: f64,
    /// Below the CB [m].
    pub z: f64,
}

/// Mass properties with water in the tanks, about the CB.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Total mass, water included [kg].
    pub mass: f64,
    /// CG forward of the CB [m].
    pub xg: f64,
    /// CG below the CB [m].
    pub zg: f64,
    /// Pitch moment of inertia about the CB [kg m²].
    pub iy: f64,
    /// Weight W [N].
    pub weight: f64,
}

/// The rigid body and its hydrodynamics: everything of docs/model.md §7 but the actuators.
#[derive(Debug, Clone, PartialEq)]
pub struct Body {
    /// Water density [kg/m³].
    pub rho: f64,
    /// Gravity [m/s²].
    pub g: f64,
    /// Dry components relative to the CB (tanks included, without water).
    pub points: Vec<Point>,
    /// Tank positions relative to the CB, `[fore, aft]`.
    pub tanks: [(f64, f64); 2],
    /// Total buoyancy B [N].
    pub buoyancy: f64,
    /// The CB in file coordinates (from the aft end, down from the hull axis) [m].
    pub cb: (f64, f64),
    /// Added mass.
    pub added: AddedMass,
    /// Hull length l [m].
    pub length: f64,
    /// Hull width d [m].
    pub width: f64,
    /// Hull centre forward of the CB [m].
    pub hull_centre: f64,
    /// Axial drag coefficient CA0.
    pub axial_drag: f64,
    /// Crossflow drag coefficient Cdn = CDq.
    pub crossflow_drag: f64,
    /// The buoyant components as spheres, for the free surface (at most [`MAX_SPHERES`]).
    pub spheres: Vec<Sphere>,
    /// Switch damping off (energy-conservation checks). On by default.
    pub damping: bool,
    /// Switch the added mass off (energy checks across the surface, where the neglected
    /// `φ̇ M_A ν` would move energy). On by default.
    pub added_mass: bool,
    /// An external net buoyancy [N], upward (positive: lighter), acting at the CB: a step of
    /// net buoyancy from outside the model (trapped air, a dropped payload; docs/model.md
    /// §7.8). 0 by default.
    pub external_buoyancy: f64,
    /// The floor the hull rests on (docs/model.md §7.9); None: open water.
    pub floor: Option<Floor>,
    // Sums over the dry points, precomputed.
    dry_mass: f64,
    dry_mx: f64,
    dry_mz: f64,
    dry_iy: f64,
}

/// Why a vehicle cannot be built from a parameter set.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VehicleError {
    /// The set has no `[hull]` or no vehicle components.
    #[error("{0}")]
    Incomplete(String),
    /// More buoyant components than the free surface's event slots.
    #[error(
        "{set}: {count} components have buoyancy; the free surface allows at most {max} (merge components that sit together)"
    )]
    TooManyBuoyant {
        /// The parameter set.
        set: String,
        /// Buoyant components given.
        count: usize,
        /// The largest number allowed.
        max: usize,
    },
}

/// Why a vehicle has no floating equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum FloatError {
    /// It is heavy at these fills: it sinks.
    #[error(
        "no floating equilibrium: the vehicle is heavy at these fills (W - B = {excess_n:.6} N, i.e. W − B ≥ 0: its weight is not less than its buoyancy; it floats only with W < B)"
    )]
    Heavy {
        /// W − B [N] (≥ 0).
        excess_n: f64,
    },
    /// No stable pose was found (not expected for W < B).
    #[error("no stable floating pose found at these fills (W - B = {excess_n:.6} N)")]
    NoStablePose {
        /// W − B [N] (< 0).
        excess_n: f64,
    },
}

impl Body {
    /// The body of a parameter set: components from `[vehicle]`, hull from `[hull]`.
    pub fn from_params(p: &Params) -> Result<Self, VehicleError> {
        let hull = p.hull.ok_or_else(|| {
            VehicleError::Incomplete(format!("{}: a vehicle needs a [hull] section", p.source))
        })?;
        let tank = |t: Tank| {
            p.tank_component(t).ok_or_else(|| {
                VehicleError::Incomplete(format!(
                    "{}: a vehicle needs a component with tank = \"{t}\"",
                    p.source
                ))
            })
        };
        let (fore, aft) = (tank(Tank::Fore)?, tank(Tank::Aft)?);
        let count = p.components.iter().filter(|c| c.buoyancy > 0.0).count();
        if count > MAX_SPHERES {
            return Err(VehicleError::TooManyBuoyant {
                set: p.source.clone(),
                count,
                max: MAX_SPHERES,
            });
        }
        let mut body = Self::new(
            &p.components,
            (fore.x, fore.z),
            (aft.x, aft.z),
            p.environment.rho,
            p.environment.g,
            hull.length,
            hull.width,
            hull.centre_x,
            hull.axial_drag_coefficient,
            hull.crossflow_drag_coefficient,
        );
        if let Some(depth) = p.environment.floor_depth {
            // The heaviest the tanks can make it: both full.
            let full = body.mass_properties([p.actuator.tank_volume; 2]);
            body.floor = Some(Floor::new(
                depth,
                hull.length,
                hull.width,
                body.hull_centre,
                -body.cb.1,
                full.weight - body.buoyancy,
                body.buoyancy,
                full.mass - body.added.z_wdot,
            ));
        }
        Ok(body)
    }

    /// A body from components in file coordinates (from the aft end, down from the hull axis).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        components: &[Component],
        fore: (f64, f64),
        aft: (f64, f64),
        rho: f64,
        g: f64,
        length: f64,
        width: f64,
        centre_x: f64,
        axial_drag: f64,
        crossflow_drag: f64,
    ) -> Self {
        let buoyancy: f64 = components.iter().map(|c| c.buoyancy).sum();
        // Eq. 30: the CB is the buoyancy-weighted mean position.
        let xcb = components.iter().map(|c| c.buoyancy * c.x).sum::<f64>() / buoyancy;
        let zcb = components.iter().map(|c| c.buoyancy * c.z).sum::<f64>() / buoyancy;
        let points: Vec<Point> = components
            .iter()
            .map(|c| Point {
                mass: c.mass,
                buoyancy: c.buoyancy,
                x: c.x - xcb,
                z: c.z - zcb,
            })
            .collect();
        let dry_mass = points.iter().map(|p| p.mass).sum();
        let dry_mx = points.iter().map(|p| p.mass * p.x).sum();
        let dry_mz = points.iter().map(|p| p.mass * p.z).sum();
        let dry_iy = points
            .iter()
            .map(|p| p.mass * (p.x * p.x + p.z * p.z))
            .sum();
        let spheres = points
            .iter()
            .filter(|p| p.buoyancy > 0.0)
            .map(|p| Sphere::new(p.buoyancy, p.x, p.z, rho, g))
            .collect();
        Self {
            rho,
            g,
            points,
            tanks: [(fore.0 - xcb, fore.1 - zcb), (aft.0 - xcb, aft.1 - zcb)],
            buoyancy,
            cb: (xcb, zcb),
            added: AddedMass::prolate_ellipsoid(length, width, rho),
            length,
            width,
            hull_centre: centre_x - xcb,
            axial_drag,
            crossflow_drag,
            spheres,
            damping: true,
            added_mass: true,
            external_buoyancy: 0.0,
            floor: None,
            dry_mass,
            dry_mx,
            dry_mz,
            dry_iy,
        }
    }

    /// Eq. 31 and M_RB's entries with water volumes `vw = [fore, aft]` [m³] at the tanks.
    #[inline]
    pub fn mass_properties(&self, vw: [f64; 2]) -> MassProperties {
        let (mut m, mut mx, mut mz, mut iy) =
            (self.dry_mass, self.dry_mx, self.dry_mz, self.dry_iy);
        for (k, &(x, z)) in self.tanks.iter().enumerate() {
            let mw = self.rho * vw[k];
            m += mw;
            mx += mw * x;
            mz += mw * z;
            iy += mw * (x * x + z * z);
        }
        MassProperties {
            mass: m,
            xg: mx / m,
            zg: mz / m,
            iy,
            weight: m * self.g,
        }
    }

    /// `tan θ0 = −xg/zg`: the stable static pitch with water volumes `vw` [rad].
    pub fn static_pitch(&self, vw: [f64; 2]) -> f64 {
        let mp = self.mass_properties(vw);
        (-mp.xg).atan2(mp.zg)
    }

    /// The total water volume at which the vehicle is neutral, W = B [m³].
    pub fn neutral_water_volume(&self) -> f64 {
        (self.buoyancy / self.g - self.dry_mass) / self.rho
    }

    /// Each tank's depth, `Z_k = Z − x_k sin θ + z_k cos θ`, `[fore, aft]` [m].
    #[inline]
    pub fn tank_depths(&self, depth: f64, theta: f64) -> [f64; 2] {
        let (s, c) = theta.sin_cos();
        self.tank_depths_at(depth, s, c)
    }

    /// [`Body::tank_depths`] with the pitch given as `(sin θ, cos θ)`.
    #[inline]
    pub fn tank_depths_at(&self, depth: f64, s: f64, c: f64) -> [f64; 2] {
        let [(xf, zf), (xa, za)] = self.tanks;
        [depth - xf * s + zf * c, depth - xa * s + za * c]
    }

    /// The damping vector `D = [FA, Dz, Dθ]` of docs/model.md §7.3 (zero with damping off).
    #[inline]
    pub fn damping(&self, nu: [f64; 3]) -> [f64; 3] {
        if !self.damping {
            return [0.0; 3];
        }
        let [u, w, q] = nu;
        let (a, d) = (self.length / 2.0, self.width);
        let ar = PI * d * d / 4.0;
        let fa = 0.5 * self.rho * ar * self.axial_drag * u * u.abs();
        // Along the axis, x = x_c + a s (s in [−1, 1]): w_p = (w − q x_c) − (q a) s.
        let (j0, j1) = strip_integrals(w - q * self.hull_centre, q * a);
        let k = 0.5 * self.rho * self.crossflow_drag * d * a;
        [fa, k * j0, -k * (self.hull_centre * j0 + a * j1)]
    }

    /// The buoyancy of the spheres with the CB at `depth` and pitch `theta`.
    #[inline]
    pub fn immersion(&self, depth: f64, theta: f64) -> Immersion {
        let (s, c) = theta.sin_cos();
        surface::immersion(&self.spheres, self.buoyancy, depth, s, c)
    }

    /// The restoring forces G (eq. 42, and across the surface each component's weight less
    /// its immersed buoyancy at its position) with pitch `(sin θ, cos θ)`; the
    /// [`Body::external_buoyancy`] acts at the CB (no moment).
    #[inline]
    pub fn restoring(&self, mp: &MassProperties, im: &Immersion, s: f64, c: f64) -> [f64; 3] {
        let w = mp.weight - self.external_buoyancy;
        let moment = mp.zg * mp.weight * s + mp.xg * mp.weight * c;
        if im.submerged {
            let wb = w - self.buoyancy;
            [wb * s, -wb * c, moment]
        } else {
            let wb = w - im.buoyancy;
            [wb * s, -wb * c, moment - im.moment]
        }
    }

    /// Accelerations `ν̇ = −M⁻¹ (C(ν) ν + D(ν) + G(η))` at depth `depth` and pitch `theta`
    /// with water `vw`.
    #[inline]
    pub fn accelerations(&self, vw: [f64; 2], depth: f64, theta: f64, nu: [f64; 3]) -> [f64; 3] {
        let mp = self.mass_properties(vw);
        self.accelerations_with(&mp, depth, theta, nu)
    }

    /// The added-mass coefficients `[A11, A33, A55]` that act with immersed fraction `phi`.
    #[inline]
    fn added(&self, phi: f64) -> [f64; 3] {
        if !self.added_mass {
            return [0.0; 3];
        }
        [
            -self.added.x_udot * phi,
            -self.added.z_wdot * phi,
            -self.added.m_qdot * phi,
        ]
    }

    /// As [`Body::accelerations`], with the mass properties already at hand. Across the
    /// surface the added mass and the damping act in proportion to the immersed fraction
    /// `φ = B′/B` (the term `φ̇ M_A ν` neglected).
    #[inline]
    pub fn accelerations_with(
        &self,
        mp: &MassProperties,
        depth: f64,
        theta: f64,
        nu: [f64; 3],
    ) -> [f64; 3] {
        let (s, co) = theta.sin_cos();
        self.accelerations_at(mp, depth, s, co, nu)
    }

    /// [`Body::accelerations_with`] with the pitch given as `(sin θ, cos θ)` (the right-hand
    /// side evaluates them once for the tanks, the body and the kinematics).
    #[inline]
    pub fn accelerations_at(
        &self,
        mp: &MassProperties,
        depth: f64,
        s: f64,
        co: f64,
        nu: [f64; 3],
    ) -> [f64; 3] {
        self.accelerations_forced(mp, depth, s, co, nu, None)
    }

    /// [`Body::accelerations_at`] with the hull's corners `contact` (`[fore, aft]`) in the
    /// floor (docs/model.md §7.9): their normal forces join the restoring forces. With no
    /// corner in contact, or no floor, it is [`Body::accelerations_at`] exactly.
    #[inline]
    pub fn accelerations_in_contact(
        &self,
        mp: &MassProperties,
        depth: f64,
        s: f64,
        co: f64,
        nu: [f64; 3],
        contact: [bool; 2],
    ) -> [f64; 3] {
        let force = match &self.floor {
            Some(f) if contact[0] || contact[1] => Some(f.force(depth, s, co, nu, contact)),
            _ => None,
        };
        self.accelerations_forced(mp, depth, s, co, nu, force)
    }

    /// The accelerations with a further generalised force `extra` (body axes) on the body.
    #[inline]
    fn accelerations_forced(
        &self,
        mp: &MassProperties,
        depth: f64,
        s: f64,
        co: f64,
        nu: [f64; 3],
        extra: Option<[f64; 3]>,
    ) -> [f64; 3] {
        let [u, w, q] = nu;
        let (m, xg, zg) = (mp.mass, mp.xg, mp.zg);
        let im = surface::immersion(&self.spheres, self.buoyancy, depth, s, co);
        let [a11, a33, a55] = self.added(im.phi);
        let mass = Matrix3::new(
            m + a11,
            0.0,
            m * zg,
            0.0,
            m + a33,
            -m * xg,
            m * zg,
            -m * xg,
            mp.iy + a55,
        );
        let c = [
            m * (w * q - xg * q * q) + a33 * w * q,
            m * (-u * q - zg * q * q) - a11 * u * q,
            m * zg * w * q + m * xg * u * q + (a11 - a33) * u * w,
        ];
        let mut dmp = self.damping(nu);
        if !im.submerged {
            for d in &mut dmp {
                *d *= im.phi;
            }
        }
        let gr = self.restoring(mp, &im, s, co);
        let mut rhs = -Vector3::new(
            c[0] + dmp[0] + gr[0],
            c[1] + dmp[1] + gr[1],
            c[2] + dmp[2] + gr[2],
        );
        if let Some(f) = extra {
            rhs += Vector3::from(f);
        }
        solve3(&mass, &rhs)
    }

    /// Eqs. 44–46: `[Ẋ, Ż, θ̇]`.
    #[inline]
    pub fn kinematics(theta: f64, nu: [f64; 3]) -> [f64; 3] {
        let (s, c) = theta.sin_cos();
        Self::kinematics_at(s, c, nu)
    }

    /// [`Body::kinematics`] with the pitch given as `(sin θ, cos θ)`.
    #[inline]
    pub fn kinematics_at(s: f64, c: f64, nu: [f64; 3]) -> [f64; 3] {
        let [u, w, q] = nu;
        [u * c + w * s, -u * s + w * c, q]
    }

    /// Kinetic energy `½ νᵀ M ν` [J] with the whole added mass (submerged).
    pub fn kinetic_energy(&self, vw: [f64; 2], nu: [f64; 3]) -> f64 {
        self.kinetic_energy_immersed(vw, 1.0, nu)
    }

    /// Kinetic energy `½ νᵀ (M_RB + φ M_A) ν` [J] with immersed fraction `phi`.
    pub fn kinetic_energy_immersed(&self, vw: [f64; 2], phi: f64, nu: [f64; 3]) -> f64 {
        let mp = self.mass_properties(vw);
        let [u, w, q] = nu;
        let [a11, a33, a55] = self.added(phi);
        0.5 * ((mp.mass + a11) * u * u
            + (mp.mass + a33) * w * w
            + (mp.iy + a55) * q * q
            + 2.0 * mp.mass * mp.zg * u * q
            - 2.0 * mp.mass * mp.xg * w * q)
    }

    /// Potential energy of weight and buoyancy [J] (its gradient through the kinematics is
    /// G): `−(W − B) Z + W xg sin θ − W zg cos θ` submerged; across the surface each sphere's
    /// buoyancy contributes `B_n r_n F(Z_n / r_n)`, F the integral of the immersed fraction;
    /// the external buoyancy `F_e Z`; the floor's springs `½ k δ²` at the corners in it.
    pub fn potential_energy(&self, vw: [f64; 2], depth: f64, theta: f64) -> f64 {
        let mp = self.mass_properties(vw);
        let (s, c) = theta.sin_cos();
        let mut weight = -mp.weight * depth + mp.weight * mp.xg * s - mp.weight * mp.zg * c
            + self.external_buoyancy * depth;
        if let Some(f) = &self.floor {
            let contact = f.potential(depth, s, c);
            if contact > 0.0 {
                weight += contact;
            }
        }
        if self.immersion(depth, theta).submerged {
            return weight + self.buoyancy * depth;
        }
        let buoyancy: f64 = self
            .spheres
            .iter()
            .map(|sp| {
                sp.buoyancy
                    * sp.r
                    * surface::immersed_fraction_integral(sp.depth(depth, s, c) / sp.r)
            })
            .sum();
        weight + buoyancy
    }
}

/// Solve the 3 × 3 system by Cramer's rule (M is symmetric positive definite here).
#[inline]
fn solve3(m: &Matrix3<f64>, b: &Vector3<f64>) -> [f64; 3] {
    let det = m.determinant();
    let mut out = [0.0; 3];
    for (k, o) in out.iter_mut().enumerate() {
        let mut mk = *m;
        mk.set_column(k, b);
        *o = mk.determinant() / det;
    }
    out
}

/// [`antiderivatives`] at `s = 1`, as its general formula evaluates there: `u = 0`, so
/// `(½ (0 + asin 1), −0/3, (asin 1 − 0)/8, −0/3 + 0)`.
const END_ANTIDERIVATIVES: (f64, f64, f64, f64) = (
    0.5 * std::f64::consts::FRAC_PI_2,
    -0.0,
    std::f64::consts::FRAC_PI_2 / 8.0,
    0.0,
);

/// The pieces of `[−1, 1]` on which `f(s) = α − β s` keeps its sign: the cut points and how
/// many of them there are (2: one piece; 3: split at s* = α/β).
pub(crate) fn strip_pieces(alpha: f64, beta: f64) -> ([f64; 3], usize) {
    if beta != 0.0 {
        let s_star = alpha / beta;
        if s_star > -1.0 && s_star < 1.0 {
            return ([-1.0, s_star, 1.0], 3);
        }
    }
    ([-1.0, 1.0, 1.0], 2)
}

/// `J0 = ∫ √(1−s²) f|f| ds` and `J1 = ∫ s √(1−s²) f|f| ds` over `[−1, 1]` with
/// `f(s) = α − β s`, in closed form: split where f changes sign (s* = α/β), and on each piece
/// `f² = α² − 2αβ s + β² s²` against the antiderivatives of `s^k √(1−s²)`, k = 0…3.
pub fn strip_integrals(alpha: f64, beta: f64) -> (f64, f64) {
    let (cuts, n) = strip_pieces(alpha, beta);
    let (a2, ab2, b2) = (alpha * alpha, 2.0 * alpha * beta, beta * beta);
    let (mut j0, mut j1) = (0.0, 0.0);
    for k in 0..n - 1 {
        let (lo, hi) = (cuts[k], cuts[k + 1]);
        let mid = 0.5 * (lo + hi);
        let sign = if alpha - beta * mid >= 0.0 { 1.0 } else { -1.0 };
        let (f0, f1, f2, f3) = antiderivatives(hi);
        let (g0, g1, g2, g3) = antiderivatives(lo);
        let (d0, d1, d2, d3) = (f0 - g0, f1 - g1, f2 - g2, f3 - g3);
        j0 += sign * (a2 * d0 - ab2 * d1 + b2 * d2);
        j1 += sign * (a2 * d1 - ab2 * d2 + b2 * d3);
    }
    (j0, j1)
}

/// `∫ s^k √(1−s²) ds`, k = 0…3, at `s` in `[−1, 1]`. At the ends, where the root vanishes,
/// they are `(±π/4, 0, ±π/16, 0)`: returned as such (the same numbers the general formula
/// gives there, without its arcsine and square root), since most strips are cut at the ends
/// only.
#[inline]
fn antiderivatives(s: f64) -> (f64, f64, f64, f64) {
    if s == 1.0 {
        return END_ANTIDERIVATIVES;
    }
    if s == -1.0 {
        let (a, b, c, d) = END_ANTIDERIVATIVES;
        return (-a, b, -c, d);
    }
    let u = (1.0 - s * s).max(0.0);
    let r = u.sqrt();
    let asin = s.clamp(-1.0, 1.0).asin();
    let u32_ = u * r;
    (
        0.5 * (s * r + asin),
        -u32_ / 3.0,
        (asin - s * r * (1.0 - 2.0 * s * s)) / 8.0,
        -u32_ / 3.0 + u32_ * u / 5.0,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn notional() -> Body {
        Body::from_params(&Params::notional().unwrap()).unwrap()
    }

    #[test]
    fn added_mass_of_the_notional_hull() {
        // docs/model.md §7.2: l = 0.68 m, d = 0.1 m, ρ = 1000: −0.1334 kg, −3.312 kg, −0.06719 kg m².
        let a = AddedMass::prolate_ellipsoid(0.68, 0.1, 1000.0);
        assert!((a.x_udot - -0.1334).abs() < 0.00005, "{a:?}");
        assert!((a.z_wdot - -3.312).abs() < 0.0005, "{a:?}");
        assert!((a.m_qdot - -0.06719).abs() < 0.000005, "{a:?}");
    }

    #[test]
    fn added_mass_tends_to_the_slender_body_limits() {
        // A long thin ellipsoid: axial added mass → 0, transverse → the displaced mass.
        let a = AddedMass::prolate_ellipsoid(100.0, 1.0, 1000.0);
        let m_f = 4.0 / 3.0 * PI * 1000.0 * 50.0 * 0.25;
        assert!(-a.x_udot / m_f < 0.002);
        assert!((-a.z_wdot / m_f - 1.0).abs() < 0.002);
    }

    #[test]
    fn static_pitch_and_neutral_buoyancy_of_the_notional_vehicle() {
        let b = notional();
        let vw = [0.4 * 250e-6; 2];
        let theta = b.static_pitch(vw).to_degrees();
        assert!((theta - -7.6).abs() < 0.05, "static pitch {theta}°");
        // Neutral with 0.8 Vt of water in total (docs/model.md §10.1, Table 3's lost keel).
        let v = b.neutral_water_volume();
        assert!(
            (v / 250e-6 - 0.8).abs() < 2e-3,
            "neutral at {} Vt",
            v / 250e-6
        );
        let mp = b.mass_properties(vw);
        assert!(((mp.weight - b.buoyancy) / b.buoyancy).abs() < 2e-4);
        // At rest in that pose the accelerations vanish.
        let acc = b.accelerations(vw, 5.0, b.static_pitch(vw), [0.0; 3]);
        assert!(acc.iter().all(|a| a.abs() < 2e-3), "{acc:?}");
    }

    #[test]
    fn a_mirrored_layout_has_zero_pitch() {
        // Mirror every component about the hull centre (and the tanks with them): xg = 0.
        let p = Params::notional().unwrap();
        let mut comps = p.components.clone();
        let mut mirrored = comps.clone();
        for c in &mut mirrored {
            c.x = 2.0 * 0.34 - c.x;
            c.name.push_str("_m");
            c.tank = None;
        }
        comps.extend(mirrored);
        let hull = p.hull.unwrap();
        let fore = p.tank_component(Tank::Fore).unwrap();
        let aft = p.tank_component(Tank::Aft).unwrap();
        // Water only in symmetric pairs: give both tanks equal fills.
        let b = Body::new(
            &comps,
            (fore.x, fore.z),
            (aft.x, aft.z),
            1000.0,
            9.81,
            hull.length,
            hull.width,
            0.34,
            0.25,
            1.2,
        );
        // The tanks are at 0.595 and 0.085, symmetric about 0.34: equal water keeps xg = 0.
        let theta = b.static_pitch([1e-4, 1e-4]);
        assert!(theta.abs() < 1e-12, "{theta}");
    }

    #[test]
    fn tank_depths_follow_the_pose() {
        let b = notional();
        let [f, a] = b.tank_depths(5.0, 0.0);
        assert!(
            (f - (5.0 + b.tanks[0].1)).abs() < 1e-15 && (a - (5.0 + b.tanks[1].1)).abs() < 1e-15
        );
        // Nose down 90°: the fore tank is x_f below the CB.
        let [f, _] = b.tank_depths(5.0, -PI / 2.0);
        assert!((f - (5.0 + b.tanks[0].0)).abs() < 1e-12);
    }

    /// Composite Gauss–Legendre on pieces split at the kink: an independent check of the
    /// closed form.
    fn numeric(alpha: f64, beta: f64) -> (f64, f64) {
        let f =
            |s: f64| (1.0 - s * s).max(0.0).sqrt() * (alpha - beta * s) * (alpha - beta * s).abs();
        let mut cuts = vec![-1.0, 1.0];
        if beta != 0.0 && (alpha / beta).abs() < 1.0 {
            cuts.insert(1, alpha / beta);
        }
        let (x, w) = (
            [
                -0.906_179_845_938_664,
                -0.538_469_310_105_683,
                0.0,
                0.538_469_310_105_683,
                0.906_179_845_938_664,
            ],
            [
                0.236_926_885_056_189,
                0.478_628_670_499_366,
                0.568_888_888_888_889,
                0.478_628_670_499_366,
                0.236_926_885_056_189,
            ],
        );
        let (mut j0, mut j1) = (0.0, 0.0);
        for piece in cuts.windows(2) {
            // Cosine-graded panels resolve the square-root ends.
            let n = 4000;
            for k in 0..n {
                let t0 = piece[0]
                    + (piece[1] - piece[0]) * (1.0 - (PI * k as f64 / n as f64).cos()) / 2.0;
                let t1 = piece[0]
                    + (piece[1] - piece[0]) * (1.0 - (PI * (k + 1) as f64 / n as f64).cos()) / 2.0;
                let (m, h) = (0.5 * (t0 + t1), 0.5 * (t1 - t0));
                for i in 0..5 {
                    let s = m + h * x[i];
                    j0 += w[i] * h * f(s);
                    j1 += w[i] * h * s * f(s);
                }
            }
        }
        (j0, j1)
    }

    #[test]
    fn strip_integrals_match_quadrature() {
        for (alpha, beta) in [
            (1.0, 0.0),
            (0.0, 1.0),
            (0.3, 0.9),
            (-0.2, 0.05),
            (0.5, -2.0),
            (-1.5, 0.7),
            (0.0, 0.0),
        ] {
            let (j0, j1) = strip_integrals(alpha, beta);
            let (n0, n1) = numeric(alpha, beta);
            let scale = (alpha * alpha + beta * beta).max(1e-300);
            assert!(
                (j0 - n0).abs() < 1e-9 * scale,
                "J0({alpha}, {beta}) = {j0} vs {n0}"
            );
            assert!(
                (j1 - n1).abs() < 1e-9 * scale,
                "J1({alpha}, {beta}) = {j1} vs {n1}"
            );
        }
        // q = 0: J0 = α|α| π/2, the thesis' FN with CN = (Ap/Ar) Cdn sin²α (eq. 35–37).
        let (j0, j1) = strip_integrals(0.7, 0.0);
        assert!((j0 - 0.49 * PI / 2.0).abs() < 1e-14 && j1.abs() < 1e-14);
    }

    #[test]
    fn heave_damping_is_the_thesis_normal_force_when_not_pitching() {
        // Dz = ½ ρ Ap Cdn w|w| with Ap = π l d / 4 (eq. 37 with eq. 35 and U sin α = w).
        let b = notional();
        let w = 0.3;
        let d = b.damping([0.0, w, 0.0]);
        let ap = PI * b.length * b.width / 4.0;
        assert!((d[1] - 0.5 * 1000.0 * ap * 1.2 * w * w).abs() < 1e-12);
    }

    #[test]
    fn damping_dissipates() {
        // νᵀ D ≥ 0 for any velocity: one crossflow coefficient for both strip integrals.
        let b = notional();
        for u in [-0.5, 0.0, 0.3] {
            for w in [-0.4, -0.01, 0.0, 0.2] {
                for q in [-2.0, -0.1, 0.0, 0.5, 3.0] {
                    let d = b.damping([u, w, q]);
                    assert!(
                        u * d[0] + w * d[1] + q * d[2] >= -1e-15,
                        "{u} {w} {q}: {d:?}"
                    );
                }
            }
        }
    }
}
