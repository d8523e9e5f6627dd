//! One actuator on its own at a fixed depth, with its energy bookkeeping: the system behind
//! the actuator analyses (fills, venting, efficiency) and the energy-balance checks.
//!
//! State `[ω, i, Vw, ∫E i dt, ∫R i² dt, ∫Bv ω² dt, ∫τ ω dt, ∫β dh]`: the three actuator states
//! and five quadratures (nothing feeds back from them, so they cost no Jacobian columns).
//! `TankRun<3>` carries the actuator states alone, for speed where no energies are needed.

use crate::actuator::{
    Actuator, CURRENT, EVENT_SLOTS, EventKind, Input, Modes, OMEGA, Outputs, Rotor, VOLUME,
};
use crate::ode::{Dynamics, Matrix, Options, Stats, Vector};
use crate::sim::{Ended, Flow, Grid, Hybrid, SimError, Stepper, cut_voltage};
use crate::words::{Reader, Words};

/// Number of states of a [`TankRun`] with its energy bookkeeping.
pub const STATES: usize = 8;
/// Number of states of a bare [`TankRun<3>`].
pub const CORE_STATES: usize = 3;
/// Number of event slots of a [`TankRun`]: the actuator's, four fill markers, the speed floor.
pub const SLOTS: usize = EVENT_SLOTS + MARKERS + 1;
/// Number of fill markers.
pub const MARKERS: usize = 4;
/// Index of `∫E i dt` (electrical energy drawn) [J].
pub const Q_ELECTRICAL: usize = 3;
/// Index of `∫R i² dt` (resistive loss) [J].
pub const Q_RESISTIVE: usize = 4;
/// Index of `∫Bv ω² dt` (viscous loss) [J].
pub const Q_VISCOUS: usize = 5;
/// Index of `∫τ ω dt` (shaft work into the pump) [J].
pub const Q_SHAFT: usize = 6;
/// Index of `∫β dh` (efficiency integrated over the fill fraction, eq. 16) [1].
pub const Q_EFFICIENCY: usize = 7;

const SLOT_FLOOR: usize = EVENT_SLOTS + MARKERS;

pub use crate::events::EventRecord;

/// A fill fraction whose crossing is recorded (and may end the run).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker {
    /// The fill fraction.
    pub fill: f64,
    /// Fire on the way up (filling) or down (venting).
    pub rising: bool,
    /// End the run when it fires.
    pub stop: bool,
}

/// When a run ends early.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StopOn {
    /// At the `empty` event.
    pub empty: bool,
    /// At the `pressure_limit` event.
    pub pressure_limit: bool,
    /// At the `stall` event.
    pub stall: bool,
}

/// One actuator at a fixed depth with piecewise-constant inputs. `N` is [`STATES`] (with
/// energy bookkeeping, the default) or [`CORE_STATES`] (without).
#[derive(Debug, Clone)]
pub struct TankRun<const N: usize = STATES> {
    /// The actuator.
    pub act: Actuator,
    /// Depth of the tank [m] (fixed).
    pub depth: f64,
    /// Current inputs.
    pub input: Input,
    /// Current modes.
    pub modes: Modes,
    /// Remove the voltage at the stall event (docs/model.md §3).
    pub cut_at_stall: bool,
    /// Early ends.
    pub stop_on: StopOn,
    /// End the run when the powered pump's speed falls below this fraction of `E/Kb`
    /// (the approach to a stall is exponential: this is "at stall" for practical purposes).
    pub speed_floor: Option<f64>,
    markers: [Option<Marker>; MARKERS],
    hits: [Option<(f64, Vector<N>)>; MARKERS],
    /// Events so far.
    pub events: Vec<EventRecord>,
}

/// Which samples a run records.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Output {
    /// Only the final state.
    None,
    /// t = 0, every `dt` seconds on the grid `k dt`, and the end.
    Every(f64),
    /// t = 0, `k` points evenly inside every accepted step (on the dense output), and the end:
    /// a curve whose density follows the solution, for plots of runs of unknown length.
    PerStep(usize),
}

