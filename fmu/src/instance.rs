//! One FMU instance, in safe Rust: the FMI 2.0 Co-Simulation state machine checked on every
//! call (a mask of allowed states per function, as the Reference FMUs do), the variable
//! values checked against the table, logging through the host's callback, FMU states and
//! their serialisation. The `extern "C"` shims in [`crate::ffi`] only check pointers and call
//! the methods here.
//!
//! Status only escalates within a call; a call that fails with fmi2Error logs a message
//! naming the function and the problem and moves the instance to Terminated (from where
//! Reset, FreeInstance, the getters and the FMU-state functions remain).

use crate::info::LogCategory;
use crate::models::{Kind, Model};
use crate::vars::{Causality, Type, Var};
use vbs_model::words::{Reader, Words};

/// fmi2Status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    /// fmi2OK.
    Ok = 0,
    /// fmi2Warning.
    Warning = 1,
    /// fmi2Discard.
    Discard = 2,
    /// fmi2Error.
    Error = 3,
    /// fmi2Fatal.
    Fatal = 4,
}

/// The FMI 2.0 Co-Simulation states an instance can be in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated = 1,
    /// Between Enter- and ExitInitializationMode.
    InitializationMode = 2,
    /// After initialisation and after each successful step.
    StepComplete = 4,
    /// After a step that failed (not used: failures terminate).
    StepFailed = 8,
    /// After fmi2Terminate or an error.
    Terminated = 16,
}

impl State {
    fn code(self) -> f64 {
        self as i32 as f64
    }
    fn from_code(c: f64) -> Option<Self> {
        Some(match c as i32 {
            1 => State::Instantiated,
            2 => State::InitializationMode,
            4 => State::StepComplete,
            8 => State::StepFailed,
            16 => State::Terminated,
            _ => return None,
        })
    }
}

/// Masks of allowed states.
pub mod mask {
    use super::State::*;
    /// Any state of a live instance.
    pub const ANY: u32 = Instantiated as u32
        | InitializationMode as u32
        | StepComplete as u32
        | StepFailed as u32
        | Terminated as u32;
    /// fmi2SetupExperiment, fmi2EnterInitializationMode.
    pub const INSTANTIATED: u32 = Instantiated as u32;
    /// fmi2ExitInitializationMode.
    pub const INIT: u32 = InitializationMode as u32;
    /// fmi2DoStep.
    pub const STEP: u32 = StepComplete as u32;
    /// fmi2Terminate.
    pub const TERMINATE: u32 = StepComplete as u32 | StepFailed as u32;
    /// fmi2Get*.
    pub const GET: u32 =
        InitializationMode as u32 | StepComplete as u32 | StepFailed as u32 | Terminated as u32;
    /// fmi2Set*.
    pub const SET: u32 = Instantiated as u32 | InitializationMode as u32 | StepComplete as u32;
    /// fmi2GetStatus and friends.
    pub const STATUS: u32 = StepComplete as u32 | StepFailed as u32 | Terminated as u32;
}

/// A set of log categories.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Categories(u8);

impl Categories {
    /// No category.
    pub const NONE: Self = Self(0);
    /// Every declared category.
    pub const EVERY: Self = Self::DEFAULT.with(LogCategory::All);
    /// Enabled at instantiation when logging is on: all but the per-call `logAll`.
    pub const DEFAULT: Self = Self::NONE
        .with(LogCategory::Events)
        .with(LogCategory::StatusWarning)
        .with(LogCategory::StatusError);

    const fn bit(c: LogCategory) -> u8 {
        1 << c as u8
    }

    /// This set and `c`.
    pub const fn with(self, c: LogCategory) -> Self {
        Self(self.0 | Self::bit(c))
    }

    /// Whether `c` is in the set.
    pub const fn contains(self, c: LogCategory) -> bool {
        self.0 & Self::bit(c) != 0
    }
}

/// How messages reach the host: `(status, category, message)`.
pub type LogSink = Box<dyn Fn(Status, &str, &str)>;

