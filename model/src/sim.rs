//! The hybrid-system driver: integrate, handle events, apply inputs, restart, sample outputs.
//!
//! A [`Hybrid`] system is a [`Dynamics`] with piecewise-constant inputs and discrete modes
//! that its event handler switches. One driver, [`Stepper`], advances every system of the
//! crate — a tank alone, the vehicle, the bare hull — whoever owns the clock:
//! - a batch run ([`Stepper::run_plan`]: `vbs simulate`, the analyses, the fit) integrates
//!   to each input change exactly and hands every accepted step to an observer, which samples
//!   outputs on the dense output (so the output grid never changes the solution);
//! - a caller with its own clock (an FMU's doStep, the virtual prototype's real-time loop)
//!   asks for times with [`Stepper::cover`] and reads the dense output in between.
//!
//! Both go through one event loop, one input-application path ([`apply_inputs`]) and one
//! stall cut ([`cut_voltage`]).

use crate::events::{EventKind, EventRecord};
use crate::ode::{Dynamics, OdeError, Options, Rodas, Stats, StepResult, Vector};
use crate::params::Tank;
use crate::words::{Reader, Words};

/// What the driver should do after an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// Go on integrating.
    Continue,
    /// Stop here (the run's end condition was met).
    Stop,
}

/// A system with piecewise-constant inputs and modes switched at its events.
pub trait Hybrid<const N: usize, const M: usize>: Dynamics<N, M> + Clone + std::fmt::Debug {
    /// The inputs (piecewise constant).
    type Inputs: Copy + PartialEq + std::fmt::Debug;
    /// The discrete modes.
    type Modes: Copy + PartialEq + std::fmt::Debug;
    /// The inputs in force.
    fn inputs(&self) -> Self::Inputs;
    /// The modes in force.
    fn modes(&self) -> Self::Modes;
    /// Put modes and inputs in force (saved earlier, or new inputs before [`Hybrid::resolve`]).
    fn restore(&mut self, modes: Self::Modes, inputs: Self::Inputs);
    /// Set the modes consistent with the state `y` (which the system may adjust onto a
    /// boundary) and the inputs in force: at a start (`previous` None: the rest state is no
    /// event) or after an input change at `t` (`previous`: the modes and inputs before it;
    /// warnings that newly apply are recorded).
    fn resolve(&mut self, t: f64, previous: Option<(Self::Modes, Self::Inputs)>, y: &mut Vector<N>);
    /// Slot `slot` fired at time `t` with state `y`: switch modes, adjust `y` where the event
    /// fixes it, record what happened.
    fn on_event(&mut self, slot: usize, t: f64, y: &mut Vector<N>) -> Flow;
    /// The events recorded so far.
    fn events(&self) -> &[EventRecord];
    /// The event log, to append to or trim.
    fn events_mut(&mut self) -> &mut Vec<EventRecord>;
}

/// The one way inputs change: `inputs` from `t` on, the modes resolved against the state `y`
/// (adjusted where a mode fixes it), warnings that newly apply recorded.
pub fn apply_inputs<S: Hybrid<N, M>, const N: usize, const M: usize>(
    sys: &mut S,
    t: f64,
    inputs: S::Inputs,
    y: &mut Vector<N>,
) {
    let previous = (sys.modes(), sys.inputs());
    sys.restore(previous.0, inputs);
    sys.resolve(t, Some(previous), y);
}

/// The stall cut of docs/model.md §3 (`cut_at_stall`): the voltage removed at a pump's stall, i.e.
/// the inputs `cut` (the ones in force with that pump's voltage at 0) applied at `t`, and a
/// `voltage_cut` event for `tank`.
pub fn cut_voltage<S: Hybrid<N, M>, const N: usize, const M: usize>(
    sys: &mut S,
    t: f64,
    cut: S::Inputs,
    tank: Option<Tank>,
    y: &mut Vector<N>,
) {
    apply_inputs(sys, t, cut, y);
    sys.events_mut().push(EventRecord {
        t,
        kind: EventKind::VoltageCut,
        tank,
    });
}

/// Why a run could not go on.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The integrator failed.
    #[error(transparent)]
    Ode(#[from] OdeError),
    /// Events kept firing at one instant (a chattering mode switch).
    #[error("{count} events at t = {t} s without time advancing (chattering between modes)")]
    Chattering {
        /// Time at which it happened.
        t: f64,
        /// Number of events.
        count: usize,
    },
    /// The run needed more steps than allowed.
    #[error("more than {limit} steps before t = {t} s")]
    TooManySteps {
        /// Time reached.
        t: f64,
        /// The limit.
        limit: u64,
    },
    /// Inputs were set at a time the integrator can no longer go back to: before the start
    /// of its last step (the state there is no longer known).
    #[error(
        "inputs set at t = {t} s, before the earliest time the run can go back to ({earliest} s: the start of its last step)"
    )]
    InputsTooLate {
        /// The time asked for.
        t: f64,
        /// The earliest time allowed.
        earliest: f64,
    },
}

