//! Logs that say how they were made, and a fit that never calls a wrong answer a success
//! (issue "a new user's first hour"): `vbs simulate --out x.mcap` writes the parameters as
//! used, the scenario and the initial state into the log's metadata; `vbs fit` of that log with
//! no other flag takes them and gets the parameters back exactly; a log whose vehicle is not the
//! one its metadata names is exit 1 naming the signal the model does not explain; a closed
//! stdout is a quiet exit.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use vbs_telemetry::{FileMetadata, LogWriter, Topic, read_log};

fn vbs(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vbs"))
        .args(args)
        .output()
        .expect("vbs runs")
}

fn repo(rel: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(rel)
        .display()
        .to_string()
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vbs-selfdesc-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The identification scenario of the demo platform with `sets`, as `vbs simulate` logs it.
fn simulate(dir: &Path, name: &str, sets: &[&str]) -> PathBuf {
    let out = dir.join(name);
    let mut args = vec![
        "simulate".to_string(),
        "--params".into(),
        repo("data/demo_platform.toml"),
        "--scenario".into(),
        repo("data/identification_scenario.toml"),
        "--output-interval".into(),
        "0.05".into(),
        "--quiet".into(),
        "--out".into(),
        out.display().to_string(),
    ];
    for s in sets {
        args.extend(["--set".to_string(), s.to_string()]);
    }
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = vbs(&a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

/// The issue's own case: a log made with `--set actuator.initial_fill=0.804`, fitted with no
/// other flag: the fit takes the set as used and the fills from the metadata, and the six
/// default parameters come back to 1e-6 (it starts at them; the point is that it is not led
/// astray by the file's 0.4).
#[test]
fn a_simulated_log_fitted_with_no_flag_gives_back_what_made_it() {
    let dir = tmpdir("exact");
    let log = simulate(&dir, "ident.mcap", &["actuator.initial_fill=0.804"]);
    let meta = &read_log(&std::fs::read(&log).unwrap()).unwrap().metadata["vbs"];
    assert!(
        meta["params_toml"].contains("initial_fill = [0.804,"),
        "{meta:?}"
    );
    assert!(meta["scenario_toml"].contains("initial_depth = \"float\""));
    assert!(meta["initial_state"].contains("\"floating\":true"));
    let o = vbs(&["fit", log.to_str().unwrap(), "--json", "--no-plot"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["explains_log"], true, "{v}");
    assert_eq!(v["converged"], true, "{v}");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("from the log's metadata"),
        "said so: {stderr}"
    );
    let from: Vec<&str> = v["from_log_metadata"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    assert_eq!(from, ["params", "initial_fill", "start"]);
    for (k, e) in v["parameters"].as_object().unwrap() {
        let (value, initial) = (e["value"].as_f64().unwrap(), e["initial"].as_f64().unwrap());
        assert!(
            ((value - initial) / initial).abs() < 1e-6,
            "{k}: {value} vs {initial}"
        );
    }
}

/// A log of one vehicle carrying the metadata of another (here the pool vehicle's run, with
/// the file's vehicle in its metadata) and only the nozzle free: the model cannot explain it,
/// and the fit says so with exit 1, naming the signal and by how much; the JSON is printed all
/// the same, with `explains_log` false.
#[test]
fn a_log_of_another_vehicle_than_its_metadata_says_is_exit_1_naming_the_signal() {
    let dir = tmpdir("mismatch");
    let truth = simulate(
        &dir,
        "truth.mcap",
        &[
            "vehicle.enclosure.buoyancy=10.45",
            "actuator.pump_displacement=1.1e-7",
        ],
    );
    let file = simulate(&dir, "file.mcap", &[]);
    let records = read_log(&std::fs::read(&truth).unwrap()).unwrap();
    let claimed = read_log(&std::fs::read(&file).unwrap()).unwrap();
    let meta = FileMetadata::from_record(&claimed.metadata["vbs"]);
    let mixed = dir.join("mixed.mcap");
    let mut w = LogWriter::new(std::fs::File::create(&mixed).unwrap(), &meta).unwrap();
    for r in &records.records {
        let topic = Topic::from_name(&r.topic).unwrap();
        w.write_json_bytes(topic, r.log_time, r.publish_time, &r.data)
            .unwrap();
    }
    w.finish().unwrap();
    let o = vbs(&[
        "fit",
        mixed.to_str().unwrap(),
        "--free",
        "actuator.nozzle_efficiency",
        "--json",
        "--no-plot",
        "--quiet",
    ]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["explains_log"], false, "{v}");
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("does not explain the log") && stderr.contains("times the noise"),
        "{stderr}"
    );
    assert!(
        ["depth:", "pitch:", "pump current:"]
            .iter()
            .any(|s| stderr.contains(s)),
        "names the signal: {stderr}"
    );
}

/// `vbs params | head -1`: the reader closes the pipe; vbs exits quietly, 0, no panic.
#[test]
fn a_closed_stdout_is_a_quiet_exit() {
    for args in [
        vec!["params"],
        vec!["analyze", "efficiency", "--json"],
        vec!["params", "--json"],
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_vbs"))
            .args(&args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Close our end at once, before vbs (still starting) has written anything: every
        // write it makes meets a closed pipe, as `| head -1` gives once head has its line.
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(0), "vbs {args:?}: {stderr}");
        assert!(!stderr.contains("panicked"), "vbs {args:?}: {stderr}");
    }
}
