//! What each part of one integrator step of the vehicle costs, at one state (20 s into the
//! depth maneuver, both pumps running): the right-hand side, the analytic Jacobian, the event
//! functions, the Jacobian's preparation, the LU decomposition of `W` and one solve with it.
//! A Rodas5P step takes 7 right-hand sides, 1 Jacobian, 2 event-function sets, 1 preparation,
//! 1 decomposition per attempt and 8 solves; also printed: the Jacobian's pattern in the
//! elimination order (`x` nonzero, `d` the diagonal that `W` adds).
//!
//! `cargo run --release -p vbs-model --example cost_parts`
#![allow(clippy::expect_used)] // a profiling aid that cannot build its model should stop loudly

use std::hint::black_box;
use vbs_model::maneuver::{FEEDBACK, SLOTS, STATES, Stepper, Vehicle};
use vbs_model::ode::{Dynamics, Lu, Matrix, Options, Prepared, Vector};
use vbs_model::params::Params;
use vbs_model::scenario::Scenario;

fn time(label: &str, n: u32, mut f: impl FnMut()) {
    let t0 = std::time::Instant::now();
    for _ in 0..n {
        f();
    }
    let ns = t0.elapsed().as_secs_f64() / f64::from(n) * 1e9;
    println!("{label:24} {ns:8.1} ns");
}

fn main() {
    let p = Params::notional().expect("built-in params load");
    let vehicle = Vehicle::from_params(&p).expect("the notional vehicle builds");
    let plan = Scenario::named(&p, "depth")
        .expect("built-in scenario")
        .plan;
    let mut st = Stepper::new(vehicle, plan.start, plan.initial, Options::with_rtol(1e-6))
        .expect("the start is valid");
    st.run_plan(
        plan.changes.iter().map(|c| (c.t, c.inputs)),
        20.0,
        |_, _| {},
    )
    .expect("the maneuver runs");
    let v = st.system.clone();
    let y = st.state_at(20.0);
    let n = 200_000;
    let mut f = Vector::<STATES>::zeros();
    time("right-hand side", n, || {
        v.rhs(black_box(&y), &mut f);
        black_box(&f);
    });
    let mut jac = Matrix::<STATES>::zeros();
    time("Jacobian (analytic)", n, || {
        v.jacobian(black_box(&y), &f, &mut jac);
        black_box(&jac);
    });
    let mut g = [0.0; SLOTS];
    time("event functions", n, || {
        v.event_functions(black_box(&y), &mut g);
        black_box(&g);
    });
    let order = v.elimination_order();
    time("Jacobian prepared", n, || {
        black_box(Prepared::new(black_box(&jac), FEEDBACK, order));
    });
    let prepared = Prepared::new(&jac, FEEDBACK, order);
    let mut lu = Lu::empty();
    time("LU of W", n, || {
        black_box(lu.refactor_shifted(black_box(&prepared), 10.0, FEEDBACK));
        black_box(&lu);
    });
    time("solve with W", n, || {
        black_box(lu.solve(black_box(f)));
    });
    let order = order.expect("the vehicle has an elimination order");
    println!("\nJacobian pattern, rows and columns in the elimination order {order:?}:");
    for &i in &order {
        let row: String = order
            .iter()
            .map(|&j| match (jac[(i, j)] != 0.0, i == j) {
                (true, _) => 'x',
                (false, true) => 'd',
                (false, false) => '.',
            })
            .collect();
        println!("{i:3} {row}");
    }
    let nonzero = jac.iter().filter(|x| **x != 0.0).count();
    println!("{nonzero} nonzero entries of {}", STATES * STATES);
}
