//! Scenarios: a params file's `[scenario.NAME]` tables, or a scenario file holding the same
//! keys at its top level, turned into a [`Plan`] for [`crate::maneuver::run`].
//!
//! Keys: `initial_depth` [m] or `"float"` (at rest at the floating equilibrium of the initial
//! fills; `initial_pitch` is then not allowed), `duration` [s], `fore`/`aft` = `{voltage, vent_ratio,
//! cut_at_stall}` (a pump per tank), `pump = {voltage, tank, cut_at_stall}` (a shared pump, in
//! place of the per-tank voltages), `initial_pitch` [rad] (default: the static pitch of the
//! initial fills), `initial_fill = {fore, aft}` (default: the params' `initial_fill`),
//! `params = "FILE"` (scenario files only), and `[[step]]` tables with `t_s` and any of
//! `fore`, `aft`, `pump`, each changing only what it names, from `t_s` on. A step at t = 0
//! overrides the top-level inputs. Unknown keys, steps out of order or past `duration`, and
//! values out of range are errors naming the key.

use crate::maneuver::{Change, Inputs, Plan, Start, Vehicle};
use crate::params::{Params, SCENARIO_KEYS, Tank, Topology};

/// The scenarios of docs/model.md §9, by name, as the shipped params files define them.
pub const BUILT_IN: [&str; 3] = ["pitch", "pitch_depth", "depth"];

/// What is wrong with a scenario.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("scenario {scenario}: {key}: {message}")]
pub struct ScenarioError {
    /// The scenario's name or file.
    pub scenario: String,
    /// The key concerned (dotted path, e.g. `step[2].fore.voltage`).
    pub key: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

/// A scenario, ready to run.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Its name (or file).
    pub name: String,
    /// What it does.
    pub plan: Plan,
    /// The params file it names (`params = "FILE"`), relative to the scenario file.
    pub params_file: Option<String>,
    /// It starts floating (`initial_depth = "float"`): the plan's start is the floating
    /// equilibrium of its fills.
    pub floating: bool,
}

/// Where a run starts: at a depth, or floating at the surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InitialDepth {
    /// At rest at this depth of the CB [m].
    At(f64),
    /// At rest at the floating equilibrium of the initial fills.
    Float,
}

impl std::str::FromStr for InitialDepth {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s.trim() == "float" {
            return Ok(Self::Float);
        }
        match s.trim().parse::<f64>() {
            Ok(z) if z.is_finite() => Ok(Self::At(z)),
            _ => Err(format!(
                "\"{s}\": a depth in m or \"float\" (at rest at the floating equilibrium of the initial fills)"
            )),
        }
    }
}

/// The deepest start allowed [m] (the model has no depth of its own beyond the tanks' rating;
/// a kilometre is past any this vehicle class reaches).
pub const MAX_INITIAL_DEPTH_M: f64 = 1000.0;

/// The highest start allowed above the water [m]: the vehicle's length (the hull's, else 1 m),
/// a vehicle let go just above the surface. One rule for `vbs simulate`, scenario files and the
/// virtual prototype.
pub fn min_initial_depth(params: &Params) -> f64 {
    -params.hull.map_or(1.0, |h| h.length)
}

/// Check a start's depth of the CB `z` [m] for the vehicle of `params`: from
/// [`min_initial_depth`] (above the water) to [`MAX_INITIAL_DEPTH_M`]; the message says what is
/// allowed.
pub fn check_initial_depth(params: &Params, z: f64) -> Result<(), String> {
    let lo = min_initial_depth(params);
    if z.is_finite() && (lo..=MAX_INITIAL_DEPTH_M).contains(&z) {
        Ok(())
    } else {
        Err(format!(
            "{z} m (allowed: \"float\", or a depth of the centre of buoyancy from {lo} m, the vehicle's length above the water, to {MAX_INITIAL_DEPTH_M} m)"
        ))
    }
}

/// Check that a start `start` of the vehicle of `params` has its hull clear of the floor
/// (`environment.floor_depth`, docs/model.md §7.9; none: always). The message names the
/// floor and the deepest start at that pitch.
pub fn check_floor(params: &Params, start: &Start) -> Result<(), String> {
    let Ok(v) = Vehicle::from_params(params) else {
        return Ok(());
    };
    match (v.floor_clearance(start), params.environment.floor_depth) {
        (Some(clear), Some(floor)) if clear < 0.0 => Err(format!(
            "{} m puts the hull {:.4} m into the floor at {floor} m (environment.floor_depth) (allowed: the centre of buoyancy at most {:.4} m deep at this start's pitch and fills, where the hull's lowest corner touches the floor)",
            start.depth,
            -clear,
            start.depth + clear
        )),
        _ => Ok(()),
    }
}

