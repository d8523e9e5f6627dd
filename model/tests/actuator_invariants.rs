//! Invariants of the actuator model over whole runs: mass of air, energy, tolerance
//! convergence, independence from the output grid.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use vbs_model::actuator::{Actuator, EventKind, Input};
use vbs_model::ode::Options;
use vbs_model::params::Params;
use vbs_model::tank::{
    Output, Q_ELECTRICAL, Q_RESISTIVE, Q_SHAFT, Q_VISCOUS, RunResult, STATES, TankRun,
};

fn act() -> Actuator {
    Actuator::from_params(&Params::notional().expect("built-in params"))
}

/// A fill from empty at 18 V to the stall event, at the surface.
fn fill(rtol: f64, output: Output) -> RunResult {
    let mut run = TankRun::<STATES>::new(
        act(),
        0.0,
        Input {
            voltage: 18.0,
            vent_ratio: 0.0,
        },
    );
    run.stop_on.stall = true;
    run.run([0.0; 3], 500.0, &[], Options::with_rtol(rtol), output)
        .expect("fill runs")
}

/// A busy run: pump at 18 V with cut at stall, then vent to empty, then pump again at 12 V
/// while venting, at 10 m.
fn busy(output: Output) -> RunResult {
    let mut run = TankRun::<STATES>::new(
        act(),
        10.0,
        Input {
            voltage: 18.0,
            vent_ratio: 0.0,
        },
    );
    run.cut_at_stall = true;
    let changes = [
        (
            60.0,
            Input {
                voltage: 0.0,
                vent_ratio: 3e-4,
            },
        ),
        (
            120.0,
            Input {
                voltage: 12.0,
                vent_ratio: 2e-5,
            },
        ),
    ];
    run.run(
        [0.0, 0.0, 0.3 * 250e-6],
        200.0,
        &changes,
        Options::with_rtol(1e-8),
        output,
    )
    .expect("busy run")
}

#[test]
fn captive_air_obeys_boyle_along_any_run() {
    // Eq. 2: Pg (Vt − Vw) = Pg0 Vt at every sample, through pumping, a cut, venting to the
    // empty event and mixed pumping and venting.
    let r = busy(Output::Every(0.05));
    let a = act();
    let kinds: Vec<_> = r.events.iter().map(|e| e.kind).collect();
    assert!(
        kinds.contains(&EventKind::VoltageCut) && kinds.contains(&EventKind::Empty),
        "{kinds:?}"
    );
    let invariant = a.precharge * a.tank_volume;
    for s in &r.samples {
        let pv = s.out.tank_pressure * (a.tank_volume - s.out.water_volume);
        assert!(
            ((pv - invariant) / invariant).abs() < 1e-13,
            "t = {}: {pv} vs {invariant}",
            s.t
        );
        assert!(s.out.water_volume >= 0.0 && s.out.water_volume < a.tank_volume);
    }
}

#[test]
fn energy_balance_closes_over_a_fill() {
    // ∫E i dt = ∫R i² dt + ∫Bv ω² dt + ∫τ ω dt + ½ L i² + ½ J ω² (Ke = Kb in SI), from rest.
    let r = fill(1e-8, Output::None);
    let a = act();
    let y = r.last.y;
    let (omega, i) = (y[0], y[1]);
    let stored = 0.5 * a.l * i * i + 0.5 * a.j * omega * omega;
    let supplied = y[Q_ELECTRICAL];
    let accounted = y[Q_RESISTIVE] + y[Q_VISCOUS] + y[Q_SHAFT] + stored;
    let rel = (supplied - accounted) / supplied;
    assert!(
        rel.abs() < 1e-6,
        "supplied {supplied} J, accounted {accounted} J, rel {rel:e}"
    );
    // And the same through a cut and a spin-down (the rotor stops and is held).
    let r = busy(Output::None);
    let y = r.last.y;
    let stored = 0.5 * a.l * y[1] * y[1] + 0.5 * a.j * y[0] * y[0];
    let rel =
        (y[Q_ELECTRICAL] - (y[Q_RESISTIVE] + y[Q_VISCOUS] + y[Q_SHAFT] + stored)) / y[Q_ELECTRICAL];
    assert!(rel.abs() < 1e-6, "busy run: rel {rel:e}");
}

