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

/// The virtual prototype's sensor noise (`vbs-bridge sim-vehicle`: depth 2 mm, attitude 0.1°,
/// current 10 mA sent in 10 mA steps) added to a `vbs simulate` log, seeded; the rest of the
/// log (its metadata, its inputs, every time) as it was.
fn add_noise(log: &Path, out: &Path, seed: u64) {
    let bytes = std::fs::read(log).unwrap();
    let log = vbs_telemetry::read_log(&bytes).unwrap();
    let meta = FileMetadata::from_record(&log.metadata[vbs_telemetry::METADATA_NAME]);
    let mut state = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    let mut gauss = move || {
        let mut u = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (a, b) = (u(), u());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    };
    let mut w = LogWriter::new(Cursor::new(Vec::new()), &meta).unwrap();
    for r in &log.records {
        let (Some(topic), Some(json)) = (Topic::from_name(&r.topic), &r.json) else {
            continue;
        };
        let mut j = json.clone();
        let mut add = |field: &str, sigma: f64, step: Option<f64>| {
            let v = j[field].as_f64().unwrap() + sigma * gauss();
            j[field] = json!(step.map_or(v, |s| (v / s).round() * s));
        };
        match topic {
            Topic::Depth => add("depth_m", 0.002, None),
            Topic::Attitude => add("pitch_rad", 0.1f64.to_radians(), None),
            Topic::Pump => add("current_a", 0.01, Some(0.01)),
            _ => {}
        }
        w.write(topic, r.log_time, r.publish_time, &j).unwrap();
    }
    std::fs::write(out, w.finish().unwrap().into_inner()).unwrap();
}

/// `vbs fit LOG --json` from data/demo_platform.toml's values, no plot.
fn fit_from_the_file(log: &Path) -> Value {
    ok_json(&[
        "fit",
        log.to_str().unwrap(),
        "--params",
        &repo("data/demo_platform.toml"),
        "--no-plot",
        "--json",
        "--quiet",
    ])
}

/// The fit of one noisy log from the file's values: its JSON's fields and numbers as the
/// single-log fit gave them before fits of several logs (captured with `vbs fit` at 14e5d46,
/// serde_json's `float_roundtrip` on as every build has it since, on this log: the fields, the
/// values and intervals to 1e-9 relative, the iterations and starts exactly). One log is
/// fitted exactly as it was, and by the same path: the search's costlier starts (the growing
/// horizons) only come after the staged start that found this one. The simulations to 3 %:
/// the first start (far off, out of patience) wanders a path whose length hangs on the last
/// bit of every number it reads (without `float_roundtrip` in the binary, the log's JSON read
/// a bit off here and there gave 753 simulations and the correlations 1.6e-9 off).
#[test]
fn one_log_is_fitted_exactly_as_before_fits_of_several() {
    let dir = tmpdir("golden");
    let clean = simulated_log(&dir);
    let log = dir.join("noisy.mcap");
    add_noise(&clean, &log, 3);
    let v = fit_from_the_file(&log);
    let golden: Value = serde_json::from_str(GOLDEN).unwrap();
    let mut keys: Vec<&String> = v.as_object().unwrap().keys().collect();
    let mut want: Vec<&String> = golden.as_object().unwrap().keys().collect();
    keys.sort();
    want.sort();
    assert_eq!(keys, want, "the JSON's fields");
    same(&v, &golden, "");
}