/// The floating start of the vehicle of `params` with fills `fill`, or why there is none.
fn floating_start(cx: &Ctx<'_>, params: &Params, fill: [f64; 2]) -> Result<Start, ScenarioError> {
    let v = Vehicle::from_params(params).map_err(|e| cx.err("initial_depth", e.to_string()))?;
    v.floating_start(fill).map_err(|e| {
        cx.err(
            "initial_depth",
            format!("\"float\" at fills {} fore, {} aft: {e}", fill[0], fill[1]),
        )
    })
}

struct Ctx<'a> {
    scenario: &'a str,
    params: &'a Params,
}

impl Ctx<'_> {
    fn err(&self, key: &str, message: impl Into<String>) -> ScenarioError {
        ScenarioError {
            scenario: self.scenario.to_string(),
            key: key.to_string(),
            message: message.into(),
        }
    }

    fn number(&self, key: &str, v: &toml::Value) -> Result<f64, ScenarioError> {
        let x = match v {
            toml::Value::Float(x) => *x,
            toml::Value::Integer(i) => *i as f64,
            other => {
                return Err(self.err(key, format!("must be a number, found {}", other.type_str())));
            }
        };
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.err(key, format!("{x} is not a finite number")))
        }
    }

    /// `v` as a table, or an error naming the keys such a table takes.
    fn table<'v>(
        &self,
        key: &str,
        v: &'v toml::Value,
        keys: &[&str],
    ) -> Result<&'v toml::Table, ScenarioError> {
        v.as_table().ok_or_else(|| {
            self.err(
                key,
                format!(
                    "must be a table {{ {} }}, found {}",
                    keys.join(", "),
                    v.type_str()
                ),
            )
        })
    }

    fn check_keys(
        &self,
        key: &str,
        t: &toml::Table,
        allowed: &[&str],
    ) -> Result<(), ScenarioError> {
        for k in t.keys() {
            if !allowed.contains(&k.as_str()) {
                let full = if key.is_empty() {
                    k.clone()
                } else {
                    format!("{key}.{k}")
                };
                return Err(self.err(
                    &full,
                    format!("unknown key (allowed: {})", allowed.join(", ")),
                ));
            }
        }
        Ok(())
    }

    /// `initial_fill`: `{ fore = H, aft = H }` (a missing one: the params' `initial_fill`), one
    /// fill H for both tanks, or `"neutral"` (equal fills at which the weight equals the
    /// buoyancy).
    fn fills(&self, v: &toml::Value) -> Result<[f64; 2], ScenarioError> {
        let key = "initial_fill";
        let h0 = self.params.actuator.initial_fill;
        let check = |key: &str, h: f64| {
            if (0.0..1.0).contains(&h) {
                Ok(h)
            } else {
                Err(self.err(key, format!("{h} (allowed: 0 <= h < 1)")))
            }
        };
        match v {
            toml::Value::String(s) if s == "neutral" => {
                let v = Vehicle::from_params(self.params).map_err(|e| self.err(key, e.to_string()))?;
                let h = v.body.neutral_water_volume() / (v.tank_volumes()[0] + v.tank_volumes()[1]);
                if (0.0..1.0).contains(&h) {
                    Ok([h, h])
                } else {
                    Err(self.err(
                        key,
                        format!("\"neutral\": this vehicle is neutral at no fill in 0 <= h < 1 (it needs {h:.3} of both tanks)"),
                    ))
                }
            }
            toml::Value::Float(_) | toml::Value::Integer(_) => {
                let h = check(key, self.number(key, v)?)?;
                Ok([h, h])
            }
            toml::Value::Table(ft) => {
                self.check_keys(key, ft, &["fore", "aft"])?;
                let mut fill = [h0, h0];
                for (k, side) in ["fore", "aft"].iter().enumerate() {
                    if let Some(x) = ft.get(*side) {
                        let key = format!("initial_fill.{side}");
                        fill[k] = check(&key, self.number(&key, x)?)?;
                    }
                }
                Ok(fill)
            }
            other => Err(self.err(
                key,
                format!(
                    "must be a table {{ fore, aft }}, one fill for both tanks or \"neutral\", found {}",
                    other.type_str()
                ),
            )),
        }
    }

    /// Apply an actuator table (`fore`, `aft` or `pump`) to `inputs`.
    fn apply(
        &self,
        key: &str,
        name: &str,
        v: &toml::Value,
        inputs: &mut Inputs,
    ) -> Result<(), ScenarioError> {
        let shared = self.params.actuator.topology == Topology::SharedPump;
        let is_pump = name == "pump";
        if is_pump && !shared {
            return Err(self.err(
                key,
                "this vehicle has a pump per tank (topology pump_per_tank): give fore.voltage and aft.voltage",
            ));
        }
        let allowed: &[&str] = if is_pump {
            &["voltage", "tank", "cut_at_stall"]
        } else if shared {
            &["vent_ratio"]
        } else {
            &["voltage", "vent_ratio", "cut_at_stall"]
        };
        let t = self.table(key, v, allowed)?;
        for k in t.keys() {
            if !allowed.contains(&k.as_str()) {
                let hint = if shared && !is_pump && (k == "voltage" || k == "cut_at_stall") {
                    " (the shared pump's voltage goes in pump = {voltage, tank, cut_at_stall})"
                } else {
                    ""
                };
                return Err(self.err(
                    &format!("{key}.{k}"),
                    format!("unknown key here (allowed: {}){hint}", allowed.join(", ")),
                ));
            }
        }
        let index = match name {
            "aft" => 1,
            _ => 0,
        };
        if let Some(v) = t.get("voltage") {
            let x = self.number(&format!("{key}.voltage"), v)?;
            if x < 0.0 {
                return Err(self.err(
                    &format!("{key}.voltage"),
                    format!("{x} V: the pump turns one way only (allowed: >= 0)"),
                ));
            }
            inputs.voltage[index] = x;
        }
        if let Some(v) = t.get("vent_ratio") {
            let k = format!("{key}.vent_ratio");
            let x = self.number(&k, v)?;
            let max = self.params.actuator.vent_ratio_max;
            if !(0.0..1.0).contains(&x) || x > max {
                return Err(self.err(
                    &k,
                    format!("{x}: outside the valve's range (allowed: 0 <= K <= actuator.vent_ratio_max = {max})"),
                ));
            }
            inputs.vent_ratio[index] = x;
        }
        if let Some(v) = t.get("cut_at_stall") {
            inputs.cut_at_stall[index] = v
                .as_bool()
                .ok_or_else(|| self.err(&format!("{key}.cut_at_stall"), "must be true or false"))?;
        }
        if let Some(v) = t.get("tank") {
            inputs.selector = match v.as_str() {
                Some("fore") => Tank::Fore,
                Some("aft") => Tank::Aft,
                _ => return Err(self.err(&format!("{key}.tank"), "must be \"fore\" or \"aft\"")),
            };
        }
        Ok(())
    }
}