/// A sample of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<const N: usize = STATES> {
    /// Time [s].
    pub t: f64,
    /// The full state.
    pub y: Vector<N>,
    /// Inputs in force.
    pub input: Input,
    /// Derived outputs.
    pub out: Outputs,
}

/// The outcome of [`TankRun::run`].
#[derive(Debug, Clone)]
pub struct RunResult<const N: usize = STATES> {
    /// The final sample.
    pub last: Sample<N>,
    /// Samples at t = 0, every output interval and at the end (if asked for).
    pub samples: Vec<Sample<N>>,
    /// Every event.
    pub events: Vec<EventRecord>,
    /// Marker crossings: time and state, in the order the markers were given.
    pub marker_hits: [Option<(f64, Vector<N>)>; MARKERS],
    /// Whether an end condition stopped it before the end time.
    pub stopped_early: bool,
    /// Integrator work.
    pub stats: Stats,
}

impl<const N: usize> TankRun<N> {
    /// A run at depth `depth` starting from the actuator's state `x0` with inputs `input`.
    pub fn new(act: Actuator, depth: f64, input: Input) -> Self {
        let () = Self::LAYOUT;
        Self {
            act,
            depth,
            input,
            modes: Modes::default(),
            cut_at_stall: false,
            stop_on: StopOn::default(),
            speed_floor: None,
            markers: [None; MARKERS],
            hits: [None; MARKERS],
            events: Vec::new(),
        }
    }

    /// Add a fill marker (at most [`MARKERS`]); returns its index.
    pub fn add_marker(&mut self, m: Marker) -> Option<usize> {
        let i = self.markers.iter().position(|s| s.is_none())?;
        self.markers[i] = Some(m);
        Some(i)
    }

    const ACCOUNTING: bool = N >= STATES;
    /// Only the two layouts exist (checked when `new` is instantiated).
    const LAYOUT: () = assert!(
        N == STATES || N == CORE_STATES,
        "TankRun<N> exists for N = 3 and N = 8"
    );

    fn core(y: &Vector<N>) -> [f64; 3] {
        [y[OMEGA], y[CURRENT], y[VOLUME]]
    }

    /// Derived outputs at state `y`.
    pub fn outputs(&self, y: &Vector<N>) -> Outputs {
        self.act
            .outputs(&self.modes, &self.input, self.depth, &Self::core(y))
    }

    /// Integrate from `x0 = [ω, i, Vw]` to `t_end`, with `changes` (time, inputs) applied in
    /// order, recording the samples `output` asks for.
    pub fn run(
        self,
        x0: [f64; 3],
        t_end: f64,
        changes: &[(f64, Input)],
        opts: Options,
        output: Output,
    ) -> Result<RunResult<N>, SimError> {
        let depth = self.depth;
        let mut st = Stepper::start(self, 0.0, Self::state(x0), opts)?;
        let mut samples = Vec::new();
        let mut grid = match output {
            Output::Every(dt) => Some(Grid::new(dt)),
            _ => None,
        };
        let per_step = match output {
            Output::PerStep(k) => k.max(1),
            _ => 0,
        };
        let sampling = output != Output::None;
        let sample = |run: &TankRun<N>, t: f64, y: Vector<N>| Sample {
            t,
            y,
            input: run.input,
            out: run.outputs(&y),
        };
        if sampling {
            samples.push(sample(&st.system, 0.0, st.state_at(0.0)));
        }
        let changes = changes
            .iter()
            .map(|&(t, input)| (t, TankInputs { input, depth }));
        let ended = st.run_plan(changes, t_end, |integ, run| {
            if let Some(g) = grid.as_mut() {
                g.take_until(integ.t(), |t| {
                    samples.push(sample(run, t, integ.interpolate(t)))
                });
            }
            for k in 1..=per_step {
                let t = integ.t_prev() + (integ.t() - integ.t_prev()) * k as f64 / per_step as f64;
                samples.push(sample(run, t, integ.interpolate(t)));
            }
        })?;
        let t = st.horizon();
        let last = sample(&st.system, t, st.state_at(t));
        if sampling && samples.last().is_none_or(|s| s.t < last.t) {
            samples.push(last);
        }
        let stats = st.stats();
        let run = st.system;
        Ok(RunResult {
            last,
            samples,
            events: run.events,
            marker_hits: run.hits,
            stopped_early: ended == Ended::Stopped,
            stats,
        })
    }

