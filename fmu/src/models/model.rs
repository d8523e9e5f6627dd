//! What an FMU model is to the instance: the [`FmuModel`] trait it implements, the events it
//! reports, and the integrator options the three share.

use super::table::Table;
use vbs_model::ode::Options;
use vbs_model::words::Reader;

/// Relative tolerance of the FMUs' integrators.
pub const RTOL: f64 = 1e-8;

/// Integrator options of the FMUs.
pub fn options() -> Options {
    Options::with_rtol(RTOL)
}

/// An event to log.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedEvent {
    /// Model time, s.
    pub t: f64,
    /// What.
    pub text: String,
    /// Whether it is a warning.
    pub warning: bool,
}

/// An input beyond what the hardware can do, taken as what the hardware does: a vent command
/// above the fully open valve is the valve fully open, a voltage above the supply is the
/// supply's voltage; or an input the hardware reads otherwise than its name says (a voltage
/// on the side a shared pump's selector does not feed). The instance says so once per input
/// (logEvents, a warning).
#[derive(Debug, Clone, PartialEq)]
pub struct Saturated {
    /// The input, e.g. `fore.vent_ratio` (what it is said once for).
    pub input: String,
    /// What is said.
    pub text: String,
}

impl Saturated {
    /// `input` = `value` beyond `limit` = `at`, taken as `at`: `what` the hardware does there.
    pub fn beyond(input: String, value: f64, limit: String, at: f64, what: &str) -> Self {
        let text = format!(
            "{input} = {value} is beyond {limit} = {at}: taken as {at} ({what}; said once)"
        );
        Self { input, text }
    }

    /// The message.
    pub fn message(&self) -> String {
        self.text.clone()
    }
}

/// A built FMU model, as the instance drives it. Model time is 0 at the experiment's start.
///
/// Each model finds its variables by name when it is built ([`Table`], `group!` in [`super::table`]) and
/// keeps their value references; afterwards it reads its inputs from, and writes its outputs
/// into, the instance's values by those references.
pub trait FmuModel: std::fmt::Debug {
    /// Build from the values (parameters and inputs) at model time 0.
    fn build(table: &Table<'_>) -> Result<Self, String>
    where
        Self: Sized;

    /// Read the inputs from `values`, in force from model time `t`.
    fn set_inputs(&mut self, t: f64, values: &[f64]) -> Result<(), String>;

    /// Integrate to model time `t`; the events up to it.
    fn advance(&mut self, t: f64) -> Result<Vec<LoggedEvent>, String>;

    /// Integrate to model time `t` as [`FmuModel::advance`] does, but stop at the first event
    /// after `after` and before `t` at which an FMI 3.0 step may return early
    /// ([`returns_early`]): the events up to where it stopped, and the time it stopped at
    /// (None: it reached `t`). Continuing from there gives what [`FmuModel::advance`] to `t`
    /// would have given. A model without such events just advances.
    fn advance_until_event(
        &mut self,
        _after: f64,
        t: f64,
    ) -> Result<(Vec<LoggedEvent>, Option<f64>), String> {
        Ok((self.advance(t)?, None))
    }

    /// Whether outputs depend on inputs at the same instant (a sampled controller computes its
    /// command from the measurement it is given): then they are recomputed when inputs are
    /// set between steps.
    fn feedthrough(&self) -> bool {
        false
    }

    /// Write the outputs at model time `t` into `values`.
    fn outputs(&self, t: f64, values: &mut [f64]);

    /// The inputs in `values` beyond what the hardware can do (the model takes them as what
    /// it does).
    fn saturated(&self, _values: &[f64]) -> Vec<Saturated> {
        Vec::new()
    }

    /// The dynamic state as words.
    fn put_words(&self, out: &mut Vec<f64>);

    /// Restore the dynamic state from words (the model built from the same parameters).
    fn take_words(&mut self, r: &mut Reader<'_>) -> Option<()>;

    /// A copy, boxed (FMU states are copies of the instance).
    fn boxed(&self) -> Model;
}

/// The [`FmuModel`] methods of a model whose dynamic state is its field `stepper` (a
/// `vbs_model::sim::Stepper`): advance by the stepper's clock, its events, its words, a boxed
/// copy. Expands inside an `impl FmuModel for T`.
macro_rules! stepper_methods {
    () => {
        fn advance(&mut self, t: f64) -> Result<Vec<LoggedEvent>, String> {
            self.stepper.cover(t).map_err(|e| e.to_string())?;
            Ok(drain_events(&mut self.stepper.system.events, t))
        }

        fn advance_until_event(
            &mut self,
            after: f64,
            t: f64,
        ) -> Result<(Vec<LoggedEvent>, Option<f64>), String> {
            let early = |e: &vbs_model::events::EventRecord| {
                e.t > after && e.t < t && super::model::returns_early(e.kind)
            };
            // Located already, at the end of the last step taken beyond the last time asked.
            let located = self
                .stepper
                .system
                .events
                .iter()
                .find(|e| early(e))
                .map(|e| e.t);
            let stop = match located {
                Some(te) => Some(te),
                None => match self.stepper.cover_until(t, early) {
                    Ok(vbs_model::sim::Ended::Halted(te)) => Some(te),
                    Ok(_) => None,
                    Err(e) => return Err(e.to_string()),
                },
            };
            let until = stop.unwrap_or(t);
            Ok((drain_events(&mut self.stepper.system.events, until), stop))
        }

        fn put_words(&self, out: &mut Vec<f64>) {
            self.stepper.put_words(out);
        }

        fn take_words(&mut self, r: &mut Reader<'_>) -> Option<()> {
            self.stepper.take_words(r)
        }

        fn boxed(&self) -> Model {
            Box::new(self.clone())
        }
    };
}
pub(crate) use stepper_methods;

/// Whether an event of this kind ends an FMI 3.0 step early (when the importer allowed it):
/// the surface crossed, a stall, a tank empty or at its rating (full), the voltage cut — the
/// moments a master may want to act at. A pump starting or stopping follows the master's own
/// input and the model's validity warnings change nothing: they do not.
pub fn returns_early(kind: vbs_model::events::EventKind) -> bool {
    use vbs_model::events::EventKind as K;
    matches!(
        kind,
        K::Surface | K::Stall | K::Empty | K::PressureLimit | K::VoltageCut
    )
}

/// A built model of any kind.
pub type Model = Box<dyn FmuModel>;

impl Clone for Model {
    fn clone(&self) -> Self {
        self.boxed()
    }
}

/// Events of `events` up to `t`, as log lines; they are removed from the list.
pub fn drain_events(events: &mut Vec<vbs_model::tank::EventRecord>, t: f64) -> Vec<LoggedEvent> {
    let n = events.iter().take_while(|e| e.t <= t).count();
    events
        .drain(..n)
        .map(|e| LoggedEvent {
            t: e.t,
            text: match e.tank {
                Some(k) => format!("{} ({k})", e.kind.name()),
                None => e.kind.name().to_string(),
            },
            warning: e.kind.is_warning(),
        })
        .collect()
}