/// The keys a scenario file may hold at its top level: a `[scenario.NAME]` table's, and
/// `params`.
pub const FILE_KEYS: [&str; 9] = {
    let mut keys = ["params"; 9];
    let mut k = 0;
    while k < SCENARIO_KEYS.len() {
        keys[k] = SCENARIO_KEYS[k];
        k += 1;
    }
    keys
};

impl Scenario {
    /// A named scenario of the params file (`[scenario.NAME]`).
    pub fn named(params: &Params, name: &str) -> Result<Self, ScenarioError> {
        let table = params.scenarios.get(name).ok_or_else(|| ScenarioError {
            scenario: name.to_string(),
            key: "scenario".to_string(),
            message: format!(
                "{} has no [scenario.{name}] (it has: {})",
                params.source,
                params
                    .scenarios
                    .keys()
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        })?;
        Self::from_table(name, table, params, false)
    }

    /// A scenario from its TOML text (a scenario file).
    pub fn parse(text: &str, name: &str, params: &Params) -> Result<Self, ScenarioError> {
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| ScenarioError {
            scenario: name.to_string(),
            key: "(file)".to_string(),
            message: format!("not valid TOML: {}", e.to_string().trim()),
        })?;
        Self::from_table(name, &table, params, true)
    }

    /// The `params` key of a scenario file's text, if any (to load the params before parsing).
    pub fn params_key(text: &str) -> Option<String> {
        let table: toml::Table = text.parse().ok()?;
        table.get("params")?.as_str().map(str::to_string)
    }

