//! The floor the hull rests on (a pool's, docs/model.md §7.9): a flat, horizontal floor at
//! depth `Z_f`, touched by the hull's two ends on its keel line — the bottom corners of the
//! cylinder of the hull's length and width, `(x_c ± l/2, hull axis + d/2)` — each with a
//! normal spring and damper while it is in the floor.
//!
//! Corner `j` at `(x_j, z_j)` from the CB is `δ_j = Z − x_j sin θ + z_j cos θ − Z_f` into the
//! floor, moving into it at `δ̇_j = −u sin θ + w cos θ − ℓ_j q` with the lever
//! `ℓ_j = x_j cos θ + z_j sin θ`. In contact it is pushed up (in the earth frame) by
//! `F_j = k δ_j + c δ̇_j`, whose generalised force in body axes is `F_j [sin θ, −cos θ, ℓ_j]`
//! (its power is `−F_j δ̇_j`), and held back along the floor by a light friction
//! `T_j = −μ_v k δ_j v_j`, a Coulomb friction `μ k δ_j` regularised over a slip speed
//! (`μ_v = μ / v_s`), at the corner's horizontal speed `v_j = u cos θ + w sin θ + ℓ′_j q`,
//! `ℓ′_j = −x_j sin θ + z_j cos θ`: generalised `T_j [cos θ, sin θ, ℓ′_j]`, power `T_j v_j`. The
//! spring is the gradient of `½ k δ_j²`; the damper and the friction only take energy out
//! (`c δ̇_j² + μ_v k δ_j v_j²`).

/// How far one corner sinks into the floor carrying the largest excess weight the tanks can
/// make (both tanks full) [m]: the stiffness is that weight over this (both corners: half).
pub const FLOOR_PENETRATION_M: f64 = 1e-3;

/// The floor's friction per unit normal load and sliding speed `μ_v = μ / v_s` [s/m]: a
/// Coulomb coefficient μ = 0.3 (wet plastic on pool tiles) regularised over v_s = 5 cm/s, the
/// speed at which a hull slides after touching down at a pitch. Light: a hull resting with
/// half a newton slows from sliding with a time constant `(m + A11)/(μ_v W′)` of about 0.7 s,
/// and a nearly neutral one (little load) hardly at all.
pub const FLOOR_FRICTION_S_PER_M: f64 = 0.3 / 0.05;

/// The floor and the hull's contact with it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Floor {
    /// Depth of the floor `Z_f` [m].
    pub depth: f64,
    /// The hull's ends on its keel line, `[fore, aft]`: (forward of, below) the CB [m].
    pub corners: [(f64, f64); 2],
    /// Normal stiffness `k` of each corner [N/m].
    pub stiffness: f64,
    /// Normal damping `c` of each corner [N s/m] (0: a lossless contact, for energy checks).
    pub damping: f64,
    /// Friction per unit normal load and speed `μ_v` [s/m] (0: a frictionless floor).
    pub friction: f64,
}

/// The derivatives of the contact's generalised force `[X, Z, M]` (body axes) with respect
/// to the depth, the pitch and the velocities `[u, w, q]`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactSlopes {
    /// `∂f/∂Z`.
    pub depth: [f64; 3],
    /// `∂f/∂θ`.
    pub pitch: [f64; 3],
    /// `∂f/∂u`, `∂f/∂w`, `∂f/∂q`.
    pub velocity: [[f64; 3]; 3],
}

