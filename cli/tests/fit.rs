//! `vbs fit` as users call it (docs/interfaces.md §3.6): a log written by `vbs simulate` of a "true"
//! vehicle off the params file, fitted back to 0.1 %; the JSON contract; the default params
//! named by the log; bad logs refused with exit 2 naming the topic and time; a log cut short
//! fitted with a warning.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use serde_json::{Value, json};
use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use vbs_model::maneuver::Vehicle;
use vbs_model::params::Params;
use vbs_telemetry::{FileMetadata, LogWriter, Topic};

fn vbs(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vbs"))
        .args(args)
        .output()
        .expect("vbs runs")
}

/// Run `vbs ARGS`, which must succeed, and read its stdout as JSON.
fn ok_json(args: &[&str]) -> Value {
    let o = vbs(args);
    assert!(
        o.status.success(),
        "vbs {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

fn repo(rel: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(rel)
        .display()
        .to_string()
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vbs-fit-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The "pool vehicle" the virtual prototype runs: data/virtual_pool_vehicle.sets, the demo
/// platform's keys and the values that replace the file's (5 to 20 % off).
fn truth_sets() -> Vec<(String, f64)> {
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

/// The pool vehicle: the demo platform with the truth's values.
fn truth() -> Params {
    let mut truth = Params::demo_platform().unwrap();
    for (k, v) in truth_sets() {
        truth.set(&k, v).unwrap();
    }
    truth
}

/// `vbs simulate` of the truth through the shipped identification scenario, from floating at
/// rest at the surface with the params' initial fill, logged at 20 Hz.
fn simulated_log(dir: &Path) -> PathBuf {
    let out = dir.join("run.mcap");
    let mut args: Vec<String> = [
        "simulate",
        "--params",
        &repo("data/demo_platform.toml"),
        "--scenario",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    args.push(repo("data/identification_scenario.toml"));
    for (k, v) in truth_sets() {
        args.extend(["--set".to_string(), format!("{k}={v}")]);
    }
    args.extend(
        [
            "--out",
            out.to_str().unwrap(),
            "--output-interval",
            "0.05",
            "--quiet",
        ]
        .map(String::from),
    );
    let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let o = vbs(&a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

#[test]
fn a_simulated_log_gives_the_true_parameters_back_to_0_1_percent_in_the_interface_json() {
    let dir = tmpdir("recover");
    let log = simulated_log(&dir);
    let plot = dir.join("fit.png");
    let v = ok_json(&[
        "fit",
        log.to_str().unwrap(),
        "--params",
        &repo("data/demo_platform.toml"),
        "--plot",
        plot.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(v["converged"], true, "{v}");
    assert!(v["iterations"].as_u64().unwrap() > 0);
    assert_eq!(v["warnings"], json!([]), "{v}");
    let params = v["parameters"].as_object().unwrap();
    assert_eq!(
        params.len(),
        truth_sets().len(),
        "the default free set: {v}"
    );
    for (k, t) in truth_sets() {
        let e = &params[&k];
        let value = e["value"].as_f64().unwrap();
        assert!(((value - t) / t).abs() < 1e-3, "{k}: {value} (true {t})");
        let file = Params::demo_platform().unwrap().get(&k).unwrap();
        assert_eq!(
            e["initial"].as_f64().unwrap(),
            file,
            "{k}: initial is the file's"
        );
        let se = e["std_error"].as_f64().unwrap();
        let ci = e["ci95"].as_array().unwrap();
        let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
        assert!(se > 0.0 && lo < value && value < hi, "{k}: {e}");
        assert!(
            ((hi - lo) / 2.0 - 1.96 * se).abs() <= 1e-9 * value.abs().max(se),
            "{k}: {e}"
        );
    }
    for (signal, limit) in [("depth_m", 1e-4), ("pitch_rad", 1e-4), ("current_a", 1e-3)] {
        let r = v["rmse"][signal].as_f64().unwrap();
        assert!((0.0..limit).contains(&r), "rmse {signal} = {r}");
    }
    // The correlation matrix: the parameters' names, symmetric, unit diagonal.
    let names: Vec<&str> = v["correlation"]["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert_eq!(names.len(), truth_sets().len());
    let m = v["correlation"]["matrix"].as_array().unwrap();
    for (a, row) in m.iter().enumerate() {
        for (b, c) in row.as_array().unwrap().iter().enumerate() {
            let c = c.as_f64().unwrap();
            let t = m[b][a].as_f64().unwrap();
            assert!(
                (c - t).abs() < 1e-9 && c.abs() <= 1.0 + 1e-9,
                "{a},{b}: {c} {t}"
            );
            if a == b {
                assert!((c - 1.0).abs() < 1e-9);
            }
        }
    }
    assert_eq!(v["residual_plot"], plot.display().to_string());
    let png = std::fs::read(&plot).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // The log starts floating: the start is the fitted set's floating pose, the truth's.
    assert_eq!(v["start_floating"], true, "{v}");
    let pose = Vehicle::from_params(&truth())
        .unwrap()
        .floating_start([0.4, 0.4])
        .unwrap();
    assert!(
        (v["start"]["start.depth_m"]["value"].as_f64().unwrap() - pose.depth).abs() < 1e-6,
        "{v}"
    );
}

#[test]
fn without_params_the_log_names_them_and_the_free_keys_can_be_chosen() {
    let dir = tmpdir("defaults");
    let log = simulated_log(&dir);
    // The log's metadata carries the set as used (the demo platform's file with the truth's
    // --sets): it is used, and said so; with one parameter free the rest are already right,
    // so the model explains the log and the one comes back exactly.
    let v = ok_json(&[
        "fit",
        log.to_str().unwrap(),
        "--free",
        "actuator.nozzle_efficiency",
        "--no-plot",
        "--json",
        "--quiet",
    ]);
    assert!(
        v["params"].as_str().unwrap().contains("demo_platform"),
        "{}",
        v["params"]
    );
    assert_eq!(v["from_log_metadata"][0], "params", "{v}");
    assert_eq!(v["residual_plot"], Value::Null);
    let keys: Vec<&String> = v["parameters"].as_object().unwrap().keys().collect();
    assert_eq!(keys, ["actuator.nozzle_efficiency"]);
    assert_eq!(v["explains_log"], true, "{v}");
    let eta = v["parameters"]["actuator.nozzle_efficiency"]["value"]
        .as_f64()
        .unwrap();
    assert!((eta - 0.12).abs() < 1e-6, "{eta}");
    // The file's set instead (--params), one parameter free, the rest at the file's values: a
    // misfit, said so (the model does not explain the log: exit 1, the JSON all the same),
    // not a confident number passed off as good.
    let o = vbs(&[
        "fit",
        log.to_str().unwrap(),
        "--params",
        &repo("data/demo_platform.toml"),
        "--free",
        "actuator.nozzle_efficiency",
        "--no-plot",
        "--json",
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
    let warned = v["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("times the noise"));
    assert!(warned, "{}", v["warnings"]);
}

/// A minimal log: depth, attitude, pump and actuator echo at 10 Hz for `n` samples, with
/// `tweak` applied to each message (topic, sample index, JSON) before it is written.
fn synthetic_log(
    path: &Path,
    n: usize,
    skip: Option<Topic>,
    tweak: impl Fn(Topic, usize, &mut Value, &mut f64),
) {
    let meta = FileMetadata {
        version: "test".into(),
        port: "test".into(),
        baud: "0".into(),
        output_map: "{}".into(),
        params: "built-in demo platform (data/demo_platform.toml)".into(),
        ..FileMetadata::default()
    };
    let mut w = LogWriter::new(Cursor::new(Vec::new()), &meta).unwrap();
    let epoch = 1_700_000_000_000_000_000u64;
    for k in 0..n {
        for topic in [Topic::Depth, Topic::Attitude, Topic::Pump, Topic::Actuators] {
            if Some(topic) == skip {
                continue;
            }
            let mut t = k as f64 * 0.1;
            let ms = (t * 1e3).round() as u64;
            let mut m = match topic {
                Topic::Depth => {
                    json!({"time_boot_ms": ms, "pressure_pa": 111_000.0, "depth_m": 1.0})
                }
                Topic::Attitude => {
                    json!({"time_boot_ms": ms, "roll_rad": 0.0, "pitch_rad": 0.0, "yaw_rad": 0.0, "pitch_rate_rad_s": 0.0})
                }
                Topic::Pump => json!({"current_a": 0.0, "voltage_v": 11.1}),
                _ => {
                    json!({"voltage_fore_v": if k > 5 { 11.1 } else { 0.0 }, "voltage_aft_v": 0.0, "vent_ratio_fore": 0.0, "vent_ratio_aft": 0.0})
                }
            };
            tweak(topic, k, &mut m, &mut t);
            if let Some(ms) = m.get_mut("time_boot_ms") {
                *ms = json!((t * 1e3).round() as u64);
            }
            let lt = epoch + (t * 1e9) as u64;
            let pt = if topic == Topic::Pump {
                lt
            } else {
                (t * 1e9) as u64
            };
            w.write(topic, lt, pt, &m).unwrap();
        }
    }
    std::fs::write(path, w.finish().unwrap().into_inner()).unwrap();
}

fn refused(log: &Path, extra: &[&str], needles: &[&str]) {
    let mut args = vec!["fit", log.to_str().unwrap(), "--json", "--quiet"];
    args.extend_from_slice(extra);
    let o = vbs(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(o.stdout.is_empty(), "nothing on stdout when refusing");
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr lacks {n:?}: {err}");
    }
}

#[test]
fn bad_logs_are_refused_with_exit_2_naming_the_topic_and_time() {
    let dir = tmpdir("bad");
    let p = |name: &str| dir.join(name);
    synthetic_log(&p("no_pump.mcap"), 30, Some(Topic::Pump), |_, _, _, _| {});
    refused(&p("no_pump.mcap"), &[], &["/vbs/pump", "missing"]);
    synthetic_log(&p("nan.mcap"), 30, None, |topic, k, m, _| {
        if topic == Topic::Depth && k == 12 {
            m["depth_m"] = Value::Null; // NaN in the JSON the recorder writes
        }
    });
    refused(
        &p("nan.mcap"),
        &[],
        &["/vbs/depth", "t = 1.200 s", "depth_m"],
    );
    synthetic_log(&p("backwards.mcap"), 30, None, |topic, k, _, t| {
        if topic == Topic::Attitude && k == 20 {
            *t = 1.5;
        }
    });
    refused(
        &p("backwards.mcap"),
        &[],
        &["/vbs/attitude", "backwards", "t = 1.500 s"],
    );
    synthetic_log(&p("gap.mcap"), 30, None, |_, k, _, t| {
        if k >= 15 {
            *t += 2.0;
        }
    });
    refused(
        &p("gap.mcap"),
        &[],
        &["/vbs/depth", "gap of 2.100 s", "t = 1.400 s"],
    );
    std::fs::write(p("junk.mcap"), b"this is not an MCAP file at all").unwrap();
    refused(&p("junk.mcap"), &[], &["junk.mcap", "MCAP"]);
    refused(&p("missing.mcap"), &[], &["missing.mcap", "cannot read"]);
    // Bad options, on a good log.
    synthetic_log(&p("ok.mcap"), 30, None, |_, _, _, _| {});
    refused(
        &p("ok.mcap"),
        &["--free", "actuator.no_such_key"],
        &["actuator.no_such_key"],
    );
    refused(
        &p("ok.mcap"),
        &["--initial-fill", "1.5"],
        &["--initial-fill 1.5", "[0, 1)"],
    );
    refused(
        &p("ok.mcap"),
        &["--sigma-depth", "-1"],
        &["--sigma-depth", "positive"],
    );
}

#[test]
fn a_log_cut_short_is_fitted_on_what_it_holds_with_a_warning() {
    let dir = tmpdir("cut");
    let log = simulated_log(&dir);
    let bytes = std::fs::read(&log).unwrap();
    // A recording killed at 70 %: no summary, no footer, the last chunk cut.
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 7 / 10]).unwrap();
    let o = vbs(&[
        "fit",
        cut.to_str().unwrap(),
        "--params",
        &repo("data/demo_platform.toml"),
        "--free",
        "vehicle.enclosure.buoyancy,actuator.pump_displacement",
        "--no-plot",
        "--json",
        "--quiet",
    ]);
    let v: Value = serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|_| panic!("{}", String::from_utf8_lossy(&o.stderr)));
    assert!(
        v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("cut short")),
        "{v}"
    );
    let n = v["samples"]["depth"].as_u64().unwrap();
    assert!((600..1150).contains(&n), "a part of the 1201 samples: {n}");
}

/// A run whose vehicle cuts its own pump at the stall (the notional vehicle's `pitch`
/// scenario, pump per tank): the log echoes the cut at its instant, so the model of the same
/// parameters follows the log exactly and the fit stays where it started.
#[test]
fn a_stall_cut_is_in_the_log_at_its_instant() {
    let dir = tmpdir("cut-at-stall");
    let log = dir.join("pitch.mcap");
    let run = ok_json(&[
        "simulate",
        "--scenario",
        "pitch",
        "--out",
        log.to_str().unwrap(),
        "--output-interval",
        "0.05",
        "--json",
        "--quiet",
    ]);
    assert!(
        run["events"]
            .as_array()
            .unwrap()
            .iter()
            .any(|e| e["kind"] == "voltage_cut"),
        "{run}"
    );
    let v = ok_json(&[
        "fit",
        log.to_str().unwrap(),
        "--free",
        "actuator.nozzle_efficiency",
        "--no-plot",
        "--json",
        "--quiet",
    ]);
    assert!(
        v["params"].as_str().unwrap().contains("notional"),
        "{}",
        v["params"]
    );
    let eta = v["parameters"]["actuator.nozzle_efficiency"]["value"]
        .as_f64()
        .unwrap();
    assert!((eta - 0.9).abs() < 1e-6, "{eta}");
    assert!(
        v["rmse"]["current_a"].as_f64().unwrap() < 1e-6,
        "{}",
        v["rmse"]
    );
}
