//! The VBS against a consumable compressed-air buoyancy system, CABS (thesis §4, docs/model.md §5).
//!
//! Both have the same water volume limit Vw,max. The CABS tank fills completely, so its volume
//! is Vw,max; the VBS tank is `Vt = Vw,max / H` for a VBS fill-fraction limit H, precharged by
//! eq. 3 at the cycle depth.

use super::{AnalysisError, in_range};
use crate::params::{Environment, precharge_rule};
use serde::Serialize;

/// Li-Po volumetric energy density of the thesis: 1.2 MJ/L [J/m³].
pub const LIPO_ENERGY_DENSITY: f64 = 1.2e9;
/// Specific gas constant of air [J/(kg K)].
pub const R_AIR: f64 = 287.05;
/// Air temperature [K].
pub const T_AIR: f64 = 293.15;

/// Inputs of the comparison.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CabsInput {
    /// Cycle depth Z [m] (also the design depth of the precharge, eq. 3).
    pub depth: f64,
    /// VBS fill-fraction limit H [1].
    pub fill: f64,
    /// Compressed-air tank pressure limit P_CABS [Pa].
    pub cabs_pressure: f64,
    /// Number of cycles N.
    pub cycles: f64,
    /// Average VBS efficiency β̄ [1].
    pub efficiency: f64,
    /// Water volume limit Vw,max [m³].
    pub water_volume: f64,
    /// Safety factor σ of eq. 3.
    pub safety_factor: f64,
    /// Battery energy density ε [J/m³].
    pub energy_density: f64,
    /// Gas constant of air [J/(kg K)].
    pub r_air: f64,
    /// Temperature [K].
    pub temperature: f64,
}

/// The comparison (docs/interfaces.md §3.1, `vbs analyze cabs`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Cabs {
    /// `Wgas(Vw,max) = Pg0 Vt ln(Vt/(Vt − Vw,max))` of the VBS tank [J]: the ideal energy per
    /// cycle, the isothermal work of compressing the captive air (the pump's output, not the
    /// battery's: it does not depend on the efficiency; see `vbs_battery_energy_per_cycle_j`).
    pub vbs_energy_per_cycle_j: f64,
    /// `Wgas / β̄` [J]: the electrical energy drawn from the battery per cycle at the average
    /// efficiency used (what eq. 21 stores, per cycle).
    pub vbs_battery_energy_per_cycle_j: f64,
    /// `Wgas − Patm Vw,max`, the gauge-based figure the thesis compares at H → 0 [J].
    pub vbs_gauge_energy_per_cycle_j: f64,
    /// `(Pg0 − Patm) Vw,max` [J].
    pub cabs_energy_per_cycle_j: f64,
    /// `N Wgas / (β̄ ε) + Vt − Vw,max` (eq. 21) [m³].
    pub vbs_storage_volume_m3: f64,
    /// `N Pg0 Vw,max / (P_CABS − Pg0)` (eq. 20) [m³].
    pub cabs_storage_volume_m3: f64,
    /// The β̄ at which both storage volumes are equal; null where even β̄ = 1 loses.
    pub break_even_efficiency: Option<f64>,
    /// Whether no efficiency ≤ 1 lets the VBS win (the captive air alone is too big).
    pub vbs_cannot_win: bool,
    /// The β̄ used [1].
    pub efficiency_used: f64,
    /// The precharge, eq. 3 at the cycle depth [Pa].
    pub precharge_pa: f64,
    /// The VBS tank volume Vw,max/H [m³].
    pub tank_volume_m3: f64,
    /// Air blown per ascent by the CABS, eq. 19 [kg].
    pub air_mass_per_cycle_kg: f64,
    /// Vw,max [m³].
    pub water_volume_m3: f64,
}

