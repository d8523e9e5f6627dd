//! The hybrid-system driver: integrate, handle events, restart, sample outputs.
//!
//! A [`Hybrid`] system is a [`Dynamics`] with discrete modes that its event handler switches.
//! [`advance`] integrates it to a stop time, calling the handler at every located event and
//! restarting the integrator after it, and hands every accepted step to an observer (which
//! samples outputs on the dense output, so that the output grid never changes the solution).

use crate::ode::{Dynamics, OdeError, Rodas, StepResult, Vector};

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