/// How a drive ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ended {
    /// It reached the time asked for.
    Reached,
    /// An event handler asked to stop.
    Stopped,
    /// Halted after an event at this time, as the caller asked ([`Stepper::cover_until`]).
    Halted(f64),
}

/// Largest number of steps in one drive.
pub const MAX_STEPS: u64 = 50_000_000;
/// Largest number of events at one instant before the modes count as chattering.
pub const MAX_EVENTS_AT_ONE_INSTANT: usize = 64;

/// Sample times on a fixed grid `k × dt`, for observers: yields the grid points in
/// `(t_prev, t]` not yet sampled, and the final time if `at_end`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    dt: f64,
    next: u64,
}

impl Grid {
    /// A grid of spacing `dt` starting at `k = 1` (t = 0 is sampled separately).
    pub fn new(dt: f64) -> Self {
        Self { dt, next: 1 }
    }

    /// The grid times in `(.., t]`, advancing the grid.
    pub fn take_until(&mut self, t: f64, mut f: impl FnMut(f64)) {
        loop {
            let tk = self.next as f64 * self.dt;
            // A grid point within rounding of t belongs to this step.
            if tk <= t * (1.0 + 4.0 * f64::EPSILON) {
                f(tk.min(t));
                self.next += 1;
            } else {
                break;
            }
        }
    }
}

/// A hybrid system and its integrator: the one driver.
///
/// With [`Stepper::cover`] the integrator runs ahead of the caller by at most one of its own
/// steps and answers for any time inside that step from its dense output; so the steps it
/// takes, and hence the results, do not depend on how often the caller asks (as long as the
/// inputs do not change). When the inputs change at a time it has already passed, it goes
/// back to that time on the dense output (restoring the modes, inputs and events of the
/// step) and restarts there. `Clone` and pointer-free apart from the system's own data: a
/// copy is a full snapshot.
#[derive(Debug, Clone)]
pub struct Stepper<S: Hybrid<N, M>, const N: usize, const M: usize> {
    /// The system, in the modes and inputs at the integrator's time.
    pub system: S,
    integ: Rodas<N>,
    /// A copy of the integrator after its last step, before any event restart: its dense
    /// output covers the step.
    last: Rodas<N>,
    step: Option<StepContext<S::Modes, S::Inputs>>,
}

/// Modes, inputs and event count in force during the last step.
#[derive(Debug, Clone, Copy)]
struct StepContext<Mo, In> {
    modes: Mo,
    inputs: In,
    events: usize,
}

impl<S: Hybrid<N, M>, const N: usize, const M: usize> Stepper<S, N, M> {
    /// Start `system` (inputs in force, modes not yet resolved) at `(t, y)`: its modes are
    /// resolved against `y` first (which they may adjust onto a boundary).
    pub fn start(mut system: S, t: f64, mut y: Vector<N>, opts: Options) -> Result<Self, SimError> {
        system.resolve(t, None, &mut y);
        Self::from_state(system, t, y, opts)
    }

    /// Start `system` (modes and inputs already resolved) at `(t, y)`.
    pub fn from_state(system: S, t: f64, y: Vector<N>, opts: Options) -> Result<Self, SimError> {
        let integ = Rodas::new(t, y, opts)?;
        Ok(Self {
            step: None,
            system,
            integ,
            last: integ,
        })
    }

    /// How far the integrator has got [s].
    pub fn horizon(&self) -> f64 {
        self.integ.t()
    }

    /// Integrator work so far.
    pub fn stats(&self) -> Stats {
        self.integ.stats
    }

