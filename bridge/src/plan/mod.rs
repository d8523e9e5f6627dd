//! Timed command plans (`--script PLAN.toml`, docs/interfaces.md §5.3) and their execution: each
//! command goes out at its time as COMMAND_LONG DO_SET_SERVO, is sent again every 0.5 s until
//! its COMMAND_ACK arrives, at most 5 times in all, and is given up 0.5 s after the last copy.
//!
//! ```toml
//! [[command]]
//! t_s = 1.0          # seconds after the first frame received from the vehicle
//! output = "pump"    # a name of the topology's output map, or a servo number 9-16
//! value = 0.5        # 0-1 of 1100-1900 us (selector: 1 = fore, 0 = aft) ...
//! # pwm_us = 1500    # ... or the pulse width itself
//! ```

use crate::decode::LinkModel;
use serde::Deserialize;
use vbs_telemetry::output_map::pwm;

mod runner;
pub use runner::{CommandFailure, CommandState, FailureKind, PlanEvent, PlanRunner, result_name};

/// Interval between copies of an unacknowledged command [s].
pub const RESEND_INTERVAL_S: f64 = 0.5;
/// Copies of a command sent at most.
pub const MAX_COPIES: u32 = 5;
/// Pulse widths a plan may ask for [µs].
pub const PWM_RANGE_US: (f64, f64) = (800.0, 2200.0);
/// Servo numbers a plan may name.
pub const SERVO_RANGE: (i64, i64) = (9, 16);

/// Why a plan is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--script {path}: {message}")]
pub struct PlanError {
    /// The plan file.
    pub path: String,
    /// What is wrong, naming the command and key, why, and what is allowed.
    pub message: String,
}

/// One command of a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedCommand {
    /// Seconds after the first frame received from the vehicle.
    pub t_s: f64,
    /// Servo output number.
    pub servo: u32,
    /// Pulse width [µs], whole.
    pub pwm_us: f64,
    /// The output's name (the map's, or `servoN`).
    pub name: String,
}

/// A validated plan.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plan {
    /// The commands in time order.
    pub commands: Vec<PlannedCommand>,
}

/// A plan file as written: `[[command]]` tables and nothing else (serde refuses any other key).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanFile {
    #[serde(default)]
    command: Vec<toml::Table>,
}

/// One `[[command]]` table as written (serde refuses unknown keys and wrong types).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCommand {
    t_s: Option<f64>,
    output: Option<OutputRef>,
    value: Option<f64>,
    pwm_us: Option<f64>,
}

/// The keys of a `[[command]]` table.
const COMMAND_KEYS: &str = "t_s, output, value, pwm_us";

/// `output = "name"` or `output = N`.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum OutputRef {
    Name(String),
    Servo(i64),
}

/// What serde said, in the words of a plan's other messages: the key, why, what is allowed.
/// `allowed(key)` says what a key may hold; `keys` lists the keys allowed where it failed.
fn serde_message(e: &toml::de::Error, keys: &str, allowed: impl Fn(&str) -> String) -> String {
    let message = e.message();
    if let Some(rest) = message.strip_prefix("unknown field `") {
        let key = rest.split('`').next().unwrap_or(rest);
        return format!("unknown key `{key}` (allowed: {keys})");
    }
    // toml names the key a value failed in as a last line "in `key`".
    let key = e.to_string().lines().rev().find_map(|l| {
        l.strip_prefix("in `")
            .and_then(|k| k.strip_suffix('`'))
            .map(str::to_string)
    });
    match key {
        Some(key) => {
            let why = message.replace(
                "data did not match any variant of untagged enum OutputRef",
                "neither a name nor a whole number",
            );
            format!("{key}: {why} (allowed: {})", allowed(&key))
        }
        None => message.to_string(),
    }
}

