//! A log's file metadata (docs/interfaces.md §7.4): how the log was made, one typed struct
//! written by `vbs simulate` and the recorder and read by `vbs fit`. MCAP metadata is a map of
//! strings; [`FileMetadata::to_record`] and [`FileMetadata::from_record`] are the only places
//! that know its keys and how each value is spelled.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// How a logged run started (known for a simulated one; a recorder cannot know a vehicle's
/// fills).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InitialState {
    /// Depth of the CB [m].
    pub depth_m: f64,
    /// Pitch [rad].
    pub pitch_rad: f64,
    /// Fore tank fill fraction [1].
    pub fill_fore: f64,
    /// Aft tank fill fraction [1].
    pub fill_aft: f64,
    /// At rest floating at the surface (the floating equilibrium of those fills).
    pub floating: bool,
}

impl InitialState {
    /// As the metadata value (JSON).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// From the metadata value.
    pub fn from_json(text: &str) -> Option<Self> {
        serde_json::from_str(text).ok()
    }
}

/// The file metadata record `vbs`: what every log has (`version`, `port`, `baud`,
/// `output_map`, `params`), what its writer knows of how it was made (the parameter set as
/// used, the plan or scenario, the start), and any other keys as they came.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FileMetadata {
    /// Software version.
    pub version: String,
    /// Serial port (or "simulation").
    pub port: String,
    /// Baud rate.
    pub baud: String,
    /// The output map, as JSON text.
    pub output_map: String,
    /// The parameter set: its source, and for the bridge its `--set` overrides as
    /// `SOURCE with --set K=V --set …` (see [`FileMetadata::params_source`]).
    pub params: String,
    /// `params_toml`: the parameter set as used (the file with each `--set` applied), as a
    /// parameter file.
    pub params_toml: Option<String>,
    /// `topology`: the actuator topology's name.
    pub topology: Option<String>,
    /// `scenario`: the scenario's name (`vbs simulate`).
    pub scenario: Option<String>,
    /// `scenario_toml`: the scenario as run, as a scenario file (`vbs simulate`).
    pub scenario_toml: Option<String>,
    /// `initial_state`: how the run started, where the writer knows it (JSON).
    pub initial_state: Option<InitialState>,
    /// `plan`: the plan file the recorder ran.
    pub plan: Option<String>,
    /// `plan_toml`: that plan's text.
    pub plan_toml: Option<String>,
    /// `signing`: the recorder signed its link (`on`/`off`).
    pub signing: Option<bool>,
    /// `surface_pressure_pa`: the surface pressure the recorder's depths are from [Pa].
    pub surface_pressure_pa: Option<f64>,
    /// `speed`: the vehicle's clock ran this many times real time (the recorder's `--speed`).
    pub speed: Option<f64>,
    /// Any other key, as it came (also a known key whose value did not read as its type:
    /// nothing read is lost).
    pub extra: BTreeMap<String, String>,
}

/// The keys of the typed optional fields, in one place.
mod key {
    pub const VERSION: &str = "version";
    pub const PORT: &str = "port";
    pub const BAUD: &str = "baud";
    pub const OUTPUT_MAP: &str = "output_map";
    pub const PARAMS: &str = "params";
    pub const PARAMS_TOML: &str = "params_toml";
    pub const TOPOLOGY: &str = "topology";
    pub const SCENARIO: &str = "scenario";
    pub const SCENARIO_TOML: &str = "scenario_toml";
    pub const INITIAL_STATE: &str = "initial_state";
    pub const PLAN: &str = "plan";
    pub const PLAN_TOML: &str = "plan_toml";
    pub const SIGNING: &str = "signing";
    pub const SURFACE_PRESSURE_PA: &str = "surface_pressure_pa";
    pub const SPEED: &str = "speed";
}

fn on_off(b: bool) -> String {
    if b { "on" } else { "off" }.to_string()
}

fn parse_on_off(s: &str) -> Option<bool> {
    match s {
        "on" => Some(true),
        "off" => Some(false),
        _ => None,
    }
}

fn parse_number(s: &str) -> Option<f64> {
    s.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}

impl FileMetadata {
    /// The record as MCAP stores it: every field set, by its key (`extra` first, so a typed
    /// field wins over an extra key of the same name).
    pub fn to_record(&self) -> BTreeMap<String, String> {
        let mut m = self.extra.clone();
        let mut put = |k: &str, v: String| {
            m.insert(k.to_string(), v);
        };
        put(key::VERSION, self.version.clone());
        put(key::PORT, self.port.clone());
        put(key::BAUD, self.baud.clone());
        put(key::OUTPUT_MAP, self.output_map.clone());
        put(key::PARAMS, self.params.clone());
        let texts = [
            (key::PARAMS_TOML, &self.params_toml),
            (key::TOPOLOGY, &self.topology),
            (key::SCENARIO, &self.scenario),
            (key::SCENARIO_TOML, &self.scenario_toml),
            (key::PLAN, &self.plan),
            (key::PLAN_TOML, &self.plan_toml),
        ];
        for (k, v) in texts {
            if let Some(v) = v {
                put(k, v.clone());
            }
        }
        if let Some(s) = &self.initial_state {
            put(key::INITIAL_STATE, s.to_json());
        }
        if let Some(s) = self.signing {
            put(key::SIGNING, on_off(s));
        }
        if let Some(p) = self.surface_pressure_pa {
            put(key::SURFACE_PRESSURE_PA, p.to_string());
        }
        if let Some(s) = self.speed {
            put(key::SPEED, s.to_string());
        }
        m
    }

