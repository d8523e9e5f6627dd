//! Venting: the time for the captive air to push the water from one fill to another (Fig. 5).
//!
//! The full actuator model runs with the motor off: the check valve holds the rotor while the
//! tank pressure exceeds the ambient, so the water volume obeys `dVw/dt = −Qv(Vw)` (eq. 4).

use super::{AnalysisError, finite, in_range};
use crate::actuator::{Actuator, EventKind, Input};
use crate::ode::Options;
use crate::tank::{CORE_STATES, Marker, Output, TankRun};
use serde::Serialize;

/// A venting run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VentTime {
    /// Time from the start fill to the end fill [s].
    pub vent_time_s: f64,
    /// The trajectory: time [s] and fill fraction (for plots; not in the JSON).
    #[serde(skip_serializing)]
    pub curve: VentCurve,
    /// The lowest fill the tank can vent to at this depth.
    pub equilibrium_fill: f64,
}

/// Fill fraction against time while venting.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct VentCurve {
    /// Time [s].
    pub t_s: Vec<f64>,
    /// Fill fraction [1].
    pub fill: Vec<f64>,
}

/// The lowest fill the tank vents to at depth `depth`: where the tank pressure equals the
/// ambient, `1 − Pg0/Pz` (0 when the precharge exceeds the ambient).
pub fn equilibrium_fill(act: &Actuator, depth: f64) -> f64 {
    (1.0 - act.precharge / act.ambient_pressure(depth)).max(0.0)
}

