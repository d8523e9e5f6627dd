//! The `vbs` command line as users call it: JSON contracts of docs/interfaces.md §3, exit codes,
//! error messages, figures on disk.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use serde_json::Value;
use std::path::PathBuf;
use std::process::{Command, Output};

fn vbs(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vbs"))
        .args(args)
        .output()
        .expect("vbs runs")
}

fn json(args: &[&str]) -> Value {
    let out = vbs(args);
    assert!(
        out.status.success(),
        "vbs {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

fn fails_with(args: &[&str], code: i32, needle: &str) {
    let out = vbs(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "vbs {args:?}: {err}");
    assert!(
        err.contains(needle),
        "vbs {args:?}: stderr lacks {needle:?}: {err}"
    );
    assert!(out.stdout.is_empty(), "nothing on stdout when failing");
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number in {v}"))
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vbs-cli-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn fill_limit_json() {
    // docs/model.md §4.1: 0.800 at 18 V (the nominal voltage), 4.35 bar, surface.
    let v = json(&["analyze", "fill-limit", "--json"]);
    assert!((num(&v, "fill_fraction_limit") - 0.800).abs() < 5e-4, "{v}");
    assert_eq!(v["can_pump"], Value::Bool(true));
    let v = json(&[
        "analyze",
        "fill-limit",
        "--voltage",
        "18",
        "--depth",
        "0",
        "--json",
    ]);
    assert!((num(&v, "fill_fraction_limit") - 0.800).abs() < 5e-4);
    // Ten times the displacement at 2 V: negative, reported as such.
    let v = json(&[
        "analyze",
        "fill-limit",
        "--voltage",
        "2",
        "--set",
        "actuator.pump_displacement=7e-7",
        "--json",
    ]);
    assert!(num(&v, "fill_fraction_limit") < 0.0);
    assert_eq!(v["can_pump"], Value::Bool(false));
}

#[test]
fn force_json() {
    // Pressure-limited: Zmax 30 m (Pg0 = 435187.5 Pa), 9 bar: ρ g Vt (1 − Pg0/Pg,f)/2.
    let v = json(&[
        "analyze",
        "force",
        "--depth-limit",
        "30",
        "--pressure-limit",
        "9e5",
        "--json",
    ]);
    let expect = 1000.0 * 9.81 * 250e-6 * (1.0 - 435_187.5 / 9e5) / 2.0;
    assert!((num(&v, "max_force_n") - expect).abs() < 1e-12, "{v}");
    assert!((num(&v, "water_volume_max_m3") - 250e-6 * (1.0 - 435_187.5 / 9e5)).abs() < 1e-15);
    assert_eq!(v["limited_by"], "pressure");
    let v = json(&[
        "analyze",
        "force",
        "--depth-limit",
        "30",
        "--pressure-limit",
        "25e5",
        "--json",
    ]);
    assert_eq!(v["limited_by"], "stall");
    fails_with(
        &[
            "analyze",
            "force",
            "--depth-limit",
            "60",
            "--pressure-limit",
            "5e5",
            "--json",
        ],
        2,
        "pressure_limit",
    );
}

#[test]
fn vent_time_json() {
    let v = json(&["analyze", "vent-time", "--vent-ratio", "1e-4", "--json"]);
    let t = num(&v, "vent_time_s");
    let v2 = json(&[
        "analyze",
        "vent-time",
        "--vent-ratio",
        "2e-4",
        "--from-fill",
        "0.8",
        "--to-fill",
        "0",
        "--json",
    ]);
    assert!(t > num(&v2, "vent_time_s") && t > 0.0);
    fails_with(
        &["analyze", "vent-time", "--vent-ratio", "0", "--json"],
        2,
        "--vent-ratio",
    );
    fails_with(
        &[
            "analyze",
            "vent-time",
            "--vent-ratio",
            "1e-4",
            "--to-fill",
            "0.1",
            "--depth",
            "50",
            "--json",
        ],
        2,
        "venting stops",
    );
}

#[test]
fn efficiency_json() {
    let v = json(&["analyze", "efficiency", "--json"]);
    for key in [
        "average_efficiency",
        "average_efficiency_04_08",
        "fill_fraction_limit",
        "fill_time_s",
        "energy_j",
    ] {
        assert!(v[key].is_f64(), "{key}: {v}");
    }
    let curve = &v["curve"];
    assert_eq!(
        curve["fill"].as_array().unwrap().len(),
        curve["efficiency"].as_array().unwrap().len()
    );
    // Where the pump cannot start every field but fill_fraction_limit is null, and
    // null_reason says why (docs/interfaces.md §1, §3.1).
    let v = json(&[
        "analyze",
        "efficiency",
        "--voltage",
        "2",
        "--displacement",
        "7e-7",
        "--json",
    ]);
    let obj = v.as_object().unwrap();
    for (k, val) in obj {
        if k == "fill_fraction_limit" {
            assert!(val.as_f64().unwrap() < 0.0);
        } else if k == "null_reason" {
            assert!(
                val.as_str().unwrap().starts_with("the pump cannot start"),
                "{v}"
            );
        } else {
            assert!(val.is_null(), "{k} should be null: {v}");
        }
    }
    assert!(obj.contains_key("curve") && obj.contains_key("average_efficiency_04_08"));
    assert!(obj.contains_key("null_reason"), "{v}");
}

#[test]
fn cabs_json() {
    let v = json(&[
        "analyze",
        "cabs",
        "--depth",
        "30",
        "--fill",
        "0.8",
        "--cabs-pressure",
        "350e5",
        "--efficiency",
        "0.5",
        "--json",
    ]);
    // Per m³ of water: CABS storage N Pg0 Vw/(P − Pg0), eq. 20.
    assert!(
        (num(&v, "cabs_storage_volume_m3") - 20.0 * 435_187.5 / (350e5 - 435_187.5)).abs() < 1e-12
    );
    for key in [
        "vbs_energy_per_cycle_j",
        "cabs_energy_per_cycle_j",
        "vbs_storage_volume_m3",
    ] {
        assert!(num(&v, key) > 0.0);
    }
    assert!(v.as_object().unwrap().contains_key("break_even_efficiency"));
    // Without --efficiency: the average efficiency of the nominal fill is used.
    let v = json(&[
        "analyze",
        "cabs",
        "--depth",
        "30",
        "--fill",
        "0.8",
        "--cabs-pressure",
        "350e5",
        "--json",
    ]);
    let b = num(&v, "efficiency_used");
    assert!(b > 0.5 && b < 1.0, "{v}");
}

#[test]
fn size_json_and_bounds() {
    let v = json(&[
        "analyze",
        "size",
        "--neutral-volume",
        "200e-6",
        "--tank-volume",
        "250e-6",
        "--json",
    ]);
    assert!((num(&v, "max_force_n") - 0.4905).abs() < 1e-12);
    assert!((num(&v, "pressure_ratio") - 5.0 / 3.0).abs() < 1e-9);
    assert!((num(&v, "tank_volume_m3") - 250e-6).abs() < 1e-18);
    assert!((num(&v, "neutral_volume_m3") - 200e-6).abs() < 1e-18);
    fails_with(
        &[
            "analyze",
            "size",
            "--neutral-volume",
            "200e-6",
            "--tank-volume",
            "500e-6",
            "--json",
        ],
        2,
        "Vt < 2 V0,NB",
    );
    fails_with(
        &["analyze", "size", "--neutral-volume", "200e-6", "--json"],
        2,
        "exactly two",
    );
}

#[test]
fn bad_params_are_exit_2_naming_the_key() {
    fails_with(
        &[
            "analyze",
            "fill-limit",
            "--set",
            "actuator.tank_volume=-1",
            "--json",
        ],
        2,
        "actuator.tank_volume",
    );
    fails_with(
        &[
            "analyze",
            "fill-limit",
            "--set",
            "actuator.nozzle_efficiency=1.5",
            "--json",
        ],
        2,
        "(0, 1]",
    );
    fails_with(
        &[
            "analyze",
            "fill-limit",
            "--params",
            "/nonexistent/x.toml",
            "--json",
        ],
        2,
        "/nonexistent/x.toml",
    );
    let dir = tmpdir("badparams");
    let bad = dir.join("bad.toml");
    let text = vbs_model::params::NOTIONAL_VEHICLE_TOML.replacen("\"ohm\"", "\"kohm\"", 1);
    std::fs::write(&bad, text).unwrap();
    fails_with(
        &[
            "analyze",
            "fill-limit",
            "--params",
            bad.to_str().unwrap(),
            "--json",
        ],
        2,
        "\"kohm\" where \"ohm\"",
    );
    // The demo platform file loads and gives its own limit (no precharge, 11.1 V).
    let demo = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/demo_platform.toml");
    let v = json(&["analyze", "fill-limit", "--params", demo, "--json"]);
    assert!(num(&v, "fill_fraction_limit") > 0.9);
}

#[test]
fn plots_are_drawn_on_request() {
    let dir = tmpdir("plots");
    for (args, file) in [
        (vec!["analyze", "fill-limit"], "fill.png"),
        (
            vec![
                "analyze",
                "force",
                "--depth-limit",
                "30",
                "--pressure-limit",
                "9e5",
            ],
            "force.svg",
        ),
        (
            vec!["analyze", "vent-time", "--vent-ratio", "1e-4"],
            "vent.png",
        ),
        (vec!["analyze", "efficiency"], "eff.svg"),
        (
            vec![
                "analyze",
                "cabs",
                "--depth",
                "30",
                "--fill",
                "0.8",
                "--cabs-pressure",
                "350e5",
            ],
            "cabs.png",
        ),
        (
            vec![
                "analyze",
                "size",
                "--neutral-volume",
                "2e-4",
                "--max-force",
                "0.4",
            ],
            "size.png",
        ),
    ] {
        let path = dir.join(file);
        let mut a = args.clone();
        let p = path.to_str().unwrap().to_string();
        a.extend(["--plot", &p, "--json"]);
        let _ = json(&a);
        let bytes = std::fs::read(&path).unwrap_or_else(|_| panic!("{file} written"));
        assert!(bytes.len() > 1000, "{file}");
    }
    fails_with(
        &[
            "analyze",
            "fill-limit",
            "--plot",
            dir.join("x.jpg").to_str().unwrap(),
        ],
        2,
        ".jpg",
    );
}

#[test]
fn figures_are_written_with_their_data() {
    let dir = tmpdir("figures");
    let out = vbs(&[
        "figures",
        "--out",
        dir.to_str().unwrap(),
        "--only",
        "3,5,11",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for stem in [
        "fig03_fill_limit_vs_depth",
        "fig05_venting",
        "fig11_tank_sizing",
    ] {
        for ext in ["png", "svg", "csv"] {
            assert!(dir.join(format!("{stem}.{ext}")).exists(), "{stem}.{ext}");
        }
    }
    // Fig. 3's CSV holds eq. 14 for 12–28 V: its first row (2.7 bar panel, 12 V, Z = 0) is
    // 1 − Pg0/(2π Ke E/(R δ) + Patm) with Pg0 = 1.1 × (101325 + 9810 × 15) by hand.
    let csv = std::fs::read_to_string(dir.join("fig03_fill_limit_vs_depth.csv")).unwrap();
    assert!(csv.contains("12 V") && csv.contains("28 V"));
    let first = csv
        .lines()
        .find(|l| !l.starts_with('#') && !l.starts_with("panel"))
        .unwrap();
    let y: f64 = first.rsplit(',').next().unwrap().parse().unwrap();
    let pg0 = 1.1 * (101_325.0 + 9810.0 * 15.0);
    let stall = 2.0 * std::f64::consts::PI * 0.01772 * 12.0 / (13.8 * 7e-8) + 101_325.0;
    assert!((y - (1.0 - pg0 / stall)).abs() < 1e-12, "{first}");
    fails_with(
        &["figures", "--out", dir.to_str().unwrap(), "--only", "10"],
        2,
        "no such figure",
    );
}

#[test]
fn simulate_json_matches_the_interface() {
    let v = json(&["simulate", "--scenario", "pitch", "--json"]);
    let f = &v["final"];
    for key in [
        "depth_m",
        "pitch_deg",
        "fill_fore",
        "fill_aft",
        "heave_velocity_m_s",
    ] {
        assert!(f[key].is_f64(), "final.{key}: {v}");
    }
    assert!(num(&v, "energy_j") > 0.0);
    let events = v["events"].as_array().unwrap();
    let kinds: Vec<&str> = events.iter().map(|e| e["kind"].as_str().unwrap()).collect();
    assert!(
        kinds.contains(&"empty") && kinds.contains(&"stall") && kinds.contains(&"voltage_cut"),
        "{kinds:?}"
    );
    for e in events {
        assert!(e["t_s"].is_f64() && e["tank"].is_string());
    }
    let s = &v["solver"];
    for key in ["name", "rtol", "steps", "rhs_evaluations", "wall_time_s"] {
        assert!(!s[key].is_null(), "solver.{key}");
    }
    assert_eq!(s["rtol"].as_f64(), Some(1e-8));
    // docs/model.md §9: maneuver 1 ends near 0.8 fore, empty aft, at about −74°.
    assert!((f["fill_fore"].as_f64().unwrap() - 0.8).abs() < 0.01);
    assert_eq!(f["fill_aft"].as_f64(), Some(0.0));
    assert!((f["pitch_deg"].as_f64().unwrap() + 74.0).abs() < 1.0);
}

#[test]
fn simulate_csv_has_the_named_columns_and_rows() {
    let dir = tmpdir("simcsv");
    let out = dir.join("run.csv");
    let _ = json(&[
        "simulate",
        "--scenario",
        "depth",
        "--duration",
        "2.005",
        "--output-interval",
        "0.01",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for col in [
        "t_s",
        "x_m",
        "depth_m",
        "pitch_deg",
        "u_m_s",
        "w_m_s",
        "q_rad_s",
        "fill_fore",
        "fill_aft",
        "current_fore_a",
        "current_aft_a",
        "voltage_fore_v",
        "voltage_aft_v",
        "vent_fore",
        "vent_aft",
    ] {
        assert!(header.contains(&col), "missing column {col}");
    }
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // t = 0, every 0.01 s to 2.0, and the end at 2.005: 202 rows.
    assert_eq!(rows.len(), 202);
    let t = |r: &Vec<&str>| r[0].parse::<f64>().unwrap();
    assert_eq!(t(&rows[0]), 0.0);
    assert!((t(&rows[100]) - 1.0).abs() < 1e-12);
    assert_eq!(t(rows.last().unwrap()), 2.005);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    assert_eq!(rows[0][col("voltage_fore_v")], "14");
    assert_eq!(rows[0][col("depth_m")], "5");
    fails_with(
        &[
            "simulate",
            "--scenario",
            "depth",
            "--out",
            dir.join("x.txt").to_str().unwrap(),
        ],
        2,
        ".csv or .mcap",
    );
}

#[test]
fn simulate_mcap_is_the_pool_log_schema() {
    let dir = tmpdir("simmcap");
    let out = dir.join("run.mcap");
    let _ = json(&[
        "simulate",
        "--scenario",
        "pitch",
        "--duration",
        "5",
        "--out",
        out.to_str().unwrap(),
        "--epoch-ns",
        "1700000000000000000",
        "--json",
    ]);
    let bytes = std::fs::read(&out).unwrap();
    let log = vbs_telemetry::read_log(&bytes).unwrap();
    assert!(!log.truncated, "{:?}", log.damage);
    for t in vbs_telemetry::Topic::ALL {
        let recs: Vec<_> = log.topic(t.name()).collect();
        assert!(!recs.is_empty(), "{} missing", t.name());
        for r in recs {
            let j = r.json.as_ref().unwrap();
            for f in t.required_fields() {
                assert!(j.get(*f).is_some(), "{} lacks {f}: {j}", t.name());
            }
        }
    }
    // 501 samples (t = 0 … 5 s at 0.01 s), log time = epoch + t, publish time = time_boot_ms.
    let depth: Vec<_> = log.topic("/vbs/depth").collect();
    assert_eq!(depth.len(), 501);
    assert_eq!(
        depth[100].log_time,
        1_700_000_000_000_000_000 + 1_000_000_000
    );
    assert_eq!(depth[100].publish_time, 1_000_000_000);
    let d = depth[0].json.as_ref().unwrap();
    assert!((d["pressure_pa"].as_f64().unwrap() - (101_325.0 + 9810.0 * 5.0)).abs() < 1e-6);
    let act = log
        .topic("/vbs/actuators")
        .next()
        .unwrap()
        .json
        .clone()
        .unwrap();
    assert_eq!(act["voltage_fore_v"].as_f64(), Some(18.0));
    assert_eq!(act["vent_ratio_aft"].as_f64(), Some(7.8e-5));
    assert_eq!(log.metadata["vbs"]["port"], "simulation");
    for key in ["version", "port", "baud", "output_map", "params"] {
        assert!(
            log.metadata["vbs"].contains_key(key),
            "metadata lacks {key}"
        );
    }
}

#[test]
fn scenario_files_and_their_errors() {
    let dir = tmpdir("scenario");
    let good = dir.join("good.toml");
    std::fs::write(
        &good,
        "initial_depth = 3.0\nduration = 20.0\nfore = { voltage = 12.0 }\n[[step]]\nt_s = 10.0\nfore = { voltage = 0.0 }\naft = { vent_ratio = 1e-4 }\n",
    )
    .unwrap();
    let v = json(&["simulate", "--scenario", good.to_str().unwrap(), "--json"]);
    assert!(
        num(&v["final"], "fill_aft") < 0.4,
        "the aft tank vented after 10 s: {v}"
    );
    // A shared-pump scenario naming its params file, relative to the scenario.
    let demo = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/demo_platform.toml");
    std::fs::copy(demo, dir.join("demo.toml")).unwrap();
    let shared = dir.join("shared.toml");
    std::fs::write(
        &shared,
        "params = \"demo.toml\"\ninitial_depth = 1.0\nduration = 6.0\npump = { voltage = 11.1, tank = \"fore\" }\n[[step]]\nt_s = 3.0\npump = { tank = \"aft\" }\n",
    )
    .unwrap();
    let v = json(&["simulate", "--scenario", shared.to_str().unwrap(), "--json"]);
    assert!(
        num(&v["final"], "fill_fore") > 0.4 && num(&v["final"], "fill_aft") > 0.4,
        "{v}"
    );
    for (text, needle) in [
        ("duration = 10\nfore = { voltage = -1.0 }", "fore.voltage"),
        ("duration = 10\ncolour = 1", "colour"),
        ("duration = 10\n[[step]]\nt_s = 12\n", "step[1].t_s"),
    ] {
        let bad = dir.join("bad.toml");
        std::fs::write(&bad, text).unwrap();
        fails_with(
            &["simulate", "--scenario", bad.to_str().unwrap(), "--json"],
            2,
            needle,
        );
    }
    fails_with(
        &["simulate", "--scenario", "no_such", "--json"],
        2,
        "no [scenario.no_such]",
    );
    fails_with(
        &["simulate", "--scenario", "pitch", "--rtol", "0", "--json"],
        2,
        "--rtol",
    );
}

/// Issue 20 item 5: inputs taken that should have been refused. A start 200 m above the water
/// (the virtual prototype's rule, one for both: from the vehicle's length above the water to
/// 1000 m), in a flag or a scenario file, and a duration with its unit written in.
#[test]
fn a_start_above_the_water_and_a_duration_with_a_unit_are_refused() {
    fails_with(
        &[
            "simulate",
            "--scenario",
            "depth",
            "--initial-depth",
            "-200",
            "--json",
        ],
        2,
        "the vehicle's length above the water",
    );
    fails_with(
        &[
            "simulate",
            "--scenario",
            "depth",
            "--initial-depth",
            "1001",
            "--json",
        ],
        2,
        "to 1000 m",
    );
    // Half a metre above the water, falling in, is a start the model handles.
    let v = json(&[
        "simulate",
        "--scenario",
        "depth",
        "--initial-depth",
        "-0.5",
        "--duration",
        "5",
        "--json",
    ]);
    assert!(
        v["events"]
            .as_array()
            .unwrap()
            .iter()
            .any(|e| e["kind"] == "surface"),
        "{v}"
    );
    let dir = tmpdir("initial-depth");
    let f = dir.join("high.toml");
    std::fs::write(&f, "initial_depth = -200.0\nduration = 5\n").unwrap();
    fails_with(
        &["simulate", "--scenario", f.to_str().unwrap(), "--json"],
        2,
        "initial_depth: -200 m",
    );
    fails_with(
        &[
            "simulate",
            "--scenario",
            "depth",
            "--duration",
            "60s",
            "--json",
        ],
        2,
        "expected seconds",
    );
}

/// Issue 20 item 5: a parameter file's refusal names the file (and the `--set`s that went
/// with it), then the key and what is wrong, for every command that loads one.
#[test]
fn a_refusal_in_a_params_file_names_the_file() {
    let dir = tmpdir("bad-params");
    let bad = dir.join("my_vehicle.toml");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/demo_platform.toml"
    ))
    .expect("the shipped demo platform");
    // The demo platform with one entry's value written as a string.
    let broken = text.replacen(
        "motor_resistance      = [0.35,",
        "motor_resistance      = [\"x\",",
        1,
    );
    assert_ne!(
        broken, text,
        "the demo platform has actuator.motor_resistance"
    );
    std::fs::write(&bad, broken).expect("write the broken file");
    let path = bad.to_str().expect("a UTF-8 temp path");
    for cmd in [
        &["params", "--params", path][..],
        &["simulate", "--scenario", "depth", "--params", path],
    ] {
        fails_with(cmd, 2, &format!("{path}: actuator.motor_resistance"));
    }
    // A value that a --set puts out of range: the file and the --set named.
    fails_with(
        &[
            "params",
            "--params",
            path.replace("my_vehicle", "none").as_str(),
        ],
        2,
        "cannot read it",
    );
    fails_with(
        &["params", "--set", "actuator.motor_resistance=-1"],
        2,
        "with --set actuator.motor_resistance=-1: actuator.motor_resistance = -1 ohm",
    );
}