/// Compare, per docs/interfaces.md §3.1.
pub fn compare(env: &Environment, c: &CabsInput) -> Result<Cabs, AnalysisError> {
    let depth = in_range("--depth", c.depth, |z| z >= 0.0, ">= 0 m")?;
    let h = in_range("--fill", c.fill, |h| h > 0.0 && h < 1.0, "0 < H < 1")?;
    let n = in_range("--cycles", c.cycles, |n| n >= 1.0, ">= 1")?;
    let beta = in_range(
        "--efficiency",
        c.efficiency,
        |b| b > 0.0 && b <= 1.0,
        "0 < B <= 1",
    )?;
    let vw = in_range("--water-volume", c.water_volume, |v| v > 0.0, "> 0 m^3")?;
    let pg0 = precharge_rule(c.safety_factor, depth, env);
    let p_cabs = super::finite("--cabs-pressure", c.cabs_pressure)?;
    if p_cabs <= pg0 {
        return Err(AnalysisError::bad(
            "--cabs-pressure",
            p_cabs,
            format!(
                "the compressed air must be above the ballast tank's precharge at {depth} m, {pg0:.1} Pa"
            ),
            format!("> {pg0:.1} Pa"),
        ));
    }
    let vt = vw / h;
    let wgas = pg0 * vt * (vt / (vt - vw)).ln();
    let captive = vt - vw;
    let vs_cabs = n * pg0 * vw / (p_cabs - pg0);
    let vs_vbs = n * wgas / (beta * c.energy_density) + captive;
    // Vs,VBS(β) = Vs,CABS ⇔ β = N Wgas / (ε (Vs,CABS − (Vt − Vw))).
    let margin = vs_cabs - captive;
    let break_even = if margin > 0.0 {
        let b = n * wgas / (c.energy_density * margin);
        (b <= 1.0).then_some(b)
    } else {
        None
    };
    Ok(Cabs {
        vbs_energy_per_cycle_j: wgas,
        vbs_battery_energy_per_cycle_j: wgas / beta,
        vbs_gauge_energy_per_cycle_j: wgas - env.p_atm * vw,
        cabs_energy_per_cycle_j: (pg0 - env.p_atm) * vw,
        vbs_storage_volume_m3: vs_vbs,
        cabs_storage_volume_m3: vs_cabs,
        break_even_efficiency: break_even,
        vbs_cannot_win: break_even.is_none(),
        efficiency_used: beta,
        precharge_pa: pg0,
        tank_volume_m3: vt,
        air_mass_per_cycle_kg: pg0 * vw / (c.r_air * c.temperature),
        water_volume_m3: vw,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env() -> Environment {
        Environment {
            rho: 1000.0,
            g: 9.81,
            p_atm: 101_325.0,
            floor_depth: None,
        }
    }

    fn input(depth: f64, fill: f64, p: f64, beta: f64) -> CabsInput {
        CabsInput {
            depth,
            fill,
            cabs_pressure: p,
            cycles: 20.0,
            efficiency: beta,
            water_volume: 1.0,
            safety_factor: 1.1,
            energy_density: LIPO_ENERGY_DENSITY,
            r_air: R_AIR,
            temperature: T_AIR,
        }
    }

    #[test]
    fn formulas_by_hand_at_30m() {
        let c = compare(&env(), &input(30.0, 0.8, 350e5, 0.5)).unwrap();
        let pg0 = 435_187.5;
        let vt: f64 = 1.0 / 0.8;
        let wgas = pg0 * vt * (vt / (vt - 1.0)).ln();
        assert!((c.vbs_energy_per_cycle_j - wgas).abs() < 1e-6);
        // The battery's energy is the gas work over the efficiency; it scales with 1/β̄ and
        // the gas work does not.
        assert!((c.vbs_battery_energy_per_cycle_j - wgas / c.efficiency_used).abs() < 1e-6);
        assert!((c.cabs_energy_per_cycle_j - (pg0 - 101_325.0)).abs() < 1e-9);
        assert!((c.cabs_storage_volume_m3 - 20.0 * pg0 / (350e5 - pg0)).abs() < 1e-12);
        assert!((c.vbs_storage_volume_m3 - (20.0 * wgas / (0.5 * 1.2e9) + 0.25)).abs() < 1e-12);
        // Eq. 19 and eq. 20 agree: N m_air R T / (P − Pg0) is the same volume.
        let m = c.air_mass_per_cycle_kg;
        assert!(
            (20.0 * m * R_AIR * T_AIR / (350e5 - pg0) - c.cabs_storage_volume_m3).abs() < 1e-12
        );
    }

    #[test]
    fn break_even_makes_the_volumes_equal() {
        let base = input(60.0, 0.8, 350e5, 0.5);
        let c = compare(&env(), &base).unwrap();
        let b = c
            .break_even_efficiency
            .expect("at 60 m, H = 0.8 the VBS can win");
        let at_b = compare(
            &env(),
            &CabsInput {
                efficiency: b,
                ..base
            },
        )
        .unwrap();
        assert!((at_b.vbs_storage_volume_m3 - at_b.cabs_storage_volume_m3).abs() < 1e-12);
    }

    #[test]
    fn thesis_claim_15_percent_is_checked_not_forced() {
        // docs/model.md §5: the thesis' "about 15 % suffices at 350 bar, N = 20, depth limits over 30 m"
        // holds at H ≈ 0.9 for 30 m, and at H = 0.8 only near 60 m.
        let at = |z: f64, h: f64| compare(&env(), &input(z, h, 350e5, 0.5)).unwrap();
        let b30_09 = at(30.0, 0.9).break_even_efficiency.unwrap();
        assert!(b30_09 < 0.17, "30 m, H 0.9: {b30_09}");
        let c30_08 = at(30.0, 0.8);
        assert!(
            c30_08.break_even_efficiency.is_none_or(|b| b > 0.2),
            "30 m, H 0.8: {:?}",
            c30_08.break_even_efficiency
        );
        let b60_08 = at(60.0, 0.8).break_even_efficiency.unwrap();
        assert!(b60_08 < 0.2, "60 m, H 0.8: {b60_08}");
    }

    #[test]
    fn gauge_energy_approaches_cabs_as_h_vanishes() {
        // Fig. 8: as H → 0 the VBS curve approaches the CABS curve.
        let c = compare(&env(), &input(30.0, 1e-4, 350e5, 0.5)).unwrap();
        let rel = (c.vbs_gauge_energy_per_cycle_j - c.cabs_energy_per_cycle_j)
            / c.cabs_energy_per_cycle_j;
        assert!(rel.abs() < 1e-3, "{rel}");
        let c8 = compare(&env(), &input(30.0, 0.8, 350e5, 0.5)).unwrap();
        assert!(c8.vbs_gauge_energy_per_cycle_j > c8.cabs_energy_per_cycle_j);
    }

    #[test]
    fn hopeless_cases_are_flagged() {
        // At the surface a 350 bar CABS stores 20 cycles in 20 × 1.1 Patm / (350 bar) = 0.064 m³
        // per m³ of water; a VBS at H = 0.5 has 1 m³ of captive air alone.
        let c = compare(&env(), &input(0.0, 0.5, 350e5, 1.0)).unwrap();
        assert!(c.cabs_storage_volume_m3 < 0.07 && c.tank_volume_m3 - c.water_volume_m3 > 0.99);
        assert!(c.vbs_cannot_win && c.break_even_efficiency.is_none());
        let e = compare(&env(), &input(30.0, 0.8, 4e5, 0.5)).unwrap_err();
        assert!(e.to_string().contains("--cabs-pressure"), "{e}");
        assert!(compare(&env(), &input(30.0, 1.0, 350e5, 0.5)).is_err());
    }
}