/// Vent from fill `from` to fill `to` (0: until the empty event) with vent ratio `kappa` at
/// depth `depth`, at relative tolerance `rtol`.
pub fn vent_time(
    act: &Actuator,
    kappa: f64,
    from: f64,
    to: f64,
    depth: f64,
    rtol: f64,
) -> Result<VentTime, AnalysisError> {
    let kappa = in_range(
        "--vent-ratio",
        kappa,
        |k| k > 0.0 && k < 1.0,
        "0 < K < 1 (a closed vent never vents)",
    )?;
    let from = in_range(
        "--from-fill",
        from,
        |h| (0.0..1.0).contains(&h),
        "0 <= from < 1",
    )?;
    let to = in_range("--to-fill", to, |h| (0.0..1.0).contains(&h), "0 <= to < 1")?;
    let depth = finite("--depth", depth)?;
    if to >= from {
        return Err(AnalysisError::Inconsistent(format!(
            "--to-fill {to} must be below --from-fill {from}: venting only empties the tank"
        )));
    }
    let h_eq = equilibrium_fill(act, depth);
    if h_eq > 0.0 && to <= h_eq {
        return Err(AnalysisError::bad(
            "--to-fill",
            to,
            format!(
                "at depth {depth} m the ambient {:.0} Pa exceeds the precharge, so venting stops at fill {h_eq:.6} where the tank pressure equals it",
                act.ambient_pressure(depth)
            ),
            format!("above {h_eq:.6} at this depth"),
        ));
    }
    let mut run = TankRun::<CORE_STATES>::new(
        *act,
        depth,
        Input {
            voltage: 0.0,
            vent_ratio: kappa,
        },
    );
    if to > 0.0 {
        run.add_marker(Marker {
            fill: to,
            rising: false,
            stop: true,
        });
    } else {
        run.stop_on.empty = true;
    }
    // Generous end: the run stops at the marker or the empty event long before.
    let r = run.run(
        act.rest_state(from),
        1e7,
        &[],
        Options::with_rtol(rtol),
        Output::PerStep(4),
    )?;
    let reached = if to > 0.0 {
        r.marker_hits[0].map(|(t, _)| t)
    } else {
        r.events
            .iter()
            .find(|e| e.kind == EventKind::Empty)
            .map(|e| e.t)
    };
    let Some(t) = reached else {
        return Err(AnalysisError::Inconsistent(format!(
            "the tank did not vent from {from} to {to} within 1e7 s"
        )));
    };
    let curve = VentCurve {
        t_s: r.samples.iter().map(|s| s.t).collect(),
        fill: r.samples.iter().map(|s| s.out.fill_fraction).collect(),
    };
    Ok(VentTime {
        vent_time_s: t,
        curve,
        equilibrium_fill: h_eq,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    fn act() -> Actuator {
        Actuator::from_params(&Params::notional().unwrap())
    }

    /// Eq. 4 written out again from the parameter file's numbers, and its time integral
    /// `t = ∫ dV / Qv(V)` by composite 5-point Gauss–Legendre: an independent quadrature of the
    /// same equation the ODE integrates.
    fn quadrature_vent_time(kappa: f64, from: f64, to: f64, depth: f64) -> f64 {
        let (vt, at, eta, rho, g, patm) = (250e-6, 3.02e-3, 0.9, 1000.0, 9.81, 101_325.0);
        let pg0 = 1.1 * (patm + rho * g * 30.0);
        let pz = patm + rho * g * depth;
        let qv = |v: f64| {
            let pg = pg0 * vt / (vt - v);
            kappa * at * (2.0 * eta * (pg - pz) / (rho * (1.0 - kappa * kappa))).sqrt()
        };
        let (x, w) = (
            [
                0.0,
                -0.538_469_310_105_683,
                0.538_469_310_105_683,
                -0.906_179_845_938_664,
                0.906_179_845_938_664,
            ],
            [
                0.568_888_888_888_889,
                0.478_628_670_499_366,
                0.478_628_670_499_366,
                0.236_926_885_056_189,
                0.236_926_885_056_189,
            ],
        );
        let (a, b) = (to * vt, from * vt);
        let n = 400;
        let mut sum = 0.0;
        for k in 0..n {
            let (lo, hi) = (
                a + (b - a) * k as f64 / n as f64,
                a + (b - a) * (k + 1) as f64 / n as f64,
            );
            let (mid, half) = (0.5 * (lo + hi), 0.5 * (hi - lo));
            for i in 0..5 {
                sum += w[i] * half / qv(mid + half * x[i]);
            }
        }
        sum
    }

    #[test]
    fn ode_matches_independent_quadrature() {
        for (kappa, from, to, depth) in [
            (7.8e-5, 0.8, 0.0, 0.0),
            (3e-4, 0.8, 0.0, 0.0),
            (1e-4, 0.6, 0.2, 10.0),
            (5e-5, 0.4, 0.0, 25.0),
        ] {
            let ode = vent_time(&act(), kappa, from, to, depth, 1e-10)
                .unwrap()
                .vent_time_s;
            let quad = quadrature_vent_time(kappa, from, to, depth);
            assert!(
                ((ode - quad) / quad).abs() < 1e-8,
                "κ {kappa} {from}→{to} at {depth} m: ODE {ode} s, quadrature {quad} s"
            );
        }
    }

    #[test]
    fn vent_time_falls_with_kappa_with_decreasing_sensitivity() {
        // Fig. 5: κ = 5e-5 … 3e-4 in steps of 5e-5, from 0.8 to empty at 4.4 bar.
        let times: Vec<f64> = (1..=6)
            .map(|k| {
                vent_time(&act(), 5e-5 * k as f64, 0.8, 0.0, 0.0, 1e-8)
                    .unwrap()
                    .vent_time_s
            })
            .collect();
        for w in times.windows(2) {
            assert!(w[1] < w[0], "{times:?}");
        }
        let drops: Vec<f64> = times.windows(2).map(|w| w[0] - w[1]).collect();
        for d in drops.windows(2) {
            assert!(d[1] < d[0], "each step of κ saves less time: {drops:?}");
        }
    }

    #[test]
    fn impossible_venting_is_refused() {
        // At 50 m the ambient (5.9 bar) exceeds the 4.35 bar precharge: equilibrium at 0.261.
        let e = vent_time(&act(), 1e-4, 0.8, 0.1, 50.0, 1e-8).unwrap_err();
        assert!(e.to_string().contains("venting stops at fill 0.26"), "{e}");
        assert!(vent_time(&act(), 1e-4, 0.8, 0.3, 50.0, 1e-8).is_ok());
        assert!(vent_time(&act(), 0.0, 0.8, 0.0, 0.0, 1e-8).is_err());
        assert!(vent_time(&act(), 1e-4, 0.3, 0.5, 0.0, 1e-8).is_err());
    }
}