    /// Read a record back. A missing common key is an empty string; a known key whose value
    /// does not read as its type stays in `extra` as it came.
    pub fn from_record(record: &BTreeMap<String, String>) -> Self {
        let mut extra = record.clone();
        let mut text = |k: &str| extra.remove(k);
        let mut meta = FileMetadata {
            version: text(key::VERSION).unwrap_or_default(),
            port: text(key::PORT).unwrap_or_default(),
            baud: text(key::BAUD).unwrap_or_default(),
            output_map: text(key::OUTPUT_MAP).unwrap_or_default(),
            params: text(key::PARAMS).unwrap_or_default(),
            params_toml: text(key::PARAMS_TOML),
            topology: text(key::TOPOLOGY),
            scenario: text(key::SCENARIO),
            scenario_toml: text(key::SCENARIO_TOML),
            plan: text(key::PLAN),
            plan_toml: text(key::PLAN_TOML),
            ..FileMetadata::default()
        };
        // A typed value: taken out of `extra` only where it reads.
        fn typed<T>(
            extra: &mut BTreeMap<String, String>,
            k: &str,
            read: impl Fn(&str) -> Option<T>,
        ) -> Option<T> {
            let v = read(extra.get(k)?)?;
            extra.remove(k);
            Some(v)
        }
        meta.initial_state = typed(&mut extra, key::INITIAL_STATE, InitialState::from_json);
        meta.signing = typed(&mut extra, key::SIGNING, parse_on_off);
        meta.surface_pressure_pa = typed(&mut extra, key::SURFACE_PRESSURE_PA, parse_number);
        meta.speed = typed(&mut extra, key::SPEED, parse_number);
        meta.extra = extra;
        meta
    }

    /// The parameter set's source without the recorder's `--set`s: `data/x.toml` of
    /// `data/x.toml with --set a=b`.
    pub fn params_source(&self) -> &str {
        self.params
            .split(" with --set ")
            .next()
            .unwrap_or_default()
            .trim()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn full() -> FileMetadata {
        FileMetadata {
            version: "vbs-bridge 0.1.0".into(),
            port: "/dev/ttyACM0".into(),
            baud: "57600".into(),
            output_map: r#"{"9":"pump"}"#.into(),
            params: "data/demo_platform.toml with --set actuator.supply_voltage=12".into(),
            params_toml: Some("[environment]\nrho = 1000.0\n".into()),
            topology: Some("shared_pump".into()),
            scenario: Some("dive".into()),
            scenario_toml: Some("[scenario]\n".into()),
            initial_state: Some(InitialState {
                depth_m: 0.0337,
                pitch_rad: -0.01,
                fill_fore: 0.4,
                fill_aft: 0.4,
                floating: true,
            }),
            plan: Some("data/identification_plan.toml".into()),
            plan_toml: Some("[[command]]\n".into()),
            signing: Some(false),
            surface_pressure_pa: Some(101_325.0),
            speed: Some(2.5),
            extra: BTreeMap::from([("operator".to_string(), "pool team".to_string())]),
        }
    }

    #[test]
    fn a_record_reads_back_to_the_same_struct_and_the_same_strings() {
        let m = full();
        let r = m.to_record();
        assert_eq!(FileMetadata::from_record(&r), m);
        assert_eq!(FileMetadata::from_record(&r).to_record(), r);
        // The spellings of docs/interfaces.md §7.4.
        assert_eq!(r["signing"], "off");
        assert_eq!(r["speed"], "2.5");
        assert_eq!(r["surface_pressure_pa"], "101325");
        assert!(r["initial_state"].contains("\"floating\":true"));
        assert_eq!(r.len(), 16);
        // Unset options are absent, not empty.
        let bare = FileMetadata::default().to_record();
        assert_eq!(bare.len(), 5, "{bare:?}");
    }

    #[test]
    fn a_value_that_does_not_read_as_its_type_is_kept_as_it_came() {
        let mut r = full().to_record();
        r.insert("speed".into(), "fast".into());
        r.insert("initial_state".into(), "{not json".into());
        r.insert("signing".into(), "yes".into());
        let m = FileMetadata::from_record(&r);
        assert_eq!(m.speed, None);
        assert_eq!(m.initial_state, None);
        assert_eq!(m.signing, None);
        assert_eq!(m.extra["speed"], "fast");
        assert_eq!(m.extra["initial_state"], "{not json");
        assert_eq!(m.extra["signing"], "yes");
        assert_eq!(m.to_record(), r, "nothing read is lost");
    }

    #[test]
    fn the_params_source_is_the_part_before_the_sets() {
        assert_eq!(full().params_source(), "data/demo_platform.toml");
        let m = FileMetadata {
            params: "built-in demo platform (data/demo_platform.toml)".into(),
            ..FileMetadata::default()
        };
        assert_eq!(
            m.params_source(),
            "built-in demo platform (data/demo_platform.toml)"
        );
    }
}
