//! Efficiency along a fill (eqs. 15–16, Figs. 6–7).
//!
//! A fill from empty at constant voltage at the surface, up to `h_end = min(h_lim, h_p)`: it
//! stops at the tank rating when that binds, otherwise it approaches the stall exponentially
//! and is followed until the pump speed is below 1e-7 of its no-load speed (what remains of
//! `∫β dh` beyond that is below 1e-7). Fill time and energy are taken at `0.99 h_end`.

use super::{AnalysisError, in_range};
use crate::actuator::{Actuator, Input};
use crate::ode::Options;
use crate::tank::{Marker, Output, Q_EFFICIENCY, Q_ELECTRICAL, STATES, TankRun};
use serde::Serialize;

/// Speed (fraction of `E/Kb`) at which a stall-limited fill counts as complete.
pub const STALL_SPEED_FLOOR: f64 = 1e-7;

/// Instantaneous efficiency against fill fraction.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct EfficiencyCurve {
    /// Fill fraction [1].
    pub fill: Vec<f64>,
    /// Instantaneous efficiency β (eq. 15) [1].
    pub efficiency: Vec<f64>,
}

/// The efficiency analysis (docs/interfaces.md §3.1, `vbs analyze efficiency`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Efficiency {
    /// `β̄ = (1/h_end) ∫₀^h_end β dh` (eq. 16); null where the pump cannot start.
    pub average_efficiency: Option<f64>,
    /// The average of β over fills 0.4–0.8; null where the fill does not reach 0.8.
    pub average_efficiency_04_08: Option<f64>,
    /// The end of the fill, `min(h_lim, h_p)` (negative: the pump cannot start).
    pub fill_fraction_limit: f64,
    /// Time to `0.99 h_end` [s].
    pub fill_time_s: Option<f64>,
    /// Electrical energy `∫E i dt` to `0.99 h_end` [J].
    pub energy_j: Option<f64>,
    /// β against h, on an even grid of fills from 0 to h_end.
    pub curve: Option<EfficiencyCurve>,
    /// Beyond the interface, only where the pump can start (so that, where it cannot, every
    /// field but `fill_fraction_limit` is null as docs/interfaces.md §3.1 says).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub details: Option<EfficiencyDetails>,
}

/// What else the efficiency analysis reports.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EfficiencyDetails {
    /// The stall limit h_lim (eq. 14) at the surface.
    pub stall_fill_limit: f64,
    /// The tank-rating limit h_p.
    pub pressure_fill_limit: f64,
    /// What ends the fill.
    pub limited_by: crate::analysis::force::LimitedBy,
    /// The voltage [V].
    pub voltage_v: f64,
    /// The pump displacement [m³/rev].
    pub displacement_m3_per_rev: f64,
}

/// The efficiency study of one fill at `voltage` with the actuator's displacement.
/// `curve_points`: grid size of the returned curve (0: no curve).
pub fn efficiency(
    act: &Actuator,
    voltage: f64,
    rtol: f64,
    curve_points: usize,
) -> Result<Efficiency, AnalysisError> {
    let voltage = in_range("--voltage", voltage, |v| v > 0.0, "> 0 V")?;
    let h_lim = act.stall_fill_limit(voltage, 0.0);
    let h_p = act.pressure_fill_limit();
    let h_end = h_lim.min(h_p);
    let mut result = Efficiency {
        average_efficiency: None,
        average_efficiency_04_08: None,
        fill_fraction_limit: h_end,
        fill_time_s: None,
        energy_j: None,
        curve: None,
        details: None,
    };
    if h_end <= 0.0 {
        return Ok(result);
    }
    result.details = Some(EfficiencyDetails {
        stall_fill_limit: h_lim,
        pressure_fill_limit: h_p,
        limited_by: if h_p <= h_lim {
            crate::analysis::force::LimitedBy::Pressure
        } else {
            crate::analysis::force::LimitedBy::Stall
        },
        voltage_v: voltage,
        displacement_m3_per_rev: act.pump_displacement,
    });
    let mut run = TankRun::<STATES>::new(
        *act,
        0.0,
        Input {
            voltage,
            vent_ratio: 0.0,
        },
    );
    let m99 = run.add_marker(Marker {
        fill: 0.99 * h_end,
        rising: true,
        stop: false,
    });
    let (m04, m08) = if h_end >= 0.8 {
        (
            run.add_marker(Marker {
                fill: 0.4,
                rising: true,
                stop: false,
            }),
            run.add_marker(Marker {
                fill: 0.8,
                rising: true,
                stop: false,
            }),
        )
    } else {
        (None, None)
    };
    if h_p <= h_lim {
        run.stop_on.pressure_limit = true;
    } else {
        run.speed_floor = Some(STALL_SPEED_FLOOR);
    }
    let output = if curve_points > 0 {
        Output::PerStep(4)
    } else {
        Output::None
    };
    let r = run.run(
        act.rest_state(0.0),
        1e6,
        &[],
        Options::with_rtol(rtol),
        output,
    )?;
    if !r.stopped_early {
        return Err(AnalysisError::Inconsistent(format!(
            "the fill at {voltage} V did not reach its end within 1e6 s"
        )));
    }
    let hit = |m: Option<usize>| m.and_then(|i| r.marker_hits[i]);
    result.average_efficiency = Some(r.last.y[Q_EFFICIENCY] / h_end);
    if let (Some((_, y4)), Some((_, y8))) = (hit(m04), hit(m08)) {
        result.average_efficiency_04_08 = Some((y8[Q_EFFICIENCY] - y4[Q_EFFICIENCY]) / 0.4);
    }
    if let Some((t, y)) = hit(m99) {
        result.fill_time_s = Some(t);
        result.energy_j = Some(y[Q_ELECTRICAL]);
    }
    if curve_points > 0 {
        result.curve = Some(resample(
            &r.samples
                .iter()
                .map(|s| (s.out.fill_fraction, s.out.efficiency))
                .collect::<Vec<_>>(),
            h_end,
            curve_points,
        ));
    }
    Ok(result)
}

