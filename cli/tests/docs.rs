//! `docs/` is the contract in the repository: these tests keep it describing what the code
//! does, and keep the repository from citing documents it does not hold. Each name below is
//! taken from the code (or from the files it generates), never typed here.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use vbs_model::params::{COMPONENT_FIELDS, KEYS, SCENARIO_KEYS};
use vbs_telemetry::Topic;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

fn read(p: &str) -> String {
    std::fs::read_to_string(repo(p)).unwrap_or_else(|e| panic!("{p}: {e}"))
}

/// The names between double quotes after `=> ` in `EventKind::name` (model/src/events.rs).
fn event_kinds() -> Vec<String> {
    let src = read("model/src/events.rs");
    let body = src.split("pub fn name(self)").nth(1).unwrap();
    let body = body.split("pub fn is_warning").next().unwrap();
    let kinds: Vec<String> = body
        .split("=> \"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap().to_string())
        .collect();
    assert!(kinds.len() >= 8, "{kinds:?}");
    kinds
}

#[test]
fn every_event_kind_is_described_in_both_documents() {
    let (model, interfaces) = (read("docs/model.md"), read("docs/interfaces.md"));
    for k in event_kinds() {
        let quoted = format!("`{k}`");
        assert!(model.contains(&quoted), "docs/model.md lacks {quoted}");
        assert!(
            interfaces.contains(&quoted),
            "docs/interfaces.md lacks {quoted}"
        );
    }
}

#[test]
fn every_parameter_key_and_scenario_key_is_in_the_interfaces() {
    let doc = read("docs/interfaces.md");
    for spec in &KEYS {
        let key = format!("`{}`", spec.full_key());
        assert!(doc.contains(&key), "docs/interfaces.md lacks {key}");
        let unit = format!("`{}`", spec.unit);
        assert!(
            spec.unit.is_empty() || doc.contains(&unit),
            "lacks the unit {unit}"
        );
    }
    for (field, _) in COMPONENT_FIELDS {
        assert!(
            doc.contains(&format!("`{field}`")),
            "lacks the component field {field}"
        );
    }
    for key in SCENARIO_KEYS {
        let k = if key == "step" {
            "`[[step]]`".to_string()
        } else {
            format!("`{key}`")
        };
        assert!(
            doc.contains(&k),
            "docs/interfaces.md lacks the scenario key {k}"
        );
    }
}

#[test]
fn every_topic_and_field_of_the_log_is_in_the_interfaces() {
    let doc = read("docs/interfaces.md");
    // The vehicle's topics and the model's (`record --live --params`).
    for t in Topic::EVERY {
        assert!(
            doc.contains(&format!("`{}`", t.name())),
            "lacks {}",
            t.name()
        );
        assert!(
            doc.contains(&format!("`{}`", t.schema_name())),
            "lacks {}",
            t.schema_name()
        );
        for f in t.required_fields() {
            assert!(
                doc.contains(&format!("`{f}`")),
                "{}: lacks the field {f}",
                t.name()
            );
        }
        // The optional fields of the schema too (e.g. `pump_throttle`, `current_fore_a`).
        let schema = t.schema();
        for f in schema["properties"].as_object().unwrap().keys() {
            assert!(
                doc.contains(&format!("`{f}`")),
                "{}: lacks the field {f}",
                t.name()
            );
        }
    }
    for raw in [vbs_telemetry::RAW_RX, vbs_telemetry::RAW_TX] {
        assert!(doc.contains(&format!("`{raw}`")), "lacks {raw}");
    }
}

#[test]
fn every_fmu_variable_is_in_the_interfaces() {
    let doc = read("docs/interfaces.md");
    for model in ["VbsActuator", "VbsHull", "VbsVehicle", "VbsController"] {
        assert!(doc.contains(model), "lacks {model}");
        let xml = read(&format!("modelDescription/{model}.xml"));
        let names: BTreeSet<&str> = xml
            .split("<ScalarVariable name=\"")
            .skip(1)
            .map(|s| s.split('"').next().unwrap())
            .collect();
        assert!(names.len() > 10, "{model}: {names:?}");
        for name in names {
            // `fore.voltage` is listed as such; `fore.tank_volume` as `fore.*` with the
            // actuator's `tank_volume`.
            let leaf = name.rsplit('.').next().unwrap();
            assert!(
                doc.contains(&format!("`{name}`")) || doc.contains(&format!("`{leaf}`")),
                "docs/interfaces.md lacks {model}'s variable {name}"
            );
        }
    }
}

#[test]
fn every_csv_column_of_vbs_simulate_is_in_the_interfaces() {
    let dir = std::env::temp_dir().join(format!("vbs-docs-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("run.csv");
    let out = Command::new(env!("CARGO_BIN_EXE_vbs"))
        .args([
            "simulate",
            "--scenario",
            "depth",
            "--duration",
            "0.1",
            "--quiet",
            "--out",
        ])
        .arg(&csv)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    let doc = read("docs/interfaces.md");
    // The documented list, in its order, is the header.
    let start = doc.find("```\nt_s, x_m,").expect("the CSV column list") + 4;
    let end = start + doc[start..].find("```").unwrap();
    let listed: Vec<&str> = doc[start..end]
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    assert_eq!(listed, header.split(',').collect::<Vec<_>>());
    let _ = std::fs::remove_dir_all(&dir);
}

/// GitHub's anchor of a heading: lower case, punctuation but `-` and `_` dropped, spaces to `-`.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

fn anchors(md: &str) -> BTreeSet<String> {
    md.lines()
        .filter(|l| l.starts_with('#'))
        .map(|l| slug(l.trim_start_matches('#')))
        .collect()
}

/// The project's Markdown documents: the README (the front door), the bridge's, and docs/.
const DOCUMENTS: [&str; 8] = [
    "README.md",
    "bridge/README.md",
    "docs/model.md",
    "docs/interfaces.md",
    "docs/guide.md",
    "docs/architecture.md",
    "docs/performance.md",
    "docs/tests.md",
];

/// Every relative link `[text](target)` of `md`, without its `#anchor`, and the anchor.
fn relative_links(md: &str) -> Vec<(String, Option<String>)> {
    let mut out = Vec::new();
    let mut in_code = false;
    for line in md.lines() {
        if line.trim_start().starts_with("```") {
            in_code = !in_code;
        }
        if in_code {
            continue;
        }
        for piece in line.split("](").skip(1) {
            let Some(target) = piece.split(')').next() else {
                continue;
            };
            if target.contains("://") || target.starts_with("mailto:") || target.contains(' ') {
                continue;
            }
            let (path, anchor) = match target.split_once('#') {
                Some((p, a)) => (p.to_string(), Some(a.to_string())),
                None => (target.to_string(), None),
            };
            out.push((path, anchor));
        }
    }
    out
}

/// Issue 21 item 8: every relative link of every document resolves — to a file or folder of
/// the repository, and where it names a section of a document, to a heading there.
#[test]
fn every_relative_link_resolves_to_a_file_and_its_section() {
    let mut checked = 0;
    let mut sections = 0;
    for file in DOCUMENTS {
        let text = read(file);
        let dir = std::path::Path::new(file)
            .parent()
            .map(|d| d.to_path_buf())
            .unwrap_or_default();
        for (path, anchor) in relative_links(&text) {
            let target = if path.is_empty() {
                std::path::PathBuf::from(file)
            } else {
                dir.join(&path)
            };
            let full = repo(&target.to_string_lossy());
            assert!(
                full.exists(),
                "{file}: the link to {path} reaches nothing ({})",
                full.display()
            );
            checked += 1;
            if let Some(anchor) = anchor.filter(|a| !a.is_empty())
                && full.extension().is_some_and(|e| e == "md")
            {
                let set = anchors(&std::fs::read_to_string(&full).unwrap());
                assert!(
                    set.contains(&anchor),
                    "{file}: {path}#{anchor} names no section of {}",
                    target.display()
                );
                sections += 1;
            }
        }
    }
    assert!(checked >= 15, "only {checked} links checked");
    assert!(sections >= 5, "only {sections} section links checked");
}

/// Every mention `model.md#section` or `interfaces.md#section` in the documents names a
/// section of that document (links, and the references written in text).
#[test]
fn links_into_the_documents_reach_their_sections() {
    let docs = [
        ("docs/model.md", "model.md"),
        ("docs/interfaces.md", "interfaces.md"),
    ];
    let targets: Vec<(String, BTreeSet<String>)> = docs
        .iter()
        .map(|(p, name)| (name.to_string(), anchors(&read(p))))
        .collect();
    let mut checked = 0;
    for file in DOCUMENTS {
        let text = read(file);
        for (name, set) in &targets {
            for piece in text.split(&format!("{name}#")).skip(1) {
                let anchor = piece.split(')').next().unwrap();
                assert!(
                    set.contains(anchor),
                    "{file}: {name}#{anchor} names no section"
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 10, "only {checked} links checked");
}

/// The README is the front door: what a newcomer reads in five minutes (issue 21 item 8);
/// the rest is in docs/.
#[test]
fn the_readme_is_a_short_front_door() {
    let lines = read("README.md").lines().count();
    assert!(
        lines <= 200,
        "README.md has {lines} lines: move the detail into docs/"
    );
}

/// Every text file of the repository (relative paths), but build output, environments and
/// vendored packages.
fn repository_files() -> Vec<String> {
    const SKIP: [&str; 6] = [
        "target",
        ".git",
        "node_modules",
        ".venv",
        "out",
        "__pycache__",
    ];
    const TEXT: [&str; 9] = [
        ".rs", ".md", ".toml", ".py", ".sh", ".xml", ".json", ".sets", ".mjs",
    ];
    let root = repo("");
    let mut out = Vec::new();
    let mut stack = vec![root.clone()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            let name = path.file_name().unwrap().to_string_lossy().to_string();
            if path.is_dir() {
                if !SKIP.contains(&name.as_str()) {
                    stack.push(path);
                }
            } else if TEXT.iter().any(|e| name.ends_with(e)) && name != "package-lock.json" {
                let rel = path.strip_prefix(&root).unwrap();
                out.push(rel.to_string_lossy().replace('\\', "/"));
            }
        }
    }
    out
}

#[test]
fn nothing_cites_a_document_the_repository_does_not_hold() {
    // The specification files of the project's workspace are not shipped: a citation of one
    // sends a user to nothing. docs/ says the same things in the repository.
    let files = repository_files();
    assert!(files.iter().any(|f| f == "docs/model.md"), "{files:?}");
    let gone = ["MODEL", "INTERFACES", "ARCHITECTURE", "STYLE"].map(|n| format!("{n}.md"));
    for f in files.iter().filter(|f| f.as_str() != "cli/tests/docs.rs") {
        let text = read(f);
        for g in &gone {
            assert!(!text.contains(g.as_str()), "{f} cites {g}");
        }
    }
}