    /// A scenario from a table, checked against the params (topology, valve range, fills).
    pub fn from_table(
        name: &str,
        t: &toml::Table,
        params: &Params,
        file: bool,
    ) -> Result<Self, ScenarioError> {
        let cx = Ctx {
            scenario: name,
            params,
        };
        let allowed: &[&str] = if file { &FILE_KEYS } else { &SCENARIO_KEYS };
        cx.check_keys("", t, allowed)?;
        let floating =
            matches!(t.get("initial_depth"), Some(toml::Value::String(s)) if s == "float");
        let initial_depth = match t.get("initial_depth") {
            Some(toml::Value::String(s)) if s == "float" => 0.0,
            Some(toml::Value::String(s)) => {
                return Err(cx.err(
                    "initial_depth",
                    format!("\"{s}\": must be a depth in m or \"float\" (at rest at the floating equilibrium of the initial fills)"),
                ));
            }
            Some(v) => {
                let z = cx.number("initial_depth", v)?;
                check_initial_depth(params, z).map_err(|m| cx.err("initial_depth", m))?;
                z
            }
            None => 0.0,
        };
        let duration = match t.get("duration") {
            Some(v) => cx.number("duration", v)?,
            None => return Err(cx.err("duration", "missing: how long to simulate [s]")),
        };
        if duration <= 0.0 {
            return Err(cx.err("duration", format!("{duration} s (allowed: > 0)")));
        }
        let initial_pitch = t
            .get("initial_pitch")
            .map(|v| cx.number("initial_pitch", v))
            .transpose()?;
        if floating && initial_pitch.is_some() {
            return Err(cx.err(
                "initial_pitch",
                "not allowed with initial_depth = \"float\" (a floating start has the pitch of its equilibrium)",
            ));
        }
        let h0 = params.actuator.initial_fill;
        let fill = match t.get("initial_fill") {
            None => [h0, h0],
            Some(v) => cx.fills(v)?,
        };
        let mut initial = Inputs::default();
        for side in ["fore", "aft", "pump"] {
            if let Some(v) = t.get(side) {
                cx.apply(side, side, v, &mut initial)?;
            }
        }
        let mut changes: Vec<Change> = Vec::new();
        if let Some(v) = t.get("step") {
            let steps = v
                .as_array()
                .ok_or_else(|| cx.err("step", "must be an array of [[step]] tables"))?;
            let mut current = initial;
            let mut last_t = f64::NEG_INFINITY;
            for (i, s) in steps.iter().enumerate() {
                let key = format!("step[{}]", i + 1);
                let st = cx.table(&key, s, &["t_s", "fore", "aft", "pump"])?;
                cx.check_keys(&key, st, &["t_s", "fore", "aft", "pump"])?;
                let ts = match st.get("t_s") {
                    Some(v) => cx.number(&format!("{key}.t_s"), v)?,
                    None => {
                        return Err(
                            cx.err(&format!("{key}.t_s"), "missing: when the step applies [s]")
                        );
                    }
                };
                if ts < 0.0 || ts > duration {
                    return Err(cx.err(
                        &format!("{key}.t_s"),
                        format!(
                            "{ts} s is outside the run (allowed: 0 <= t_s <= duration = {duration})"
                        ),
                    ));
                }
                if ts <= last_t {
                    return Err(cx.err(&format!("{key}.t_s"), format!("{ts} s is not after the previous step ({last_t} s): steps must be in time order")));
                }
                last_t = ts;
                for side in ["fore", "aft", "pump"] {
                    if let Some(v) = st.get(side) {
                        cx.apply(&format!("{key}.{side}"), side, v, &mut current)?;
                    }
                }
                if ts == 0.0 {
                    initial = current;
                } else {
                    changes.push(Change {
                        t: ts,
                        inputs: current,
                    });
                }
            }
        }
        let params_file = t.get("params").map(|v| {
            v.as_str()
                .map(str::to_string)
                .ok_or_else(|| cx.err("params", "must be a file name (a string)"))
        });
        let params_file = params_file.transpose()?;
        let start = if floating {
            floating_start(&cx, params, fill)?
        } else {
            Start {
                depth: initial_depth,
                pitch: initial_pitch,
                fill,
            }
        };
        check_floor(params, &start).map_err(|m| cx.err("initial_depth", m))?;
        Ok(Self {
            name: name.to_string(),
            floating,
            plan: Plan {
                start,
                initial,
                changes,
                duration,
            },
            params_file,
        })
    }