/// `a` and `b` the same JSON: numbers to 1e-9 relative (exactly for integers, the simulations
/// to 3 %), the wall time and the params file's path aside.
fn same(a: &Value, b: &Value, at: &str) {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, vb) in y {
                if k == "wall_time_s" || k == "params" {
                    continue;
                }
                same(&x[k], vb, &format!("{at}.{k}"));
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}");
            for (k, (p, q)) in x.iter().zip(y).enumerate() {
                same(p, q, &format!("{at}[{k}]"));
            }
        }
        (Value::Number(p), Value::Number(q)) if at == ".simulations" => {
            let (p, q) = (p.as_f64().unwrap(), q.as_f64().unwrap());
            assert!((p - q).abs() <= 0.03 * q, "{at}: {p} (was {q})");
        }
        (Value::Number(p), Value::Number(q)) if q.is_u64() => assert_eq!(p, q, "{at}"),
        (Value::Number(p), Value::Number(q)) => {
            let (p, q) = (p.as_f64().unwrap(), q.as_f64().unwrap());
            assert!(
                (p - q).abs() <= 1e-9 * q.abs().max(1e-300),
                "{at}: {p} (was {q})"
            );
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

const GOLDEN: &str = r#"{
  "parameters": {
    "actuator.motor_resistance": {
      "value": 0.40389604317296784,
      "initial": 0.35,
      "std_error": 0.0027311028519549367,
      "ci95": [
        0.39854308158313617,
        0.4092490047627995
      ]
    },
    "actuator.motor_torque_constant": {
      "value": 0.010004641194079397,
      "initial": 0.0095,
      "std_error": 0.000011628023677455363,
      "ci95": [
        0.009981850267671583,
        0.01002743212048721
      ]
    },
    "actuator.nozzle_efficiency": {
      "value": 0.11990172366977486,
      "initial": 0.1,
      "std_error": 0.00006765408071359184,
      "ci95": [
        0.11976912167157622,
        0.12003432566797351
      ]
    },
    "actuator.pump_displacement": {
      "value": 1.1005714521818472e-7,
      "initial": 1e-7,
      "std_error": 4.3010755917922343e-11,
      "ci95": [
        1.0997284413658559e-7,
        1.1014144629978384e-7
      ]
    },
    "vehicle.enclosure.buoyancy": {
      "value": 10.450697160117523,
      "initial": 10.5,
      "std_error": 0.0006522976790358442,
      "ci95": [
        10.449418656666612,
        10.451975663568433
      ]
    },
    "vehicle.enclosure.x": {
      "value": 0.3350017422482324,
      "initial": 0.32,
      "std_error": 4.360729689880439e-6,
      "ci95": [
        0.3349931952180403,
        0.3350102892784246
      ]
    }
  },
  "rmse": {
    "depth_m": 0.0020407413397114573,
    "pitch_rad": 0.0017496897589438709,
    "current_a": 0.010195927990717486
  },
  "converged": true,
  "explains_log": true,
  "iterations": 6,
  "residual_plot": null,
  "warnings": [],
  "correlation": {
    "names": [
      "actuator.nozzle_efficiency",
      "vehicle.enclosure.buoyancy",
      "vehicle.enclosure.x",
      "actuator.motor_torque_constant",
      "actuator.motor_resistance",
      "actuator.pump_displacement"
    ],
    "matrix": [
      [
        1.0,
        -0.8348897634780356,
        0.762093884973089,
        -0.6293293990486064,
        -0.7225913440369179,
        -0.9274938262878082
      ],
      [
        -0.8348897634780383,
        1.0,
        -0.6629301203446312,
        0.7296658179022332,
        0.37643474517205844,
        0.9382965949662501
      ],
      [
        0.7620938849730905,
        -0.662930120344634,
        1.0,
        -0.5188022379833508,
        -0.7415830837466763,
        -0.8206449350667108
      ],
      [
        -0.629329399048605,
        0.7296658179022316,
        -0.5188022379833479,
        1.0,
        0.39712674169022033,
        0.7011541422058843
      ],
      [
        -0.7225913440369189,
        0.37643474517205855,
        -0.7415830837466744,
        0.39712674169022055,
        1.0,
        0.6691820360035327
      ],
      [
        -0.9274938262878082,
        0.9382965949662503,
        -0.8206449350667079,
        0.701154142205886,
        0.6691820360035327,
        1.0
      ]
    ]
  },
  "start": {
    "start.depth_m": {
      "value": 0.03496073622584639,
      "initial": 0.035279607065008926,
      "std_error": null,
      "ci95": null
    },
    "start.pitch_rad": {
      "value": 0.03445076542134373,
      "initial": 0.03434855409199508,
      "std_error": null,
      "ci95": null
    }
  },
  "start_floating": true,
  "from_log_metadata": [
    "initial_fill",
    "start"
  ],
  "sigma": {
    "depth_m": 0.0020590036947608363,
    "pitch_rad": 0.001785614495116757,
    "current_a": 0.011022221268969653
  },
  "simulations": 741,
  "starts": 2,
  "samples": {
    "depth": 1201,
    "pitch": 1201,
    "current": 1201,
    "input_changes": 46
  },
  "input_source": "/vbs/actuators",
  "params": "/work/wt/golden/data/demo_platform.toml",
  "wall_time_s": 3.737353667
}"#;

