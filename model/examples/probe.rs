use vbs_model::actuator::*;
use vbs_model::ode::Options;
use vbs_model::params::Params;
use vbs_model::tank::*;
fn main() {
    let a = Actuator::from_params(&Params::notional().unwrap());
    for rtol in [1e-6, 1e-8, 1e-10, 1e-12] {
        let t0 = std::time::Instant::now();
        let n = 200;
        let mut r = None;
        for _ in 0..n {
            let mut run = TankRun::new(a, 0.0, Input { voltage: 18.0, vent_ratio: 0.0 });
            run.stop_on.stall = true;
            r = Some(run.run([0.0; 3], 200.0, &[], Options::with_rtol(rtol), None).unwrap());
        }
        let dt = t0.elapsed().as_secs_f64() / n as f64;
        let r = r.unwrap();
        println!("rtol {rtol:e}: {:.1} us, t_stall {:.10} h {:.12} stats {:?} events {:?}", dt * 1e6, r.events[1].t, r.last.out.fill_fraction, r.stats, r.events.iter().map(|e| (e.t, e.kind)).collect::<Vec<_>>());
    }
}