    /// The scenario as a scenario file that runs the same plan (for a log that must say how it
    /// was made): its start (the floating one written as `"float"`), duration, the inputs at
    /// t = 0 and every change as a `[[step]]` naming every input.
    pub fn to_toml(&self, params: &Params) -> String {
        use std::fmt::Write as _;
        let shared = params.actuator.topology == Topology::SharedPump;
        let start = &self.plan.start;
        let mut out = format!("# scenario {} (as run)\n", self.name);
        if self.floating {
            out.push_str("initial_depth = \"float\"\n");
        } else {
            let _ = writeln!(out, "initial_depth = {:?}", start.depth);
            if let Some(p) = start.pitch {
                let _ = writeln!(out, "initial_pitch = {p:?}");
            }
        }
        let _ = writeln!(
            out,
            "initial_fill = {{ fore = {:?}, aft = {:?} }}",
            start.fill[0], start.fill[1]
        );
        let _ = writeln!(out, "duration = {:?}", self.plan.duration);
        let inputs = |u: &Inputs| -> String {
            let side = |k: usize| if k == 0 { "fore" } else { "aft" };
            let mut s = String::new();
            if shared {
                let fed = if u.selector == Tank::Fore {
                    "fore"
                } else {
                    "aft"
                };
                let _ = writeln!(
                    s,
                    "pump = {{ voltage = {:?}, tank = \"{fed}\", cut_at_stall = {} }}",
                    u.voltage[0], u.cut_at_stall[0]
                );
                for k in 0..2 {
                    let _ = writeln!(s, "{} = {{ vent_ratio = {:?} }}", side(k), u.vent_ratio[k]);
                }
            } else {
                for k in 0..2 {
                    let _ = writeln!(
                        s,
                        "{} = {{ voltage = {:?}, vent_ratio = {:?}, cut_at_stall = {} }}",
                        side(k),
                        u.voltage[k],
                        u.vent_ratio[k],
                        u.cut_at_stall[k]
                    );
                }
            }
            s
        };
        out.push_str(&inputs(&self.plan.initial));
        for c in &self.plan.changes {
            let _ = write!(out, "\n[[step]]\nt_s = {:?}\n{}", c.t, inputs(&c.inputs));
        }
        out
    }

    /// The same scenario started elsewhere: at depth `z` (with its pitch as before), or
    /// floating (the pitch of the equilibrium; an `initial_pitch` is overridden).
    pub fn with_initial_depth(
        mut self,
        params: &Params,
        depth: InitialDepth,
    ) -> Result<Self, ScenarioError> {
        match depth {
            InitialDepth::At(z) => {
                check_initial_depth(params, z).map_err(|message| ScenarioError {
                    scenario: self.name.clone(),
                    key: "--initial-depth".to_string(),
                    message,
                })?;
                if self.floating {
                    self.plan.start.pitch = None;
                }
                self.plan.start.depth = z;
                self.floating = false;
                check_floor(params, &self.plan.start).map_err(|message| ScenarioError {
                    scenario: self.name.clone(),
                    key: "--initial-depth".to_string(),
                    message,
                })?;
            }
            InitialDepth::Float => {
                let cx = Ctx {
                    scenario: &self.name,
                    params,
                };
                self.plan.start =
                    floating_start(&cx, params, self.plan.start.fill).map_err(|e| {
                        ScenarioError {
                            key: "--initial-depth".to_string(),
                            ..e
                        }
                    })?;
                self.floating = true;
            }
        }
        Ok(self)
    }

