use vbs_model::actuator::*;
use vbs_model::ode::{Options, Rodas, Vector, StepResult};
use vbs_model::params::Params;
use vbs_model::tank::*;
use vbs_model::sim::Hybrid;
fn main() {
    let a = Actuator::from_params(&Params::notional().unwrap());
    let mut run = TankRun::new(a, 0.0, Input { voltage: 18.0, vent_ratio: 0.0 });
    let mut x = [0.0;3];
    let (m,_) = a.resolve_modes(None, &run.input, 0.0, &mut x); run.modes = m;
    let mut integ = Rodas::new(0.0, Vector::<8>::zeros(), Options::with_rtol(1e-8)).unwrap();
    let mut bins = [0u32; 8];
    loop {
        let r = integ.step(&run, 43.0).unwrap();
        let t = integ.t();
        let b = if t < 1e-4 {0} else if t < 1e-3 {1} else if t < 1e-2 {2} else if t < 0.1 {3} else if t < 1.0 {4} else if t < 10.0 {5} else if t < 30.0 {6} else {7};
        bins[b] += 1;
        match r { StepResult::Event(k) => { let mut y=*integ.y(); run.on_event(k, integ.t(), &mut y); integ.restart(y); println!("event {k} at {}", integ.t()); }, StepResult::Reached => break, _ => {} }
        if integ.t() >= 43.0 { break; }
    }
    println!("steps per decade (<1e-4, <1e-3, <1e-2, <0.1, <1, <10, <30, <43): {:?} {:?}", bins, integ.stats);
}
