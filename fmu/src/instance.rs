//! One FMU instance, in safe Rust, for FMI 2.0 and FMI 3.0 alike: each call checked against
//! the state machine (the masks of [`crate::state`]), the variable values checked against the
//! table, the model driven through initialisation and steps, messages sent through its
//! [`Logger`], its live state kept in a [`Snapshot`] (so that getting and setting an FMU state
//! is a clone). The `extern "C"` shims in [`crate::ffi`] (FMI 2.0) and [`crate::ffi::fmi3`]
//! (FMI 3.0) only check pointers and call the methods here; what differs between the two
//! standards is the instance's [`Api`]: the names its messages use, Event Mode, early return.
//!
//! Status only escalates within a call; a call that fails with an error logs a message
//! naming the function and the problem and moves the instance to Terminated (from where
//! Reset, FreeInstance, the getters and the FMU-state functions remain).

use crate::info::LogCategory;
use crate::logging::{LogSink, Logger};
use crate::models::table::Table;
use crate::models::{Kind, Model};
use crate::snapshot::Snapshot;
use crate::state::{State, Status};
use crate::vars::{Causality, Type, Var};
use std::collections::BTreeSet;

/// Which standard an instance was created through, with the FMI 3.0 instantiation flags.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Api {
    /// fmi2Instantiate.
    Fmi2,
    /// fmi3InstantiateCoSimulation.
    Fmi3 {
        /// The importer uses Event Mode: a step that returns early at an event asks for it
        /// (eventHandlingNeeded), and fmi3ExitInitializationMode enters it.
        event_mode_used: bool,
        /// The importer allows fmi3DoStep to return early at the model's events.
        early_return_allowed: bool,
    },
}

impl Api {
    /// 2 or 3.
    pub fn version(self) -> u8 {
        match self {
            Api::Fmi2 => 2,
            Api::Fmi3 { .. } => 3,
        }
    }
}

/// How an FMI 3.0 step ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepEnd {
    /// The step returned early, at an event of the model (earlyReturn).
    pub early_return: bool,
    /// The importer should enter Event Mode (eventHandlingNeeded): it returned early and
    /// Event Mode is used.
    pub event_handling_needed: bool,
    /// The time the FMU stands at (lastSuccessfulTime).
    pub last_successful_time: f64,
}

/// An FMU instance.
pub struct Instance {
    /// The instance name.
    pub name: String,
    api: Api,
    vars: Vec<Var>,
    logger: Logger,
    /// Everything an FMU state saves.
    run: Snapshot,
    /// Whether a parameter or input changed since the outputs in the values were computed
    /// (they are computed on demand in Initialization Mode only).
    outputs_stale: bool,
    /// The inputs whose saturation has been said (once each, until Reset).
    said: BTreeSet<String>,
}

impl Instance {
    /// A new FMI 2.0 instance of the model whose GUID is `guid`.
    pub fn new(
        name: &str,
        guid: &str,
        logging_on: bool,
        log: Option<LogSink>,
    ) -> Result<Self, String> {
        Self::with_api(Api::Fmi2, name, guid, logging_on, log)
    }

    /// A new instance through `api` of the model whose GUID (FMI 3.0: instantiationToken)
    /// is `guid`.
    pub fn with_api(
        api: Api,
        name: &str,
        guid: &str,
        logging_on: bool,
        log: Option<LogSink>,
    ) -> Result<Self, String> {
        let mut known = Vec::new();
        for kind in Kind::ALL {
            let g = kind.guid()?;
            if g == guid {
                let vars = kind.variables()?;
                return Ok(Self {
                    name: name.to_string(),
                    api,
                    run: Snapshot::start(kind, &vars),
                    vars,
                    logger: Logger::new(log, logging_on),
                    outputs_stale: true,
                    said: BTreeSet::new(),
                });
            }
            known.push(format!("{} {g}", kind.info().name));
        }
        let (function, what) = match api {
            Api::Fmi2 => ("fmi2Instantiate", "GUID"),
            Api::Fmi3 { .. } => ("fmi3InstantiateCoSimulation", "instantiationToken"),
        };
        Err(format!(
            "{function}: unknown {what} {guid} (this binary has: {})",
            known.join(", ")
        ))
    }

    /// The standard and flags it was created with.
    pub fn api(&self) -> Api {
        self.api
    }

