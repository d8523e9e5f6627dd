//! The virtual prototype as a ground station sees it: MAVProxy (the venv's, pinned in
//! tests/requirements.txt), headless on the pty of `vbs-bridge sim-vehicle`, fetches the
//! parameters (its MAVFTP attempt answered with a NAK, so it falls back to the parameter
//! protocol at once), sets servo 9 and is acked, and shows no battery fault
//! (tests/bridge/mavproxy_gcs.py drives it and reads its telemetry log).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use vbs_bridge::sim_vehicle::ParamTable;
use vbs_bridge::sim_vehicle::params::{BATTERY_CAPACITY_MAH, SERVO_FUNCTIONS};
use vbs_model::params::Params;

struct Guard(Child);

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

#[test]
fn mavproxy_lists_the_parameters_gets_its_servo_command_acked_and_sees_no_battery_fault() {
    let dir = tempdir("mavproxy");
    let mut sim = Guard(
        Command::new(bridge())
            .args(["sim-vehicle", "--pty", "--quiet"])
            .stdout(Stdio::piped())
            .spawn()
            .unwrap(),
    );
    let mut line = String::new();
    BufReader::new(sim.0.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let pty = line.trim().to_string();
    let o = Command::new(python())
        .arg(repo().join("tests/bridge/mavproxy_gcs.py"))
        .arg(&pty)
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "mavproxy_gcs.py: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    let lines: Vec<&str> = j["lines"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_str().unwrap())
        .collect();
    // Every parameter of the table, by the parameter protocol (MAVFTP refused).
    let demo = Params::demo_platform().unwrap();
    let table = ParamTable::new(&demo, &SERVO_FUNCTIONS, BATTERY_CAPACITY_MAH);
    assert_eq!(
        j["received"].as_u64(),
        Some(table.params.len() as u64),
        "{lines:?}"
    );
    assert_eq!(j["received_ftp"], false);
    let params = &j["params"];
    for q in &table.params {
        let got = params[&q.name]
            .as_f64()
            .unwrap_or_else(|| panic!("{} not listed", q.name));
        // The f32 a PARAM_VALUE carries (through Python's JSON and back).
        assert!(
            got as f32 == q.value,
            "{} = {got}, the vehicle's {}",
            q.name,
            q.value
        );
    }
    assert_eq!(
        j["saved"].as_array().unwrap().len(),
        table.params.len(),
        "MAVProxy saved them all"
    );
    assert!((params["ACT_NOZZLE_EFF"].as_f64().unwrap() - 0.1).abs() < 1e-7);
    assert_eq!(params["C_ENCLOSURE_B"], 10.5);
    // MAVFTP: each request NAKed within 0.5 s, the parameter list asked for within 3 s.
    let t = &j["tlog"];
    let n = t["ftp_requests"].as_u64().unwrap();
    assert!(n >= 1, "MAVProxy tries MAVFTP first: {t}");
    assert_eq!(t["ftp_naks"].as_u64(), Some(n), "{t}");
    let nak = t["first_nak_s"].as_f64().unwrap() - t["first_ftp_s"].as_f64().unwrap();
    assert!(nak < 0.5, "{t}");
    let list = t["param_request_list_s"].as_f64().unwrap() - t["first_nak_s"].as_f64().unwrap();
    assert!((0.0..3.0).contains(&list), "fell back after {list} s: {t}");
    // `servo set 9 1500`: acked, and the vehicle's outputs say so.
    assert_eq!(j["servo_ack"], "ACCEPTED", "{lines:?}");
    assert_eq!(t["servo9_after_ack"], 1500);
    // No battery fault: none in the messages, none announced.
    assert!(t["battery_status"].as_u64().unwrap() > 10, "{t}");
    assert_eq!(t["battery_faults"], 0, "{t}");
    for l in &lines {
        let l = l.to_ascii_lowercase();
        assert!(
            !((l.contains("batt") || l.contains("cell"))
                && ["warn", "fault", "low", "critical"]
                    .iter()
                    .any(|w| l.contains(w))),
            "MAVProxy says: {l}"
        );
        assert!(!l.contains("fence breach"), "MAVProxy says: {l}");
    }
}
