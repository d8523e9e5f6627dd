//! The body's accelerations differentiated with respect to the state they read (depth, pitch,
//! velocities, the tanks' water), for the vehicle's analytic Jacobian (`maneuver::jacobian`).
//!
//! With `ν̇ = M⁻¹ r`, `r = −(C(ν) ν + φ D(ν) + G(η))`: `∂ν̇/∂y = M⁻¹ (∂r/∂y − (∂M/∂y) ν̇)`. The
//! mass matrix moves with the water (`m`, `m xg`, `m zg` and `Iy` are linear in each tank's
//! water) and, across the surface, with the immersed fraction `φ` (the added mass); `φ`, the
//! immersed buoyancy `B′` and its moment move with the depth and the pitch
//! ([`surface::immersion_with_slopes`]).

use super::{Body, antiderivatives};
use crate::surface;
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;

/// `∂ν̇/∂(Z, θ, u, w, q, Vw_fore, Vw_aft)`, each a column `[∂u̇, ∂ẇ, ∂q̇]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelerationSlopes {
    /// With respect to the depth Z [1/s²].
    pub depth: [f64; 3],
    /// With respect to the pitch θ [m/(s² rad)].
    pub pitch: [f64; 3],
    /// With respect to u, w and q.
    pub velocity: [[f64; 3]; 3],
    /// With respect to the water volume of the fore and of the aft tank.
    pub water: [[f64; 3]; 2],
}

/// The strip integrals of [`super::strip_integrals`], `(J0, J1)`, and their derivatives
/// `[[∂J0/∂α, ∂J0/∂β], [∂J1/∂α, ∂J1/∂β]]`. Since `d(f|f|)/df = 2|f|`, they are
/// `2 ∫ s^k √(1−s²) |f| ds` with the signs of `∂f/∂α = 1`, `∂f/∂β = −s`, in closed form from the
/// same antiderivatives on the same pieces.
pub fn strip_integrals_with_slopes(alpha: f64, beta: f64) -> ((f64, f64), [[f64; 2]; 2]) {
    let (cuts, n) = super::strip_pieces(alpha, beta);
    let (a2, ab2, b2) = (alpha * alpha, 2.0 * alpha * beta, beta * beta);
    let (mut j0, mut j1) = (0.0, 0.0);
    // K_k = ∫ s^k √(1−s²) |f| ds.
    let (mut k0, mut k1, mut k2) = (0.0, 0.0, 0.0);
    for k in 0..n - 1 {
        let (lo, hi) = (cuts[k], cuts[k + 1]);
        let mid = 0.5 * (lo + hi);
        let sign = if alpha - beta * mid >= 0.0 { 1.0 } else { -1.0 };
        let (f0, f1, f2, f3) = antiderivatives(hi);
        let (g0, g1, g2, g3) = antiderivatives(lo);
        let (d0, d1, d2, d3) = (f0 - g0, f1 - g1, f2 - g2, f3 - g3);
        j0 += sign * (a2 * d0 - ab2 * d1 + b2 * d2);
        j1 += sign * (a2 * d1 - ab2 * d2 + b2 * d3);
        k0 += sign * (alpha * d0 - beta * d1);
        k1 += sign * (alpha * d1 - beta * d2);
        k2 += sign * (alpha * d2 - beta * d3);
    }
    ((j0, j1), [[2.0 * k0, -2.0 * k1], [2.0 * k1, -2.0 * k2]])
}

impl Body {
    /// `[∂D/∂u, ∂D/∂w, ∂D/∂q]` of [`Body::damping`] (zero with damping off).
    pub fn damping_slopes(&self, nu: [f64; 3]) -> [[f64; 3]; 3] {
        if !self.damping {
            return [[0.0; 3]; 3];
        }
        let [u, w, q] = nu;
        let (a, d, xc) = (self.length / 2.0, self.width, self.hull_centre);
        let ar = PI * d * d / 4.0;
        let dfa_du = self.rho * ar * self.axial_drag * u.abs();
        let (_, [[j0a, j0b], [j1a, j1b]]) = strip_integrals_with_slopes(w - q * xc, q * a);
        let k = 0.5 * self.rho * self.crossflow_drag * d * a;
        // α = w − q x_c and β = q a: ∂/∂w = ∂/∂α, ∂/∂q = −x_c ∂/∂α + a ∂/∂β.
        let (j0q, j1q) = (-xc * j0a + a * j0b, -xc * j1a + a * j1b);
        [
            [dfa_du, 0.0, 0.0],
            [0.0, k * j0a, -k * (xc * j0a + a * j1a)],
            [0.0, k * j0q, -k * (xc * j0q + a * j1q)],
        ]
    }