#[test]
fn shaft_work_is_the_flow_work_of_a_lossless_pump() {
    // With μ = 1 the pump delivers Qp against Pg − Pz (plus the dynamic-pressure term, which
    // the tank recovers), so ∫τω dt ≈ ∫Qp (Pg − Patm) dt = Wgas − Patm Vw at the surface
    // (docs/model.md §4.5, eq. 18): Wflow = Wgas − Patm Vw. The dynamic-pressure term lowers the
    // torque by ρ/2 (Qp/Ap)² — a few kPa here — so the two agree to about 1 %.
    let r = fill(1e-8, Output::None);
    let a = act();
    let vw = r.last.out.water_volume;
    let w_flow_expected = a.compression_work(vw) - a.p_atm * vw;
    let shaft = r.last.y[Q_SHAFT];
    let rel = (shaft - w_flow_expected) / w_flow_expected;
    assert!(
        rel < 0.0 && rel > -0.02,
        "shaft {shaft} J, Wgas − Patm Vw {w_flow_expected} J ({rel})"
    );
}

#[test]
fn results_converge_with_tolerance() {
    // rtol 1e-8 against 1e-10: stall time, fill and energy agree to 1e-7 relative.
    let a = fill(1e-8, Output::None);
    let b = fill(1e-10, Output::None);
    let stall = |r: &RunResult| {
        r.events
            .iter()
            .find(|e| e.kind == EventKind::Stall)
            .map(|e| e.t)
            .unwrap()
    };
    let rel = |x: f64, y: f64| ((x - y) / y).abs();
    assert!(
        rel(stall(&a), stall(&b)) < 1e-7,
        "{} vs {}",
        stall(&a),
        stall(&b)
    );
    assert!(rel(a.last.out.fill_fraction, b.last.out.fill_fraction) < 1e-7);
    assert!(rel(a.last.y[Q_ELECTRICAL], b.last.y[Q_ELECTRICAL]) < 1e-7);
}

#[test]
fn output_interval_does_not_change_the_solution() {
    // Outputs are read off the dense output, so the steps and events are identical.
    let runs = [
        busy(Output::None),
        busy(Output::Every(0.001)),
        busy(Output::Every(0.1)),
        busy(Output::PerStep(3)),
    ];
    for r in &runs[1..] {
        assert_eq!(
            r.events, runs[0].events,
            "events must not depend on the output grid"
        );
        assert_eq!(
            r.last.y, runs[0].last.y,
            "final state must be bit-identical"
        );
        assert_eq!(r.stats, runs[0].stats);
    }
    // And a 1 ms grid has the row count of docs/interfaces.md §3.2: t = 0, every interval, the end.
    assert_eq!(runs[1].samples.len(), 200_001);
    assert_eq!(runs[1].samples[0].t, 0.0);
    assert_eq!(runs[1].samples.last().unwrap().t, 200.0);
}

#[test]
fn pump_start_time_matches_the_electrical_solution() {
    // While the rotor is held, L di/dt = E − R i exactly: i = (E/R)(1 − e^{−Rt/L}); it is
    // released when Ke i = δ (Pg0 − Pz)/2π. At 10 m with 0.3 fill.
    let a = act();
    let r = busy(Output::None);
    let start = r
        .events
        .iter()
        .find(|e| e.kind == EventKind::PumpStart)
        .unwrap();
    let pg = a.gas_pressure(0.3 * a.tank_volume);
    let i_star =
        a.pump_displacement * (pg - a.ambient_pressure(10.0)) / (2.0 * std::f64::consts::PI) / a.ke;
    let t = -(a.l / a.r) * (1.0 - i_star * a.r / 18.0).ln();
    assert!((start.t - t).abs() < 1e-10, "{} vs {t}", start.t);
}
