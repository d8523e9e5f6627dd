//! The hybrid-system driver: integrate, handle events, restart, sample outputs.
//!
//! A [`Hybrid`] system is a [`Dynamics`] with discrete modes that its event handler switches.
//! [`advance`] integrates it to a stop time, calling the handler at every located event and
//! restarting the integrator after it, and hands every accepted step to an observer (which
//! samples outputs on the dense output, so that the output grid never changes the solution).

use crate::ode::{Dynamics, OdeError, Options, Rodas, Stats, StepResult, Vector};

/// What the driver should do after an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// Go on integrating.
    Continue,
    /// Stop here (the run's end condition was met).
    Stop,
}

/// A system with modes switched at its events.
pub trait Hybrid<const N: usize, const M: usize>: Dynamics<N, M> {
    /// Slot `slot` fired at time `t` with state `y`: switch modes, adjust `y` where the event
    /// fixes it, record what happened.
    fn on_event(&mut self, slot: usize, t: f64, y: &mut Vector<N>) -> Flow;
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
}

/// How a call to [`advance`] ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ended {
    /// It reached the stop time.
    Reached,
    /// An event handler asked to stop.
    Stopped,
}

/// Largest number of steps in one call of [`advance`].
pub const MAX_STEPS: u64 = 50_000_000;

/// Integrate `sys` from the integrator's time to `t_stop` (exactly), handling events.
/// `observe` is called after every accepted step with the integrator (whose dense output covers
/// the step) and the system in the modes that held during the step; after an event it is called
/// before the handler runs.
pub fn advance<const N: usize, const M: usize, H: Hybrid<N, M>>(
    sys: &mut H,
    integ: &mut Rodas<N>,
    t_stop: f64,
    mut observe: impl FnMut(&Rodas<N>, &H),
) -> Result<Ended, SimError> {
    let start_steps = integ.stats.steps;
    let mut same_instant = 0usize;
    let mut last_event_t = f64::NAN;
    loop {
        match integ.step(&*sys, t_stop)? {
            StepResult::Reached => return Ok(Ended::Reached),
            StepResult::Step => {
                observe(integ, sys);
                if integ.t() >= t_stop {
                    return Ok(Ended::Reached);
                }
            }
            StepResult::Event(slot) => {
                observe(integ, sys);
                let t = integ.t();
                if t == last_event_t {
                    same_instant += 1;
                    if same_instant > 64 {
                        return Err(SimError::Chattering {
                            t,
                            count: same_instant,
                        });
                    }
                } else {
                    same_instant = 0;
                    last_event_t = t;
                }
                let mut y = *integ.y();
                let flow = sys.on_event(slot, t, &mut y);
                integ.restart(y);
                if flow == Flow::Stop {
                    return Ok(Ended::Stopped);
                }
            }
        }
        if integ.stats.steps - start_steps > MAX_STEPS {
            return Err(SimError::TooManySteps {
                t: integ.t(),
                limit: MAX_STEPS,
            });
        }
    }
}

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

/// A hybrid system a [`Stepper`] can drive: its inputs and modes can be read, restored and
/// changed, and its event log trimmed.
pub trait Steppable<const N: usize, const M: usize>:
    Hybrid<N, M> + Clone + std::fmt::Debug
{
    /// The inputs (piecewise constant).
    type Inputs: Copy + PartialEq + std::fmt::Debug;
    /// The discrete modes.
    type Modes: Copy + PartialEq + std::fmt::Debug;
    /// The inputs in force.
    fn inputs(&self) -> Self::Inputs;
    /// The modes in force.
    fn modes(&self) -> Self::Modes;
    /// Put back modes and inputs saved earlier.
    fn restore(&mut self, modes: Self::Modes, inputs: Self::Inputs);
    /// New inputs at time `t`: resolve the modes consistent with them and the state `y`
    /// (which the system may adjust onto a boundary).
    fn apply_inputs(&mut self, t: f64, inputs: Self::Inputs, y: &mut Vector<N>);
    /// How many events the system has recorded.
    fn event_count(&self) -> usize;
    /// Keep the first `keep` events, and of those none after `after`.
    fn forget_events(&mut self, keep: usize, after: f64);
}