    /// The one event loop: step until the integrator stands at or beyond `until`, never past
    /// `limit`; `observe` sees every accepted step (the integrator, whose dense output covers
    /// it, and the system in the modes that held during it) before any event there is handled.
    fn drive(
        &mut self,
        until: f64,
        limit: f64,
        mut observe: impl FnMut(&Rodas<N>, &S),
        mut halt: impl FnMut(&[EventRecord]) -> bool,
    ) -> Result<Ended, SimError> {
        let start_steps = self.integ.stats.steps;
        let mut same_instant = 0usize;
        let mut last_event_t = f64::NAN;
        while self.integ.t() < until {
            self.step = Some(StepContext {
                modes: self.system.modes(),
                inputs: self.system.inputs(),
                events: self.system.events().len(),
            });
            let result = self.integ.step(&self.system, limit)?;
            if result == StepResult::Reached {
                break;
            }
            self.last = self.integ;
            observe(&self.integ, &self.system);
            if let StepResult::Event(slot) = result {
                let t = self.integ.t();
                if t == last_event_t {
                    same_instant += 1;
                    if same_instant > MAX_EVENTS_AT_ONE_INSTANT {
                        return Err(SimError::Chattering {
                            t,
                            count: same_instant,
                        });
                    }
                } else {
                    same_instant = 0;
                    last_event_t = t;
                }
                let mut y = *self.integ.y();
                let recorded = self.system.events().len();
                let flow = self.system.on_event(slot, t, &mut y);
                self.integ.restart(y);
                if flow == Flow::Stop {
                    return Ok(Ended::Stopped);
                }
                if halt(&self.system.events()[recorded.min(self.system.events().len())..]) {
                    return Ok(Ended::Halted(t));
                }
            }
            if self.integ.stats.steps - start_steps > MAX_STEPS {
                return Err(SimError::TooManySteps {
                    t: self.integ.t(),
                    limit: MAX_STEPS,
                });
            }
        }
        Ok(Ended::Reached)
    }

    /// Integrate to `t_stop` exactly (never past it), handing every accepted step to `observe`
    /// (see [`Stepper::run_plan`]).
    pub fn advance(
        &mut self,
        t_stop: f64,
        observe: impl FnMut(&Rodas<N>, &S),
    ) -> Result<Ended, SimError> {
        self.drive(t_stop, t_stop, observe, |_| false)
    }

    /// A batch run: the inputs `changes` (time, inputs; in time order) applied at their times,
    /// to `t_end` (a change at or after `t_end` is applied at `t_end`). `observe` is called
    /// after every accepted step with the integrator (whose dense output covers the step) and
    /// the system in the modes that held during the step; after an event it is called before
    /// the handler runs. Ends early when an event handler says [`Flow::Stop`].
    pub fn run_plan(
        &mut self,
        changes: impl IntoIterator<Item = (f64, S::Inputs)>,
        t_end: f64,
        mut observe: impl FnMut(&Rodas<N>, &S),
    ) -> Result<Ended, SimError> {
        for (t, inputs) in changes {
            let t = t.min(t_end);
            if t > self.horizon() && self.advance(t, &mut observe)? == Ended::Stopped {
                return Ok(Ended::Stopped);
            }
            self.set_inputs(self.horizon(), inputs)?;
        }
        self.advance(t_end, observe)
    }

    /// Integrate until the integrator stands at or beyond `t` (at most a day ahead of it):
    /// for a caller that owns the clock and reads the dense output ([`Stepper::state_at`],
    /// [`Stepper::at`]).
    pub fn cover(&mut self, t: f64) -> Result<Ended, SimError> {
        let limit = t.max(self.integ.t()) + 86_400.0;
        self.drive(t, limit, |_, _| {}, |_| false)
    }

    /// As [`Stepper::cover`], but halt right after an event whose handler recorded an event
    /// for which `halt` is true (the handler run, the integrator restarted there): then
    /// [`Ended::Halted`] with the event's time, the integrator standing at it. The steps taken
    /// are those of [`Stepper::cover`]: covering on from there gives, bit for bit, what one
    /// call would have given (an FMI 3 early return).
    pub fn cover_until(
        &mut self,
        t: f64,
        halt: impl FnMut(&EventRecord) -> bool,
    ) -> Result<Ended, SimError> {
        let limit = t.max(self.integ.t()) + 86_400.0;
        let mut halt = halt;
        self.drive(t, limit, |_, _| {}, |new| new.iter().any(&mut halt))
    }

    /// The state at `t`, which must lie in the last step (`cover(t)` first).
    pub fn state_at(&self, t: f64) -> Vector<N> {
        if t >= self.integ.t() {
            *self.integ.y()
        } else {
            self.last.interpolate(t)
        }
    }

    /// Call `f` with the system as it was at `t` (its modes and inputs then) and the state.
    pub fn at<R>(&self, t: f64, f: impl FnOnce(&S, &Vector<N>) -> R) -> R {
        let y = self.state_at(t);
        match &self.step {
            Some(c)
                if t < self.integ.t()
                    && (c.modes != self.system.modes() || c.inputs != self.system.inputs()) =>
            {
                let mut s = self.system.clone();
                s.restore(c.modes, c.inputs);
                f(&s, &y)
            }
            _ => f(&self.system, &y),
        }
    }

