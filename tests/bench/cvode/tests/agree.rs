//! CVODE integrates the same equations as `vbs simulate`: for each of the five runs of the
//! speed bench, CVODE at the tolerance `cvode-bench` chooses for the headline accuracy (the
//! loosest rtol of the grid from which on every tighter one is within 1e-6 of the reference),
//! and vbs at its own, both agree with `maneuver::run` at rtol 1e-10 (what `vbs simulate
//! --rtol 1e-10` integrates) to 1e-6: the final state (depth, pitch, fills, x, u, w, q,
//! relative to the absolute tolerances' scales) and every event's time, with the same events
//! in the same order. The tolerances are the ones the bench chose (README, Performance); a
//! change of either integrator that moves them makes this fail until docs/performance.md is updated.

use vbs_cvode_bench::runs::{Case, REFERENCE_RTOL, grid_rtol};

/// The headline accuracy of cvode-bench (`TARGETS[0]`).
const TARGET: f64 = 1e-6;

/// (run, vbs rtol, CVODE rtol) as cvode-bench chose them, each `10^(−k/4)` by its `k`.
const CHOSEN: [(&str, u32, u32); 5] = [
    ("pitch", 26, 39),       // 3.2e-7, 1.8e-10
    ("pitch_depth", 20, 25), // 1e-5, 5.6e-7
    ("depth", 27, 34),       // 1.8e-7, 3.2e-9
    ("dive", 23, 28),        // 1.8e-6, 1e-7
    ("ascent", 25, 35),      // 5.6e-7, 1.8e-9
];

#[test]
fn cvode_and_vbs_agree_with_the_reference_at_the_tolerances_chosen() {
    for (name, vbs_k, cvode_k) in CHOSEN {
        let (vbs_rtol, cvode_rtol) = (grid_rtol(vbs_k), grid_rtol(cvode_k));
        let case = Case::named(name).unwrap();
        let reference = case.vbs(REFERENCE_RTOL).unwrap();
        let mut solver = case.cvode_solver(cvode_rtol).unwrap();
        let cvode = case.cvode(&mut solver).unwrap();
        let vbs = case.vbs(vbs_rtol).unwrap();
        assert_eq!(
            cvode.t, case.plan.duration,
            "{name}: CVODE ends at the plan's end"
        );
        for (label, sol) in [("CVODE", &cvode), ("vbs", &vbs)] {
            let a = case.accuracy(sol, &reference);
            assert!(
                a.state <= TARGET && a.events <= TARGET,
                "{name}: {label} off the reference by {:e} (state) and {:e} (events; infinite: \
                 other events than the reference's {:?})",
                a.state,
                a.events,
                reference.events
            );
        }
        // A run restarted on the same CVODE memory repeats itself exactly (the bench times
        // the repeats).
        let again = case.cvode(&mut solver).unwrap();
        assert_eq!(again.y, cvode.y, "{name}");
        assert_eq!(again.work, cvode.work, "{name}");
    }
}