/// A hybrid system advanced step by step by a caller that owns the clock: an FMU's doStep,
/// the virtual prototype's real-time loop.
///
/// The integrator runs ahead of the caller by at most one of its own steps and answers for
/// any time inside that step from its dense output; so the steps it takes, and hence the
/// results, do not depend on how often the caller asks (as long as the inputs do not change).
/// When the inputs change at a time it has already passed, it goes back to that time on the
/// dense output (restoring the modes, inputs and events of the step) and restarts there.
/// `Clone` and pointer-free apart from the system's own data: a copy is a full snapshot.
#[derive(Debug, Clone)]
pub struct Stepper<S: Steppable<N, M>, const N: usize, const M: usize> {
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

impl<S: Steppable<N, M>, const N: usize, const M: usize> Stepper<S, N, M> {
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

    /// The integrator (for serialisation).
    pub fn integrators(&self) -> (&Rodas<N>, &Rodas<N>) {
        (&self.integ, &self.last)
    }

    /// The modes and inputs of the last step, if it is still the one the dense output covers.
    pub fn step_context(&self) -> Option<(S::Modes, S::Inputs)> {
        self.step.map(|c| (c.modes, c.inputs))
    }

    /// Put back integrators, modes, inputs and step context saved earlier (recorded events
    /// are dropped: they belong to the time before).
    pub fn restore_parts(
        &mut self,
        integ: Rodas<N>,
        last: Rodas<N>,
        modes: S::Modes,
        inputs: S::Inputs,
        step: Option<(S::Modes, S::Inputs)>,
    ) {
        self.integ = integ;
        self.last = last;
        self.system.restore(modes, inputs);
        self.system.forget_events(0, f64::NEG_INFINITY);
        self.step = step.map(|(modes, inputs)| StepContext {
            modes,
            inputs,
            events: 0,
        });
    }

    /// Integrate until the integrator stands at or beyond `t`.
    pub fn cover(&mut self, t: f64) -> Result<(), SimError> {
        let mut events = 0usize;
        while self.integ.t() < t {
            self.step = Some(StepContext {
                modes: self.system.modes(),
                inputs: self.system.inputs(),
                events: self.system.event_count(),
            });
            // Never integrate more than a day ahead of the caller.
            let result = self
                .integ
                .step(&self.system, t.max(self.integ.t()) + 86_400.0)?;
            self.last = self.integ;
            if let StepResult::Event(slot) = result {
                let te = self.integ.t();
                let mut y = *self.integ.y();
                self.system.on_event(slot, te, &mut y);
                self.integ.restart(y);
                if te >= t {
                    break;
                }
                events += 1;
                if events > 100_000 {
                    return Err(SimError::Chattering {
                        t: te,
                        count: events,
                    });
                }
            }
        }
        Ok(())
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

    /// Set new inputs from time `t` on (`t` at or before the horizon, inside the last step):
    /// the integrator goes back to `t` if it has passed it, and restarts.
    pub fn set_inputs(&mut self, t: f64, inputs: S::Inputs) {
        if t >= self.integ.t() && inputs == self.system.inputs() {
            return;
        }
        if t < self.integ.t() {
            let y = self.state_at(t);
            if let Some(c) = self.step {
                self.system.restore(c.modes, c.inputs);
                self.system.forget_events(c.events, t);
            }
            self.integ.rewind(t, y);
            self.last = self.integ;
            self.step = None;
            if inputs == self.system.inputs() {
                return;
            }
        }
        let t = self.integ.t();
        let mut y = *self.integ.y();
        self.system.apply_inputs(t, inputs, &mut y);
        self.integ.restart(y);
        self.last = self.integ;
        self.step = None;
    }
}
