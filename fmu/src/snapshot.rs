//! The saved state of an instance (fmi2GetFMUstate) and its byte format
//! (fmi2SerializeFMUstate).
//!
//! A [`Snapshot`] is everything an instance holds but its name, its variable table and its
//! logger; the instance keeps its live state in one, so that getting and setting an FMU state
//! is a clone. The bytes: the magic `VBSFMUS\0`, the format version, the model's code and the
//! number of words (u32 each), the FNV-1a hash of the payload (u64), then the payload as
//! little-endian f64 words: the machine state, the start time, the stop time (a flag and the
//! value), the time, whether inputs are pending, the values and the set flags of every
//! variable, and the model's dynamic state (a flag and its words). Reading refuses anything
//! but a whole, unaltered state of the same model and format version, and checks every value
//! against the table again.

use crate::models::table::Table;
use crate::models::{Kind, Model};
use crate::state::State;
use crate::vars::Var;
use std::hash::Hasher as _;
use vbs_model::words::{Reader, Words};

/// Magic of serialised states.
const MAGIC: &[u8; 8] = b"VBSFMUS\0";
/// Version of the serialised state format.
pub const STATE_FORMAT: u32 = 1;
/// Bytes before the payload: magic, version, model code, word count, checksum.
const HEADER: usize = 8 + 4 + 4 + 4 + 8;

/// A saved FMU state (fmi2GetFMUstate): everything of an instance but its name, table and
/// logger.
#[derive(Clone, Debug)]
pub struct Snapshot {
    /// Which model.
    pub(crate) kind: Kind,
    /// The state machine's state.
    pub(crate) state: State,
    /// The value of every variable, by value reference (Booleans as 0/1).
    pub(crate) values: Vec<f64>,
    /// Which variables the master has set.
    pub(crate) set: Vec<bool>,
    /// The model, once initialised.
    pub(crate) model: Option<Model>,
    /// startTime of fmi2SetupExperiment (model time 0).
    pub(crate) start_time: f64,
    /// stopTime of fmi2SetupExperiment, if defined.
    pub(crate) stop_time: Option<f64>,
    /// The FMU's time: the end of the last step.
    pub(crate) time: f64,
    /// Whether inputs were set since the model last read them.
    pub(crate) inputs_dirty: bool,
}

impl Snapshot {
    /// The state after fmi2Instantiate or fmi2Reset: start values, nothing set.
    pub(crate) fn start(kind: Kind, vars: &[Var]) -> Self {
        Self {
            kind,
            state: State::Instantiated,
            values: vars.iter().map(|v| v.start.unwrap_or(0.0)).collect(),
            set: vec![false; vars.len()],
            model: None,
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            inputs_dirty: false,
        }
    }

    /// Which model the state is of.
    pub fn kind(&self) -> Kind {
        self.kind
    }

    /// fmi2SerializeFMUstate: the bytes.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w: Vec<f64> = Vec::new();
        w.push(self.state.code());
        w.push(self.start_time);
        match self.stop_time {
            Some(t) => {
                true.put(&mut w);
                w.push(t);
            }
            None => false.put(&mut w),
        }
        w.push(self.time);
        self.inputs_dirty.put(&mut w);
        w.push(self.values.len() as f64);
        w.extend(&self.values);
        for b in &self.set {
            b.put(&mut w);
        }
        match &self.model {
            Some(m) => {
                true.put(&mut w);
                m.put_words(&mut w);
            }
            None => false.put(&mut w),
        }
        let mut payload = Vec::with_capacity(8 * w.len());
        for x in &w {
            payload.extend_from_slice(&x.to_le_bytes());
        }
        let mut bytes = Vec::with_capacity(HEADER + payload.len());
        bytes.extend_from_slice(MAGIC);
        bytes.extend_from_slice(&STATE_FORMAT.to_le_bytes());
        bytes.extend_from_slice(&self.kind.code().to_le_bytes());
        bytes.extend_from_slice(&(w.len() as u32).to_le_bytes());
        bytes.extend_from_slice(&checksum(&payload).to_le_bytes());
        bytes.extend_from_slice(&payload);
        bytes
    }

    /// fmi2DeSerializeFMUstate: a state of a `kind` instance with the table `vars` from bytes,
    /// refused (with the reason) unless they are a whole, unaltered state of this model
    /// written by this format version.
    pub fn from_bytes(kind: Kind, vars: &[Var], bytes: &[u8]) -> Result<Self, String> {
        if bytes.len() < HEADER {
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
        if u32_at(12) != kind.code() {
            return Err(format!(
                "the state is not of a {} instance",
                kind.info().name
            ));
        }
        let n = u32_at(16) as usize;
        let payload = &bytes[HEADER..];
        if payload.len() != 8 * n {
            return Err(format!(
                "{} payload bytes where {} were announced (truncated or padded)",
                payload.len(),
                8 * n
            ));
        }
        let mut sum = [0u8; 8];
        sum.copy_from_slice(&bytes[20..28]);
        if u64::from_le_bytes(sum) != checksum(payload) {
            return Err("checksum mismatch: the bytes were altered".into());
        }
        let w: Vec<f64> = payload
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
            .collect();
        Self::from_words(kind, vars, &mut Reader::new(&w))
    }

    /// The payload's words, read and checked.
    fn from_words(kind: Kind, vars: &[Var], r: &mut Reader<'_>) -> Result<Self, String> {
        let bad = || "the state's contents are not valid".to_string();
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
        if nv != vars.len() {
            return Err(format!("{nv} variables where this FMU has {}", vars.len()));
        }
        let mut values = Vec::with_capacity(nv);
        for v in vars {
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
            let mut m = kind
                .build(&Table::new(vars, &values, &set))
                .map_err(|e| format!("the state's parameters: {e}"))?;
            m.take_words(r).ok_or_else(bad)?;
            Some(m)
        } else {
            None
        };
        if !r.done() {
            return Err(bad());
        }
        Ok(Self {
            kind,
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

/// The checksum of a payload: FNV-1a, 64 bits (the crate's; the GUIDs use it too).
fn checksum(payload: &[u8]) -> u64 {
    let mut h = fnv::FnvHasher::default();
    h.write(payload);
    h.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The FNV-1a 64 test vectors of its authors (offset basis 0xcbf29ce484222325).
    #[test]
    fn the_checksum_is_fnv1a_64() {
        assert_eq!(checksum(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(checksum(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(checksum(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn a_fresh_state_round_trips_and_every_header_field_is_checked() {
        let kind = Kind::Actuator;
        let vars = kind.variables().unwrap();
        let s = Snapshot::start(kind, &vars);
        let bytes = s.to_bytes();
        let back = Snapshot::from_bytes(kind, &vars, &bytes).unwrap();
        assert_eq!(back.values, s.values);
        assert_eq!(back.set, s.set);
        assert_eq!(back.state, State::Instantiated);
        assert!(back.model.is_none());
        let refused = |i: usize, why: &str| {
            let mut b = bytes.clone();
            b[i] ^= 1;
            let e = Snapshot::from_bytes(kind, &vars, &b).unwrap_err();
            assert!(e.contains(why), "byte {i}: {e}");
        };
        refused(0, "bad magic");
        refused(8, "format version");
        refused(12, "not of a VbsActuator");
        refused(16, "announced");
        refused(20, "checksum");
        refused(HEADER, "checksum");
        let mut padded = bytes.clone();
        padded.extend_from_slice(&0.0f64.to_le_bytes());
        assert!(Snapshot::from_bytes(kind, &vars, &padded).is_err());
    }
}
