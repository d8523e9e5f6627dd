//! Prints every accepted step of a maneuver of the notional vehicle (its end, its size, the
//! pumps' modes during it, the attempts rejected before it) and the events: where a tolerance spends its steps.
//!
//! `cargo run --release -p vbs-model --example trace_steps -- [pitch|pitch_depth|depth] [RTOL]`
#![allow(clippy::expect_used)] // a profiling aid that cannot run its model should stop loudly

use vbs_model::maneuver::{Stepper, Vehicle};
use vbs_model::ode::Options;
use vbs_model::params::Params;
use vbs_model::scenario::Scenario;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("depth", String::as_str);
    let rtol: f64 = args
        .get(2)
        .map_or(1e-6, |s| s.parse().expect("RTOL is a number"));
    let p = Params::notional().expect("built-in params load");
    let vehicle = Vehicle::from_params(&p).expect("the notional vehicle builds");
    let plan = Scenario::named(&p, name)
        .expect("a scenario of the notional vehicle")
        .plan;
    let mut st = Stepper::new(vehicle, plan.start, plan.initial, Options::with_rtol(rtol))
        .expect("the start is valid");
    let mut n = 0;
    let mut rejected = 0;
    st.run_plan(
        plan.changes.iter().map(|c| (c.t, c.inputs)),
        plan.duration,
        |integ, v| {
            n += 1;
            let new_rejections = integ.stats.rejected - rejected;
            rejected = integ.stats.rejected;
            let rotors: Vec<String> = v
                .modes
                .pumps
                .iter()
                .map(|p| format!("{:?}", p.rotor))
                .collect();
            let rejections = if new_rejections > 0 {
                format!("  ({new_rejections} rejected before it)")
            } else {
                String::new()
            };
            println!(
                "{n:5} t {:12.6} s  h {:10.3e} s  rotors {}{rejections}",
                integ.t(),
                integ.t() - integ.t_prev(),
                rotors.join("/")
            );
        },
    )
    .expect("the maneuver runs");
    for e in &st.system.events {
        println!("event at {:.9} s: {:?} {:?}", e.t, e.kind, e.tank);
    }
}
