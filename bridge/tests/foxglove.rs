//! A bridge recording of the virtual prototype as other tools see it: Foxglove's layout
//! (data/foxglove_layout.json) names only topics and fields the recording has; Foxglove's own
//! TypeScript reader (`@mcap/core`, under node: tests/node/read_mcap.mjs) reads it streamed and
//! indexed with the counts of our reader; `--compression zstd` recordings read alike (by us and
//! by Python's `mcap`), also when the recorder is killed.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;
use vbs_telemetry::{Log, read_log};

/// A child process killed when the test ends, however it ends.
struct Guard(Child);

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Start the virtual vehicle on a pty at 4 times real time; its path.
fn sim_vehicle() -> (Guard, String) {
    let mut c = Command::new(bridge())
        .args([
            "sim-vehicle",
            "--pty",
            "--quiet",
            "--speed",
            "4",
            "--seed",
            "5",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(c.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let path = line.trim().to_string();
    assert!(path.starts_with("/dev/"), "first line of stdout: {line:?}");
    (Guard(c), path)
}

/// Selector, pump on and off, a vent opened and closed: every /vbs/actuators field moves, and
/// commands are sent and acked.
const PLAN: &str = r#"
[[command]]
t_s = 0.5
output = "selector"
value = 1
[[command]]
t_s = 1.0
output = "pump"
value = 1.0
[[command]]
t_s = 3.0
output = "pump"
value = 0
[[command]]
t_s = 3.5
output = "vent_fore"
value = 1
[[command]]
t_s = 4.5
output = "vent_fore"
value = 0
"#;

/// Record 6 s of vehicle time with the plan; `extra` flags; the log read back by us.
fn record(pty: &str, out: &Path, extra: &[&str]) -> Log {
    let plan = out.with_extension("toml");
    std::fs::write(&plan, PLAN).unwrap();
    let o = Command::new(bridge())
        .args(["record", "--port", pty, "--out", out.to_str().unwrap()])
        .args(["--duration", "6", "--speed", "4", "--quiet", "--script"])
        .arg(&plan)
        .args(extra)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let log = read_log(&std::fs::read(out).unwrap()).unwrap();
    assert!(!log.truncated, "{:?}", log.damage);
    log
}

fn counts(log: &Log) -> BTreeMap<String, u64> {
    let mut m = BTreeMap::new();
    for r in &log.records {
        *m.entry(r.topic.clone()).or_default() += 1;
    }
    m
}

fn as_counts(v: &Value) -> BTreeMap<String, u64> {
    v.as_object()
        .unwrap_or_else(|| panic!("not an object: {v}"))
        .iter()
        .map(|(k, n)| (k.clone(), n.as_u64().unwrap()))
        .collect()
}

/// The compression of every chunk record of an MCAP file (the format: opcode 0x06 and a u64
/// length, then three u64, a u32 CRC and the compression string), up to the data end (0x0F).
fn chunk_compressions(b: &[u8]) -> Vec<String> {
    let mut out = Vec::new();
    let mut pos = 8;
    while pos + 9 <= b.len() && b[pos] != 0x0F {
        let len = u64::from_le_bytes(b[pos + 1..pos + 9].try_into().unwrap()) as usize;
        if b[pos] == 0x06 {
            let at = pos + 9 + 28;
            let n = u32::from_le_bytes(b[at..at + 4].try_into().unwrap()) as usize;
            out.push(String::from_utf8(b[at + 4..at + 4 + n].to_vec()).unwrap());
        }
        pos += 9 + len;
    }
    out
}

fn py_read(path: &Path, non_seeking: bool) -> Value {
    let mut c = Command::new(python());
    c.arg(repo().join("tests/bridge/read_mcap.py")).arg(path);
    if non_seeking {
        c.arg("--non-seeking");
    }
    let o = c.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// node with tests/node's packages: `VBS_NODE` or `node`; panics with what to run if the
/// packages are not installed (these tests must not be skipped silently).
fn node() -> PathBuf {
    let modules = repo().join("tests/node/node_modules/@mcap/core");
    assert!(
        modules.exists(),
        "{} is missing: run ./scripts/node-env.sh (npm ci in tests/node)",
        modules.display()
    );
    std::env::var_os("VBS_NODE").map_or_else(|| PathBuf::from("node"), PathBuf::from)
}

/// One message path of the layout: `/topic{a.b==value}.field.sub` (the forms it uses).
#[derive(Debug)]
struct MessagePath {
    topic: String,
    filters: Vec<(Vec<String>, Value)>,
    field: Vec<String>,
}

fn is_id(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Parse a path as Foxglove's message path grammar does, for the subset the layout may use
/// (no slices, no modifiers, filters only on the message itself); panics on anything else.
fn parse_path(p: &str) -> MessagePath {
    let end = p.find(['.', '{']).unwrap_or(p.len());
    let topic = &p[..end];
    assert!(
        topic.starts_with('/') && topic[1..].split('/').all(is_id),
        "{p}: topic {topic:?}"
    );
    let (mut filters, mut field) = (Vec::new(), Vec::new());
    let mut rest = &p[end..];
    while !rest.is_empty() {
        if let Some(r) = rest.strip_prefix('{') {
            assert!(field.is_empty(), "{p}: a filter on a field");
            let close = r
                .find('}')
                .unwrap_or_else(|| panic!("{p}: unclosed filter"));
            let (path, v) = r[..close].split_once("==").unwrap();
            let path: Vec<String> = path.split('.').map(String::from).collect();
            assert!(path.iter().all(|s| is_id(s)), "{p}");
            let v = match v {
                "true" => Value::Bool(true),
                "false" => Value::Bool(false),
                s if s.starts_with(['"', '\'']) => Value::String(s[1..s.len() - 1].into()),
                s => Value::from(s.parse::<i64>().unwrap()),
            };
            filters.push((path, v));
            rest = &r[close + 1..];
        } else if let Some(r) = rest.strip_prefix('.') {
            let e = r.find(['.', '{']).unwrap_or(r.len());
            assert!(is_id(&r[..e]), "{p}: field {:?} (no modifiers)", &r[..e]);
            field.push(r[..e].to_string());
            rest = &r[e..];
        } else {
            panic!("{p}: cannot parse {rest:?}");
        }
    }
    MessagePath {
        topic: topic.into(),
        filters,
        field,
    }
}

fn get<'a>(v: &'a Value, path: &[String]) -> Option<&'a Value> {
    path.iter().try_fold(v, |v, k| v.get(k))
}

/// Every panel id of a layout tree (a panel id, or a split of two trees).
fn panel_ids(node: &Value, out: &mut Vec<String>) {
    match node {
        Value::String(id) => out.push(id.clone()),
        Value::Object(split) => {
            assert!(
                matches!(split["direction"].as_str(), Some("row" | "column")),
                "{node}"
            );
            let pct = split["splitPercentage"].as_f64().unwrap();
            assert!(0.0 < pct && pct < 100.0, "{node}");
            panel_ids(&split["first"], out);
            panel_ids(&split["second"], out);
        }
        other => panic!("not a layout node: {other}"),
    }
}

/// The layout's message paths: (panel, path, must be numeric).
fn layout_paths(layout: &Value) -> Vec<(String, String, bool)> {
    let config = layout["configById"].as_object().unwrap();
    let mut ids = Vec::new();
    panel_ids(&layout["layout"], &mut ids);
    let shown: BTreeSet<&String> = ids.iter().collect();
    assert_eq!(shown.len(), ids.len(), "a panel twice");
    assert_eq!(
        shown,
        config.keys().collect::<BTreeSet<_>>(),
        "the panels laid out are the panels configured"
    );
    let mut paths = Vec::new();
    for (id, cfg) in config {
        let (kind, _) = id.split_once('!').unwrap();
        match kind {
            "Plot" | "StateTransitions" => {
                if kind == "Plot" {
                    // The Plot panel's settings (its PlotConfig), so Foxglove shows it as laid out.
                    for k in [
                        "showLegend",
                        "legendDisplay",
                        "showPlotValuesInLegend",
                        "showXAxisLabels",
                        "showYAxisLabels",
                        "isSynced",
                        "xAxisVal",
                        "sidebarDimension",
                    ] {
                        assert!(cfg.get(k).is_some(), "{id} lacks {k}");
                    }
                    assert_eq!(cfg["xAxisVal"], "timestamp", "{id}");
                }
                let series = cfg["paths"].as_array().unwrap();
                assert!(!series.is_empty(), "{id}");
                for s in series {
                    assert_eq!(s["timestampMethod"], "receiveTime", "{id}: {s}");
                    assert_eq!(s["enabled"], true, "{id}: {s}");
                    let value = s["value"].as_str().unwrap().to_string();
                    paths.push((id.clone(), value, kind == "Plot"));
                }
            }
            "RawMessages" => {
                paths.push((id.clone(), cfg["topicPath"].as_str().unwrap().into(), false));
            }
            other => panic!("{id}: panel type {other} not expected in this layout"),
        }
    }
    paths
}

#[test]
fn the_foxglove_layout_names_only_what_a_recording_has_and_foxglove_reads_it() {
    let dir = tempdir("foxglove");
    let (_sim, pty) = sim_vehicle();
    let out = dir.join("run.mcap");
    // With the model beside the vehicle: the layout's measured-vs-predicted plots and
    // residuals have their topics.
    let params = repo().join("data/demo_platform.toml");
    let log = record(
        &pty,
        &out,
        &[
            "--live",
            "127.0.0.1:0",
            "--params",
            params.to_str().unwrap(),
        ],
    );

    // The layout: every topic and field it names, in this recording.
    let layout: Value = serde_json::from_str(
        &std::fs::read_to_string(repo().join("data/foxglove_layout.json")).unwrap(),
    )
    .unwrap();
    let mut named: BTreeSet<(String, String)> = BTreeSet::new();
    for (panel, p, numeric) in layout_paths(&layout) {
        let mp = parse_path(&p);
        let msgs: Vec<&Value> = log
            .topic(&mp.topic)
            .filter_map(|r| r.json.as_ref())
            .collect();
        assert!(
            !msgs.is_empty(),
            "{panel}: {p}: no {} in the recording",
            mp.topic
        );
        let kept: Vec<&Value> = msgs
            .into_iter()
            .filter(|m| mp.filters.iter().all(|(f, v)| get(m, f) == Some(v)))
            .collect();
        assert!(
            !kept.is_empty(),
            "{panel}: {p}: no message passes the filter"
        );
        for (f, _) in &mp.filters {
            named.insert((mp.topic.clone(), f.join(".")));
        }
        if mp.field.is_empty() {
            named.insert((mp.topic.clone(), String::new()));
            continue;
        }
        for m in &kept {
            let v = get(m, &mp.field).unwrap_or_else(|| panic!("{panel}: {p}: not in {m}"));
            assert!(
                !numeric || v.is_number(),
                "{panel}: {p}: {v} is not a number to plot"
            );
        }
        named.insert((mp.topic.clone(), mp.field.join(".")));
    }
    // And it shows what it is for: depth, pitch, pump current, every actuator field of the
    // recording, the commands and the events.
    let mut want: BTreeSet<(String, String)> = [
        ("/vbs/depth", "depth_m"),
        ("/vbs/attitude", "pitch_rad"),
        ("/vbs/pump", "current_a"),
        ("/vbs/command", "pwm_us"),
        ("/vbs/event", "text"),
        ("/vbs/event", "level"),
        ("/vbs/model/depth", "depth_m"),
        ("/vbs/model/attitude", "pitch_rad"),
        ("/vbs/model/pump", "current_a"),
        ("/vbs/residual", "ratio"),
        ("/vbs/residual", "signal"),
    ]
    .map(|(t, f)| (t.to_string(), f.to_string()))
    .into();
    for r in log.topic("/vbs/actuators") {
        for k in r.json.as_ref().unwrap().as_object().unwrap().keys() {
            want.insert(("/vbs/actuators".into(), k.clone()));
        }
    }
    assert_eq!(
        want.len(),
        11 + 8,
        "the shared pump's eight actuator fields"
    );
    let missing: Vec<_> = want.difference(&named).collect();
    assert!(missing.is_empty(), "the layout does not show {missing:?}");

    // Foxglove's reader, streamed (chunk CRCs checked) and indexed: our counts, our metadata.
    let o = Command::new(node())
        .arg(repo().join("tests/node/read_mcap.mjs"))
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let ts: Value = serde_json::from_slice(&o.stdout).unwrap();
    let ours = counts(&log);
    assert!(
        ours["/vbs/command"] >= 10 && ours["/vbs/event"] >= 3,
        "{ours:?}"
    );
    assert_eq!(ts["stream"]["done"], true);
    assert_eq!(as_counts(&ts["stream"]["topics"]), ours, "streamed");
    assert_eq!(as_counts(&ts["indexed"]["topics"]), ours, "indexed");
    assert_eq!(as_counts(&ts["indexed"]["statistics"]), ours, "statistics");
    assert_eq!(ts["stream"]["compressions"], serde_json::json!([""]));
    assert_eq!(ts["indexed"]["compressions"], serde_json::json!([""]));
    assert!(
        ts["indexed"]["chunks"].as_u64().unwrap() >= 2,
        "{}",
        ts["indexed"]
    );
    for (name, m) in &log.metadata {
        for (k, v) in m {
            assert_eq!(ts["stream"]["metadata"][name][k], *v.as_str(), "{name}.{k}");
            assert_eq!(
                ts["indexed"]["metadata"][name][k],
                *v.as_str(),
                "{name}.{k}"
            );
        }
    }
    // The fields Foxglove decodes are ours.
    for (topic, fields) in ts["stream"]["fields"].as_object().unwrap() {
        let mut keys = BTreeSet::new();
        for r in log.topic(topic) {
            keys.extend(
                r.json
                    .as_ref()
                    .unwrap()
                    .as_object()
                    .unwrap()
                    .keys()
                    .cloned(),
            );
        }
        let theirs: BTreeSet<String> = fields
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_str().unwrap().to_string())
            .collect();
        assert_eq!(theirs, keys, "{topic}");
    }
}

#[test]
fn a_zstd_recording_reads_alike_also_when_the_recorder_is_killed() {
    let dir = tempdir("zstd");
    let (_sim, pty) = sim_vehicle();
    let plain = record(&pty, &dir.join("plain.mcap"), &[]);
    let out = dir.join("zstd.mcap");
    let log = record(&pty, &out, &["--compression", "zstd"]);
    let bytes = std::fs::read(&out).unwrap();
    let cs = chunk_compressions(&bytes);
    assert!(cs.len() >= 2 && cs.iter().all(|c| c == "zstd"), "{cs:?}");
    // Python's reader: our counts and metadata.
    let py = py_read(&out, false);
    assert!(py["error"].is_null(), "{}", py["error"]);
    assert_eq!(as_counts(&py["topics"]), counts(&log));
    assert_eq!(
        py["metadata"]["vbs"]["output_map"],
        log.metadata["vbs"]["output_map"].as_str()
    );
    // The same session length gives about the same messages; zstd stores them in at most
    // 0.6 of the bytes (measured: 0.44 for 0.5 s chunks of JSON and raw frames).
    let per_msg = |b: usize, l: &Log| b as f64 / l.records.len() as f64;
    let plain_bytes = std::fs::metadata(dir.join("plain.mcap")).unwrap().len() as usize;
    let ratio = per_msg(bytes.len(), &log) / per_msg(plain_bytes, &plain);
    assert!(ratio < 0.6, "zstd/plain bytes per message: {ratio}");

    // Killed (SIGKILL) mid-recording: the chunks before the one being written are all there,
    // for us and for Python's reader alike; that chunk is lost whole.
    let killed = dir.join("killed.mcap");
    let rec = Command::new(bridge())
        .args(["record", "--port", &pty, "--out", killed.to_str().unwrap()])
        .args(["--speed", "4", "--quiet", "--compression", "zstd"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut rec = Guard(rec);
    std::thread::sleep(Duration::from_millis(2200));
    rec.0.kill().unwrap();
    rec.0.wait().unwrap();
    let bytes = std::fs::read(&killed).unwrap();
    let log = read_log(&bytes).unwrap();
    assert!(log.truncated);
    // 2.2 s of wall time at speed 4, flushed every 0.5 s: well over 1 s of wall time is in
    // whole chunks, 4 s of vehicle time with ATTITUDE at 20 Hz.
    let n = log.topic("/vbs/attitude").count();
    assert!(n >= 80, "{n} ATTITUDE kept");
    let py = py_read(&killed, true);
    assert!(
        py["error"].as_str().is_some(),
        "the python reader stops at the cut"
    );
    assert_eq!(as_counts(&py["topics"]), counts(&log));
    let ms: Vec<u64> = log
        .topic("/vbs/attitude")
        .map(|r| r.json.as_ref().unwrap()["time_boot_ms"].as_u64().unwrap())
        .collect();
    assert!(ms.windows(2).all(|w| w[0] < w[1]), "in order, no hole");
}

#[test]
fn an_unknown_compression_is_refused_with_exit_2_naming_the_allowed_ones() {
    let o = Command::new(bridge())
        .args(["record", "--port", "/dev/null", "--out", "/dev/null"])
        .args(["--compression", "lz4"])
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("lz4") && e.contains("none, zstd"), "{e}");
}
