//! The hybrid driver on CVODE: a plan of timed inputs run as
//! [`Stepper::run_plan`](vbs_model::sim::Stepper::run_plan) runs it on Rodas5P, through the
//! model's own hybrid interface ([`Hybrid`]) and the one input path ([`apply_inputs`]):
//! - the modes resolved against the start state ([`Hybrid::resolve`]);
//! - CVODE stopped exactly at every input change (its stop time), the inputs applied there and
//!   CVODE restarted (`CVodeReInit`);
//! - at a root of an event slot (CVODE's root finding, falling crossings only, as the Rodas5P
//!   integrator fires a slot), the system's handler [`Hybrid::on_event`] switches modes, adjusts
//!   the state, records the event (a stall cut included), and CVODE restarts there. Slots whose
//!   roots CVODE finds at the same instant are handled in slot order, each only if it still
//!   stands fired (`g ≤ 0`) in the modes the earlier ones left: the Rodas5P driver handles one
//!   slot per step end and evaluates the rest afresh after it.

use crate::sundials::{Counters, Cvode, CvodeError, Outcome};
use vbs_model::ode::Vector;
use vbs_model::sim::{Flow, Hybrid, MAX_EVENTS_AT_ONE_INSTANT, apply_inputs};

/// Why a run stopped short.
#[derive(Debug, Clone, PartialEq)]
pub enum DriverError {
    /// CVODE failed.
    Cvode(CvodeError),
    /// Events kept firing at one instant.
    Chattering {
        /// When.
        t: f64,
        /// How many.
        count: usize,
    },
}

impl std::fmt::Display for DriverError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Cvode(e) => write!(f, "CVODE: {e}"),
            Self::Chattering { t, count } => write!(
                f,
                "{count} events at t = {t} s without time advancing (chattering between modes)"
            ),
        }
    }
}

impl std::error::Error for DriverError {}

impl From<CvodeError> for DriverError {
    fn from(e: CvodeError) -> Self {
        Self::Cvode(e)
    }
}

/// Where a run ended.
#[derive(Debug, Clone)]
pub struct Finish<S, const N: usize> {
    /// The time reached [s].
    pub t: f64,
    /// The state there.
    pub y: Vector<N>,
    /// The system in its final modes and inputs, with its event log.
    pub system: S,
    /// CVODE's work for this run.
    pub counters: Counters,
    /// The roots CVODE returned (each an event located, reported or not: the tanks' surface
    /// crossings and the spheres' wet/dry kinks are located but not reported).
    pub roots: u64,
    /// An event handler stopped the run ([`Flow::Stop`]) before the end.
    pub stopped: bool,
}

/// CVODE's state in a run.
struct Drive<'a, S: Hybrid<N, M>, const N: usize, const M: usize> {
    cvode: &'a mut Cvode<S, N, M>,
    system: S,
    t: f64,
    y: Vector<N>,
    same_instant: usize,
    last_event_t: f64,
    roots: u64,
}

impl<S: Hybrid<N, M>, const N: usize, const M: usize> Drive<'_, S, N, M> {
    /// Integrate to `t_stop`, handling every event on the way; `false` if a handler stopped
    /// the run.
    fn advance(&mut self, t_stop: f64) -> Result<bool, DriverError> {
        while self.t < t_stop {
            match self.cvode.advance(&self.system, t_stop)? {
                Outcome::Reached(t) => {
                    self.t = t;
                    self.y = self.cvode.state();
                }
                Outcome::Root(t) => {
                    self.roots += 1;
                    self.t = t;
                    self.y = self.cvode.state();
                    if t == self.last_event_t {
                        self.same_instant += 1;
                        if self.same_instant > MAX_EVENTS_AT_ONE_INSTANT {
                            return Err(DriverError::Chattering {
                                t,
                                count: self.same_instant,
                            });
                        }
                    } else {
                        self.same_instant = 0;
                        self.last_event_t = t;
                    }
                    let slots: Vec<usize> = self.cvode.roots().collect();
                    let mut g = [0.0; M];
                    for slot in slots {
                        self.system.event_functions(&self.y, &mut g);
                        if g[slot] <= 0.0
                            && self.system.on_event(slot, t, &mut self.y) == Flow::Stop
                        {
                            return Ok(false);
                        }
                    }
                    self.cvode.reinit(t, &self.y)?;
                }
            }
        }
        Ok(true)
    }
}

/// Run `system` (inputs in force, modes not yet resolved) from `(t0, y0)` through the input
/// `changes` (time, inputs; in time order; a change at or after `t_end` is applied at
/// `t_end`) to `t_end`, on `cvode` (its tolerances as made; restarted here at `t0`).
pub fn run_plan<S: Hybrid<N, M>, const N: usize, const M: usize>(
    cvode: &mut Cvode<S, N, M>,
    mut system: S,
    t0: f64,
    y0: Vector<N>,
    changes: impl IntoIterator<Item = (f64, S::Inputs)>,
    t_end: f64,
) -> Result<Finish<S, N>, DriverError> {
    let before = cvode.counters()?;
    let mut y = y0;
    system.resolve(t0, None, &mut y);
    cvode.reinit(t0, &y)?;
    let mut d = Drive {
        cvode,
        system,
        t: t0,
        y,
        same_instant: 0,
        last_event_t: f64::NAN,
        roots: 0,
    };
    let mut going = true;
    for (t, inputs) in changes {
        let t = t.min(t_end);
        if t > d.t {
            going = d.advance(t)?;
            if !going {
                break;
            }
        }
        if inputs != d.system.inputs() {
            apply_inputs(&mut d.system, d.t, inputs, &mut d.y);
            d.cvode.reinit(d.t, &d.y)?;
        }
    }
    if going {
        going = d.advance(t_end)?;
    }
    let counters = d.cvode.counters()?.since(&before);
    Ok(Finish {
        t: d.t,
        y: d.y,
        system: d.system,
        counters,
        roots: d.roots,
        stopped: !going,
    })
}