    /// The full state with the actuator's `x = [ω, i, Vw]` and the quadratures at 0.
    fn state(x: [f64; 3]) -> Vector<N> {
        let mut y = Vector::<N>::zeros();
        Self::set_core(&mut y, x);
        y
    }

    fn set_core(y: &mut Vector<N>, x: [f64; 3]) {
        y[OMEGA] = x[OMEGA];
        y[CURRENT] = x[CURRENT];
        y[VOLUME] = x[VOLUME];
    }
}

impl<const N: usize> Dynamics<N, SLOTS> for TankRun<N> {
    fn rhs(&self, y: &Vector<N>, dy: &mut Vector<N>) {
        let a = &self.act;
        let x = Self::core(y);
        let ev = a.evaluate(&self.modes, &self.input, self.depth, &x);
        dy[OMEGA] = ev.dx[0];
        dy[CURRENT] = ev.dx[1];
        dy[VOLUME] = ev.dx[2];
        if !Self::ACCOUNTING {
            return;
        }
        let (omega, i) = (x[OMEGA], x[CURRENT]);
        let power = self.input.voltage * i;
        dy[Q_ELECTRICAL] = power;
        dy[Q_RESISTIVE] = a.r * i * i;
        dy[Q_VISCOUS] = a.bv * omega * omega;
        dy[Q_SHAFT] = match self.modes.pump.rotor {
            Rotor::Held => 0.0,
            Rotor::Free => ev.torque * omega,
        };
        let flow = ev.dx[2];
        dy[Q_EFFICIENCY] = if power > 0.0 {
            flow * flow * (ev.tank_pressure - a.p_atm) / (power * a.tank_volume)
        } else {
            0.0
        };
    }

    fn scales(&self) -> Vector<N> {
        let [w, i, v] = self.act.scales();
        let energy = self.act.nominal_voltage * i; // 1 s at the stall power
        let mut s = Vector::<N>::repeat(energy);
        s[OMEGA] = w;
        s[CURRENT] = i;
        s[VOLUME] = v;
        if Self::ACCOUNTING {
            s[Q_EFFICIENCY] = 1.0;
        }
        s
    }

    fn feedback_states(&self) -> usize {
        3
    }

    fn jacobian(&self, y: &Vector<N>, _f0: &Vector<N>, jac: &mut Matrix<N>) -> u64 {
        let a = &self.act;
        let x = Self::core(y);
        let core = a.jacobian(&self.modes, &self.input, self.depth, &x);
        jac.fill(0.0);
        for i in 0..3 {
            for j in 0..3 {
                jac[(i, j)] = core[i][j];
            }
        }
        if !Self::ACCOUNTING {
            return 0;
        }
        let (omega, i, vw) = (x[OMEGA], x[CURRENT], x[VOLUME]);
        let e = self.input.voltage;
        let pg = a.gas_pressure(vw);
        let pz = a.ambient_pressure(self.depth);
        let dpg_dvw = pg * pg / (a.precharge * a.tank_volume);
        jac[(Q_ELECTRICAL, CURRENT)] = e;
        jac[(Q_RESISTIVE, CURRENT)] = 2.0 * a.r * i;
        jac[(Q_VISCOUS, OMEGA)] = 2.0 * a.bv * omega;
        if self.modes.pump.rotor == Rotor::Free {
            let k = a.pump_displacement / (2.0 * std::f64::consts::PI);
            let dqp = k * a.volumetric_efficiency;
            let tau = a.pump_torque(omega, pg, pz);
            let dtau_domega = -k * a.rho * dqp * omega * dqp / (a.tubing_area * a.tubing_area);
            jac[(Q_SHAFT, OMEGA)] = tau + omega * dtau_domega;
            jac[(Q_SHAFT, VOLUME)] = omega * k * dpg_dvw;
        }
        let power = e * i;
        if power > 0.0 {
            // φ = flow² (Pg − Patm) / (E i Vt), flow = dVw/dt.
            let flow = a.derivatives(&self.modes, &self.input, self.depth, &x)[2];
            let c = 1.0 / (power * a.tank_volume);
            let gauge = pg - a.p_atm;
            jac[(Q_EFFICIENCY, OMEGA)] = 2.0 * flow * core[VOLUME][OMEGA] * gauge * c;
            jac[(Q_EFFICIENCY, CURRENT)] = -flow * flow * gauge * c / i;
            jac[(Q_EFFICIENCY, VOLUME)] =
                (2.0 * flow * core[VOLUME][VOLUME] * gauge + flow * flow * dpg_dvw) * c;
        }
        0
    }

