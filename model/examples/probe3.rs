use vbs_model::actuator::*;
use vbs_model::ode::{Options, Rodas, Vector, StepResult, Dynamics};
use vbs_model::params::Params;
struct Core { a: Actuator, m: Modes, u: Input }
impl Dynamics<3, 5> for Core {
    fn rhs(&self, y: &Vector<3>, dy: &mut Vector<3>) { let d = self.a.derivatives(&self.m, &self.u, 0.0, &[y[0],y[1],y[2]]); dy[0]=d[0]; dy[1]=d[1]; dy[2]=d[2]; }
    fn scales(&self) -> Vector<3> { Vector::<3>::from(self.a.scales()) }
    fn event_functions(&self, y: &Vector<3>, g: &mut [f64; 5]) { self.a.event_functions(&self.m, &self.u, 0.0, &[y[0],y[1],y[2]], g); }
}
fn main() {
    let a = Actuator::from_params(&Params::notional().unwrap());
    let rtol: f64 = std::env::args().nth(1).map(|s| s.parse().unwrap()).unwrap_or(1e-8);
    let n = 300;
    let t0 = std::time::Instant::now();
    let mut stats = None; let mut tst = 0.0; let mut hh = 0.0;
    for _ in 0..n {
        let u = Input { voltage: 18.0, vent_ratio: 0.0 };
        let mut x = [0.0;3];
        let (m,_) = a.resolve_modes(None, &u, 0.0, &mut x);
        let mut sys = Core { a, m, u };
        let mut integ = Rodas::new(0.0, Vector::<3>::zeros(), Options::with_rtol(rtol)).unwrap();
        loop {
            match integ.step(&sys, 100.0).unwrap() {
                StepResult::Event(k) => { let mut xx = [integ.y()[0], integ.y()[1], integ.y()[2]]; let kind = sys.a.handle_event(k, &mut sys.m, &sys.u, 0.0, &mut xx); integ.restart(Vector::<3>::from(xx)); if kind == Some(EventKind::Stall) { tst = integ.t(); hh = xx[2]/a.tank_volume; break; } }
                StepResult::Reached => break,
                _ => {}
            }
        }
        stats = Some(integ.stats);
    }
    let dt = t0.elapsed().as_secs_f64()/n as f64;
    println!("rtol {rtol:e}: {:.1} us  t_stall {tst:.9} h {hh:.12} {:?}", dt*1e6, stats.unwrap());
}
