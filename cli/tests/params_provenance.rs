//! `vbs params` shows every value's provenance, the vehicle's component lines included
//! (issue 11: they printed an empty one).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use serde_json::Value;
use std::process::Command;

fn vbs(args: &[&str]) -> String {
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

const DEMO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../data/demo_platform.toml");

/// The `vehicle.*` rows of the text output: (key, provenance after the `#`).
fn component_rows(text: &str) -> Vec<(String, String)> {
    text.lines()
        .filter(|l| l.starts_with("vehicle."))
        .map(|l| {
            let (lhs, prov) = l.split_once("    # ").expect("a provenance column");
            let key = lhs.split(" = ").next().unwrap().to_string();
            (key, prov.trim().to_string())
        })
        .collect()
}

#[test]
fn every_component_value_of_both_shipped_files_shows_its_provenance() {
    // 6 components of the notional vehicle and 5 of the demo platform, 4 values each.
    for (args, rows) in [(&[][..], 24), (&["--params", DEMO][..], 20)] {
        let mut a = vec!["params"];
        a.extend_from_slice(args);
        let text = vbs(&a);
        let found = component_rows(&text);
        assert_eq!(found.len(), rows, "{text}");
        for (key, prov) in &found {
            assert!(
                prov.starts_with("thesis") || prov.starts_with("assumed"),
                "{key}: provenance {prov:?}"
            );
        }
        // The JSON gives the same [value, unit, provenance] for each.
        a.push("--json");
        let json: Value = serde_json::from_str(&vbs(&a)).unwrap();
        for (key, prov) in &found {
            assert_eq!(json[key][2].as_str(), Some(prov.as_str()), "{key}");
        }
    }
}

#[test]
fn a_set_component_value_says_so_and_its_line_keeps_the_files() {
    let text = vbs(&["params", "--set", "vehicle.keel.mass=0.02"]);
    let rows = component_rows(&text);
    let prov = |k: &str| rows.iter().find(|(key, _)| key == k).unwrap().1.clone();
    assert_eq!(prov("vehicle.keel.mass"), "set on the command line");
    // data/notional_vehicle.toml: the keel is Table 3's lost sixth point mass, assumed.
    assert!(prov("vehicle.keel.x").starts_with("assumed: Table 3's sixth point mass is lost"));
}

/// `vbs params --toml` is a parameter file: written for both shipped files and a `--set`
/// changed set, loaded back with `--params`, it gives the same parameters (every value, unit
/// and provenance of `vbs params --json`, the numbers bit for bit), the topology's provenance
/// aside (a plain string: the file keeps it in a comment).
#[test]
fn the_toml_template_loads_back_to_the_same_parameters() {
    let dir = std::env::temp_dir().join(format!("vbs-params-toml-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let sets: [&[&str]; 3] = [
        &[],
        &["--params", DEMO],
        &[
            "--set",
            "actuator.nozzle_efficiency=0.1234567890123",
            "--set",
            "vehicle.keel.mass=0.0203",
            "--set",
            "actuator.pump_displacement=7.000000000000001e-8",
        ],
    ];
    for (i, sel) in sets.iter().enumerate() {
        let mut a = vec!["params", "--toml"];
        a.extend_from_slice(sel);
        let text = vbs(&a);
        assert!(text.ends_with('\n') && !text.ends_with("\n\n"), "{text}");
        let file = dir.join(format!("set{i}.toml"));
        std::fs::write(&file, &text).unwrap();
        let mut first = vec!["params", "--json"];
        first.extend_from_slice(sel);
        let first: Value = serde_json::from_str(&vbs(&first)).unwrap();
        let back = vbs(&["params", "--json", "--params", file.to_str().unwrap()]);
        let back: Value = serde_json::from_str(&back).unwrap();
        let (first, back) = (first.as_object().unwrap(), back.as_object().unwrap());
        let keys = |m: &serde_json::Map<String, Value>| m.keys().cloned().collect::<Vec<_>>();
        assert_eq!(keys(first), keys(back), "set {i}");
        for (k, v) in first {
            if k == "actuator.topology" {
                assert_eq!(v[0], back[k][0], "{k}");
                continue;
            }
            assert_eq!(v, &back[k], "set {i}: {k}");
            if let (Some(x), Some(y)) = (v[0].as_f64(), back[k][0].as_f64()) {
                assert_eq!(x.to_bits(), y.to_bits(), "set {i}: {k}");
            }
        }
        // And written again from the file, the same text but for the line naming the source.
        let again = vbs(&["params", "--toml", "--params", file.to_str().unwrap()]);
        let body = |t: &str| t.lines().skip(1).map(str::to_string).collect::<Vec<_>>();
        let strip = |v: Vec<String>| {
            v.into_iter()
                .map(|l| match l.split_once("  # ") {
                    Some((e, _)) if l.starts_with("topology") => e.to_string(),
                    _ => l,
                })
                .collect::<Vec<_>>()
        };
        assert_eq!(strip(body(&again)), strip(body(&text)), "set {i}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