    /// The same scenario with another duration (steps past it are dropped; none may be left
    /// out silently: those are reported as an error).
    pub fn with_duration(mut self, duration: f64) -> Result<Self, ScenarioError> {
        if !(duration.is_finite() && duration > 0.0) {
            return Err(ScenarioError {
                scenario: self.name,
                key: "--duration".to_string(),
                message: format!("{duration} s (allowed: > 0)"),
            });
        }
        if let Some(c) = self.plan.changes.iter().find(|c| c.t > duration) {
            return Err(ScenarioError {
                scenario: self.name.clone(),
                key: "--duration".to_string(),
                message: format!(
                    "{duration} s ends before a step at {} s: lengthen it or remove the step",
                    c.t
                ),
            });
        }
        self.plan.duration = duration;
        Ok(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn notional() -> Params {
        Params::notional().unwrap()
    }

    #[test]
    fn a_floating_start_is_the_floating_equilibrium_of_the_fills() {
        let p = Params::demo_platform().unwrap();
        let s = Scenario::parse(
            "initial_depth = \"float\"\nduration = 5\ninitial_fill = { fore = 0.6, aft = 0.2 }",
            "f.toml",
            &p,
        )
        .unwrap();
        assert!(s.floating);
        // The worked pose of the demo platform at these fills (see floating.rs).
        assert!((s.plan.start.depth - 0.043_891).abs() < 1e-6);
        let pitch = s.plan.start.pitch.unwrap().to_degrees();
        assert!((pitch - -10.004_38).abs() < 1e-5, "{pitch}");
        let e =
            Scenario::parse("initial_depth = \"surface\"\nduration = 5", "f.toml", &p).unwrap_err();
        assert!(e.message.contains("\"float\""), "{e}");
        let e = Scenario::parse(
            "initial_depth = \"float\"\ninitial_pitch = 0.1\nduration = 5",
            "f.toml",
            &p,
        )
        .unwrap_err();
        assert_eq!(e.key, "initial_pitch", "{e}");
        // Heavy at full tanks: refused, naming W − B (17.658 − 16.7 N).
        let e = Scenario::parse(
            "initial_depth = \"float\"\nduration = 5\ninitial_fill = { fore = 0.99, aft = 0.99 }",
            "f.toml",
            &p,
        )
        .unwrap_err();
        assert_eq!(e.key, "initial_depth");
        assert!(e.message.contains("W - B = 0.9"), "{e}");
    }

    #[test]
    fn a_scenario_written_as_a_file_reads_back_to_the_same_plan() {
        for (p, text) in [
            (
                Params::demo_platform().unwrap(),
                include_str!("../../data/identification_scenario.toml"),
            ),
            (
                notional(),
                "initial_depth = 5.0\ninitial_pitch = -0.1\nduration = 60\nfore = { voltage = 18.0, cut_at_stall = true }\naft = { vent_ratio = 7.8e-5 }\n[[step]]\nt_s = 30\nfore = { voltage = 0.0 }",
            ),
        ] {
            let s = Scenario::parse(text, "s.toml", &p).unwrap();
            let back = Scenario::parse(&s.to_toml(&p), "written", &p).unwrap();
            assert_eq!(back.plan, s.plan);
            assert_eq!(back.floating, s.floating);
        }
    }

    #[test]
    fn initial_fills_as_a_table_one_number_or_neutral() {
        let p = Params::demo_platform().unwrap();
        let fill = |v: &str| {
            Scenario::parse(&format!("duration = 5\ninitial_fill = {v}"), "f.toml", &p)
                .map(|s| s.plan.start.fill)
        };
        assert_eq!(fill("0.5").unwrap(), [0.5, 0.5]);
        assert_eq!(
            fill("{ aft = 0.3 }").unwrap(),
            [0.4, 0.3],
            "fore: the params' 0.4"
        );
        // Neutral: (16.7 N / 9.81 − 1.3 kg) / 1000 kg/m³ = 402.3 ml over two 250 ml tanks.
        let [f, a] = fill("\"neutral\"").unwrap();
        assert_eq!(f, a);
        assert!(
            (f - (16.7 / 9.81 - 1.3) / 1000.0 / 500e-6).abs() < 1e-12,
            "{f}"
        );
        let e = fill("true").unwrap_err();
        assert!(
            e.message.contains("fore, aft") && e.message.contains("neutral"),
            "{e}"
        );
        let e = fill("1.5").unwrap_err();
        assert!(e.message.contains("0 <= h < 1"), "{e}");
        let e = Scenario::parse("duration = 5\nfore = 0.5", "f.toml", &p).unwrap_err();
        assert!(
            e.message.contains("{ vent_ratio }"),
            "the keys a fore table takes: {e}"
        );
    }

    #[test]
    fn built_in_scenarios_of_the_notional_vehicle() {
        let p = notional();
        let s = Scenario::named(&p, "pitch").unwrap();
        assert_eq!(s.plan.duration, 60.0);
        assert_eq!(s.plan.start.depth, 5.0);
        assert_eq!(s.plan.start.fill, [0.4, 0.4]);
        assert_eq!(s.plan.initial.voltage, [18.0, 0.0]);
        assert_eq!(s.plan.initial.vent_ratio, [0.0, 7.8e-5]);
        assert_eq!(s.plan.initial.cut_at_stall, [true, false]);
        let d = Scenario::named(&p, "depth").unwrap();
        assert_eq!(d.plan.initial.voltage, [14.0, 14.0]);
        assert!(
            Scenario::named(&p, "nope")
                .unwrap_err()
                .to_string()
                .contains("pitch")
        );
    }

    #[test]
    fn steps_change_only_what_they_name() {
        let p = notional();
        let text = r#"
            initial_depth = 2.0
            duration = 30.0
            initial_fill = { fore = 0.5 }
            fore = { voltage = 12.0 }
            [[step]]
            t_s = 0.0
            aft = { vent_ratio = 1e-4 }
            [[step]]
            t_s = 10.0
            fore = { voltage = 0.0 }
            [[step]]
            t_s = 20.0
            aft = { voltage = 9.0, cut_at_stall = true }
        "#;
        let s = Scenario::parse(text, "t.toml", &p).unwrap();
        assert_eq!(s.plan.start.fill, [0.5, 0.4]);
        assert_eq!(s.plan.initial.voltage, [12.0, 0.0]);
        assert_eq!(
            s.plan.initial.vent_ratio,
            [0.0, 1e-4],
            "a step at 0 overrides the top level"
        );
        assert_eq!(s.plan.changes.len(), 2);
        assert_eq!(s.plan.changes[0].inputs.voltage, [0.0, 0.0]);
        assert_eq!(s.plan.changes[0].inputs.vent_ratio, [0.0, 1e-4]);
        assert_eq!(s.plan.changes[1].inputs.voltage, [0.0, 9.0]);
        assert_eq!(s.plan.changes[1].inputs.cut_at_stall, [false, true]);
    }

    #[test]
    fn bad_scenarios_name_the_key() {
        let p = notional();
        for (text, key) in [
            ("duration = 10\nfoo = 1", "foo"),
            ("initial_depth = 1", "duration"),
            ("duration = -1", "duration"),
            ("duration = 10\nfore = { voltage = -3 }", "fore.voltage"),
            ("duration = 10\nfore = { volts = 3 }", "fore.volts"),
            (
                "duration = 10\naft = { vent_ratio = 0.01 }",
                "aft.vent_ratio",
            ),
            ("duration = 10\npump = { voltage = 3 }", "pump"),
            (
                "duration = 10\ninitial_fill = { fore = 1.2 }",
                "initial_fill.fore",
            ),
            (
                "duration = 10\n[[step]]\nt_s = 11\nfore = { voltage = 1 }",
                "step[1].t_s",
            ),
            (
                "duration = 10\n[[step]]\nt_s = 5\n[[step]]\nt_s = 4",
                "step[2].t_s",
            ),
            (
                "duration = 10\n[[step]]\nfore = { voltage = 1 }",
                "step[1].t_s",
            ),
            (
                "duration = 10\n[[step]]\nt_s = 1\nfore = { voltage = \"high\" }",
                "step[1].fore.voltage",
            ),
        ] {
            let e = Scenario::parse(text, "bad.toml", &p).unwrap_err();
            assert_eq!(e.key, key, "{text}: {e}");
        }
    }

    #[test]
    fn shared_pump_scenarios() {
        let p = Params::demo_platform().unwrap();
        let text = "duration = 20\npump = { voltage = 11.1, tank = \"fore\", cut_at_stall = true }\naft = { vent_ratio = 1e-4 }";
        let s = Scenario::parse(text, "s.toml", &p).unwrap();
        assert_eq!(s.plan.initial.voltage, [11.1, 0.0]);
        assert_eq!(s.plan.initial.selector, Tank::Fore);
        assert_eq!(s.plan.initial.cut_at_stall, [true, false]);
        let e =
            Scenario::parse("duration = 20\nfore = { voltage = 11.1 }", "s.toml", &p).unwrap_err();
        assert!(e.to_string().contains("pump = {voltage, tank"), "{e}");
    }
}