/// `vbs simulate` of the truth with the trim `trim` (enclosure buoyancy [N], x [m]) through
/// the identification scenario, its sensors' noise added with seed `seed`.
fn noisy_run(dir: &Path, name: &str, trim: (f64, f64), seed: u64) -> PathBuf {
    let clean = dir.join(format!("{name}_clean.mcap"));
    let mut args: Vec<String> = ["simulate", "--params", &repo("data/demo_platform.toml")]
        .iter()
        .map(|s| s.to_string())
        .collect();
    args.extend([
        "--scenario".into(),
        repo("data/identification_scenario.toml"),
    ]);
    for (k, v) in truth_sets() {
        let v = match k.as_str() {
            "vehicle.enclosure.buoyancy" => trim.0,
            "vehicle.enclosure.x" => trim.1,
            _ => v,
        };
        args.extend(["--set".to_string(), format!("{k}={v}")]);
    }
    args.extend(
        [
            "--out",
            clean.to_str().unwrap(),
            "--output-interval",
            "0.05",
            "--quiet",
        ]
        .map(String::from),
    );
    let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
    let o = vbs(&a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let log = dir.join(format!("{name}.mcap"));
    add_noise(&clean, &log, seed);
    log
}

/// Three runs of the pool vehicle with three trims fitted jointly from the file's values
/// (issue 24): the shared parameters (vent, motor, pump) inside their 95 % intervals, each
/// run's trim found (the buoyancy within 0.5 %, its truth inside its interval); a fourth
/// run, held out, predicted with the shared estimates and only its trim fitted, its depth
/// NRMSE within 2 %; each run left out in turn moving the shared estimates by under 4 of their
/// standard errors and predicted within 2 %; the fitted parameter file loads, with the
/// estimates and their provenance.
#[test]
fn three_runs_fitted_jointly_predict_a_fourth() {
    let dir = tmpdir("joint");
    let trims = [
        (10.45, 0.335),
        (10.43, 0.331),
        (10.47, 0.338),
        (10.44, 0.337),
    ];
    let logs: Vec<PathBuf> = trims
        .iter()
        .enumerate()
        .map(|(k, t)| noisy_run(&dir, &format!("run{k}"), *t, 11 + k as u64))
        .collect();
    let fitted = dir.join("fitted.toml");
    let mut args: Vec<&str> = vec!["fit"];
    args.extend(logs[..3].iter().map(|l| l.to_str().unwrap()));
    let params = repo("data/demo_platform.toml");
    args.extend([
        "--params",
        &params,
        "--validate",
        logs[3].to_str().unwrap(),
        "--params-out",
        fitted.to_str().unwrap(),
        "--leave-one-out",
        "--no-plot",
        "--json",
        "--quiet",
    ]);
    let v = ok_json(&args);
    let truth = truth();
    let shared = v["parameters"].as_object().unwrap();
    assert_eq!(shared.len(), 4, "{shared:?}");
    for (key, e) in shared {
        let t = truth.get(key.as_str()).unwrap();
        let [lo, hi] = [
            e["ci95"][0].as_f64().unwrap(),
            e["ci95"][1].as_f64().unwrap(),
        ];
        assert!(lo <= t && t <= hi, "{key}: truth {t} outside [{lo}, {hi}]");
    }
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    for (run, (b, x)) in runs.iter().zip(trims) {
        assert!(run["explains_log"].as_bool().unwrap(), "{run}");
        let e = &run["parameters"]["vehicle.enclosure.buoyancy"];
        let value = e["value"].as_f64().unwrap();
        assert!(
            ((value - b) / b).abs() < 0.005,
            "buoyancy {value} (true {b})"
        );
        for (key, t) in [
            ("vehicle.enclosure.buoyancy", b),
            ("vehicle.enclosure.x", x),
        ] {
            let ci = &run["parameters"][key]["ci95"];
            let [lo, hi] = [ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap()];
            assert!(lo <= t && t <= hi, "{key}: truth {t} outside [{lo}, {hi}]");
        }
    }
    let held = &v["validation"][0];
    let nrmse = held["nrmse"]["depth"].as_f64().unwrap();
    assert!(nrmse <= 0.02, "held-out depth NRMSE {nrmse}");
    assert!(held["explains_log"].as_bool().unwrap(), "{held}");
    // Each run left out: the shared estimates move by a few standard errors at most, and the
    // left-out run is predicted as a held-out one.
    let loo = v["leave_one_out"].as_array().unwrap();
    assert_eq!(loo.len(), 3);
    for (l, log) in loo.iter().zip(&logs) {
        assert_eq!(l["log"].as_str(), log.to_str());
        for (key, m) in l["parameters"].as_object().unwrap() {
            let shift = m["shift_in_std_errors"].as_f64().unwrap();
            assert!(
                shift.abs() < 4.0,
                "without {log:?}: {key} moves {shift} standard errors"
            );
        }
        let nrmse = l["prediction"]["nrmse"]["depth"].as_f64().unwrap();
        assert!(nrmse <= 0.02, "left out {log:?}: depth NRMSE {nrmse}");
    }
    let text = std::fs::read_to_string(&fitted).unwrap();
    let back = Params::parse(&text, "fitted.toml").unwrap();
    for (key, e) in shared {
        let value = e["value"].as_f64().unwrap();
        assert_eq!(back.get(key.as_str()).unwrap(), value, "{key}");
        let p = &back.provenance[key];
        assert!(
            p.starts_with("fitted: ") && p.contains("95 % ["),
            "{key}: {p}"
        );
    }
}

/// A fit that cannot be made says why, with what it had and what to do (issue 24): a log
/// taken to start floating with both tanks 99 % full — a vehicle heavy at those fills, and
/// only the nozzle efficiency free, which does not make it lighter: it floats at no start the
/// search tries, stepped back or not — is exit 1 with the JSON of the failure (the last
/// estimates, the failing simulation's log and reason) and a next step, on stdout and in the
/// message.
#[test]
fn a_fit_that_cannot_start_prints_what_it_has_and_a_next_step() {
    let dir = tmpdir("nostart");
    let log = simulated_log(&dir);
    let o = vbs(&[
        "fit",
        log.to_str().unwrap(),
        "--params",
        &repo("data/demo_platform.toml"),
        "--start",
        "float",
        "--initial-fill",
        "0.99",
        "--free",
        "actuator.nozzle_efficiency",
        "--no-plot",
        "--json",
        "--quiet",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("Next: "), "{err}");
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["failed"], "no_start", "{v}");
    assert!(
        v["reason"]
            .as_str()
            .unwrap()
            .contains("could not be simulated"),
        "{v}"
    );
    let estimates = v["estimates"].as_object().unwrap();
    let eta = estimates["actuator.nozzle_efficiency"].as_f64().unwrap();
    assert!(
        (eta - 0.10).abs() < 1e-12,
        "the start, the file's value: {v}"
    );
    let sim = &v["simulation"];
    assert_eq!(sim["log"].as_str(), log.to_str(), "{v}");
    assert!(sim["t_s"].is_null(), "{v}");
    assert!(!sim["reason"].as_str().unwrap().is_empty(), "{v}");
    assert!(!v["next_step"].as_str().unwrap().is_empty(), "{v}");
}

/// `--intervals profile`: the interval from the profile likelihood (the parameter's own, its
/// linear one kept beside it, the profile's points with Δχ² rising through 3.84 on both
/// sides), and `--plot-profiles` draws it; without `--intervals profile` it is refused
/// before any work.
#[test]
fn profile_intervals_are_reported_and_drawn() {
    let dir = tmpdir("profile");
    let log = simulated_log(&dir);
    let plots = dir.join("profiles");
    let params = repo("data/demo_platform.toml");
    let base = [
        "fit",
        log.to_str().unwrap(),
        "--params",
        &params,
        "--free",
        "actuator.nozzle_efficiency",
        "--no-plot",
        "--json",
        "--quiet",
        "--plot-profiles",
        plots.to_str().unwrap(),
    ];
    let o = vbs(&base);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("--intervals profile"));
    // The other parameters the log's vehicle's.
    let sets: Vec<String> = truth_sets()
        .into_iter()
        .filter(|(k, _)| k != "actuator.nozzle_efficiency")
        .map(|(k, v)| format!("{k}={v}"))
        .collect();
    let mut args = base.to_vec();
    args.extend(["--intervals", "profile"]);
    for s in &sets {
        args.extend(["--set", s.as_str()]);
    }
    let v = ok_json(&args);
    let e = &v["parameters"]["actuator.nozzle_efficiency"];
    let p = &e["profile"];
    assert_eq!(e["ci95"], p["ci95"], "{e}");
    assert!(p["linear_ci95"].is_array(), "{e}");
    let points = p["points"].as_array().unwrap();
    let chi2: Vec<f64> = points.iter().map(|q| q[1].as_f64().unwrap()).collect();
    assert!(
        chi2.first().unwrap() >= &3.84 && chi2.last().unwrap() >= &3.84,
        "{chi2:?}"
    );
    let [lo, hi] = [
        e["ci95"][0].as_f64().unwrap(),
        e["ci95"][1].as_f64().unwrap(),
    ];
    let value = e["value"].as_f64().unwrap();
    assert!(lo < value && value < hi, "{e}");
    let png = plots.join("actuator.nozzle_efficiency_profile.png");
    assert!(png.is_file());
    assert_eq!(v["profile_plots"][0].as_str(), png.to_str());
}