impl Plan {
    /// Parse and validate a plan's text for the link model's output map.
    pub fn parse(text: &str, path: &str, model: &LinkModel) -> Result<Self, PlanError> {
        let err = |message: String| PlanError {
            path: path.to_string(),
            message,
        };
        let _: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            err(format!("not valid TOML: {}", e.to_string().trim()))
        })?;
        let names = model.output_names();
        let outputs = format!(
            "{}, or a servo number {}-{}",
            names.join(", "),
            SERVO_RANGE.0,
            SERVO_RANGE.1
        );
        let file: PlanFile = toml::from_str(text).map_err(|e| {
            err(match e.message() {
                m if m.starts_with("unknown field `") => {
                    let key = m["unknown field `".len()..].split('`').next().unwrap_or("");
                    format!("unknown key `{key}` (allowed at the top level: [[command]] tables)")
                }
                m if m.starts_with("invalid type") => {
                    "`command` must be an array of tables, [[command]]".to_string()
                }
                m => m.to_string(),
            })
        })?;
        let allowed = |key: &str| match key {
            "t_s" => "seconds after the first frame from the vehicle, ≥ 0".to_string(),
            "output" => outputs.clone(),
            "value" => "0-1".to_string(),
            "pwm_us" => format!("{}-{} us", PWM_RANGE_US.0, PWM_RANGE_US.1),
            _ => COMMAND_KEYS.to_string(),
        };
        let mut commands = Vec::with_capacity(file.command.len());
        let mut last_t = f64::NEG_INFINITY;
        for (k, table) in file.command.into_iter().enumerate() {
            let n = k + 1;
            let c: RawCommand = toml::Value::Table(table).try_into().map_err(|e| {
                err(format!(
                    "command {n}: {}",
                    serde_message(&e, COMMAND_KEYS, allowed)
                ))
            })?;
            let t_s = c.t_s.ok_or_else(|| {
                err(format!(
                    "command {n}: t_s missing or not a number (seconds after the first frame from the vehicle, ≥ 0)"
                ))
            })?;
            if !(t_s.is_finite() && t_s >= 0.0) {
                return Err(err(format!(
                    "command {n}: t_s = {t_s}: must be a finite number ≥ 0 [s]"
                )));
            }
            if t_s < last_t {
                return Err(err(format!(
                    "command {n}: t_s = {t_s} comes before the previous command's {last_t}: commands must be in time order"
                )));
            }
            last_t = t_s;
            let (servo, name) = match c.output {
                Some(OutputRef::Name(s)) => {
                    let servo = model
                        .map
                        .outputs
                        .iter()
                        .find(|(_, o)| o.name() == s)
                        .map(|(n, _)| *n)
                        .ok_or_else(|| {
                            err(format!(
                                "command {n}: output = \"{s}\": not an output of the {} topology (allowed: {outputs})",
                                model.topology.name(),
                            ))
                        })?;
                    (servo, s)
                }
                Some(OutputRef::Servo(i)) if (SERVO_RANGE.0..=SERVO_RANGE.1).contains(&i) => {
                    let servo = i as u32;
                    let name = model
                        .map
                        .output(servo)
                        .map(|o| o.name().to_string())
                        .unwrap_or_else(|| format!("servo{servo}"));
                    (servo, name)
                }
                Some(OutputRef::Servo(i)) => {
                    return Err(err(format!(
                        "command {n}: output = {i}: not an output (allowed: {outputs})"
                    )));
                }
                None => {
                    return Err(err(format!(
                        "command {n}: output missing (allowed: {outputs})"
                    )));
                }
            };
            let pwm_us = match (c.value, c.pwm_us) {
                (Some(v), None) => {
                    if !(0.0..=1.0).contains(&v) {
                        return Err(err(format!(
                            "command {n}: value = {v}: outside the output's range (allowed: 0-1, i.e. 1100-1900 us; selector 1 = fore, 0 = aft)"
                        )));
                    }
                    pwm(v).round()
                }
                (None, Some(p)) => {
                    if !(PWM_RANGE_US.0..=PWM_RANGE_US.1).contains(&p) {
                        return Err(err(format!(
                            "command {n}: pwm_us = {p}: outside {}-{} us",
                            PWM_RANGE_US.0, PWM_RANGE_US.1
                        )));
                    }
                    p.round()
                }
                (Some(_), Some(_)) => {
                    return Err(err(format!(
                        "command {n}: both value and pwm_us given (allowed: one of them)"
                    )));
                }
                (None, None) => {
                    return Err(err(format!(
                        "command {n}: neither value (0-1) nor pwm_us given (allowed: one of them)"
                    )));
                }
            };
            commands.push(PlannedCommand {
                t_s,
                servo,
                pwm_us,
                name,
            });
        }
        Ok(Self { commands })
    }

    /// Read and validate a plan file.
    pub fn from_file(path: &std::path::Path, model: &LinkModel) -> Result<Self, PlanError> {
        Self::read(path, model).map(|(p, _)| p)
    }

    /// Read and validate a plan file: the plan and the file's text (for a log's metadata).
    pub fn read(path: &std::path::Path, model: &LinkModel) -> Result<(Self, String), PlanError> {
        let text = std::fs::read_to_string(path).map_err(|e| PlanError {
            path: path.display().to_string(),
            message: format!("cannot read it: {e}"),
        })?;
        let plan = Self::parse(&text, &path.display().to_string(), model)?;
        Ok((plan, text))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vbs_model::params::Params;

    fn model() -> LinkModel {
        LinkModel::from_params(&Params::demo_platform().unwrap(), None)
    }

    const PLAN: &str = r#"
[[command]]
t_s = 0.5
output = "selector"
value = 1
[[command]]
t_s = 1
output = "pump"
value = 0.75
[[command]]
t_s = 1
output = 13
pwm_us = 1234.4
"#;

    #[test]
    fn parses_names_numbers_values_and_pulse_widths() {
        let p = Plan::parse(PLAN, "p.toml", &model()).unwrap();
        let c = &p.commands;
        assert_eq!(
            (c[0].servo, c[0].pwm_us, c[0].name.as_str()),
            (10, 1900.0, "selector")
        );
        assert_eq!((c[1].servo, c[1].pwm_us), (9, 1700.0));
        assert_eq!(
            (c[2].servo, c[2].pwm_us, c[2].name.as_str()),
            (13, 1234.0, "servo13")
        );
    }

    #[test]
    fn bad_plans_name_the_command_the_value_and_what_is_allowed() {
        let m = model();
        let cases = [
            (
                "[[command]]\nt_s = 1\noutput = \"pump_fore\"\nvalue = 1",
                "pump_fore",
            ),
            (
                "[[command]]\nt_s = 1\noutput = 3\nvalue = 1",
                "servo number 9-16",
            ),
            (
                "[[command]]\nt_s = 1\noutput = \"pump\"\nvalue = 1.5",
                "allowed: 0-1",
            ),
            (
                "[[command]]\nt_s = 1\noutput = \"pump\"\npwm_us = 3000",
                "800-2200",
            ),
            ("[[command]]\nt_s = 1\noutput = \"pump\"", "neither value"),
            (
                "[[command]]\nt_s = 1\noutput = \"pump\"\nvalue = 1\npwm_us = 1500",
                "both",
            ),
            ("[[command]]\nt_s = -1\noutput = \"pump\"\nvalue = 1", "≥ 0"),
            (
                "[[command]]\nt_s = 2\noutput = \"pump\"\nvalue = 1\n[[command]]\nt_s = 1\noutput = \"pump\"\nvalue = 0",
                "time order",
            ),
            (
                "[[command]]\nt_s = 1\noutput = \"pump\"\nvalue = 1\ncolour = 2",
                "unknown key `colour`",
            ),
            ("[[cmd]]\nt_s = 1", "unknown key `cmd`"),
            ("[[command]\n", "not valid TOML"),
        ];
        for (text, want) in cases {
            let e = Plan::parse(text, "p.toml", &m).unwrap_err().to_string();
            assert!(e.contains(want), "{text:?}: {e}");
            assert!(e.starts_with("--script p.toml: "), "{e}");
        }
    }

    #[test]
    fn wrong_types_found_by_serde_still_name_the_command_the_key_and_what_is_allowed() {
        let m = model();
        let cases = [
            (
                "[[command]]\nt_s = \"soon\"\noutput = \"pump\"\nvalue = 1",
                &[
                    "command 1: t_s:",
                    "string \"soon\"",
                    "seconds after the first frame",
                ][..],
            ),
            (
                "[[command]]\nt_s = 1\noutput = \"pump\"\nvalue = 1\n[[command]]\nt_s = 2\noutput = \"pump\"\nvalue = \"half\"",
                &["command 2: value:", "string \"half\"", "allowed: 0-1"],
            ),
            (
                "[[command]]\nt_s = 1\noutput = 9.5\nvalue = 1",
                &[
                    "command 1: output:",
                    "neither a name nor a whole number",
                    "vent_aft, or a servo number 9-16",
                ],
            ),
            (
                "[[command]]\nt_s = 1\noutput = \"pump\"\npwm_us = true",
                &["command 1: pwm_us:", "boolean", "800-2200 us"],
            ),
            (
                "[[command]]\nt_s = 1\nvalu = 1",
                &["command 1: unknown key `valu` (allowed: t_s, output, value, pwm_us)"],
            ),
            (
                "command = 3",
                &["`command` must be an array of tables, [[command]]"],
            ),
            (
                "[plan]\nx = 1",
                &["unknown key `plan` (allowed at the top level: [[command]] tables)"],
            ),
        ];
        for (text, want) in cases {
            let e = Plan::parse(text, "p.toml", &m).unwrap_err().to_string();
            assert!(e.starts_with("--script p.toml: "), "{e}");
            for w in want {
                assert!(e.contains(w), "{text:?}: {e} lacks {w:?}");
            }
        }
        assert_eq!(Plan::parse("", "p", &m).unwrap().commands, vec![]);
    }

    #[test]
    fn resends_every_half_second_five_times_then_gives_up() {
        let p = Plan::parse(
            "[[command]]\nt_s = 1\noutput = \"pump\"\nvalue = 1",
            "p",
            &model(),
        )
        .unwrap();
        let mut r = PlanRunner::new(p);
        let mut ev = Vec::new();
        let mut t = 0.0;
        while t < 10.0 {
            r.poll(t, &mut ev);
            t += 0.01;
        }
        let sends: Vec<_> = ev
            .iter()
            .filter(|e| matches!(e, PlanEvent::Send { .. }))
            .collect();
        assert_eq!(sends.len(), MAX_COPIES as usize);
        assert_eq!(ev.last(), Some(&PlanEvent::GaveUp { index: 0 }));
        assert_eq!(r.failures().len(), 1);
        assert!(r.failures()[0].contains("never acked"));
    }

    #[test]
    fn acks_match_by_servo_then_in_order() {
        let p = Plan::parse(PLAN, "p", &model()).unwrap();
        let mut r = PlanRunner::new(p);
        let mut ev = Vec::new();
        r.poll(1.0, &mut ev);
        assert_eq!(ev.len(), 3);
        assert_eq!(r.on_ack(0, 13), Some(PlanEvent::Acked { index: 2 }));
        assert_eq!(r.on_ack(0, 0), Some(PlanEvent::Acked { index: 0 }));
        assert_eq!(
            r.on_ack(4, 0),
            Some(PlanEvent::Refused {
                index: 1,
                result: 4
            })
        );
        assert_eq!(r.on_ack(0, 0), None);
        assert!(r.done());
        assert_eq!(r.failures().len(), 1);
    }
}
