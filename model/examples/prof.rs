//! scratch
use vbs_model::maneuver::{Vehicle, run};
use vbs_model::ode::Options;
use vbs_model::params::Params;
use vbs_model::scenario::Scenario;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = &args[1];
    let rtol: f64 = args[2].parse().unwrap();
    let reps: usize = args.get(3).map(|s| s.parse().unwrap()).unwrap_or(1);
    let p = if name == "dive" || name == "ascent" {
        Params::demo_platform().unwrap()
    } else {
        Params::notional().unwrap()
    };
    let plan = Scenario::named(&p, name).unwrap().plan;
    let v = Vehicle::from_params(&p).unwrap();
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..reps {
        let t = std::time::Instant::now();
        let r = run(v.clone(), &plan, Options::with_rtol(rtol), None, |_| {}).unwrap();
        best = best.min(t.elapsed().as_secs_f64());
        last = Some(r);
    }
    let r = last.unwrap();
    println!("{name} {rtol}: {:?} best {:.3} ms", r.stats, best * 1e3);
    if std::env::var("BITS").is_ok() {
        println!(
            "{:?} {:?}",
            r.last.y.as_slice(),
            r.events.iter().map(|e| e.t).collect::<Vec<_>>()
        );
    }
}