/// The intervals' honesty on the model's own logs (`vbs simulate` with the pool vehicle's
/// values, the virtual prototype's white sensor noise added, 16 seeds): each parameter's
/// estimate against the truth in its standard errors. A study, not a check (`--ignored`).
#[test]
#[ignore = "a study: about a minute; run with --ignored --nocapture"]
fn study_interval_coverage_on_simulated_logs() {
    let dir = tmpdir("coverage");
    let clean = simulated_log(&dir);
    let truth: std::collections::HashMap<String, f64> = truth_sets().into_iter().collect();
    let mut z: std::collections::BTreeMap<String, Vec<f64>> = Default::default();
    for seed in 1..=16u64 {
        let log = dir.join(format!("noisy{seed}.mcap"));
        add_noise(&clean, &log, seed);
        let v = fit_from_the_file(&log);
        for (k, p) in v["parameters"].as_object().unwrap() {
            let (Some(t), Some(x), Some(se)) =
                (truth.get(k), p["value"].as_f64(), p["std_error"].as_f64())
            else {
                continue;
            };
            z.entry(k.clone()).or_default().push((x - t) / se);
        }
    }
    for (k, zs) in &z {
        let rms = (zs.iter().map(|x| x * x).sum::<f64>() / zs.len() as f64).sqrt();
        let outside = zs.iter().filter(|x| x.abs() > 1.96).count();
        eprintln!("{k}: rms z {rms:.2}, outside {outside} of {}", zs.len());
    }
}