impl Floor {
    /// The floor at `depth` [m] for a hull of length `length` and width `width` centred at
    /// `(centre_x, axis_z)` from the CB [m]. The stiffness holds one corner carrying
    /// `largest_excess_n` [N] (the weight less the buoyancy with both tanks full; at least
    /// 5 % of the buoyancy `buoyancy_n`, for a vehicle that floats even then) at
    /// [`FLOOR_PENETRATION_M`]; the damping makes the heave on both corners critically damped
    /// for the heaviest vehicle, `heave_mass_kg` (mass with both tanks full plus the heave
    /// added mass): `c = 2 √(k m/2)`. Lighter, or on one corner (less mass to stop), or in
    /// pitch (ζ = √(m l²/(4 I)) ≈ 2.4 for the pool prototype), the contact is overdamped.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        depth: f64,
        length: f64,
        width: f64,
        centre_x: f64,
        axis_z: f64,
        largest_excess_n: f64,
        buoyancy_n: f64,
        heave_mass_kg: f64,
    ) -> Self {
        let (a, b) = (length / 2.0, width / 2.0);
        let load = largest_excess_n.max(0.05 * buoyancy_n);
        let stiffness = load / FLOOR_PENETRATION_M;
        Self {
            depth,
            corners: [(centre_x + a, axis_z + b), (centre_x - a, axis_z + b)],
            stiffness,
            damping: 2.0 * (stiffness * heave_mass_kg / 2.0).sqrt(),
            friction: FLOOR_FRICTION_S_PER_M,
        }
    }

    /// How far each corner is into the floor with the CB at `depth` and pitch
    /// `(sin θ, cos θ)` [m] (negative: above it).
    #[inline]
    pub fn penetrations(&self, depth: f64, s: f64, c: f64) -> [f64; 2] {
        self.corners
            .map(|(x, z)| depth - x * s + z * c - self.depth)
    }

    /// The levers `ℓ_j = x_j cos θ + z_j sin θ` [m]: each corner's horizontal distance
    /// forward of the CB.
    #[inline]
    fn levers(&self, s: f64, c: f64) -> [f64; 2] {
        self.corners.map(|(x, z)| x * c + z * s)
    }

    /// `ℓ′_j = ∂ℓ_j/∂θ = −x_j sin θ + z_j cos θ` [m]: each corner's depth below the CB.
    #[inline]
    fn heights(&self, s: f64, c: f64) -> [f64; 2] {
        self.corners.map(|(x, z)| -x * s + z * c)
    }

    /// How fast each corner slides forward along the floor at velocities `nu` [m/s].
    #[inline]
    pub fn sliding_speeds(&self, s: f64, c: f64, nu: [f64; 3]) -> [f64; 2] {
        let [u, w, q] = nu;
        let xdot = u * c + w * s;
        self.heights(s, c).map(|h| xdot + h * q)
    }

    /// The friction on each corner in contact along the floor [N] (forward positive).
    #[inline]
    pub fn friction_forces(
        &self,
        depth: f64,
        s: f64,
        c: f64,
        nu: [f64; 3],
        contact: [bool; 2],
    ) -> [f64; 2] {
        let d = self.penetrations(depth, s, c);
        let v = self.sliding_speeds(s, c, nu);
        [0, 1].map(|j| {
            if contact[j] {
                -self.friction * self.stiffness * d[j] * v[j]
            } else {
                0.0
            }
        })
    }

    /// How fast each corner moves into the floor at velocities `nu = [u, w, q]` [m/s].
    #[inline]
    pub fn penetration_rates(&self, s: f64, c: f64, nu: [f64; 3]) -> [f64; 2] {
        let [u, w, q] = nu;
        let zdot = -u * s + w * c;
        self.levers(s, c).map(|l| zdot - l * q)
    }

    /// The normal force on each corner [N] (upward; 0 off the floor, `contact[j]` false).
    /// In contact it is `k δ + c δ̇` as it stands: the corner's mode, not the sign of the force,
    /// says whether it touches (the events at `δ = 0` switch it).
    #[inline]
    pub fn normal_forces(
        &self,
        depth: f64,
        s: f64,
        c: f64,
        nu: [f64; 3],
        contact: [bool; 2],
    ) -> [f64; 2] {
        let d = self.penetrations(depth, s, c);
        let r = self.penetration_rates(s, c, nu);
        [0, 1].map(|j| {
            if contact[j] {
                self.stiffness * d[j] + self.damping * r[j]
            } else {
                0.0
            }
        })
    }

    /// The generalised force of the contact in body axes `[X, Z, M]` (M nose up): the normal
    /// forces and the friction.
    #[inline]
    pub fn force(&self, depth: f64, s: f64, c: f64, nu: [f64; 3], contact: [bool; 2]) -> [f64; 3] {
        let f = self.normal_forces(depth, s, c, nu, contact);
        let t = self.friction_forces(depth, s, c, nu, contact);
        let l = self.levers(s, c);
        let h = self.heights(s, c);
        let (normal, along) = (f[0] + f[1], t[0] + t[1]);
        [
            normal * s + along * c,
            -normal * c + along * s,
            f[0] * l[0] + f[1] * l[1] + t[0] * h[0] + t[1] * h[1],
        ]
    }

    /// The contact's potential energy `Σ ½ k δ_j²` over the corners in the floor [J] (the
    /// spring's, whether or not the corner's mode has switched yet: continuous in the state).
    pub fn potential(&self, depth: f64, s: f64, c: f64) -> f64 {
        self.penetrations(depth, s, c)
            .iter()
            .filter(|d| **d > 0.0)
            .map(|d| 0.5 * self.stiffness * d * d)
            .sum()
    }

    /// The power the damper and the friction take out, `Σ c δ̇_j² + μ_v k δ_j v_j²` over the
    /// corners in contact [W].
    pub fn dissipation(&self, depth: f64, s: f64, c: f64, nu: [f64; 3], contact: [bool; 2]) -> f64 {
        let d = self.penetrations(depth, s, c);
        let r = self.penetration_rates(s, c, nu);
        let v = self.sliding_speeds(s, c, nu);
        (0..2)
            .filter(|&j| contact[j])
            .map(|j| {
                self.damping * r[j] * r[j] + self.friction * self.stiffness * d[j] * v[j] * v[j]
            })
            .sum()
    }

    /// The derivatives of [`Floor::force`] at the corners' penetrations `d`: with
    /// `F_j = k δ_j + c δ̇_j` along `N_j = [sin θ, −cos θ, ℓ_j]` and `T_j = −μ_v k δ_j v_j` along
    /// `H_j = [cos θ, sin θ, ℓ′_j]` (`δ̇_j = −N_j · ν`, `v_j = H_j · ν`): `∂δ_j/∂θ = −ℓ_j`,
    /// `∂ℓ_j/∂θ = ℓ′_j`, `∂ℓ′_j/∂θ = −ℓ_j`, so `∂N_j/∂θ = [cos θ, sin θ, ℓ′_j] = H_j` and
    /// `∂H_j/∂θ = [−sin θ, cos θ, −ℓ_j] = −N_j`.
    pub fn slopes(
        &self,
        depth: f64,
        s: f64,
        c: f64,
        nu: [f64; 3],
        contact: [bool; 2],
    ) -> ContactSlopes {
        let f = self.normal_forces(depth, s, c, nu, contact);
        let t = self.friction_forces(depth, s, c, nu, contact);
        let d = self.penetrations(depth, s, c);
        let mut out = ContactSlopes::default();
        let (k, cd, mu) = (self.stiffness, self.damping, self.friction);
        for (j, &(x, z)) in self.corners.iter().enumerate() {
            if !contact[j] {
                continue;
            }
            let l = x * c + z * s;
            let h = -x * s + z * c;
            let n = [s, -c, l];
            let hh = [c, s, h];
            let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            // δ̇ = −N·ν, v = H·ν; ∂δ̇/∂θ = −H·ν, ∂v/∂θ = −N·ν.
            let (rate, slide) = (-dot(n, nu), dot(hh, nu));
            let df_dtheta = -k * l - cd * dot(hh, nu);
            let dt_dz = -mu * k * slide;
            let dt_dtheta = -mu * k * (-l * slide + d[j] * rate);
            for i in 0..3 {
                out.depth[i] += k * n[i] + dt_dz * hh[i];
                out.pitch[i] += df_dtheta * n[i] + f[j] * hh[i] + dt_dtheta * hh[i] - t[j] * n[i];
                for v in 0..3 {
                    // ∂F/∂ν_v = −c N_v; ∂T/∂ν_v = −μ_v k δ H_v.
                    out.velocity[v][i] += -cd * n[v] * n[i] - mu * k * d[j] * hh[v] * hh[i];
                }
            }
        }
        out
    }
}
