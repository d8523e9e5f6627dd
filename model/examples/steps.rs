use vbs_model::maneuver::{Stepper, Vehicle};
use vbs_model::ode::Options;
use vbs_model::params::Params;
use vbs_model::scenario::Scenario;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = &args[1];
    let rtol: f64 = args[2].parse().unwrap();
    let p = if args.len() > 3 {
        Params::demo_platform().unwrap()
    } else {
        Params::notional().unwrap()
    };
    let plan = if name.ends_with(".toml") {
        Scenario::parse(&std::fs::read_to_string(name).unwrap(), name, &p)
            .unwrap()
            .plan
    } else {
        Scenario::named(&p, name).unwrap().plan
    };
    let v = Vehicle::from_params(&p).unwrap();
    let mut st = Stepper::new(v, plan.start, plan.initial, Options::with_rtol(rtol)).unwrap();
    let changes = plan.changes.iter().map(|c| (c.t, c.inputs));
    let mut rows = Vec::new();
    st.run_plan(changes, plan.duration, |integ, _| {
        rows.push((integ.t_prev(), integ.t() - integ.t_prev()))
    })
    .unwrap();
    for (t, h) in &rows {
        println!("{t:.6} {h:.3e}");
    }
    eprintln!("{:?}", st.stats());
    for e in &st.system.events {
        eprintln!("{e:?}");
    }
}
