//! Logs made from the model itself, in memory, in the schema of the pool recordings: the
//! shipped identification maneuver run by a "true" vehicle, sampled, with seeded noise.
//! Shared by the tests and the bench.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use vbs_model::maneuver::{Inputs, Plan, Q, THETA, Vehicle, Z, run};
use vbs_model::ode::Options;
use vbs_model::params::{Params, Tank};
use vbs_model::scenario::Scenario;
use vbs_telemetry::{Log, Record};

/// The shipped identification maneuver (data/identification_scenario.toml, the same as the
/// bridge plan data/identification_plan.toml) run by the vehicle of `truth`: from floating at
/// rest at the surface with both tanks at its `actuator.initial_fill`.
pub fn plan(truth: &Params) -> Plan {
    let text = include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/identification_scenario.toml"
    ));
    Scenario::parse(text, "identification_scenario.toml", truth)
        .unwrap()
        .plan
}

struct Noise {
    state: u64,
}
impl Noise {
    fn gauss(&mut self) -> f64 {
        let mut u = || {
            self.state ^= self.state << 13;
            self.state ^= self.state >> 7;
            self.state ^= self.state << 17;
            ((self.state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (a, b) = (u(), u());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

/// The log the recorder would write of a run of `truth` at `rate` Hz, with white noise of
/// `sigma` [m, rad, A] (seeded).
pub fn log_of(truth: &Params, plan: &Plan, rate: f64, sigma: [f64; 3], seed: u64) -> Log {
    let v = Vehicle::from_params(truth).unwrap();
    let r = run(v, plan, Options::with_rtol(1e-10), Some(1.0 / rate), |_| {}).unwrap();
    let mut noise = Noise {
        state: seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1,
    };
    let epoch = 1_700_000_000_000_000_000u64;
    let mut log = Log::default();
    let rec = |topic: &str, t: f64, json: serde_json::Value| Record {
        topic: topic.into(),
        log_time: epoch + (t * 1e9).round() as u64,
        publish_time: epoch + (t * 1e9).round() as u64,
        json: Some(json),
        data: Vec::new(),
    };
    let actuators = |u: &Inputs| {
        let (vf, va) = if u.selector == Tank::Fore {
            (u.voltage[0], 0.0)
        } else {
            (0.0, u.voltage[0])
        };
        serde_json::json!({"voltage_fore_v": vf, "voltage_aft_v": va, "vent_ratio_fore": u.vent_ratio[0], "vent_ratio_aft": u.vent_ratio[1]})
    };
    // The echo of the inputs carries the vehicle's time (SERVO_OUTPUT_RAW's time_usec).
    let echo = |t: f64, u: &Inputs| {
        let mut r = rec("/vbs/actuators", t, actuators(u));
        r.publish_time = (t * 1e9).round() as u64;
        r
    };
    let mut changes = plan.changes.iter().peekable();
    for s in &r.samples {
        // An input change between samples is echoed at its own time; one at a sample's
        // instant after that sample (which still shows the inputs before it).
        while let Some(c) = changes.next_if(|c| c.t < s.t) {
            log.records.push(echo(c.t, &c.inputs));
        }
        let ms = (s.t * 1e3).round() as u64;
        let mut depth = rec(
            "/vbs/depth",
            s.t,
            serde_json::json!({"time_boot_ms": ms, "pressure_pa": 0.0, "depth_m": s.y[Z].max(0.0) + sigma[0] * noise.gauss()}),
        );
        depth.publish_time = ms * 1_000_000;
        log.records.push(depth);
        let mut att = rec(
            "/vbs/attitude",
            s.t,
            serde_json::json!({"time_boot_ms": ms, "roll_rad": 0.0, "pitch_rad": s.y[THETA] + sigma[1] * noise.gauss(), "yaw_rad": 0.0, "pitch_rate_rad_s": s.y[Q]}),
        );
        att.publish_time = ms * 1_000_000;
        log.records.push(att);
        let i = s.out.current[0] + s.out.current[1] + sigma[2] * noise.gauss();
        log.records.push(rec(
            "/vbs/pump",
            s.t,
            serde_json::json!({"current_a": i, "voltage_v": 11.1}),
        ));
        log.records.push(echo(s.t, &s.inputs));
        while let Some(c) = changes.next_if(|c| c.t == s.t) {
            log.records.push(echo(c.t, &c.inputs));
        }
    }
    log
}

/// The "pool vehicle" the virtual prototype runs (data/virtual_pool_vehicle.sets): the demo
/// platform's keys and the values that replace the file's.
pub fn truth_sets() -> Vec<(String, f64)> {
    include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/virtual_pool_vehicle.sets"
    ))
    .lines()
    .map(str::trim)
    .filter(|l| !l.is_empty() && !l.starts_with('#'))
    .map(|l| {
        let (k, v) = l.split_once('=').unwrap();
        (k.trim().to_string(), v.trim().parse().unwrap())
    })
    .collect()
}

/// The demo platform with the pool vehicle's values.
pub fn truth() -> Params {
    let mut p = Params::demo_platform().unwrap();
    for (k, v) in truth_sets() {
        p.set(&k, v).unwrap();
    }
    p.validate().unwrap();
    p
}

pub fn neutral_fill(p: &Params) -> f64 {
    let v = Vehicle::from_params(p).unwrap();
    v.body.neutral_water_volume() / (2.0 * v.act.tank_volume)
}
