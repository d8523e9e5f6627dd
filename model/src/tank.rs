//! One actuator on its own at a fixed depth, with its energy bookkeeping: the system behind
//! the actuator analyses (fills, venting, efficiency) and the energy-balance checks.
//!
//! State `[ω, i, Vw, ∫E i dt, ∫R i² dt, ∫Bv ω² dt, ∫τ ω dt, ∫β dh]`: the three actuator states
//! and five quadratures (nothing feeds back from them, so they cost no Jacobian columns).

use crate::actuator::{
    Actuator, CURRENT, EVENT_SLOTS, EventKind, Input, Modes, OMEGA, Outputs, Rotor, VOLUME,
};
use crate::ode::{Dynamics, Options, Rodas, Stats, Vector};
use crate::params::Tank;
use crate::sim::{Ended, Flow, Grid, Hybrid, SimError, advance};

/// Number of states of a [`TankRun`].
pub const STATES: usize = 8;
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

/// An event as reported: when, what, which tank.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventRecord {
    /// Time [s].
    pub t: f64,
    /// What happened.
    pub kind: EventKind,
    /// The tank, where there is more than one.
    pub tank: Option<Tank>,
}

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

/// One actuator at a fixed depth with piecewise-constant inputs.
#[derive(Debug, Clone)]
pub struct TankRun {
    /// The actuator.
    pub act: Actuator,
    /// Depth of the tank [m] (fixed).
    pub depth: f64,
    /// Current inputs.
    pub input: Input,
    /// Current modes.
    pub modes: Modes,
    /// Remove the voltage at the stall event (MODEL.md §6).
    pub cut_at_stall: bool,
    /// Early ends.
    pub stop_on: StopOn,
    /// End the run when the powered pump's speed falls below this fraction of `E/Kb`
    /// (the approach to a stall is exponential: this is "at stall" for practical purposes).
    pub speed_floor: Option<f64>,
    markers: [Option<Marker>; MARKERS],
    hits: [Option<(f64, Vector<STATES>)>; MARKERS],
    /// Events so far.
    pub events: Vec<EventRecord>,
}

/// A sample of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time [s].
    pub t: f64,
    /// The full state.
    pub y: Vector<STATES>,
    /// Inputs in force.
    pub input: Input,
    /// Derived outputs.
    pub out: Outputs,
}

/// The outcome of [`TankRun::run`].
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The final sample.
    pub last: Sample,
    /// Samples at t = 0, every output interval and at the end (if asked for).
    pub samples: Vec<Sample>,
    /// Every event.
    pub events: Vec<EventRecord>,
    /// Marker crossings: time and state, in the order the markers were given.
    pub marker_hits: [Option<(f64, Vector<STATES>)>; MARKERS],
    /// Whether an end condition stopped it before the end time.
    pub stopped_early: bool,
    /// Integrator work.
    pub stats: Stats,
}

impl TankRun {
    /// A run at depth `depth` starting from the actuator's state `x0` with inputs `input`.
    pub fn new(act: Actuator, depth: f64, input: Input) -> Self {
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

    fn core(y: &Vector<STATES>) -> [f64; 3] {
        [y[OMEGA], y[CURRENT], y[VOLUME]]
    }

    /// Derived outputs at state `y`.
    pub fn outputs(&self, y: &Vector<STATES>) -> Outputs {
        self.act
            .outputs(&self.modes, &self.input, self.depth, &Self::core(y))
    }

    /// Integrate from `x0 = [ω, i, Vw]` at rest or otherwise to `t_end`, with `changes`
    /// (time, inputs) applied in order, sampling every `output_interval` if given.
    pub fn run(
        mut self,
        x0: [f64; 3],
        t_end: f64,
        changes: &[(f64, Input)],
        opts: Options,
        output_interval: Option<f64>,
    ) -> Result<RunResult, SimError> {
        let mut x = x0;
        let (m, _) = self.act.resolve_modes(None, &self.input, self.depth, &mut x);
        self.modes = m;
        let mut y0 = Vector::<STATES>::zeros();
        y0[OMEGA] = x[OMEGA];
        y0[CURRENT] = x[CURRENT];
        y0[VOLUME] = x[VOLUME];
        let mut integ = Rodas::new(0.0, y0, opts)?;
        let mut samples = Vec::new();
        let mut grid = output_interval.map(Grid::new);
        let sample = |run: &TankRun, t: f64, y: Vector<STATES>| Sample {
            t,
            y,
            input: run.input,
            out: run.outputs(&y),
        };
        if grid.is_some() {
            samples.push(sample(&self, 0.0, y0));
        }
        let mut stopped_early = false;
        let mut stops: Vec<(f64, Option<Input>)> =
            changes.iter().map(|(t, u)| (*t, Some(*u))).collect();
        stops.push((t_end, None));
        for (t_stop, change) in stops {
            if t_stop > integ.t() {
                let ended = advance(&mut self, &mut integ, t_stop.min(t_end), |integ, run| {
                    if let Some(g) = grid.as_mut() {
                        g.take_until(integ.t(), |t| samples.push(sample(run, t, integ.interpolate(t))));
                    }
                })?;
                if ended == Ended::Stopped {
                    stopped_early = true;
                    break;
                }
            }
            if let Some(u) = change {
                self.set_input(integ.t(), u, &mut integ);
            }
        }
        let last = sample(&self, integ.t(), *integ.y());
        if grid.is_some() && samples.last().is_none_or(|s| s.t < last.t) {
            samples.push(last);
        }
        Ok(RunResult {
            last,
            samples,
            events: self.events,
            marker_hits: self.hits,
            stopped_early,
            stats: integ.stats,
        })
    }

    fn set_input(&mut self, t: f64, u: Input, integ: &mut Rodas<STATES>) {
        let mut y = *integ.y();
        let mut x = Self::core(&y);
        let previous = (self.modes, self.input);
        self.input = u;
        let (m, warnings) =
            self.act
                .resolve_modes(Some((&previous.0, &previous.1)), &u, self.depth, &mut x);
        self.modes = m;
        for kind in warnings {
            self.events.push(EventRecord { t, kind, tank: None });
        }
        y[OMEGA] = x[OMEGA];
        y[CURRENT] = x[CURRENT];
        y[VOLUME] = x[VOLUME];
        integ.restart(y);
    }
}

impl Dynamics<STATES, SLOTS> for TankRun {
    fn rhs(&self, y: &Vector<STATES>, dy: &mut Vector<STATES>) {
        let a = &self.act;
        let x = Self::core(y);
        let d = a.derivatives(&self.modes, &self.input, self.depth, &x);
        dy[OMEGA] = d[0];
        dy[CURRENT] = d[1];
        dy[VOLUME] = d[2];
        let (omega, i, vw) = (x[OMEGA], x[CURRENT], x[VOLUME]);
        let pg = a.gas_pressure(vw);
        let pz = a.ambient_pressure(self.depth);
        let power = self.input.voltage * i;
        dy[Q_ELECTRICAL] = power;
        dy[Q_RESISTIVE] = a.r * i * i;
        dy[Q_VISCOUS] = a.bv * omega * omega;
        dy[Q_SHAFT] = match self.modes.rotor {
            Rotor::Held => 0.0,
            Rotor::Free => a.pump_torque(omega, pg, pz) * omega,
        };
        let flow = d[2];
        dy[Q_EFFICIENCY] = if power > 0.0 {
            flow * (pg - a.p_atm) / power * flow / a.tank_volume
        } else {
            0.0
        };
    }