    fn event_functions(&self, y: &Vector<N>, g: &mut [f64; SLOTS]) {
        let x = Self::core(y);
        self.act.event_functions(
            &self.modes,
            &self.input,
            self.depth,
            &x,
            &mut g[..EVENT_SLOTS],
        );
        let h = x[VOLUME] / self.act.tank_volume;
        for k in 0..MARKERS {
            g[EVENT_SLOTS + k] = match (self.markers[k], self.hits[k]) {
                (Some(m), None) if m.rising => m.fill - h,
                (Some(m), None) => h - m.fill,
                _ => 1.0,
            };
        }
        g[SLOT_FLOOR] = match self.speed_floor {
            Some(f) if self.input.voltage > 0.0 => {
                x[OMEGA] / self.act.no_load_speed(self.input.voltage) - f
            }
            _ => 1.0,
        };
    }
}

impl<const N: usize> Hybrid<N, SLOTS> for TankRun<N> {
    type Inputs = TankInputs;
    type Modes = Modes;

    fn inputs(&self) -> TankInputs {
        TankInputs {
            input: self.input,
            depth: self.depth,
        }
    }

    fn modes(&self) -> Modes {
        self.modes
    }

    fn restore(&mut self, modes: Modes, inputs: TankInputs) {
        self.modes = modes;
        self.input = inputs.input;
        self.depth = inputs.depth;
    }

    fn resolve(&mut self, t: f64, previous: Option<(Modes, TankInputs)>, y: &mut Vector<N>) {
        let mut x = Self::core(y);
        let (m, warnings) = self.act.resolve_modes(
            previous.as_ref().map(|(m, u)| (m, &u.input)),
            &self.input,
            self.depth,
            &mut x,
        );
        self.modes = m;
        Self::set_core(y, x);
        for kind in warnings {
            self.events.push(EventRecord {
                t,
                kind,
                tank: None,
            });
        }
    }

    fn on_event(&mut self, slot: usize, t: f64, y: &mut Vector<N>) -> Flow {
        if slot < EVENT_SLOTS {
            let mut x = Self::core(y);
            let kind =
                self.act
                    .handle_event(slot, &mut self.modes, &self.input, self.depth, &mut x);
            Self::set_core(y, x);
            let Some(kind) = kind else {
                return Flow::Continue;
            };
            self.events.push(EventRecord {
                t,
                kind,
                tank: None,
            });
            let stop = match kind {
                EventKind::Empty => self.stop_on.empty,
                EventKind::PressureLimit => self.stop_on.pressure_limit,
                EventKind::Stall => self.stop_on.stall,
                _ => false,
            };
            if kind == EventKind::Stall && self.cut_at_stall {
                let mut cut = self.inputs();
                cut.input.voltage = 0.0;
                cut_voltage(self, t, cut, None, y);
            }
            if stop { Flow::Stop } else { Flow::Continue }
        } else if slot < SLOT_FLOOR {
            let k = slot - EVENT_SLOTS;
            self.hits[k] = Some((t, *y));
            match self.markers[k] {
                Some(m) if m.stop => Flow::Stop,
                _ => Flow::Continue,
            }
        } else {
            Flow::Stop
        }
    }

    fn events(&self) -> &[EventRecord] {
        &self.events
    }