    /// The derivatives of [`Body::accelerations_in_contact`] at water `vw`, depth `depth`,
    /// pitch `theta`, velocities `nu` and the hull's corners `contact` in the floor, where the
    /// accelerations are `acc`.
    pub fn acceleration_slopes(
        &self,
        vw: [f64; 2],
        depth: f64,
        theta: f64,
        nu: [f64; 3],
        acc: [f64; 3],
        contact: [bool; 2],
    ) -> AccelerationSlopes {
        let [u, w, q] = nu;
        let mp = self.mass_properties(vw);
        let (m, mx, mz) = (mp.mass, mp.mass * mp.xg, mp.mass * mp.zg);
        let (s, c) = theta.sin_cos();
        let (im, sl) = surface::immersion_with_slopes(&self.spheres, self.buoyancy, depth, s, c);
        // The added mass per unit φ, and in force.
        let [b11, b33, b55] = self.added(1.0);
        let [a11, a33, a55] = self.added(im.phi);
        let mass = Matrix3::new(m + a11, 0.0, mz, 0.0, m + a33, -mx, mz, -mx, mp.iy + a55);
        let inv = mass.try_inverse().unwrap_or_else(Matrix3::zeros);
        let acc = Vector3::from(acc);
        // A column: M⁻¹ (∂r − ∂M ν̇), given ∂(C + φ D + G) (r is its negative) and ∂M.
        let column = |d_sum: Vector3<f64>, d_mass: Matrix3<f64>| -> [f64; 3] {
            let v = inv * (-d_sum - d_mass * acc);
            [v[0], v[1], v[2]]
        };
        // Through φ: the added mass in M and in C, and the damping.
        let damping = Vector3::from(self.damping(nu));
        let dc_dphi = Vector3::new(b33 * w * q, -b11 * u * q, (b11 - b33) * u * w);
        let dm_dphi = Matrix3::from_diagonal(&Vector3::new(b11, b33, b55));
        let total = self.buoyancy;
        let (dphi_dz, dphi_dth) = if total > 0.0 {
            (sl.buoyancy_depth / total, sl.buoyancy_pitch / total)
        } else {
            (0.0, 0.0)
        };
        let g = self.g;
        let wb = mp.weight - self.external_buoyancy - im.buoyancy;
        let dg_dz = Vector3::new(
            -s * sl.buoyancy_depth,
            c * sl.buoyancy_depth,
            -sl.moment_depth,
        );
        let dg_dth = Vector3::new(
            wb * c - s * sl.buoyancy_pitch,
            wb * s + c * sl.buoyancy_pitch,
            g * (mz * c - mx * s) - sl.moment_pitch,
        );
        // The floor's contact force f enters r as +f: its slopes count against ∂(C + φ D + G).
        let cs = match &self.floor {
            Some(f) if contact[0] || contact[1] => f.slopes(depth, s, c, nu, contact),
            _ => Default::default(),
        };
        let depth_col = column(
            dg_dz + (dc_dphi + damping) * dphi_dz - Vector3::from(cs.depth),
            dm_dphi * dphi_dz,
        );
        let pitch_col = column(
            dg_dth + (dc_dphi + damping) * dphi_dth - Vector3::from(cs.pitch),
            dm_dphi * dphi_dth,
        );
        // The velocities: C and φ D.
        let [dd_du, dd_dw, dd_dq] = self.damping_slopes(nu);
        let phi = im.phi;
        let dc = [
            Vector3::new(0.0, -m * q - a11 * q, mx * q + (a11 - a33) * w),
            Vector3::new(m * q + a33 * q, 0.0, mz * q + (a11 - a33) * u),
            Vector3::new(
                m * w - 2.0 * mx * q + a33 * w,
                -m * u - 2.0 * mz * q - a11 * u,
                mz * w + mx * u,
            ),
        ];
        let mut velocity = [[0.0; 3]; 3];
        for (k, dd) in [dd_du, dd_dw, dd_dq].into_iter().enumerate() {
            velocity[k] = column(
                dc[k] + Vector3::from(dd) * phi - Vector3::from(cs.velocity[k]),
                Matrix3::zeros(),
            );
        }
        // The water: m, m xg, m zg and Iy in M, C and G.
        let mut water = [[0.0; 3]; 2];
        let r = self.rho;
        for (k, &(xk, zk)) in self.tanks.iter().enumerate() {
            let d_mass = Matrix3::new(1.0, 0.0, zk, 0.0, 1.0, -xk, zk, -xk, xk * xk + zk * zk) * r;
            let d_c = Vector3::new(
                w * q - xk * q * q,
                -u * q - zk * q * q,
                zk * w * q + xk * u * q,
            ) * r;
            let d_g = Vector3::new(s, -c, zk * s + xk * c) * (r * g);
            water[k] = column(d_c + d_g, d_mass);
        }
        AccelerationSlopes {
            depth: depth_col,
            pitch: pitch_col,
            velocity,
            water,
        }
    }
}
