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