    fn events_mut(&mut self) -> &mut Vec<EventRecord> {
        &mut self.events
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ode::finite_difference_jacobian;
    use crate::params::Params;

    /// The hand-written Jacobian, quadrature rows included, against forward differences.
    #[test]
    fn jacobian_matches_finite_differences() {
        let mut run = TankRun::<STATES>::new(
            act(),
            3.0,
            Input {
                voltage: 14.0,
                vent_ratio: 5e-5,
            },
        );
        run.modes.pump.rotor = Rotor::Free;
        let y = Vector::<STATES>::from([600.0, 0.45, 1.1e-4, 3.0, 1.0, 0.1, 1.5, 0.2]);
        let mut f0 = Vector::<STATES>::zeros();
        run.rhs(&y, &mut f0);
        let (mut ja, mut jf) = (Matrix::<STATES>::zeros(), Matrix::<STATES>::zeros());
        run.jacobian(&y, &f0, &mut ja);
        finite_difference_jacobian(&run, &y, &f0, &mut jf);
        for i in 0..STATES {
            for j in 0..STATES {
                let tol = 1e-5 * ja[(i, j)].abs().max(jf[(i, j)].abs()) + 1e-7;
                assert!(
                    (ja[(i, j)] - jf[(i, j)]).abs() <= tol,
                    "J[{i}][{j}]: {} vs {}",
                    ja[(i, j)],
                    jf[(i, j)]
                );
            }
        }
    }

    fn act() -> Actuator {
        Actuator::from_params(&Params::notional().unwrap())
    }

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
        run.run([0.0; 3], 200.0, &[], Options::with_rtol(rtol), output)
            .unwrap()
    }

    #[test]
    fn a_fill_at_18v_starts_runs_and_stalls() {
        let r = fill(1e-8, Output::None);
        let kinds: Vec<_> = r.events.iter().map(|e| e.kind).collect();
        assert_eq!(kinds, [EventKind::PumpStart, EventKind::Stall]);
        // The rotor is released once Ke i exceeds the rest torque δ (Pg0 − Patm)/2π:
        // i(t) = (E/R)(1 − e^{−tR/L}) ⇒ t = −(L/R) ln(1 − i*/(E/R)).
        let a = act();
        let i_star =
            a.pump_displacement * (a.precharge - a.p_atm) / (2.0 * std::f64::consts::PI) / a.ke;
        let t_release = -(a.l / a.r) * (1.0 - i_star / (18.0 / a.r)).ln();
        assert!(
            (r.events[0].t - t_release).abs() < 1e-9 * t_release.max(1.0),
            "{} vs {t_release}",
            r.events[0].t
        );
        // Independent reference: diffsol 0.19 BDF at rtol 1e-12 on the same equations gave
        // t_stall = 42.3941455 s and Vw/Vt = 0.798077415381 (evaluated once with that tolerance and recorded here).
        let t_stall = r.events[1].t;
        assert!((t_stall - 42.394_145_5).abs() < 2e-5, "t_stall = {t_stall}");
        assert!(
            (r.last.out.fill_fraction - 0.798_077_415_381).abs() < 1e-7,
            "h = {}",
            r.last.out.fill_fraction
        );
    }
}

/// The inputs of a [`TankRun`] driven from outside: motor voltage and vent ratio, and the
/// depth of the tank (from a vehicle simulator).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TankInputs {
    /// Voltage and vent ratio.
    pub input: Input,
    /// Depth of the tank [m].
    pub depth: f64,
}

impl Words for TankInputs {
    fn put(&self, out: &mut Vec<f64>) {
        self.input.put(out);
        out.push(self.depth);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        Some(Self {
            input: Words::take(r)?,
            depth: r.finite()?,
        })
    }
}

impl<const N: usize> TankRun<N> {
    /// A stepper for this tank starting at rest with fill `h` at t = 0 under its inputs.
    pub fn stepper(self, fill: f64, opts: Options) -> Result<Stepper<Self, N, SLOTS>, SimError> {
        let x = self.act.rest_state(fill);
        Stepper::start(self, 0.0, Self::state(x), opts)
    }
}