/// β on an even grid of `n` fills from 0 to `h_end`, by linear interpolation of the samples
/// (the fill rises monotonically, so the samples are ordered in h).
fn resample(samples: &[(f64, f64)], h_end: f64, n: usize) -> EfficiencyCurve {
    let mut curve = EfficiencyCurve::default();
    let mut j = 0;
    for k in 0..n {
        let h = h_end * k as f64 / (n.max(2) - 1) as f64;
        while j + 1 < samples.len() && samples[j + 1].0 < h {
            j += 1;
        }
        let beta = match (samples.get(j), samples.get(j + 1)) {
            (Some(&(h0, b0)), Some(&(h1, b1))) if h1 > h0 && h >= h0 => {
                b0 + (b1 - b0) * ((h - h0) / (h1 - h0)).min(1.0)
            }
            (Some(&(_, b0)), _) => b0,
            _ => 0.0,
        };
        curve.fill.push(h);
        curve.efficiency.push(beta);
    }
    curve
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::logspace;
    use crate::params::Params;

    fn act() -> Actuator {
        Actuator::from_params(&Params::notional().unwrap())
    }

    #[test]
    fn notional_fill_at_18v() {
        let e = efficiency(&act(), 18.0, 1e-8, 101).unwrap();
        assert!((e.fill_fraction_limit - 0.800).abs() < 5e-4);
        let b = e.average_efficiency.unwrap();
        let b48 = e.average_efficiency_04_08.unwrap();
        assert!(b > 0.0 && b < 1.0 && b48 > 0.0 && b48 < 1.0, "{e:?}");
        // β vanishes at both ends of the fill (no flow at stall; no fluid power at Pg = Patm
        // only if Pg0 = Patm, so at h = 0 it is small but positive here) and stays below 1.
        let c = e.curve.unwrap();
        assert_eq!(c.fill.len(), 101);
        assert!(c.efficiency.iter().all(|&x| (0.0..1.0).contains(&x)));
        assert!(
            *c.efficiency.last().unwrap() < 0.01,
            "β → 0 at stall: {:?}",
            c.efficiency.last()
        );
        // The electrical energy to 0.99 h_end exceeds the ideal compression work to there.
        let a = act();
        let w = a.compression_work(0.99 * e.fill_fraction_limit * a.tank_volume);
        assert!(e.energy_j.unwrap() > w);
    }

    #[test]
    fn curve_average_agrees_with_the_quadrature_state() {
        // β̄ from the integrated state against the trapezoidal rule on the sampled curve.
        let e = efficiency(&act(), 24.0, 1e-9, 4001).unwrap();
        let c = e.curve.unwrap();
        let h_end = e.fill_fraction_limit;
        let trap: f64 = c
            .fill
            .windows(2)
            .zip(c.efficiency.windows(2))
            .map(|(h, b)| 0.5 * (b[0] + b[1]) * (h[1] - h[0]))
            .sum::<f64>()
            / h_end;
        assert!(
            (trap - e.average_efficiency.unwrap()).abs() < 2e-4,
            "{trap} vs {:?}",
            e.average_efficiency
        );
    }

    #[test]
    fn pressure_limited_fill_stops_at_the_rating() {
        let mut p = Params::notional().unwrap();
        p.actuator.pressure_limit = 9e5; // h_p = 0.516 < h_lim = 0.800
        let a = Actuator::from_params(&p);
        let e = efficiency(&a, 18.0, 1e-8, 0).unwrap();
        assert!((e.fill_fraction_limit - (1.0 - a.precharge / 9e5)).abs() < 1e-12);
        assert!(e.average_efficiency_04_08.is_none(), "0.8 is not reachable");
        assert!(e.average_efficiency.unwrap() > 0.0);
    }

    #[test]
    fn nothing_but_the_limit_where_the_pump_cannot_start() {
        let e = efficiency(&act().with_displacement(7e-7), 2.0, 1e-8, 10).unwrap();
        assert!(e.fill_fraction_limit < 0.0);
        assert!(e.average_efficiency.is_none() && e.fill_time_s.is_none() && e.curve.is_none());
    }

    /// The thesis' finding (§3): over 0.005–0.7 ml/rev, the average efficiency over fills
    /// 0.4–0.8 is highest near δ = 0.01 ml/rev. Checked at the nominal 18 V and at 28 V, on a
    /// log grid of 25 displacements. The maximum found is reported by `vbs figures` (Fig. 7).
    #[test]
    fn optimum_displacement_is_near_0_01_ml_per_rev() {
        for voltage in [18.0, 28.0] {
            let mut best = (0.0, 0.0);
            for d in logspace(0.005e-6, 0.7e-6, 25) {
                let e = efficiency(&act().with_displacement(d), voltage, 1e-7, 0).unwrap();
                if let Some(b) = e.average_efficiency_04_08
                    && b > best.1
                {
                    best = (d, b);
                }
            }
            let (d_opt, b_max) = best;
            assert!(
                (0.005e-6..=0.02e-6).contains(&d_opt),
                "{voltage} V: optimum at {} ml/rev ({b_max})",
                d_opt * 1e6
            );
            assert!(
                b_max > 0.6 && b_max < 0.95,
                "{voltage} V: max β̄(0.4–0.8) = {b_max}"
            );
        }
    }
}