    /// Keep the first `keep` recorded events, and of those none after `after`.
    fn forget_events(&mut self, keep: usize, after: f64) {
        let events = self.system.events_mut();
        events.truncate(keep);
        events.retain(|e| e.t <= after);
    }

    /// The earliest time [`Stepper::set_inputs`] can go back to: the start of the last step
    /// (after a restart, the horizon itself).
    pub fn earliest_change(&self) -> f64 {
        if self.step.is_some() {
            self.last.t_prev()
        } else {
            self.integ.t()
        }
    }

    /// Set new inputs from time `t` on: the integrator goes back to `t` if it has passed it,
    /// and restarts. `t` may lie anywhere from the start of the last step
    /// ([`Stepper::earliest_change`]) on; a `t` past the horizon is taken as the horizon (the
    /// caller decides how far to integrate before a change). Refused, leaving everything as
    /// it was, for a `t` before the last step or not a number.
    pub fn set_inputs(&mut self, t: f64, inputs: S::Inputs) -> Result<(), SimError> {
        let earliest = self.earliest_change();
        if t.is_nan() || t < earliest {
            return Err(SimError::InputsTooLate { t, earliest });
        }
        if t >= self.integ.t() && inputs == self.system.inputs() {
            return Ok(());
        }
        if t < self.integ.t() {
            let y = self.state_at(t);
            if let Some(c) = self.step {
                self.system.restore(c.modes, c.inputs);
                self.forget_events(c.events, t);
            }
            self.integ.rewind(t, y);
            self.last = self.integ;
            self.step = None;
            if inputs == self.system.inputs() {
                return Ok(());
            }
        }
        let t = self.integ.t();
        let mut y = *self.integ.y();
        apply_inputs(&mut self.system, t, inputs, &mut y);
        self.integ.restart(y);
        self.last = self.integ;
        self.step = None;
        Ok(())
    }

    /// Change the system itself from time `t` on (a constant of its dynamics that is not an
    /// input: an external force, docs/model.md §7.8): as [`Stepper::set_inputs`], the
    /// integrator goes back to `t` if it has passed it, then `change` is applied, the modes
    /// are resolved against the state with the inputs in force, and the integrator restarts.
    /// Refused, leaving everything as it was, for a `t` before the last step or not a number.
    pub fn change_system(&mut self, t: f64, change: impl FnOnce(&mut S)) -> Result<(), SimError> {
        let inputs = self.system.inputs();
        // Go back to t (or to the horizon) with the inputs unchanged.
        self.set_inputs(t, inputs)?;
        let t = self.integ.t();
        change(&mut self.system);
        let mut y = *self.integ.y();
        apply_inputs(&mut self.system, t, inputs, &mut y);
        self.integ.restart(y);
        self.last = self.integ;
        self.step = None;
        Ok(())
    }
}

impl<S, const N: usize, const M: usize> Stepper<S, N, M>
where
    S: Hybrid<N, M>,
    S::Modes: Words,
    S::Inputs: Words,
{
    /// The dynamic state as words: both integrators, the system's modes and inputs, the
    /// last step's context. The system's constants are not included (the owner rebuilds
    /// them from its parameters) and neither are recorded events.
    pub fn put_words(&self, out: &mut Vec<f64>) {
        self.integ.put(out);
        self.last.put(out);
        self.system.modes().put(out);
        self.system.inputs().put(out);
        match self.step {
            Some(c) => {
                true.put(out);
                c.modes.put(out);
                c.inputs.put(out);
            }
            None => false.put(out),
        }
    }

    /// Restore what [`Self::put_words`] wrote into this stepper (same system constants;
    /// recorded events are dropped: they belong to the time before). `None`, leaving it
    /// unchanged, when the words are not a valid encoding.
    pub fn take_words(&mut self, r: &mut Reader<'_>) -> Option<()> {
        let integ = Rodas::<N>::take(r)?;
        let last = Rodas::<N>::take(r)?;
        let modes = S::Modes::take(r)?;
        let inputs = S::Inputs::take(r)?;
        let step = if r.bool()? {
            Some(StepContext {
                modes: S::Modes::take(r)?,
                inputs: S::Inputs::take(r)?,
                events: 0,
            })
        } else {
            None
        };
        self.integ = integ;
        self.last = last;
        self.system.restore(modes, inputs);
        self.forget_events(0, f64::NEG_INFINITY);
        self.step = step;
        Some(())
    }
}