    /// The name of a type in this instance's standard (`Real` or `Float64`, …).
    fn type_name(&self, ty: Type) -> &'static str {
        match self.api {
            Api::Fmi2 => ty.fmi2_name(),
            Api::Fmi3 { .. } => ty.fmi3_name(),
        }
    }

    /// The name of a function in this instance's standard: `two` in FMI 2.0, `three` in 3.0.
    fn f(&self, two: &'static str, three: &'static str) -> &'static str {
        match self.api {
            Api::Fmi2 => two,
            Api::Fmi3 { .. } => three,
        }
    }

    /// Which model.
    pub fn kind(&self) -> Kind {
        self.run.kind
    }

    /// The state.
    pub fn state(&self) -> State {
        self.run.state
    }

    /// Log a message in a category, if enabled (errors always reach the logger).
    #[inline]
    pub fn log(&self, status: Status, category: LogCategory, msg: &str) {
        self.logger.log(status, category, msg);
    }

    /// Fail a call: log, move to Terminated, return fmi2Error.
    pub fn fail(&mut self, function: &str, msg: &str) -> Status {
        self.log(
            Status::Error,
            LogCategory::StatusError,
            &format!("{function}: {msg}"),
        );
        self.run.state = State::Terminated;
        Status::Error
    }

    /// Check the state against a mask; on failure log and terminate.
    pub fn check_state(&mut self, function: &str, allowed: u32) -> Result<(), Status> {
        if self.run.state as u32 & allowed != 0 {
            self.log(Status::Ok, LogCategory::All, function);
            Ok(())
        } else {
            let state = self.run.state.name(self.api.version());
            Err(self.fail(function, &format!("not allowed in state {state}")))
        }
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Status {
        match self.logger.set_debug_logging(on, categories) {
            Ok(()) => Status::Ok,
            Err(e) => {
                let f = self.f("fmi2SetDebugLogging", "fmi3SetDebugLogging");
                self.fail(f, &e)
            }
        }
    }

    /// fmi2SetupExperiment (FMI 3.0: the experiment of fmi3EnterInitializationMode).
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        let f = self.f("fmi2SetupExperiment", "fmi3EnterInitializationMode");
        if !start.is_finite() || stop.is_some_and(|s| !s.is_finite() || s < start) {
            return self.fail(
                f,
                &format!("startTime {start}, stopTime {stop:?}: times must be finite with stopTime >= startTime"),
            );
        }
        if let Some(tol) = tolerance
            && !(tol.is_finite() && tol > 0.0)
        {
            return self.fail(f, &format!("tolerance {tol}: must be a positive number"));
        }
        self.run.start_time = start;
        self.run.stop_time = stop;
        self.run.time = start;
        Status::Ok
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Status {
        self.run.state = State::InitializationMode;
        Status::Ok
    }

    /// fmi2ExitInitializationMode: build the model from the parameters and inputs; on to
    /// Step Mode, or (FMI 3.0, eventModeUsed) to Event Mode.
    pub fn exit_initialization_mode(&mut self) -> Status {
        match self.build() {
            Ok(m) => {
                m.outputs(0.0, &mut self.run.values);
                let saturated = m.saturated(&self.run.values);
                self.run.model = Some(m);
                self.run.state = match self.api {
                    Api::Fmi3 {
                        event_mode_used: true,
                        ..
                    } => State::EventMode,
                    _ => State::StepComplete,
                };
                self.run.inputs_dirty = false;
                self.say_saturated(saturated);
                Status::Ok
            }
            Err(e) => {
                let f = self.f("fmi2ExitInitializationMode", "fmi3ExitInitializationMode");
                self.fail(f, &e)
            }
        }
    }

    /// fmi3EnterEventMode: only for an importer that said it uses Event Mode.
    pub fn enter_event_mode(&mut self) -> Status {
        match self.api {
            Api::Fmi3 {
                event_mode_used: true,
                ..
            } => {
                self.run.state = State::EventMode;
                Status::Ok
            }
            _ => self.fail(
                "fmi3EnterEventMode",
                "the instance was created with eventModeUsed = false (Event Mode is then never entered)",
            ),
        }
    }

    /// fmi3EnterStepMode.
    pub fn enter_step_mode(&mut self) -> Status {
        self.run.state = State::StepComplete;
        Status::Ok
    }

    /// fmi3UpdateDiscreteStates: the model's own discrete changes at its events (a stalled
    /// pump, an empty tank, the free surface) happen inside the step that reaches them, so
    /// there is nothing left to update: `(discreteStatesNeedUpdate, terminateSimulation,
    /// nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged,
    /// nextEventTimeDefined, nextEventTime)` are all false (0). Inputs set in Event Mode act
    /// from this instant on.
    pub fn update_discrete_states(&mut self) -> [bool; 5] {
        [false; 5]
    }

    /// Say once for each input that it is beyond the hardware (a warning in logEvents): the
    /// model takes it as what the hardware does.
    fn say_saturated(&mut self, saturated: Vec<crate::models::Saturated>) {
        for s in saturated {
            if self.said.insert(s.input.clone()) {
                let text = format!("t = {:.9} s: {}", self.run.time, s.message());
                self.log(Status::Warning, LogCategory::Events, &text);
            }
        }
    }

    /// Terminate.
    pub fn terminate(&mut self) -> Status {
        self.run.state = State::Terminated;
        Status::Ok
    }

    /// Reset: back to the state after instantiation, start values restored.
    pub fn reset(&mut self) -> Status {
        self.run = Snapshot::start(self.run.kind, &self.vars);
        self.outputs_stale = true;
        self.said.clear();
        Status::Ok
    }

    fn var(&mut self, function: &str, vr: u32) -> Result<usize, Status> {
        let i = vr as usize;
        if i < self.vars.len() {
            Ok(i)
        } else {
            let n = self.vars.len();
            Err(self.fail(
                function,
                &format!("unknown value reference {vr} (this FMU has 0..={})", n - 1),
            ))
        }
    }

    /// The model of the current parameters and inputs, at model time 0.
    fn build(&self) -> Result<Model, String> {
        let table = Table::new(&self.vars, &self.run.values, &self.run.set);
        self.run.kind.build(&table)
    }

    /// In Initialization Mode, outputs are computed from the current parameters and inputs on
    /// demand: again only after one of them changed.
    fn refresh_outputs_in_init(&mut self, function: &str) -> Result<(), Status> {
        if self.run.state != State::InitializationMode || !self.outputs_stale {
            return Ok(());
        }
        match self.build() {
            Ok(m) => {
                m.outputs(0.0, &mut self.run.values);
                self.outputs_stale = false;
                Ok(())
            }
            Err(e) => Err(self.fail(function, &e)),
        }
    }

    /// Between steps, the outputs of a model with direct feedthrough follow inputs set since
    /// the last step (a controller's command is computed from the measurement it is given).
    fn refresh_feedthrough(&mut self, function: &str) -> Result<(), Status> {
        if !(self.run.inputs_dirty
            && matches!(self.run.state, State::StepComplete | State::EventMode))
        {
            return Ok(());
        }
        let t = self.run.time - self.run.start_time;
        let Some(model) = self.run.model.as_mut() else {
            return Ok(());
        };
        if !model.feedthrough() {
            return Ok(());
        }
        if let Err(e) = model.set_inputs(t, &self.run.values) {
            return Err(self.fail(function, &e));
        }
        model.outputs(t, &mut self.run.values);
        self.run.inputs_dirty = false;
        Ok(())
    }

    /// fmi2GetReal / fmi2GetBoolean (as 0/1) into `out`.
    pub fn get(&mut self, function: &str, ty: Type, vrs: &[u32], out: &mut [f64]) -> Status {
        self.get_each(function, ty, vrs, |k, x| out[k] = x)
    }

    /// fmi2GetReal / fmi2GetBoolean (as 0/1): the value of `vrs[k]` handed to `put(k, value)`
    /// for every `k`, once all of them have been checked (nothing is handed on an error).
    pub fn get_each(
        &mut self,
        function: &str,
        ty: Type,
        vrs: &[u32],
        mut put: impl FnMut(usize, f64),
    ) -> Status {
        if vrs.iter().any(|&vr| {
            self.vars
                .get(vr as usize)
                .is_some_and(|v| v.causality == Causality::Output)
        }) {
            if let Err(s) = self.refresh_outputs_in_init(function) {
                return s;
            }
            if let Err(s) = self.refresh_feedthrough(function) {
                return s;
            }
        }
        for &vr in vrs {
            let i = match self.var(function, vr) {
                Ok(i) => i,
                Err(s) => return s,
            };
            if self.vars[i].ty != ty {
                let name = self.vars[i].name.clone();
                let msg = format!(
                    "value reference {vr} ({name}) is of type {}, not {}",
                    self.type_name(self.vars[i].ty),
                    self.type_name(ty)
                );
                return self.fail(function, &msg);
            }
        }
        for (k, &vr) in vrs.iter().enumerate() {
            let i = vr as usize;
            match self.vars[i].causality {
                Causality::Independent => put(k, self.run.time),
                _ => put(k, self.run.values[i]),
            }
        }
        Status::Ok
    }

    /// fmi2SetReal / fmi2SetBoolean (as 0/1).
    pub fn set(&mut self, function: &str, ty: Type, vrs: &[u32], vals: &[f64]) -> Status {
        // Check everything first: a call either applies whole or not at all.
        for (&vr, &x) in vrs.iter().zip(vals) {
            let i = match self.var(function, vr) {
                Ok(i) => i,
                Err(s) => return s,
            };
            let v = &self.vars[i];
            if v.ty != ty {
                let msg = format!(
                    "value reference {vr} ({}) is of type {}, not {}",
                    v.name,
                    self.type_name(v.ty),
                    self.type_name(ty)
                );
                return self.fail(function, &msg);
            }
            match v.causality {
                Causality::Output => {
                    let msg = format!("{} is an output and cannot be set", v.name);
                    return self.fail(function, &msg);
                }
                Causality::Independent => {
                    let msg = format!("{} is the independent variable and cannot be set", v.name);
                    return self.fail(function, &msg);
                }
                Causality::Parameter
                    if !matches!(
                        self.run.state,
                        State::Instantiated | State::InitializationMode
                    ) =>
                {
                    let msg = format!(
                        "{} is a fixed parameter: it can only be set before {}",
                        v.name,
                        match self.api {
                            Api::Fmi2 => "fmi2ExitInitializationMode",
                            Api::Fmi3 { .. } => "fmi3ExitInitializationMode",
                        }
                    );
                    return self.fail(function, &msg);
                }
                _ => {}
            }
            if let Err(e) = v.check(x) {
                return self.fail(function, &e);
            }
        }
        for (&vr, &x) in vrs.iter().zip(vals) {
            let i = vr as usize;
            if self.run.values[i] != x && self.vars[i].causality == Causality::Input {
                self.run.inputs_dirty = true;
            }
            if self.run.values[i].to_bits() != x.to_bits() || !self.run.set[i] {
                self.outputs_stale = true;
            }
            self.run.values[i] = x;
            self.run.set[i] = true;
        }
        Status::Ok
    }

    /// fmi2DoStep.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        match self.step("fmi2DoStep", t, h, false) {
            Ok(_) => Status::Ok,
            Err(s) => s,
        }
    }

    /// fmi3DoStep: as fmi2DoStep, but when the importer allowed it the step returns early at
    /// the first event of the model inside it ([`crate::models::model::returns_early`]), the
    /// FMU then standing at the event.
    pub fn do_step3(&mut self, t: f64, h: f64) -> (Status, StepEnd) {
        let (early_allowed, event_mode) = match self.api {
            Api::Fmi3 {
                early_return_allowed,
                event_mode_used,
            } => (early_return_allowed, event_mode_used),
            Api::Fmi2 => (false, false),
        };
        let outcome = self.step("fmi3DoStep", t, h, early_allowed);
        let early = matches!(outcome, Ok(Some(_)));
        let end = StepEnd {
            early_return: early,
            event_handling_needed: early && event_mode,
            last_successful_time: self.run.time,
        };
        match outcome {
            Ok(_) => (Status::Ok, end),
            Err(s) => (s, end),
        }
    }

    /// A step from `t` over `h`: Ok(Some(time)) when it stopped early at an event (only when
    /// `early` allows it), Ok(None) when it reached `t + h`.
    fn step(&mut self, f: &str, t: f64, h: f64, early: bool) -> Result<Option<f64>, Status> {
        if !(h.is_finite() && h > 0.0) {
            return Err(self.fail(f, &format!("communicationStepSize {h}: must be positive")));
        }
        let tol = 1e-9 * self.run.time.abs().max(1.0);
        if !t.is_finite() || (t - self.run.time).abs() > tol {
            return Err(self.fail(
                f,
                &format!("currentCommunicationPoint {t} differs from the FMU's time {} (steps must follow each other)", self.run.time),
            ));
        }
        let t_end = t + h;
        if let Some(stop) = self.run.stop_time
            && t_end > stop + 1e-9 * stop.abs().max(1.0)
        {
            return Err(self.fail(
                f,
                &format!(
                    "a step to {t_end} passes the stopTime {stop} of {}",
                    self.f("fmi2SetupExperiment", "fmi3EnterInitializationMode")
                ),
            ));
        }
        let start = self.run.start_time;
        let (t0, t1) = (t - start, t_end - start);
        let Some(model) = self.run.model.as_mut() else {
            return Err(self.fail(f, "the model is not initialised"));
        };
        let mut saturated = Vec::new();
        if self.run.inputs_dirty {
            if let Err(e) = model.set_inputs(t0, &self.run.values) {
                return Err(self.fail(f, &e));
            }
            saturated = model.saturated(&self.run.values);
            self.run.inputs_dirty = false;
        }
        let advanced = if early {
            model.advance_until_event(t0, t1)
        } else {
            model.advance(t1).map(|events| (events, None))
        };
        match advanced {
            Ok((events, stopped)) => {
                let at = stopped.unwrap_or(t1);
                model.outputs(at, &mut self.run.values);
                self.say_saturated(saturated);
                self.run.time = match stopped {
                    Some(te) => te + start,
                    None => t_end,
                };
                for e in events {
                    let (status, text) = (
                        if e.warning {
                            Status::Warning
                        } else {
                            Status::Ok
                        },
                        format!("t = {:.9} s: {}", e.t + start, e.text),
                    );
                    self.log(status, LogCategory::Events, &text);
                }
                if let Some(te) = stopped {
                    let text = format!(
                        "t = {:.9} s: the step from {t} to {t_end} returned early at this event",
                        te + start
                    );
                    self.log(Status::Ok, LogCategory::Events, &text);
                }
                Ok(stopped.map(|te| te + start))
            }
            Err(e) => Err(self.fail(f, &format!("integration failed at t = {t}: {e}"))),
        }
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime): the FMU's time.
    pub fn last_successful_time(&self) -> f64 {
        self.run.time
    }

    /// fmi2GetFMUstate.
    pub fn snapshot(&self) -> Snapshot {
        self.run.clone()
    }

    /// fmi2SetFMUstate / fmi3SetFMUState.
    pub fn restore(&mut self, s: &Snapshot) -> Status {
        let f = self.f("fmi2SetFMUstate", "fmi3SetFMUState");
        if s.kind != self.run.kind {
            let msg = format!(
                "the state belongs to a {} instance, not a {}",
                s.kind.info().name,
                self.run.kind.info().name
            );
            return self.fail(f, &msg);
        }
        if s.state == State::EventMode
            && !matches!(
                self.api,
                Api::Fmi3 {
                    event_mode_used: true,
                    ..
                }
            )
        {
            return self.fail(
                f,
                "the state was saved in Event Mode, which this instance never enters (FMI 2.0, or eventModeUsed = false)",
            );
        }
        self.run = s.clone();
        self.outputs_stale = true;
        Status::Ok
    }

    /// fmi2DeSerializeFMUstate / fmi3DeserializeFMUState: a state of this instance's model from bytes (see
    /// [`Snapshot::from_bytes`]).
    pub fn deserialize(&self, bytes: &[u8]) -> Result<Snapshot, String> {
        Snapshot::from_bytes(self.run.kind, &self.vars, bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::mask;
    use std::cell::RefCell;
    use std::rc::Rc;

    fn instance(kind: Kind) -> (Instance, Rc<RefCell<Vec<String>>>) {
        instance_logging(kind, true)
    }

    fn instance_logging(kind: Kind, logging_on: bool) -> (Instance, Rc<RefCell<Vec<String>>>) {
        let log = Rc::new(RefCell::new(Vec::new()));
        let l = log.clone();
        let sink: LogSink = Box::new(move |s, c, m| l.borrow_mut().push(format!("{s:?} {c}: {m}")));
        let inst = Instance::new("test", &kind.guid().unwrap(), logging_on, Some(sink)).unwrap();
        (inst, log)
    }

    fn vr(inst: &Instance, name: &str) -> u32 {
        inst.vars.iter().position(|v| v.name == name).unwrap() as u32
    }

    fn initialise(inst: &mut Instance) {
        assert_eq!(inst.setup_experiment(None, 0.0, None), Status::Ok);
        assert_eq!(inst.enter_initialization_mode(), Status::Ok);
        assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    }

    #[test]
    fn a_vehicle_steps_and_fills() {
        let (mut inst, _) = instance(Kind::Vehicle);
        initialise(&mut inst);
        let v = vr(&inst, "fore.voltage");
        assert_eq!(
            inst.set("fmi2SetReal", Type::Real, &[v], &[18.0]),
            Status::Ok
        );
        for k in 0..100 {
            assert_eq!(inst.do_step(k as f64 * 0.1, 0.1), Status::Ok);
        }
        let mut out = [0.0; 2];
        let (f, d) = (vr(&inst, "fore.fill_fraction"), vr(&inst, "depth"));
        assert_eq!(
            inst.get("fmi2GetReal", Type::Real, &[f, d], &mut out),
            Status::Ok
        );
        assert!(out[0] > 0.6, "fore tank fills: {}", out[0]);
        assert!(out[1] != 5.0);
    }

    #[test]
    fn misuse_is_an_error_that_names_the_problem() {
        let (mut inst, log) = instance(Kind::Actuator);
        // doStep before initialisation.
        assert_eq!(
            inst.check_state("fmi2DoStep", mask::STEP),
            Err(Status::Error)
        );
        assert!(
            log.borrow()
                .last()
                .unwrap()
                .contains("fmi2DoStep: not allowed in state Instantiated")
        );
        assert_eq!(inst.state(), State::Terminated);
        inst.reset();
        // Unknown value reference; an output set; NaN; out of range; wrong type.
        let mut out = [0.0];
        assert_eq!(
            inst.set("fmi2SetReal", Type::Real, &[9999], &[1.0]),
            Status::Error
        );
        assert!(
            log.borrow()
                .last()
                .unwrap()
                .contains("unknown value reference 9999")
        );
        inst.reset();
        let w = vr(&inst, "water_volume");
        assert_eq!(
            inst.set("fmi2SetReal", Type::Real, &[w], &[1.0]),
            Status::Error
        );
        assert!(log.borrow().last().unwrap().contains("is an output"));
        inst.reset();
        let eta = vr(&inst, "nozzle_efficiency");
        assert_eq!(
            inst.set("fmi2SetReal", Type::Real, &[eta], &[f64::NAN]),
            Status::Error
        );
        assert_eq!(
            inst.set("fmi2SetReal", Type::Real, &[eta], &[1.5]),
            Status::Error
        );
        inst.reset();
        let s = vr(&inst, "stalled");
        initialise(&mut inst);
        assert_eq!(
            inst.get("fmi2GetReal", Type::Real, &[s], &mut out),
            Status::Error
        );
        assert!(log.borrow().last().unwrap().contains("is of type Boolean"));
        // A fixed parameter after initialisation.
        inst.reset();
        initialise(&mut inst);
        assert_eq!(
            inst.set("fmi2SetReal", Type::Real, &[eta], &[0.5]),
            Status::Error
        );
        assert!(log.borrow().last().unwrap().contains("fixed parameter"));
        // h <= 0 and a skipped communication point.
        inst.reset();
        initialise(&mut inst);
        assert_eq!(inst.do_step(0.0, 0.0), Status::Error);
        inst.reset();
        initialise(&mut inst);
        assert_eq!(inst.do_step(1.0, 0.1), Status::Error);
        assert!(
            log.borrow()
                .last()
                .unwrap()
                .contains("differs from the FMU's time")
        );
    }

    #[test]
    fn cross_checks_run_at_the_end_of_initialisation() {
        let (mut inst, log) = instance(Kind::Actuator);
        let (pl, pc) = (vr(&inst, "pressure_limit"), vr(&inst, "precharge"));
        assert_eq!(
            inst.set("fmi2SetReal", Type::Real, &[pl, pc], &[3e5, 4e5]),
            Status::Ok
        );
        inst.setup_experiment(None, 0.0, None);
        inst.enter_initialization_mode();
        assert_eq!(inst.exit_initialization_mode(), Status::Error);
        assert!(
            log.borrow().last().unwrap().contains("pressure_limit"),
            "{:?}",
            log.borrow().last()
        );
    }

    /// Set `names` to `values` (each must be accepted), initialise, and step `n` steps of
    /// 0.5 s: the Real outputs' bits after them.
    fn run_with(inst: &mut Instance, names: &[&str], values: &[f64], n: usize) -> Vec<u64> {
        let vrs: Vec<u32> = names.iter().map(|n| vr(inst, n)).collect();
        assert_eq!(
            inst.set("fmi2SetReal", Type::Real, &vrs, values),
            Status::Ok,
            "{names:?} = {values:?}"
        );
        initialise(inst);
        for k in 0..n {
            assert_eq!(inst.do_step(k as f64 * 0.5, 0.5), Status::Ok, "step {k}");
        }
        inst.vars
            .iter()
            .zip(&inst.run.values)
            .filter(|(v, _)| v.causality == Causality::Output)
            .map(|(_, x)| x.to_bits())
            .collect()
    }

    /// A vent command above the fully open valve is the valve fully open: 1.0 (the declared
    /// max, refused before) and 0.5 (accepted before, then a failed doStep) vent exactly as
    /// `vent_ratio_max` does, and the saturation is said once.
    #[test]
    fn a_vent_command_beyond_the_full_opening_is_the_valve_fully_open() {
        let (mut open, _) = instance(Kind::Actuator);
        let fully_open = run_with(&mut open, &["vent_ratio"], &[3e-4], 20);
        for kappa in [1.0, 0.5] {
            let (mut inst, log) = instance(Kind::Actuator);
            assert_eq!(
                run_with(&mut inst, &["vent_ratio"], &[kappa], 20),
                fully_open
            );
            // Commanded further on: still open, said no more.
            let k = vr(&inst, "vent_ratio");
            assert_eq!(
                inst.set("fmi2SetReal", Type::Real, &[k], &[0.7]),
                Status::Ok
            );
            assert_eq!(inst.do_step(10.0, 0.5), Status::Ok);
            let said: Vec<String> = log
                .borrow()
                .iter()
                .filter(|l| l.contains("is beyond"))
                .cloned()
                .collect();
            assert_eq!(said.len(), 1, "{said:?}");
            assert!(
                said[0].contains(&format!(
                    "vent_ratio = {kappa} is beyond vent_ratio_max = 0.0003: taken as 0.0003"
                )) && said[0].starts_with("Warning logEvents"),
                "{said:?}"
            );
            // Beyond the declared max: refused when set, naming the range.
            assert_eq!(
                inst.set("fmi2SetReal", Type::Real, &[k], &[1.5]),
                Status::Error
            );
            assert!(log.borrow().last().unwrap().contains("0 <= x <= 1"));
        }
    }

    /// A voltage beyond the supply is the supply's: 30 V on the fore pump runs as 18 V (the
    /// notional vehicle's supply, its nominal voltage), and with the supply at 12 V, 18 V runs
    /// as 12 V does.
    #[test]
    fn a_voltage_beyond_the_supply_is_the_supplys() {
        let (mut at18, _) = instance(Kind::Vehicle);
        let supply = run_with(&mut at18, &["fore.voltage"], &[18.0], 10);
        let (mut at30, log) = instance(Kind::Vehicle);
        assert_eq!(run_with(&mut at30, &["fore.voltage"], &[30.0], 10), supply);
        assert_eq!(
            log.borrow()
                .iter()
                .filter(|l| l
                    .contains("fore.voltage = 30 is beyond fore.supply_voltage = 18: taken as 18"))
                .count(),
            1,
            "{:?}",
            log.borrow()
        );
        let (mut at12, _) = instance(Kind::Vehicle);
        let low = run_with(&mut at12, &["fore.voltage"], &[12.0], 10);
        assert_ne!(low, supply);
        let (mut limited, _) = instance(Kind::Vehicle);
        let names = ["fore.supply_voltage", "fore.voltage"];
        assert_eq!(run_with(&mut limited, &names, &[12.0, 18.0], 10), low);
        // Within the supply nothing is said.
        let (mut inst, log) = instance(Kind::Vehicle);
        run_with(&mut inst, &["fore.voltage"], &[17.9], 2);
        assert!(!log.borrow().iter().any(|l| l.contains("is beyond")));
    }

    /// The message of the first refusal at fmi2ExitInitializationMode after `names` are set
    /// to `values`.
    fn refusal(kind: Kind, names: &[&str], values: &[f64]) -> String {
        let (mut inst, log) = instance(kind);
        let vrs: Vec<u32> = names.iter().map(|n| vr(&inst, n)).collect();
        assert_eq!(
            inst.set("fmi2SetReal", Type::Real, &vrs, values),
            Status::Ok
        );
        inst.setup_experiment(None, 0.0, None);
        inst.enter_initialization_mode();
        assert_eq!(inst.exit_initialization_mode(), Status::Error, "{names:?}");
        log.borrow().last().cloned().unwrap_or_default()
    }

    /// Parameters inconsistent with each other are refused at fmi2ExitInitializationMode,
    /// never later in a step, the message naming both in the FMU's own names.
    #[test]
    fn inconsistent_parameters_are_refused_at_initialisation_naming_both() {
        for (kind, names, values, needles) in [
            (
                Kind::Vehicle,
                &["fore.pressure_limit", "fore.precharge"][..],
                &[3e5, 4e5][..],
                &[
                    "fore parameters: fore.pressure_limit = 300000 Pa",
                    "(allowed: >= fore.precharge = 400000 Pa)",
                ][..],
            ),
            // A tank started beyond its rating: 1 − 435187.5 / 25e5 = 0.825925 at most.
            (
                Kind::Actuator,
                &["initial_fill"],
                &[0.9],
                &[
                    "initial_fill = 0.9",
                    "above the tank's rating pressure_limit = 2500000 Pa",
                    "<= 1 - precharge / pressure_limit = 0.825925",
                ],
            ),
            (
                Kind::Vehicle,
                &["aft.initial_fill"],
                &[0.9],
                &[
                    "aft parameters: aft.initial_fill = 0.9",
                    "aft.pressure_limit",
                ],
            ),
            (
                Kind::Actuator,
                &["precharge"],
                &[9e4],
                &["precharge = 90000 Pa", "(allowed: >= p_atm = 101325 Pa)"],
            ),
            // The hull and the vehicle's components, VbsVehicle's parameters now.
            (
                Kind::Vehicle,
                &["hull.width"],
                &[0.9],
                &["hull.width = 0.9 m", "(allowed: < hull.length = 0.68 m)"],
            ),
            (
                Kind::Hull,
                &["hull.length"],
                &[0.05],
                &["hull.width = 0.1 m", "hull.length = 0.05 m"],
            ),
        ] {
            let text = refusal(kind, names, values);
            assert!(text.contains("fmi2ExitInitializationMode"), "{text}");
            for needle in needles {
                assert!(
                    text.contains(needle),
                    "{kind:?} {names:?}: {needle:?} in {text}"
                );
            }
        }
    }

    /// VbsVehicle and VbsHull take the hull and each component from their parameters: the
    /// start's trimmed pitch and centre of gravity are those of the model of the changed
    /// set.
    #[test]
    fn the_body_parameters_reach_the_model() {
        let mut p = crate::models::notional().unwrap();
        p.set("vehicle.keel.x", 0.30).unwrap();
        p.set("vehicle.electronics.buoyancy", 10.2).unwrap();
        p.set("hull.centre_x", 0.35).unwrap();
        let body = vbs_model::vehicle::Body::from_params(&p).unwrap();
        let vw = 0.4 * p.actuator.tank_volume;
        let pitch = body.static_pitch([vw, vw]);
        let mp = body.mass_properties([vw, vw]);
        for kind in [Kind::Vehicle, Kind::Hull] {
            let (mut inst, _) = instance(kind);
            let names = [
                "vehicle.keel.x",
                "vehicle.electronics.buoyancy",
                "hull.centre_x",
            ];
            let vrs: Vec<u32> = names.iter().map(|n| vr(&inst, n)).collect();
            assert_eq!(
                inst.set("fmi2SetReal", Type::Real, &vrs, &[0.30, 10.2, 0.35]),
                Status::Ok
            );
            initialise(&mut inst);
            let mut out = [0.0; 3];
            let outs = [vr(&inst, "pitch"), vr(&inst, "xg"), vr(&inst, "zg")];
            assert_eq!(
                inst.get("fmi2GetReal", Type::Real, &outs, &mut out),
                Status::Ok
            );
            assert!(
                (out[0] - pitch).abs() < 1e-12,
                "{kind:?}: {} vs {pitch}",
                out[0]
            );
            assert!(
                (out[1] - mp.xg).abs() < 1e-12,
                "{kind:?}: {} vs {}",
                out[1],
                mp.xg
            );
            assert!(
                (out[2] - mp.zg).abs() < 1e-12,
                "{kind:?}: {} vs {}",
                out[2],
                mp.zg
            );
            let untouched = crate::models::notional().unwrap();
            let b0 = vbs_model::vehicle::Body::from_params(&untouched).unwrap();
            assert!(
                (b0.static_pitch([vw, vw]) - pitch).abs() > 1e-3,
                "the change shows"
            );
        }
    }

    #[test]
    fn outputs_in_initialization_mode_are_recomputed_only_after_a_change() {
        let (mut inst, _) = instance(Kind::Hull);
        inst.setup_experiment(None, 0.0, None);
        inst.enter_initialization_mode();
        let (d0, xg) = (vr(&inst, "initial_depth"), vr(&inst, "xg"));
        let (depth, m0, wf) = (
            vr(&inst, "depth"),
            vr(&inst, "initial_fore_water_mass"),
            vr(&inst, "fore.water_mass"),
        );
        let get = |inst: &mut Instance, r: u32| {
            let mut out = [f64::NAN];
            assert_eq!(
                inst.get("fmi2GetReal", Type::Real, &[r], &mut out),
                Status::Ok
            );
            out[0]
        };
        assert_eq!(get(&mut inst, depth), 5.0);
        assert!(!inst.outputs_stale, "computed once");
        assert_eq!(get(&mut inst, depth), 5.0);
        // The same value again, once set: nothing to recompute.
        inst.set("fmi2SetReal", Type::Real, &[d0], &[5.0]);
        let _ = get(&mut inst, depth);
        inst.set("fmi2SetReal", Type::Real, &[d0], &[5.0]);
        assert!(!inst.outputs_stale, "an unchanged value keeps the outputs");
        // A changed parameter: recomputed.
        inst.set("fmi2SetReal", Type::Real, &[d0], &[7.0]);
        assert!(inst.outputs_stale);
        assert_eq!(get(&mut inst, depth), 7.0);
        // An input set to its start value still counts: once set, it replaces the initial
        // water mass (0.1 kg) that an unset input stands for.
        let xg_trimmed = get(&mut inst, xg);
        inst.set("fmi2SetReal", Type::Real, &[m0], &[0.3]);
        let xg_fore_heavy = get(&mut inst, xg);
        assert!(
            xg_fore_heavy > xg_trimmed,
            "{xg_fore_heavy} vs {xg_trimmed}"
        );
        inst.set("fmi2SetReal", Type::Real, &[wf], &[0.1]);
        assert!(inst.outputs_stale, "an input set for the first time");
        assert_eq!(get(&mut inst, xg), xg_trimmed);
        // A restored state recomputes (its outputs may be of other values).
        let snap = inst.snapshot();
        inst.restore(&snap);
        assert!(inst.outputs_stale);
        assert_eq!(get(&mut inst, xg), xg_trimmed);
    }

    #[test]
    fn log_categories_are_honoured() {
        // Venting to empty inside one long step: an event (logEvents) and nothing else.
        let run = |logging_on: bool, categories: &[&str]| {
            let (mut inst, log) = instance_logging(Kind::Actuator, logging_on);
            let cats: Vec<String> = categories.iter().map(|c| c.to_string()).collect();
            if !cats.is_empty() {
                assert_eq!(inst.set_debug_logging(logging_on, &cats), Status::Ok);
            }
            initialise(&mut inst);
            let k = vr(&inst, "vent_ratio");
            inst.set("fmi2SetReal", Type::Real, &[k], &[3e-4]);
            inst.do_step(0.0, 60.0);
            let _ = inst.check_state("fmi2DoStep", mask::STEP);
            inst.do_step(0.5, 1.0); // an error: always logged
            log.borrow().clone()
        };
        let all = run(true, &["logEvents", "logStatusError", "logAll"]);
        assert!(
            all.iter()
                .any(|l| l.contains("logEvents") && l.contains("empty")),
            "{all:?}"
        );
        assert!(all.iter().any(|l| l.contains("logAll: fmi2DoStep")));
        let errors_only = run(true, &["logStatusError"]);
        assert!(
            !errors_only
                .iter()
                .any(|l| l.contains("logEvents") || l.contains("logAll")),
            "{errors_only:?}"
        );
        assert!(
            errors_only
                .iter()
                .any(|l| l.contains("Error logStatusError"))
        );
        let off = run(false, &[]);
        assert_eq!(
            off.len(),
            1,
            "logging off: only the error reaches the logger: {off:?}"
        );
    }

    #[test]
    fn events_are_located_inside_a_step_not_rounded_to_it() {
        // The empty event of a vent from 0.4 at κ = 3e-4 falls inside a 60 s step at the time
        // the vent-time analysis finds (the same model, integrated on its own).
        let (mut inst, log) = instance(Kind::Actuator);
        initialise(&mut inst);
        let k = vr(&inst, "vent_ratio");
        inst.set("fmi2SetReal", Type::Real, &[k], &[3e-4]);
        assert_eq!(inst.do_step(0.0, 60.0), Status::Ok);
        let act = vbs_model::actuator::Actuator::from_params(&crate::models::notional().unwrap());
        let expected = vbs_model::analysis::vent::vent_time(&act, 3e-4, 0.4, 0.0, 0.0, 1e-8)
            .unwrap()
            .vent_time_s;
        let line = log
            .borrow()
            .iter()
            .find(|l| l.contains("empty"))
            .cloned()
            .unwrap();
        let t: f64 = line
            .split("t = ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap();
        assert!((t - expected).abs() < 1e-6, "{line} vs {expected}");
    }

    #[test]
    fn states_round_trip_and_garbage_is_refused() {
        let (mut inst, _) = instance(Kind::Vehicle);
        initialise(&mut inst);
        let v = vr(&inst, "fore.voltage");
        inst.set("fmi2SetReal", Type::Real, &[v], &[18.0]);
        for k in 0..10 {
            inst.do_step(k as f64 * 0.5, 0.5);
        }
        let snap = inst.snapshot();
        let bytes = snap.to_bytes();
        let back = inst.deserialize(&bytes).unwrap();
        let (mut a, mut b) = (instance(Kind::Vehicle).0, instance(Kind::Vehicle).0);
        a.restore(&snap);
        b.restore(&back);
        for k in 10..20 {
            a.do_step(k as f64 * 0.5, 0.5);
            b.do_step(k as f64 * 0.5, 0.5);
        }
        assert_eq!(
            a.run.values, b.run.values,
            "bit-identical after a trip through bytes"
        );
        for cut in [0, 10, 27, bytes.len() - 1] {
            assert!(
                inst.deserialize(&bytes[..cut]).is_err(),
                "truncated at {cut}"
            );
        }
        let mut flipped = bytes.clone();
        let last = flipped.len() - 3;
        flipped[last] ^= 0x40;
        assert!(inst.deserialize(&flipped).is_err());
        let (other, _) = instance(Kind::Actuator);
        assert!(
            other
                .deserialize(&bytes)
                .unwrap_err()
                .contains("not of a VbsActuator")
        );
    }
}
