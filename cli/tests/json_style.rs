//! One JSON style (issue 28): every `vbs` command's `--json` — each analysis (also where
//! their numbers are null), simulate, params, fit, sweep — is one pretty-printed object with a
//! trailing newline, snake_case keys, no NaN or infinity, numbers shortest-round-trip, and a
//! reason beside every null number (tests/support/json_style.rs says exactly what is checked).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

#[path = "support/json_style.rs"]
mod json_style;

use std::path::PathBuf;
use std::process::Command;

fn repo(rel: &str) -> String {
    format!("{}/../{rel}", env!("CARGO_MANIFEST_DIR"))
}

/// `vbs ARGS` succeeds; its stdout.
fn stdout(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_vbs"))
        .args(args)
        .output()
        .expect("vbs runs");
    assert!(
        out.status.success(),
        "vbs {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn tmpdir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("vbs-json-style-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn the_checker_finds_what_it_is_for() {
    use json_style::problems;
    assert!(
        problems(
            "ok",
            "{\n  \"a_m\": 0.1,\n  \"b\": [\n    1,\n    2.5\n  ]\n}\n"
        )
        .is_empty()
    );
    let bad = |text: &str, needle: &str| {
        let p = problems("t", text);
        assert!(p.iter().any(|p| p.contains(needle)), "{text:?}: {p:?}");
    };
    bad("{\"a\": 1}", "ended by one newline");
    bad("{\"a\": 1}\n", "not pretty-printed");
    bad("{\n  \"a\": 1\n}\n\n", "ended by one newline");
    bad("{\n    \"a\": 1\n}\n", "indented 4, not 2");
    bad("{\n  \"fillFraction\": 1\n}\n", "not snake_case");
    bad(
        "{\n  \"a\": 0.10000000000000000555\n}\n",
        "not written shortest",
    );
    bad("{\n  \"a\": 1.50\n}\n", "not written shortest (1.5)");
    bad("{\n  \"a\": null\n}\n", "null with no null_reason");
    bad("{\n  \"a\": \"NaN\"\n}\n", "the string \"NaN\"");
    bad(
        "{\n  \"a\": [\n    null\n  ]\n}\n",
        "null with no null_reason",
    );
    assert!(problems("ok", "{\n  \"a\": null,\n  \"null_reason\": \"why\"\n}\n").is_empty());
    assert!(problems("ok", "{\n  \"actuator.tank_volume\": 1\n}\n").is_empty());
}

#[test]
fn every_vbs_json_is_one_style() {
    let dir = tmpdir();
    let demo = repo("data/demo_platform.toml");
    let mut runs: Vec<Vec<String>> = Vec::new();
    let mut add = |args: &[&str]| runs.push(args.iter().map(|s| s.to_string()).collect());
    // Each analysis; the efficiency where the pump cannot start (every field but the limit
    // null) and the CABS comparison the VBS cannot win (no break-even efficiency).
    add(&["analyze", "fill-limit"]);
    add(&[
        "analyze",
        "force",
        "--depth-limit",
        "30",
        "--pressure-limit",
        "760000",
    ]);
    add(&["analyze", "vent-time", "--vent-ratio", "0.0003"]);
    add(&["analyze", "efficiency", "--curve-points", "11"]);
    add(&["analyze", "efficiency", "--voltage", "0.1"]);
    add(&[
        "analyze",
        "efficiency",
        "--voltage",
        "6",
        "--curve-points",
        "11",
    ]);
    add(&[
        "analyze",
        "cabs",
        "--depth",
        "10",
        "--fill",
        "0.5",
        "--cabs-pressure",
        "2e7",
    ]);
    add(&[
        "analyze",
        "cabs",
        "--depth",
        "100",
        "--fill",
        "0.5",
        "--cabs-pressure",
        "2e7",
    ]);
    add(&[
        "analyze",
        "size",
        "--neutral-volume",
        "0.001",
        "--max-force",
        "2",
    ]);
    add(&["params"]);
    add(&["params", "--params", &demo]);
    let log = dir.join("run.mcap");
    add(&[
        "simulate",
        "--scenario",
        "depth",
        "--duration",
        "5",
        "--quiet",
    ]);
    add(&[
        "simulate",
        "--params",
        &demo,
        "--scenario",
        "dive",
        "--duration",
        "20",
        "--out",
        log.to_str().unwrap(),
        "--quiet",
    ]);
    for args in &mut runs {
        args.push("--json".into());
    }
    let spec = dir.join("sweep.toml");
    std::fs::write(
        &spec,
        "run = \"analyze:efficiency\"\nargs = { curve_points = 11 }\n[grid]\n\"args.voltage\" = [0.1, 12.0]\n",
    )
    .unwrap();
    let mut checked = 0;
    for args in &runs {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        json_style::assert_style(&args.join(" "), &stdout(&a));
        checked += 1;
    }
    // The fit of the simulated log, and a sweep with a failing case.
    let fit = [
        "fit",
        log.to_str().unwrap(),
        "--free",
        "actuator.nozzle_efficiency",
        "--starts",
        "1",
        "--no-plot",
        "--quiet",
        "--json",
    ];
    json_style::assert_style("fit", &stdout(&fit));
    let csv = dir.join("sweep.csv");
    let sweep = [
        "sweep",
        spec.to_str().unwrap(),
        "--out",
        csv.to_str().unwrap(),
        "--json",
    ];
    json_style::assert_style("sweep", &stdout(&sweep));
    // A random design's summary of one case, whose spreads have no sample deviation.
    std::fs::write(
        &spec,
        "run = \"analyze:efficiency\"\nargs = { curve_points = 11 }\n[random]\nn = 1\nseed = 1\n\"args.voltage\" = { uniform = [11.0, 12.0] }\n",
    )
    .unwrap();
    let text = stdout(&sweep);
    json_style::assert_style("sweep (random)", &text);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let eff = &v["summary"]["average_efficiency"];
    assert_eq!(eff["n"], 1, "{v}");
    assert!(eff["sd"].is_null() && eff["null_reason"].is_string(), "{v}");
    assert_eq!(checked + 3, 16);
    let _ = std::fs::remove_dir_all(&dir);
}