    fn scales(&self) -> Vector<STATES> {
        let [w, i, v] = self.act.scales();
        let energy = self.act.nominal_voltage * i; // 1 s at the stall power
        Vector::<STATES>::from([w, i, v, energy, energy, energy, energy, 1.0])
    }

    fn feedback_states(&self) -> usize {
        3
    }

    fn event_functions(&self, y: &Vector<STATES>, g: &mut [f64; SLOTS]) {
        let x = Self::core(y);
        self.act
            .event_functions(&self.modes, &self.input, self.depth, &x, &mut g[..EVENT_SLOTS]);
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

impl Hybrid<STATES, SLOTS> for TankRun {
    fn on_event(&mut self, slot: usize, t: f64, y: &mut Vector<STATES>) -> Flow {
        if slot < EVENT_SLOTS {
            let mut x = Self::core(y);
            let kind = self
                .act
                .handle_event(slot, &mut self.modes, &self.input, self.depth, &mut x);
            y[OMEGA] = x[OMEGA];
            y[CURRENT] = x[CURRENT];
            y[VOLUME] = x[VOLUME];
            let Some(kind) = kind else {
                return Flow::Continue;
            };
            self.events.push(EventRecord { t, kind, tank: None });
            let stop = match kind {
                EventKind::Empty => self.stop_on.empty,
                EventKind::PressureLimit => self.stop_on.pressure_limit,
                EventKind::Stall => self.stop_on.stall,
                _ => false,
            };
            if kind == EventKind::Stall && self.cut_at_stall {
                let previous = (self.modes, self.input);
                self.input.voltage = 0.0;
                let (m, _) = self.act.resolve_modes(
                    Some((&previous.0, &previous.1)),
                    &self.input,
                    self.depth,
                    &mut x,
                );
                self.modes = m;
                self.events.push(EventRecord {
                    t,
                    kind: EventKind::VoltageCut,
                    tank: None,
                });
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    fn act() -> Actuator {
        Actuator::from_params(&Params::notional().unwrap())
    }

    fn fill(rtol: f64, interval: Option<f64>) -> RunResult {
        let mut run = TankRun::new(act(), 0.0, Input { voltage: 18.0, vent_ratio: 0.0 });
        run.stop_on.stall = true;
        run.run([0.0; 3], 200.0, &[], Options::with_rtol(rtol), interval)
            .unwrap()
    }

    #[test]
    fn a_fill_at_18v_starts_runs_and_stalls() {
        let r = fill(1e-8, None);
        let kinds: Vec<_> = r.events.iter().map(|e| e.kind).collect();
        assert_eq!(kinds, [EventKind::PumpStart, EventKind::Stall]);
        // The rotor is released once Ke i exceeds the rest torque δ (Pg0 − Patm)/2π:
        // i(t) = (E/R)(1 − e^{−tR/L}) ⇒ t = −(L/R) ln(1 − i*/(E/R)).
        let a = act();
        let i_star = a.pump_displacement * (a.precharge - a.p_atm) / (2.0 * std::f64::consts::PI) / a.ke;
        let t_release = -(a.l / a.r) * (1.0 - i_star / (18.0 / a.r)).ln();
        assert!((r.events[0].t - t_release).abs() < 1e-9 * t_release.max(1.0), "{} vs {t_release}", r.events[0].t);
        // Independent reference: diffsol 0.19 BDF at rtol 1e-12 on the same equations gave
        // t_stall = 42.3941455 s and Vw/Vt = 0.798077415381 (evaluation recorded in the README).
        let t_stall = r.events[1].t;
        assert!((t_stall - 42.394_145_5).abs() < 2e-5, "t_stall = {t_stall}");
        assert!((r.last.out.fill_fraction - 0.798_077_415_381).abs() < 1e-7, "h = {}", r.last.out.fill_fraction);
    }
}