/// An FMU instance.
pub struct Instance {
    /// The instance name.
    pub name: String,
    kind: Kind,
    log: Option<LogSink>,
    logging_on: bool,
    categories: Categories,
    state: State,
    vars: Vec<Var>,
    values: Vec<f64>,
    set: Vec<bool>,
    model: Option<Model>,
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
    inputs_dirty: bool,
}

/// A saved FMU state (fmi2GetFMUstate): everything but the logger.
#[derive(Clone, Debug)]
pub struct Snapshot {
    kind: Kind,
    state: State,
    values: Vec<f64>,
    set: Vec<bool>,
    model: Option<Model>,
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
    inputs_dirty: bool,
}

/// Magic of serialised states.
const MAGIC: &[u8; 8] = b"VBSFMUS\0";
/// Version of the serialised state format.
pub const STATE_FORMAT: u32 = 1;

impl Instance {
    /// A new instance of the model whose GUID is `guid`.
    pub fn new(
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
                let values = vars.iter().map(|v| v.start.unwrap_or(0.0)).collect();
                let set = vec![false; vars.len()];
                return Ok(Self {
                    name: name.to_string(),
                    kind,
                    log,
                    logging_on,
                    categories: Categories::DEFAULT,
                    state: State::Instantiated,
                    vars,
                    values,
                    set,
                    model: None,
                    start_time: 0.0,
                    stop_time: None,
                    time: 0.0,
                    inputs_dirty: false,
                });
            }
            known.push(format!("{} {g}", kind.info().name));
        }
        Err(format!(
            "fmi2Instantiate: unknown GUID {guid} (this binary has: {})",
            known.join(", ")
        ))
    }

    /// Which model.
    pub fn kind(&self) -> Kind {
        self.kind
    }

    /// The state.
    pub fn state(&self) -> State {
        self.state
    }

    /// Log a message in a category, if enabled (errors always reach the logger).
    pub fn log(&self, status: Status, category: LogCategory, msg: &str) {
        let Some(sink) = &self.log else { return };
        let enabled = status >= Status::Error
            || (self.logging_on
                && (self.categories.contains(LogCategory::All)
                    || self.categories.contains(category)));
        if enabled {
            sink(status, category.name(), msg);
        }
    }

    /// Fail a call: log, move to Terminated, return fmi2Error.
    pub fn fail(&mut self, function: &str, msg: &str) -> Status {
        self.log(
            Status::Error,
            LogCategory::StatusError,
            &format!("{function}: {msg}"),
        );
        self.state = State::Terminated;
        Status::Error
    }

    /// Check the state against a mask; on failure log and terminate.
    pub fn check_state(&mut self, function: &str, allowed: u32) -> Result<(), Status> {
        if self.state as u32 & allowed != 0 {
            self.log(Status::Ok, LogCategory::All, function);
            Ok(())
        } else {
            Err(self.fail(function, &format!("not allowed in state {:?}", self.state)))
        }
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Status {
        self.logging_on = on;
        if categories.is_empty() {
            self.categories = Categories::EVERY;
            return Status::Ok;
        }
        let mut flags = Categories::NONE;
        for c in categories {
            match LogCategory::from_name(c) {
                Some(c) => flags = flags.with(c),
                None => {
                    let known: Vec<&str> = LogCategory::DECLARED.iter().map(|c| c.name()).collect();
                    return self.fail(
                        "fmi2SetDebugLogging",
                        &format!(
                            "unknown log category \"{c}\" (declared: {})",
                            known.join(", ")
                        ),
                    );
                }
            }
        }
        self.categories = flags;
        Status::Ok
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        if !start.is_finite() || stop.is_some_and(|s| !s.is_finite() || s < start) {
            return self.fail(
                "fmi2SetupExperiment",
                &format!("startTime {start}, stopTime {stop:?}: times must be finite with stopTime >= startTime"),
            );
        }
        if let Some(tol) = tolerance
            && !(tol.is_finite() && tol > 0.0)
        {
            return self.fail(
                "fmi2SetupExperiment",
                &format!("tolerance {tol}: must be a positive number"),
            );
        }
        self.start_time = start;
        self.stop_time = stop;
        self.time = start;
        Status::Ok
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Status {
        self.state = State::InitializationMode;
        Status::Ok
    }

    /// fmi2ExitInitializationMode: build the model from the parameters and inputs.
    pub fn exit_initialization_mode(&mut self) -> Status {
        match Model::build(self.kind, &self.vars, &self.values, &self.set) {
            Ok(m) => {
                m.outputs(0.0, &mut self.values);
                self.model = Some(m);
                self.state = State::StepComplete;
                self.inputs_dirty = false;
                Status::Ok
            }
            Err(e) => self.fail("fmi2ExitInitializationMode", &e),
        }
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Status {
        self.state = State::Terminated;
        Status::Ok
    }

    /// fmi2Reset: back to the state after fmi2Instantiate, start values restored.
    pub fn reset(&mut self) -> Status {
        self.values = self.vars.iter().map(|v| v.start.unwrap_or(0.0)).collect();
        self.set = vec![false; self.vars.len()];
        self.model = None;
        self.start_time = 0.0;
        self.stop_time = None;
        self.time = 0.0;
        self.state = State::Instantiated;
        self.inputs_dirty = false;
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

    /// In Initialization Mode, outputs are computed from the current parameters on demand.
    fn refresh_outputs_in_init(&mut self, function: &str) -> Result<(), Status> {
        if self.state != State::InitializationMode {
            return Ok(());
        }
        match Model::build(self.kind, &self.vars, &self.values, &self.set) {
            Ok(m) => {
                m.outputs(0.0, &mut self.values);
                Ok(())
            }
            Err(e) => Err(self.fail(function, &e)),
        }
    }

    /// fmi2GetReal / fmi2GetBoolean (as 0/1).
    pub fn get(&mut self, function: &str, ty: Type, vrs: &[u32], out: &mut [f64]) -> Status {
        if vrs.iter().any(|&vr| {
            self.vars
                .get(vr as usize)
                .is_some_and(|v| v.causality == Causality::Output)
        }) && let Err(s) = self.refresh_outputs_in_init(function)
        {
            return s;
        }
        for (k, &vr) in vrs.iter().enumerate() {
            let i = match self.var(function, vr) {
                Ok(i) => i,
                Err(s) => return s,
            };
            if self.vars[i].ty != ty {
                let name = self.vars[i].name.clone();
                return self.fail(
                    function,
                    &format!(
                        "value reference {vr} ({name}) is a {:?}, not a {ty:?}",
                        self.vars[i].ty
                    ),
                );
            }
            out[k] = self.values[i];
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
                    "value reference {vr} ({}) is a {:?}, not a {ty:?}",
                    v.name, v.ty
                );
                return self.fail(function, &msg);
            }
            match v.causality {
                Causality::Output => {
                    let msg = format!("{} is an output and cannot be set", v.name);
                    return self.fail(function, &msg);
                }
                Causality::Parameter
                    if !matches!(self.state, State::Instantiated | State::InitializationMode) =>
                {
                    let msg = format!(
                        "{} is a fixed parameter: it can only be set before fmi2ExitInitializationMode",
                        v.name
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
            if self.values[i] != x && self.vars[i].causality == Causality::Input {
                self.inputs_dirty = true;
            }
            self.values[i] = x;
            self.set[i] = true;
        }
        Status::Ok
    }

    /// fmi2DoStep.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        const F: &str = "fmi2DoStep";
        if !(h.is_finite() && h > 0.0) {
            return self.fail(F, &format!("communicationStepSize {h}: must be positive"));
        }
        let tol = 1e-9 * self.time.abs().max(1.0);
        if !t.is_finite() || (t - self.time).abs() > tol {
            return self.fail(
                F,
                &format!("currentCommunicationPoint {t} differs from the FMU's time {} (steps must follow each other)", self.time),
            );
        }
        let t_end = t + h;
        if let Some(stop) = self.stop_time
            && t_end > stop + 1e-9 * stop.abs().max(1.0)
        {
            return self.fail(
                F,
                &format!("a step to {t_end} passes the stopTime {stop} of fmi2SetupExperiment"),
            );
        }
        let (t0, t1) = (t - self.start_time, t_end - self.start_time);
        let Some(model) = self.model.as_mut() else {
            return self.fail(F, "the model is not initialised");
        };
        if self.inputs_dirty {
            if let Err(e) = model.set_inputs(t0, &self.vars, &self.values) {
                return self.fail(F, &e);
            }
            self.inputs_dirty = false;
        }
        match model.advance(t1) {
            Ok(events) => {
                model.outputs(t1, &mut self.values);
                self.time = t_end;
                for e in events {
                    let (status, text) = (
                        if e.warning {
                            Status::Warning
                        } else {
                            Status::Ok
                        },
                        format!("t = {:.9} s: {}", e.t + self.start_time, e.text),
                    );
                    self.log(status, LogCategory::Events, &text);
                }
                Status::Ok
            }
            Err(e) => self.fail(F, &format!("integration failed at t = {t}: {e}")),
        }
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> f64 {
        self.time
    }

    /// fmi2GetFMUstate.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            kind: self.kind,
            state: self.state,
            values: self.values.clone(),
            set: self.set.clone(),
            model: self.model.clone(),
            start_time: self.start_time,
            stop_time: self.stop_time,
            time: self.time,
            inputs_dirty: self.inputs_dirty,
        }
    }

    /// fmi2SetFMUstate.
    pub fn restore(&mut self, s: &Snapshot) -> Status {
        if s.kind != self.kind {
            let msg = format!(
                "the state belongs to a {} instance, not a {}",
                s.kind.info().name,
                self.kind.info().name
            );
            return self.fail("fmi2SetFMUstate", &msg);
        }
        self.state = s.state;
        self.values = s.values.clone();
        self.set = s.set.clone();
        self.model = s.model.clone();
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.time = s.time;
        self.inputs_dirty = s.inputs_dirty;
        Status::Ok
    }

    /// fmi2SerializeFMUstate: the bytes of a snapshot.
    pub fn serialize(s: &Snapshot) -> Vec<u8> {
        let mut w: Vec<f64> = Vec::new();
        w.push(s.state.code());
        w.push(s.start_time);
        match s.stop_time {
            Some(t) => {
                true.put(&mut w);
                w.push(t);
            }
            None => false.put(&mut w),
        }
        w.push(s.time);
        s.inputs_dirty.put(&mut w);
        w.push(s.values.len() as f64);
        w.extend(&s.values);
        for b in &s.set {
            b.put(&mut w);
        }
        match &s.model {
            Some(m) => {
                true.put(&mut w);
                m.put_words(&mut w);
            }
            None => false.put(&mut w),
        }
        let mut bytes = Vec::with_capacity(28 + 8 * w.len());
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&STATE_FORMAT.to_le_bytes());
        bytes.extend_from_slice(&s.kind.code().to_le_bytes());
        bytes.extend_from_slice(&(w.len() as u32).to_le_bytes());
        let mut payload = Vec::with_capacity(8 * w.len());
        for x in &w {
            payload.extend_from_slice(&x.to_le_bytes());
        }
        bytes.extend_from_slice(&fnv1a(&payload).to_le_bytes());
        bytes.extend_from_slice(&payload);
        bytes
    }

    /// fmi2DeSerializeFMUstate: a snapshot from bytes, refused (with the reason) unless they
    /// are a whole, unaltered state of this model written by this format version.
    pub fn deserialize(&self, bytes: &[u8]) -> Result<Snapshot, String> {
        let header = 8 + 4 + 4 + 4 + 8;
        if bytes.len() < header {
            return Err(format!(
                "{} bytes: too short to be a serialized state",
                bytes.len()
            ));
        }
        if &bytes[..8] != MAGIC {
            return Err("not a serialized state of this FMU (bad magic)".into());
        }
        let u32_at =
            |i: usize| u32::from_le_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
        let version = u32_at(8);
        if version != STATE_FORMAT {
            return Err(format!(
                "state format version {version}, this FMU reads version {STATE_FORMAT}"
            ));
        }
        if u32_at(12) != self.kind.code() {
            return Err(format!(
                "the state is not of a {} instance",
                self.kind.info().name
            ));
        }
        let n = u32_at(16) as usize;
        let payload = &bytes[header..];
        if payload.len() != 8 * n {
            return Err(format!(
                "{} payload bytes where {} were announced (truncated or padded)",
                payload.len(),
                8 * n
            ));
        }
        let mut sum = [0u8; 8];
        sum.copy_from_slice(&bytes[20..28]);
        if u64::from_le_bytes(sum) != fnv1a(payload) {
            return Err("checksum mismatch: the bytes were altered".into());
        }
        let w: Vec<f64> = payload
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
            .collect();
        let bad = || "the state's contents are not valid".to_string();
        let mut r = Reader::new(&w);
        let state = r.finite().and_then(State::from_code).ok_or_else(bad)?;
        let start_time = r.finite().ok_or_else(bad)?;
        let stop_time = if r.bool().ok_or_else(bad)? {
            Some(r.finite().ok_or_else(bad)?)
        } else {
            None
        };
        let time = r.finite().ok_or_else(bad)?;
        let inputs_dirty = r.bool().ok_or_else(bad)?;
        let nv = r.count().ok_or_else(bad)? as usize;
        if nv != self.vars.len() {
            return Err(format!(
                "{nv} variables where this FMU has {}",
                self.vars.len()
            ));
        }
        let mut values = Vec::with_capacity(nv);
        for v in &self.vars {
            let x = r.finite().ok_or_else(bad)?;
            v.check(x)
                .map_err(|e| format!("the state holds an invalid value: {e}"))?;
            values.push(x);
        }
        let mut set = Vec::with_capacity(nv);
        for _ in 0..nv {
            set.push(r.bool().ok_or_else(bad)?);
        }
        let model = if r.bool().ok_or_else(bad)? {
            let mut m = Model::build(self.kind, &self.vars, &values, &set)
                .map_err(|e| format!("the state's parameters: {e}"))?;
            m.take_words(&mut r).ok_or_else(bad)?;
            Some(m)
        } else {
            None
        };
        if !r.done() {
            return Err(bad());
        }
        Ok(Snapshot {
            kind: self.kind,
            state,
            values,
            set,
            model,
            start_time,
            stop_time,
            time,
            inputs_dirty,
        })
    }
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;
    use std::rc::Rc;

    fn instance(kind: Kind) -> (Instance, Rc<RefCell<Vec<String>>>) {
        let log = Rc::new(RefCell::new(Vec::new()));
        let l = log.clone();
        let sink: LogSink = Box::new(move |s, c, m| l.borrow_mut().push(format!("{s:?} {c}: {m}")));
        let inst = Instance::new("test", &kind.guid().unwrap(), true, Some(sink)).unwrap();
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
        assert!(log.borrow().last().unwrap().contains("is a Boolean"));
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

    #[test]
    fn log_categories_are_honoured() {
        // Venting to empty inside one long step: an event (logEvents) and nothing else.
        let run = |logging_on: bool, categories: &[&str]| {
            let (mut inst, log) = instance(Kind::Actuator);
            inst.logging_on = logging_on;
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
        let bytes = Instance::serialize(&snap);
        let back = inst.deserialize(&bytes).unwrap();
        let (mut a, mut b) = (instance(Kind::Vehicle).0, instance(Kind::Vehicle).0);
        a.restore(&snap);
        b.restore(&back);
        for k in 10..20 {
            a.do_step(k as f64 * 0.5, 0.5);
            b.do_step(k as f64 * 0.5, 0.5);
        }
        assert_eq!(
            a.values, b.values,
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
