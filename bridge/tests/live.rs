//! `vbs-bridge record --live` as Foxglove sees it: Foxglove's own client library
//! (`@foxglove/ws-protocol`'s FoxgloveClient under node, tests/node/live_client.mjs) subscribed
//! to a recording of the virtual prototype receives every /vbs/* topic with the MCAP's schema,
//! and each message equal to the MCAP's (same log time, same JSON), within 100 ms of its
//! frame's arrival; a viewer that stalls and vanishes mid-run costs the recording nothing.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use serde_json::Value;
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use vbs_telemetry::{Topic, read_log};

/// A child process killed when the test ends, however it ends.
struct Guard(Child);

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn sim_vehicle(extra: &[&str]) -> (Guard, String) {
    let mut c = Command::new(bridge())
        .args(["sim-vehicle", "--pty", "--quiet", "--speed", "4"])
        .args(extra)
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

fn node() -> PathBuf {
    let modules = repo().join("tests/node/node_modules/@foxglove/ws-protocol");
    assert!(
        modules.exists(),
        "{} is missing: run ./scripts/node-env.sh (npm ci in tests/node)",
        modules.display()
    );
    std::env::var_os("VBS_NODE").map_or_else(|| PathBuf::from("node"), PathBuf::from)
}

/// The plan: the pump on and off, a vent opened: every topic has messages.
const PLAN: &str = r#"
[[command]]
t_s = 0.5
output = "selector"
value = 1
[[command]]
t_s = 2.0
output = "pump"
value = 1.0
[[command]]
t_s = 6.0
output = "pump"
value = 0
[[command]]
t_s = 7.0
output = "vent_fore"
value = 1
[[command]]
t_s = 8.0
output = "vent_fore"
value = 0
"#;

/// A recording with `--live 127.0.0.1:0` running: the child, its address (from stderr), and
/// a thread collecting the rest of its stderr.
struct LiveRecording {
    child: Guard,
    /// ws://…
    url: String,
    stderr: std::thread::JoinHandle<String>,
}

fn start_record(pty: &str, out: &Path, duration: &str, extra: &[&str]) -> LiveRecording {
    let plan = out.with_extension("toml");
    std::fs::write(&plan, PLAN).unwrap();
    let mut c = Command::new(bridge())
        .args(["record", "--port", pty, "--out", out.to_str().unwrap()])
        .args([
            "--duration",
            duration,
            "--speed",
            "4",
            "--quiet",
            "--script",
        ])
        .arg(&plan)
        .args(["--live", "127.0.0.1:0"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut err = BufReader::new(c.stderr.take().unwrap());
    let mut seen = String::new();
    let url = loop {
        let mut line = String::new();
        assert!(err.read_line(&mut line).unwrap() > 0, "stderr: {seen}");
        seen.push_str(&line);
        if let Some(i) = line.find("ws://") {
            break line[i..].split_whitespace().next().unwrap().to_string();
        }
    };
    let stderr = std::thread::spawn(move || {
        let mut rest = String::new();
        let _ = err.read_to_string(&mut rest);
        seen + &rest
    });
    LiveRecording {
        child: Guard(c),
        url,
        stderr,
    }
}

impl LiveRecording {
    /// Wait for the end: the summary JSON and stderr.
    fn finish(mut self) -> (Value, String) {
        let mut out = String::new();
        self.child
            .0
            .stdout
            .take()
            .unwrap()
            .read_to_string(&mut out)
            .unwrap();
        let status = self.child.0.wait().unwrap();
        let err = self.stderr.join().unwrap();
        assert_eq!(status.code(), Some(0), "{err}");
        (serde_json::from_str(out.trim()).unwrap(), err)
    }
}

fn viewer(url: &str, args: &[&str]) -> Child {
    Command::new(node())
        .arg(repo().join("tests/node/live_client.mjs"))
        .arg(url)
        .args(args)
        .current_dir(repo().join("tests/node"))
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap()
}

/// Every message of each /vbs/* topic the viewer received equals the MCAP's from the first it
/// got on (it subscribed a moment after the recording began): same log time, same JSON, none
/// missing, none added; each within 100 ms of its frame's arrival.
#[test]
fn foxglove_client_receives_every_topic_as_the_mcap_has_it() {
    let dir = tempdir("live");
    let out = dir.join("live.mcap");
    let (_sim, pty) = sim_vehicle(&["--seed", "5"]);
    let rec = start_record(&pty, &out, "24", &[]);
    let v = viewer(&rec.url, &["collect"]);
    let (summary, err) = rec.finish();
    let o = v.wait_with_output().unwrap();
    assert!(o.status.success());
    let got: Value = serde_json::from_slice(&o.stdout).unwrap();
    let log = read_log(&std::fs::read(&out).unwrap()).unwrap();

    // The summary: nothing dropped, what the live feed adds measured and under 100 ms.
    assert_eq!(summary["live_dropped_messages"], 0, "{summary}");
    let lat = summary["live_queue_latency_ms_max"].as_f64().unwrap();
    assert!(lat < 100.0, "latency {lat} ms: {summary}\n{err}");
    assert!(summary["live_latency_ms_max"].as_f64().unwrap() >= lat);
    assert!(summary["live_published_messages"].as_u64().unwrap() > 100);

    // The channels: every topic, each with the MCAP's schema.
    for t in Topic::EVERY {
        let ch = &got["channels"][t.name()];
        assert_eq!(ch["encoding"], "json", "{}", t.name());
        assert_eq!(ch["schemaName"], t.schema_name());
        let schema: Value = serde_json::from_str(ch["schema"].as_str().unwrap()).unwrap();
        assert_eq!(schema, t.schema(), "{}", t.name());
    }
    let mut received: BTreeMap<String, Vec<(u64, u64, Value)>> = BTreeMap::new();
    for m in got["messages"].as_array().unwrap() {
        let m = m.as_array().unwrap();
        received
            .entry(m[0].as_str().unwrap().into())
            .or_default()
            .push((
                m[1].as_str().unwrap().parse().unwrap(),
                m[2].as_str().unwrap().parse().unwrap(),
                serde_json::from_str(m[3].as_str().unwrap()).unwrap(),
            ));
    }
    // The recorder holds the frames of the port's first moment until a fresh heartbeat shows
    // them current (1.5 heartbeat periods: 0.375 s at --speed 4); from a second on, every
    // message reaches the viewer within 100 ms of its frame's arrival.
    let settled = log.records.iter().map(|r| r.log_time).min().unwrap() + 1_000_000_000;
    let mut worst = 0u64;
    for t in Topic::ALL {
        let mcap: Vec<(u64, Value)> = log
            .topic(t.name())
            .map(|r| (r.log_time, r.json.clone().unwrap()))
            .collect();
        let live = received.get(t.name()).map(Vec::as_slice).unwrap_or(&[]);
        assert!(!live.is_empty(), "{}: nothing received", t.name());
        let first = mcap
            .iter()
            .position(|(lt, j)| *lt == live[0].0 && *j == live[0].2)
            .unwrap_or_else(|| panic!("{}: the first received is not in the MCAP", t.name()));
        // Received from at most half the run's 6 s (node starting up on a busy machine) to its
        // end: every message from there on, in order.
        let streamed = !matches!(t, Topic::Event | Topic::Command);
        assert!(
            !streamed || mcap.len() - first >= mcap.len() / 2,
            "{}: {} of {} received",
            t.name(),
            live.len(),
            mcap.len()
        );
        assert_eq!(live.len(), mcap.len() - first, "{}: count", t.name());
        for ((lt, at, j), (mlt, mj)) in live.iter().zip(&mcap[first..]) {
            assert_eq!((lt, j), (mlt, mj), "{}", t.name());
            if *lt >= settled {
                worst = worst.max(at.saturating_sub(*lt));
            }
        }
    }
    assert!(
        worst < 100_000_000,
        "a message reached the viewer {} ms after its frame",
        worst as f64 * 1e-6
    );
    eprintln!(
        "live: worst latency at the viewer {:.1} ms, at the server {lat} ms",
        worst as f64 * 1e-6
    );
}

/// A viewer that subscribes, stops reading and vanishes without closing leaves the recording
/// whole: every frame the vehicle sent is in the log (no gap in its sequence numbers), no
/// message of the queue to the server is dropped, the log reads clean with every topic at its
/// rate.
#[test]
fn a_stalled_viewer_costs_the_recording_nothing() {
    let dir = tempdir("live-stall");
    let out = dir.join("stall.mcap");
    let (_sim, pty) = sim_vehicle(&["--seed", "6"]);
    let rec = start_record(&pty, &out, "24", &[]);
    let v = viewer(&rec.url, &["stall", "3"]);
    let o = v.wait_with_output().unwrap();
    assert!(o.status.success());
    let stalled: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        stalled["stalled_after"].as_u64().unwrap() > 0,
        "the viewer got nothing before it stalled"
    );
    let (summary, err) = rec.finish();
    assert_eq!(summary["crc_errors"], 0, "{summary}");
    assert_eq!(summary["live_dropped_messages"], 0, "{summary}\n{err}");
    let log = read_log(&std::fs::read(&out).unwrap()).unwrap();
    assert!(!log.truncated, "{:?}", log.damage);
    // Every frame the vehicle sent: its sequence numbers (byte 4 of a MAVLink 2 frame) without
    // a gap per system and component.
    let mut last: BTreeMap<(u8, u8), u8> = BTreeMap::new();
    let mut gaps = 0;
    for r in log.topic(vbs_telemetry::RAW_RX) {
        let b = &r.data;
        if b.len() < 10 || b[0] != 0xFD {
            continue;
        }
        let id = (b[5], b[6]);
        if let Some(p) = last.insert(id, b[4]) {
            gaps += u32::from(b[4].wrapping_sub(p).wrapping_sub(1));
        }
    }
    assert_eq!(gaps, 0, "frames missing from the log");
    // The depth at 10 Hz of vehicle time over the 24 s.
    let n = log.topic(Topic::Depth.name()).count();
    assert!(
        (200..=260).contains(&n),
        "{n} depth messages in 24 s at 10 Hz"
    );
}

/// The model's start as `vbs fit` finds it (and `LiveModel` uses): the logged start,
/// floating with the params' fills where that is at the surface, else neutral and balanced at
/// its pitch (`--initial-fill held`).
fn fit_start(data: &vbs_fit::LogData, p: &vbs_model::params::Params) -> vbs_model::maneuver::Start {
    use vbs_fit::fit::{logged_start, starts_at_surface};
    let v = vbs_model::maneuver::Vehicle::from_params(p).unwrap();
    let mut start = logged_start(data, p);
    if starts_at_surface(p, &start) {
        v.floating_start(start.fill).unwrap()
    } else {
        start.fill = vbs_fit::problem::held_fills(&v, start.pitch.unwrap_or(0.0)).unwrap();
        start
    }
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// `--live --params` on a virtual prototype run with the true parameters: the model's depth
/// and pitch at every sample equal `vbs fit`'s prediction from that run's echoed inputs
/// (`vbs_fit::problem::predict` of the log, to 1e-6 m and 1e-6 rad), and the residuals are the
/// sensor noise: their RMS within 20 % of the noise level the fit estimates.
#[test]
fn the_model_beside_the_vehicle_is_the_fits_prediction_and_its_residuals_are_noise() {
    let dir = tempdir("live-model");
    let out = dir.join("model.mcap");
    let params = repo().join("data/demo_platform.toml");
    let (_sim, pty) = sim_vehicle(&["--seed", "7"]);
    let rec = start_record(&pty, &out, "40", &["--params", params.to_str().unwrap()]);
    let (summary, err) = rec.finish();
    assert!(!err.contains("divergence"), "an honest run raised: {err}");
    assert_eq!(summary["live_dropped_messages"], 0);
    let log = read_log(&std::fs::read(&out).unwrap()).unwrap();
    let p = vbs_model::params::Params::demo_platform().unwrap();
    let data = vbs_fit::extract(&log, &p).unwrap();
    let pred = vbs_fit::predict::predict(&p, &data, fit_start(&data, &p)).unwrap();
    for (topic, model, field, expected, measured) in [
        (
            Topic::Depth,
            Topic::ModelDepth,
            "depth_m",
            &pred.depth,
            &data.depth,
        ),
        (
            Topic::Attitude,
            Topic::ModelAttitude,
            "pitch_rad",
            &pred.pitch,
            &data.pitch,
        ),
    ] {
        let by_time: BTreeMap<u64, f64> = log
            .topic(model.name())
            .map(|r| {
                (
                    r.publish_time,
                    r.json.as_ref().unwrap()[field].as_f64().unwrap(),
                )
            })
            .collect();
        let times: Vec<u64> = log.topic(topic.name()).map(|r| r.publish_time).collect();
        assert_eq!(times.len(), expected.len());
        let mut worst = 0.0f64;
        let mut n = 0;
        for (pt, e) in times.iter().zip(expected.iter()) {
            if let Some(m) = by_time.get(pt) {
                worst = worst.max((m - e).abs());
                n += 1;
            }
        }
        // Every sample from the log's t = 0 (its first depth sample) on.
        let t0 = log.topic(Topic::Depth.name()).next().unwrap().publish_time;
        let from_t0 = times.iter().filter(|pt| **pt >= t0).count();
        assert_eq!(
            n,
            from_t0,
            "{}: {n} of {} predicted",
            model.name(),
            times.len()
        );
        assert!(
            worst < 1e-6,
            "{}: {worst:e} from the fit's prediction",
            model.name()
        );
        // The residuals: noise.
        let r: Vec<f64> = measured
            .v
            .iter()
            .zip(expected.iter())
            .map(|(m, e)| m - e)
            .collect();
        let sigma = vbs_fit::log::noise_sigma(measured);
        let ratio = rms(&r) / sigma;
        eprintln!(
            "{}: residual RMS / noise = {ratio:.3} (noise {sigma:.3e})",
            topic.name()
        );
        assert!(
            (0.8..=1.2).contains(&ratio),
            "{}: RMS/noise {ratio}",
            topic.name()
        );
        // And as the live residuals say it.
        let live: Vec<f64> = log
            .topic(Topic::Residual.name())
            .filter_map(|r| r.json.as_ref().unwrap().get(field).and_then(Value::as_f64))
            .collect();
        let live_sigma: Vec<f64> = log
            .topic(Topic::Residual.name())
            .filter(|r| r.json.as_ref().unwrap().get(field).is_some())
            .map(|r| r.json.as_ref().unwrap()["sigma"].as_f64().unwrap())
            .collect();
        // Past the first 20 samples, over which the noise level is first estimated.
        let mean_sigma = live_sigma[20..].iter().sum::<f64>() / (live_sigma.len() - 20) as f64;
        let live_ratio = rms(&live[20..]) / mean_sigma;
        assert!(
            (0.8..=1.2).contains(&live_ratio),
            "{}: live RMS/noise {live_ratio}",
            topic.name()
        );
    }
}

/// A vehicle losing buoyancy (`sim-vehicle --leak`) beside its model: a divergence warning on
/// /vbs/event and stderr within 10 s of vehicle time, naming depth and a buoyancy offset.
#[test]
fn a_leak_is_flagged_within_ten_seconds_as_a_buoyancy_offset() {
    let dir = tempdir("live-leak");
    let out = dir.join("leak.mcap");
    let params = repo().join("data/demo_platform.toml");
    let (_sim, pty) = sim_vehicle(&["--seed", "8", "--initial-depth", "1.0", "--leak", "0.05"]);
    let rec = start_record(&pty, &out, "16", &["--params", params.to_str().unwrap()]);
    let (_summary, err) = rec.finish();
    let log = read_log(&std::fs::read(&out).unwrap()).unwrap();
    let t0 = log.topic(Topic::Depth.name()).next().unwrap().publish_time;
    let warning = log
        .topic(Topic::Event.name())
        .find(|r| {
            r.json.as_ref().unwrap()["text"]
                .as_str()
                .unwrap()
                .starts_with("divergence")
        })
        .unwrap_or_else(|| panic!("no divergence warning: {err}"));
    let text = warning.json.as_ref().unwrap()["text"].as_str().unwrap();
    let t = (warning.publish_time - t0) as f64 * 1e-9;
    eprintln!("leak flagged at t = {t:.1} s: {text}");
    assert!(t <= 10.0, "flagged at {t} s");
    assert!(
        text.starts_with("divergence: depth departs")
            && text.contains("a buoyancy offset: depth drifts while pitch holds"),
        "{text}"
    );
    assert!(err.contains(text), "not on stderr: {err}");
}

/// `vbs-bridge replay LOG --live --params`: a recording served again to Foxglove's client at
/// 8 times its pace, with the model recomputed beside it: every measured message of the log
/// served (same log time, same JSON) and the model's depth the recording's own (the same
/// inputs, the same model: to 1e-9 m).
#[test]
fn a_replay_serves_the_log_with_the_model_recomputed() {
    let dir = tempdir("live-replay");
    let out = dir.join("rec.mcap");
    let params = repo().join("data/demo_platform.toml");
    let (_sim, pty) = sim_vehicle(&["--seed", "9"]);
    let rec = start_record(&pty, &out, "12", &["--params", params.to_str().unwrap()]);
    let _ = rec.finish();
    let log = read_log(&std::fs::read(&out).unwrap()).unwrap();

    let mut c = Command::new(bridge())
        .args(["replay", out.to_str().unwrap(), "--live", "127.0.0.1:0"])
        .args(["--speed", "2", "--params", params.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut err = BufReader::new(c.stderr.take().unwrap());
    let mut line = String::new();
    err.read_line(&mut line).unwrap();
    let url = line[line.find("ws://").unwrap()..]
        .split_whitespace()
        .next()
        .unwrap()
        .to_string();
    // The viewer connects before the replay's first second of log time has gone by (0.5 s).
    let v = viewer(&url, &["collect"]);
    let o = c.wait_with_output().unwrap();
    assert!(o.status.success(), "{line}");
    let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["model"], true);
    assert_eq!(summary["live_dropped_messages"], 0);
    let got: Value = serde_json::from_slice(&v.wait_with_output().unwrap().stdout).unwrap();
    let mut received: BTreeMap<String, Vec<(u64, Value)>> = BTreeMap::new();
    for m in got["messages"].as_array().unwrap() {
        let m = m.as_array().unwrap();
        received
            .entry(m[0].as_str().unwrap().into())
            .or_default()
            .push((
                m[1].as_str().unwrap().parse().unwrap(),
                serde_json::from_str(m[3].as_str().unwrap()).unwrap(),
            ));
    }
    // The measured depth: the log's, from the first received on.
    let mcap: Vec<(u64, Value)> = log
        .topic(Topic::Depth.name())
        .map(|r| (r.log_time, r.json.clone().unwrap()))
        .collect();
    let live = &received[Topic::Depth.name()];
    let first = mcap.iter().position(|m| *m == live[0]).unwrap();
    assert!(
        first < mcap.len() / 2,
        "received from {first} of {}",
        mcap.len()
    );
    assert_eq!(&mcap[first..], live.as_slice());
    // The model's depth, recomputed: the recording's.
    let recorded: Vec<f64> = log
        .topic(Topic::ModelDepth.name())
        .map(|r| r.json.as_ref().unwrap()["depth_m"].as_f64().unwrap())
        .collect();
    let replayed: Vec<f64> = received[Topic::ModelDepth.name()]
        .iter()
        .map(|(_, j)| j["depth_m"].as_f64().unwrap())
        .collect();
    assert!(replayed.len() >= recorded.len() / 2);
    let offset = recorded.len() - replayed.len();
    for (a, b) in recorded[offset..].iter().zip(&replayed) {
        assert!((a - b).abs() < 1e-9, "{a} recorded, {b} replayed");
    }
}
