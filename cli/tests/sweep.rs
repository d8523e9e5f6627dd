//! `vbs sweep` as users call it: analysis rows equal single `vbs analyze` results bit for bit,
//! scenario rows equal `vbs simulate`'s final state, shards tile the sweep, the thread count
//! does not change the file, a case that cannot run is a row, bad specs are exit 2 naming the
//! problem, the random design's summary matches its rows, and `scripts/sweep_dask.py` gives
//! the local run's rows.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(rel)
}

fn vbs(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vbs"))
        .args(args)
        .output()
        .expect("vbs runs")
}

fn ok(args: &[&str]) -> Output {
    let o = vbs(args);
    assert!(
        o.status.success(),
        "vbs {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vbs-sweep-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A CSV: header and rows.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(str::to_string).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(str::to_string).collect())
        .collect();
    (header, rows)
}

/// Write `spec` to DIR/NAME and sweep it into DIR/OUT with `extra` flags; the rows.
fn sweep(dir: &Path, name: &str, spec: &str, out: &str, extra: &[&str]) -> Output {
    let s = dir.join(name);
    std::fs::write(&s, spec).unwrap();
    let o = dir.join(out);
    let mut args = vec![
        "sweep",
        s.to_str().unwrap(),
        "--out",
        o.to_str().unwrap(),
        "--quiet",
    ];
    args.extend(extra);
    vbs(&args)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

/// A cell against a JSON value: the same f64, bit for bit (empty for null or absent).
fn same_number(cell: &str, v: Option<&Value>, what: &str) {
    match v.and_then(Value::as_f64) {
        Some(x) => {
            let c: f64 = cell
                .parse()
                .unwrap_or_else(|_| panic!("{what}: {cell:?} not a number (JSON {x})"));
            assert_eq!(c.to_bits(), x.to_bits(), "{what}: row {c} vs vbs {x}");
        }
        None => assert_eq!(cell, "", "{what}: JSON has no number"),
    }
}

#[test]
fn analysis_rows_equal_single_vbs_analyze_bit_for_bit() {
    let dir = tmpdir("analysis");
    // Fig. 7's study at two voltages, over a displacement range where the last value cannot
    // start the pump at 12 V (null fields: empty cells, status ok, as vbs analyze prints).
    let spec = r#"
run = "analyze:efficiency"
args = { curve_points = 11 }
[grid]
"actuator.pump_displacement" = { from = 5e-9, to = 4e-7, steps = 4, log = true }
"args.voltage" = [12.0, 28.0]
"#;
    let o = sweep(&dir, "eff.toml", spec, "eff.csv", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (h, rows) = read_csv(&dir.join("eff.csv"));
    assert_eq!(rows.len(), 8);
    let mut nulls = 0;
    for r in &rows {
        assert_eq!(r[col(&h, "status")], "ok");
        let d = &r[col(&h, "actuator.pump_displacement")];
        let v = &r[col(&h, "args.voltage")];
        let single = ok(&[
            "analyze",
            "efficiency",
            "--voltage",
            v,
            "--curve-points",
            "11",
            "--set",
            &format!("actuator.pump_displacement={d}"),
            "--json",
        ]);
        let j: Value = serde_json::from_slice(&single.stdout).unwrap();
        let obj = j.as_object().unwrap();
        nulls += usize::from(obj["average_efficiency"].is_null());
        // Every numeric field of the single run is a column, with the same bits; a null one
        // is an empty cell (but the curve's, an object where there is one).
        for (k, x) in obj {
            if x.is_number() || (x.is_null() && k != "curve") {
                same_number(&r[col(&h, k)], Some(x), &format!("{k} at {d}, {v} V"));
            }
        }
    }
    assert!(nulls >= 1, "the grid reaches a pump that cannot start");

    // A flag and a parameter that re-derives the precharge (eq. 3), for force.
    let spec = r#"
run = "analyze:force"
args = { pressure_limit = 9e5 }
[grid]
"args.depth_limit" = [10, 30.5]
"actuator.motor_resistance" = [10.0, 13.8]
"#;
    let o = sweep(&dir, "force.toml", spec, "force.csv", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (h, rows) = read_csv(&dir.join("force.csv"));
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let z = &r[col(&h, "args.depth_limit")];
        let res = &r[col(&h, "actuator.motor_resistance")];
        let single = ok(&[
            "analyze",
            "force",
            "--depth-limit",
            z,
            "--pressure-limit",
            "9e5",
            "--set",
            &format!("actuator.motor_resistance={res}"),
            "--json",
        ]);
        let j: Value = serde_json::from_slice(&single.stdout).unwrap();
        for k in [
            "max_force_n",
            "water_volume_max_m3",
            "precharge_pa",
            "stall_fill_limit",
        ] {
            same_number(&r[col(&h, k)], j.get(k), k);
        }
    }
}

/// The `events` cell of `vbs simulate --json`'s events: `kind(tank)@t;…`.
fn events_cell(events: &Value) -> String {
    events
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            let t = serde_json::to_string(&e["t_s"]).unwrap();
            match e["tank"].as_str() {
                Some(tank) => format!("{}({tank})@{t}", e["kind"].as_str().unwrap()),
                None => format!("{}@{t}", e["kind"].as_str().unwrap()),
            }
        })
        .collect::<Vec<_>>()
        .join(";")
}

fn check_scenario_rows(dir: &Path, csv: &str, scenario: &str, keys: &[&str]) {
    let (h, rows) = read_csv(&dir.join(csv));
    for r in &rows {
        assert_eq!(r[col(&h, "status")], "ok", "{r:?}");
        let mut args = vec![
            "simulate".to_string(),
            "--scenario".into(),
            scenario.into(),
            "--json".into(),
            "--quiet".into(),
        ];
        for k in keys {
            let v = &r[col(&h, k)];
            match k.strip_prefix("args.") {
                Some(flag) => args.extend([format!("--{flag}"), v.clone()]),
                None => args.extend(["--set".into(), format!("{k}={v}")]),
            }
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let j: Value = serde_json::from_slice(&ok(&args).stdout).unwrap();
        for k in [
            "depth_m",
            "pitch_deg",
            "fill_fore",
            "fill_aft",
            "heave_velocity_m_s",
        ] {
            same_number(&r[col(&h, k)], j["final"].get(k), k);
        }
        same_number(&r[col(&h, "energy_j")], j.get("energy_j"), "energy_j");
        assert_eq!(r[col(&h, "events")], events_cell(&j["events"]));
    }
}

#[test]
fn scenario_rows_equal_vbs_simulate_final_state() {
    let dir = tmpdir("scenario");
    let spec = r#"
run = "scenario:pitch"
[grid]
"actuator.initial_fill" = [0.35, 0.45]
"args.duration" = [20, 40.5]
"#;
    let o = sweep(&dir, "pitch.toml", spec, "pitch.csv", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check_scenario_rows(
        &dir,
        "pitch.csv",
        "pitch",
        &["actuator.initial_fill", "args.duration"],
    );

    // A scenario file (relative to the spec) that starts floating at the free surface.
    std::fs::write(
        dir.join("float.toml"),
        "initial_depth = \"float\"\nduration = 30.0\ninitial_fill = { fore = 0.3, aft = 0.3 }\n\
         fore = { voltage = 18.0 }\naft = { voltage = 18.0 }\n",
    )
    .unwrap();
    let spec = r#"
run = "scenario:float.toml"
[grid]
"vehicle.keel.mass" = [0.019, 0.025]
"#;
    let o = sweep(&dir, "float_sweep.toml", spec, "float.csv", &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    check_scenario_rows(
        &dir,
        "float.csv",
        dir.join("float.toml").to_str().unwrap(),
        &["vehicle.keel.mass"],
    );
}

const RANDOM_SCENARIO: &str = r#"
run = "scenario:depth"
args = { duration = 15.0 }
[random]
n = 13
seed = 5
"actuator.initial_fill" = { uniform = [0.3, 0.5] }
"actuator.motor_resistance" = { normal = [13.8, 0.5] }
[trace]
every = 5.0
"#;

#[test]
fn shards_tile_the_sweep_and_threads_do_not_change_the_file() {
    let dir = tmpdir("shards");
    let whole = sweep(
        &dir,
        "r.toml",
        RANDOM_SCENARIO,
        "whole.csv",
        &["--jobs", "1"],
    );
    assert!(whole.status.success());
    let two = sweep(&dir, "r.toml", RANDOM_SCENARIO, "two.csv", &["--jobs", "2"]);
    assert!(two.status.success());
    let a = std::fs::read(dir.join("whole.csv")).unwrap();
    assert_eq!(a, std::fs::read(dir.join("two.csv")).unwrap());
    let (h, rows) = read_csv(&dir.join("whole.csv"));
    assert_eq!(rows.len(), 13);
    // The trace: t = 0, 5, 10, 15.
    for t in ["depth_m@0", "depth_m@5", "depth_m@10", "depth_m@15"] {
        col(&h, t);
    }
    let mut union = Vec::new();
    for k in 1..=3 {
        let name = format!("s{k}.csv");
        let shard = format!("{k}/3");
        let o = sweep(&dir, "r.toml", RANDOM_SCENARIO, &name, &["--shard", &shard]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let (hs, rs) = read_csv(&dir.join(&name));
        assert_eq!(hs, h);
        // Contiguous slices of 4, 4 and 5 cases (⌊k·13/3⌋).
        assert_eq!(rs.len(), [4, 4, 5][k - 1]);
        union.extend(rs);
    }
    assert_eq!(union, rows);
    // The final depth of the trace's last sample is the final state's (t = 15 = duration).
    for r in &rows {
        assert_eq!(r[col(&h, "depth_m@15")], r[col(&h, "depth_m")]);
    }
}

#[test]
fn impossible_values_are_error_rows_and_the_sweep_goes_on() {
    let dir = tmpdir("errors");
    // A precharge below atmospheric, in a scenario sweep.
    let spec = r#"
run = "scenario:depth"
args = { duration = 5 }
[grid]
"actuator.precharge" = [4.4e5, 5e4, 3e5]
"#;
    let o = sweep(&dir, "pre.toml", spec, "pre.csv", &["--json"]);
    assert_eq!(o.status.code(), Some(0));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["cases"], 3);
    assert_eq!(j["failed"], 1);
    let (h, rows) = read_csv(&dir.join("pre.csv"));
    let s = col(&h, "status");
    assert_eq!(rows[0][s], "ok");
    assert!(rows[1][s].contains("actuator.precharge") && rows[1][s].contains("atmospheric"));
    assert!(rows[1][col(&h, "depth_m")].is_empty());
    assert_eq!(rows[2][s], "ok");
    // A pump that cannot start: the CABS comparison has no VBS efficiency to use.
    let spec = r#"
run = "analyze:cabs"
args = { depth = 30, fill = 0.8, cabs_pressure = 3.5e7 }
[grid]
"actuator.nominal_voltage" = [18.0, 0.5]
"#;
    let o = sweep(&dir, "cabs.toml", spec, "cabs.csv", &[]);
    assert_eq!(o.status.code(), Some(0));
    let (h, rows) = read_csv(&dir.join("cabs.csv"));
    let s = col(&h, "status");
    assert_eq!(rows[0][s], "ok");
    assert!(rows[1][s].contains("cannot fill"), "{}", rows[1][s]);
    assert!(rows[1][col(&h, "vbs_storage_volume_m3")].is_empty());
}

/// Issue 20 item 4: a sweep whose every case fails did nothing: exit 1 with the first case's
/// reason, the summary counting the failures (it exited 0 before). A sweep whose cases partly
/// ran exits 0 (docs/interfaces.md §3.7), or 1 with `--fail-on-error`.
#[test]
fn a_sweep_whose_every_case_fails_exits_1_with_the_first_reason() {
    let dir = tmpdir("all-failed");
    // Four cases with a negative motor resistance: four rows that say so.
    let spec = r#"
run = "analyze:fill-limit"
[grid]
"actuator.motor_resistance" = [-1.0, -2.0, -3.0, -4.0]
"#;
    let o = sweep(&dir, "neg.toml", spec, "neg.csv", &["--json"]);
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("every case failed") && err.contains("4 of 4"),
        "{err}"
    );
    assert!(
        err.contains("case 0") && err.contains("actuator.motor_resistance"),
        "{err}"
    );
    // The summary is printed all the same, counting them, and the rows say why.
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (j["cases"].as_u64(), j["failed"].as_u64()),
        (Some(4), Some(4))
    );
    assert_eq!(j["first_failure"]["case"], 0);
    let (h, rows) = read_csv(&dir.join("neg.csv"));
    assert_eq!(rows.len(), 4);
    for r in &rows {
        assert!(r[col(&h, "status")].contains("motor_resistance"), "{r:?}");
    }
    // Without --json the stderr line counts them too.
    let o = vbs(&[
        "sweep",
        dir.join("neg.toml").to_str().unwrap(),
        "--out",
        dir.join("neg2.csv").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("4 cases (4 failed)"));
    // One case of three fails: the sweep ran, exit 0; with --fail-on-error, exit 1.
    let spec = r#"
run = "analyze:fill-limit"
[grid]
"actuator.motor_resistance" = [13.8, -1.0, 10.0]
"#;
    let o = sweep(&dir, "some.toml", spec, "some.csv", &["--json"]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (j["cases"].as_u64(), j["failed"].as_u64()),
        (Some(3), Some(1))
    );
    assert_eq!(j["first_failure"]["case"], 1);
    let o = sweep(&dir, "some.toml", spec, "some.csv", &["--fail-on-error"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("1 of 3 cases failed") && err.contains("--fail-on-error"),
        "{err}"
    );
    assert!(err.contains("case 1"), "{err}");
    let (_, rows) = read_csv(&dir.join("some.csv"));
    assert_eq!(rows.len(), 3, "every row written all the same");
}

#[test]
fn bad_specs_exit_2_naming_the_problem() {
    let dir = tmpdir("bad");
    let cases: [(&str, &str); 10] = [
        (
            "run = \"scenario:depth\"\n[grid]\n\"actuator.nope\" = [1]\n",
            "actuator.nope",
        ),
        (
            "run = \"scenario:depth\"\nsweep = 1\n[grid]\n\"actuator.initial_fill\" = [0.4]\n",
            "unknown key `sweep`",
        ),
        (
            "run = \"scenario:depth\"\n[grid]\n\"actuator.initial_fill\" = []\n",
            "empty",
        ),
        (
            "run = \"scenario:depth\"\n[grid]\n\"actuator.initial_fill\" = { from = 0.3, to = 0.5, steps = 0 }\n",
            "empty range",
        ),
        (
            "run = \"analyze:nothing\"\n[grid]\n\"args.depth\" = [0]\n",
            "no such analysis",
        ),
        (
            "run = \"analyze:fill-limit\"\n[grid]\n\"args.dept\" = [0]\n",
            "has no flag --dept",
        ),
        (
            "run = \"analyze:force\"\n[grid]\n\"args.depth\" = [0]\n",
            "--depth-limit",
        ),
        (
            "run = \"scenario:depth\"\n[grid]\na = [1]\n[random]\nn = 2\n",
            "both [grid] and [random]",
        ),
        (
            "run = \"scenario:nowhere\"\n[grid]\n\"actuator.initial_fill\" = [0.4]\n",
            "nowhere",
        ),
        (
            "run = \"scenario:depth\"\n[random]\nn = 0\n\"actuator.initial_fill\" = { uniform = [0.3, 0.5] }\n",
            "n = 0",
        ),
    ];
    for (i, (spec, needle)) in cases.iter().enumerate() {
        let o = sweep(&dir, &format!("b{i}.toml"), spec, "b.csv", &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{spec}: {err}");
        assert!(
            err.contains(needle),
            "{spec}: stderr lacks {needle:?}: {err}"
        );
    }
    let good = "run = \"scenario:depth\"\n[grid]\n\"actuator.initial_fill\" = [0.4]\n";
    for (flags, needle) in [
        (&["--shard", "0/3"][..], "--shard 0/3"),
        (&["--shard", "4/3"][..], "--shard 4/3"),
        (&["--jobs", "0"][..], "--jobs 0"),
    ] {
        let o = sweep(&dir, "good.toml", good, "g.csv", flags);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flags:?}: {err}");
        assert!(err.contains(needle), "{flags:?}: {err}");
    }
    let o = sweep(&dir, "good.toml", good, "g.parquet", &[]);
    assert_eq!(o.status.code(), Some(2));
    // A fit parameter the log did not determine cannot be drawn.
    std::fs::write(
        dir.join("fit.json"),
        r#"{"parameters": {"actuator.nozzle_efficiency": {"value": 0.9, "std_error": null}},
            "correlation": {"names": ["actuator.nozzle_efficiency"], "matrix": [[null]]}}"#,
    )
    .unwrap();
    let o = sweep(
        &dir,
        "fit.toml",
        "run = \"scenario:depth\"\n[random]\nn = 3\nfrom_fit = \"fit.json\"\n",
        "f.csv",
        &[],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("actuator.nozzle_efficiency has no standard error"),
        "{err}"
    );
}

/// numpy's default quantile of sorted values.
fn quantile(x: &[f64], p: f64) -> f64 {
    let h = p * (x.len() - 1) as f64;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(x.len() - 1);
    x[lo] + (h - lo as f64) * (x[hi] - x[lo])
}

#[test]
fn the_summary_of_a_random_design_is_that_of_its_rows_and_the_band_is_drawn() {
    let dir = tmpdir("summary");
    let o = sweep(
        &dir,
        "r.toml",
        RANDOM_SCENARIO,
        "r.csv",
        &["--json", "--plot", dir.join("band.png").to_str().unwrap()],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["cases"], 13);
    assert_eq!(j["failed"], 0);
    assert!(j["cases_per_s"].as_f64().unwrap() > 0.0);
    let (h, rows) = read_csv(&dir.join("r.csv"));
    for out in ["depth_m", "energy_j", "depth_m@10"] {
        let mut x: Vec<f64> = rows
            .iter()
            .map(|r| r[col(&h, out)].parse().unwrap())
            .collect();
        x.sort_by(f64::total_cmp);
        let s = &j["summary"][out];
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
        assert!(close(s["mean"].as_f64().unwrap(), mean), "{out}: {s}");
        assert!(close(s["sd"].as_f64().unwrap(), sd), "{out}: {s}");
        for (q, p) in [("q05", 0.05), ("q50", 0.5), ("q95", 0.95)] {
            assert!(
                close(s[q].as_f64().unwrap(), quantile(&x, p)),
                "{out} {q}: {s}"
            );
        }
        // The draws spread the outcome: a band, not a line.
        assert!(s["q95"].as_f64().unwrap() > s["q05"].as_f64().unwrap());
    }
    assert!(j["summary"].get("events").is_none());
    let png = std::fs::read(dir.join("band.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

/// The test venv's Python: `VBS_PYTHON`, else `<repo>/.venv/bin/python`.
fn python() -> PathBuf {
    let p = std::env::var_os("VBS_PYTHON").map_or_else(|| repo(".venv/bin/python"), PathBuf::from);
    assert!(
        p.exists(),
        "no Python at {}: set VBS_PYTHON or run ./scripts/python-env.sh",
        p.display()
    );
    p
}

#[test]
fn sweep_dask_local_gives_the_local_rows() {
    let dir = tmpdir("dask");
    let spec = dir.join("r.toml");
    std::fs::write(&spec, RANDOM_SCENARIO).unwrap();
    let local = dir.join("local.csv");
    ok(&[
        "sweep",
        spec.to_str().unwrap(),
        "--out",
        local.to_str().unwrap(),
        "--quiet",
    ]);
    let dask = dir.join("dask.csv");
    let parquet = dir.join("dask.parquet");
    for (out, shards) in [(&dask, "3"), (&parquet, "5")] {
        let o = Command::new(python())
            .arg(repo("scripts/sweep_dask.py"))
            .args([spec.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .args([
                "--local",
                "2",
                "--shards",
                shards,
                "--vbs",
                env!("CARGO_BIN_EXE_vbs"),
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert_eq!(
        std::fs::read(&local).unwrap(),
        std::fs::read(&dask).unwrap(),
        "the Dask run's CSV is the local one, byte for byte"
    );
    // The Parquet file holds the same rows: every number with the same bits.
    let o = Command::new(python())
        .args([
            "-c",
            "import sys, json, pyarrow.parquet as pq; t = pq.read_table(sys.argv[1]); \
             print(json.dumps({'names': t.column_names, 'rows': [list(r.values()) for r in t.to_pylist()]}))",
            parquet.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p: Value = serde_json::from_slice(&o.stdout).unwrap();
    let (h, rows) = read_csv(&local);
    let names: Vec<String> = p["names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap().to_string())
        .collect();
    assert_eq!(names, h);
    let prow = p["rows"].as_array().unwrap();
    assert_eq!(prow.len(), rows.len());
    for (pr, r) in prow.iter().zip(&rows) {
        for (j, cell) in r.iter().enumerate() {
            match &pr[j] {
                Value::String(s) => assert_eq!(s, cell),
                Value::Null => assert_eq!(cell, ""),
                x => same_number(cell, Some(x), &h[j]),
            }
        }
    }
}
