//! `vbs-bridge hold` against the virtual prototype over a pty (issue 23, the live part): the
//! controller designed from data/demo_platform.toml holds the "pool vehicle"
//! (data/virtual_pool_vehicle.sets: 5-20 % off the file, the virtual prototype's sensor noise
//! and its telemetry rates) through data/hold_pool.toml, each segment settled within ±5 cm and
//! ±2° in 90 s (120 s for the first, which starts by filling the tanks from floating); a
//! controller designed from a `vbs fit` of that vehicle's identification recording settles
//! faster; the floor limit, a lost link and SIGINT each stop the pump and open the vents
//! (commands in the log), an event saying why, and leave a readable log. Everything runs 10
//! times faster than real time (the setpoints' times and --duration are vehicle time).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{bridge, repo, tempdir, truth_sets};
use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;
use vbs_fit::{FitOptions, default_free, extract, fit};
use vbs_model::params::Params;
use vbs_telemetry::{Log, Topic, read_log};

/// The virtual prototype and the hold run this many times faster than real time.
const SPEED: &str = "10";

/// A child process killed when the test ends, however it ends.
struct Guard(Child);

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The pool vehicle's `--set`s.
fn truth_args() -> Vec<String> {
    truth_sets()
        .iter()
        .flat_map(|(k, v)| ["--set".to_string(), format!("{k}={v}")])
        .collect()
}

/// The virtual pool vehicle on a pty, floating at rest at the params' initial fill, noise
/// seed `seed`; its path.
fn pool_vehicle(seed: u64) -> (Guard, String) {
    pool_vehicle_with(seed, &[])
}

/// [`pool_vehicle`] with more `sim-vehicle` options.
fn pool_vehicle_with(seed: u64, extra: &[&str]) -> (Guard, String) {
    let mut c = Command::new(bridge())
        .args([
            "sim-vehicle",
            "--pty",
            "--quiet",
            "--speed",
            SPEED,
            "--seed",
        ])
        .arg(seed.to_string())
        .args(truth_args())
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

/// `vbs-bridge hold` on `pty` to `out` with `args`, started.
fn hold(pty: &str, out: &Path, args: &[String]) -> Child {
    Command::new(bridge())
        .args(["hold", "--quiet", "--port", pty, "--speed", SPEED, "--out"])
        .arg(out)
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|s| s.to_string()).collect()
}

/// The summary on stdout, the log read back (it must be readable and whole).
fn finished(o: &Output, out: &Path) -> (Value, Log) {
    let stderr = String::from_utf8_lossy(&o.stderr);
    let summary: Value = serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("summary: {e}; stderr: {stderr}"));
    let log = read_log(&std::fs::read(out).unwrap()).unwrap();
    assert!(!log.truncated, "{}: cut short", out.display());
    (summary, log)
}

/// A topic's messages with their publish times.
fn messages(log: &Log, topic: Topic) -> Vec<(u64, Value)> {
    log.topic(topic.name())
        .map(|r| (r.publish_time, r.json.clone().unwrap()))
        .collect()
}

/// A topic's messages with their log (host) times.
fn logged(log: &Log, topic: Topic) -> Vec<(u64, Value)> {
    log.topic(topic.name())
        .map(|r| (r.log_time, r.json.clone().unwrap()))
        .collect()
}

/// The settling times of the summary's segments (None: not settled).
fn settling(summary: &Value) -> Vec<Option<f64>> {
    summary["hold"]["segments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["settling_time_s"].as_f64())
        .collect()
}

/// The hold of data/hold_pool.toml with the controller designed from the parameters of
/// `extra` (the demo platform, with the `--set`s given) on the pool vehicle of noise seed
/// `seed`: its summary and log.
fn hold_pool(name: &str, seed: u64, extra: &[String]) -> (Value, Log, PathBuf) {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("hold");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join(format!("{name}.mcap"));
    let (sim, pty) = pool_vehicle(seed);
    let mut args = strings(&["--setpoints"]);
    args.push(repo().join("data/hold_pool.toml").display().to_string());
    args.extend(strings(&["--duration", "600"]));
    args.extend_from_slice(extra);
    let o = hold(&pty, &out, &args).wait_with_output().unwrap();
    drop(sim);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (summary, log) = finished(&o, &out);
    (summary, log, out)
}

/// A `vbs fit` of the pool vehicle's identification recording (data/identification_plan.toml
/// through `vbs-bridge record`, as bridge/tests/identification.rs makes them): the fitted
/// values as `--set`s over the demo platform.
fn fitted_sets(seed: u64) -> Vec<String> {
    let dir = tempdir("hold-fit");
    let out = dir.join("identification.mcap");
    let (sim, pty) = pool_vehicle(seed);
    let o = Command::new(bridge())
        .args(["record", "--quiet", "--port", &pty, "--speed", SPEED])
        .args(["--duration", "61", "--out"])
        .arg(&out)
        .arg("--script")
        .arg(repo().join("data/identification_plan.toml"))
        .output()
        .unwrap();
    drop(sim);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let base = Params::demo_platform().unwrap();
    let log = read_log(&std::fs::read(&out).unwrap()).unwrap();
    let data = extract(&log, &base).unwrap();
    let r = fit(
        &base,
        &default_free(&base),
        &data,
        &FitOptions::default(),
        &|_| {},
    )
    .unwrap();
    assert!(r.converged, "{:?}", r.warnings);
    r.estimates
        .iter()
        .flat_map(|(k, e)| ["--set".to_string(), format!("{k}={}", e.value)])
        .collect()
}

/// Every segment settled, within `limits` of its setpoint change.
fn assert_settled(name: &str, summary: &Value, limits: &[f64]) {
    let s = settling(summary);
    assert_eq!(s.len(), limits.len(), "{name}: {summary}");
    for (k, (t, limit)) in s.iter().zip(limits).enumerate() {
        let t = t.unwrap_or_else(|| panic!("{name}: segment {} never settled: {summary}", k + 1));
        assert!(
            t <= *limit,
            "{name}: segment {} settled in {t} s (allowed {limit} s): {summary}",
            k + 1
        );
    }
}

#[test]
fn the_demo_design_and_a_fitted_design_hold_the_pool_vehicle() {
    // The bar over a pty, with the mismatch, the noise and the link's latency: 120 s
    // for the first segment (the fill from floating), 90 s for the others.
    let limits = [120.0, 90.0, 90.0, 90.0];
    let (demo, fitted) = std::thread::scope(|s| {
        let demo = s.spawn(|| hold_pool("demo", 1, &[]));
        let fitted = s.spawn(|| {
            let sets = fitted_sets(2);
            let (summary, log, _) = hold_pool("fitted", 1, &sets);
            (summary, log, sets)
        });
        (demo.join().unwrap(), fitted.join().unwrap())
    });
    let (summary, log, out) = demo;
    eprintln!("demo design: settling {:?}", settling(&summary));
    assert_settled("demo design", &summary, &limits);
    let hold = &summary["hold"];
    assert_eq!(hold["stopped"], "duration", "{summary}");
    assert_eq!(hold["controller"], "vbs");
    assert_eq!(
        summary["failures"].as_array().unwrap().len(),
        0,
        "{summary}"
    );
    // After settling the errors stay inside the band (the hold's figures, from the log).
    for seg in hold["segments"].as_array().unwrap() {
        assert!(seg["rms_depth_error_m"].as_f64().unwrap() <= 0.05, "{seg}");
        assert!(seg["rms_pitch_error_deg"].as_f64().unwrap() <= 2.0, "{seg}");
    }
    // Never near the floor: the deepest setpoint is 2.0 m.
    assert!(hold["max_depth_m"].as_f64().unwrap() < 2.2, "{summary}");
    check_topics_and_commands(&log, &out);

    let (fsummary, _, sets) = fitted;
    eprintln!(
        "fitted design ({}): settling {:?}",
        sets.join(" "),
        settling(&fsummary)
    );
    assert_settled("fitted design", &fsummary, &limits);
    // Faster, measured: live the link's jitter under load moves a run's total by as much as
    // the designs differ (121-134 s against 127-136 s over three runs here; once the fitted
    // design's was the longer), so the comparison is made where only the design differs:
    // control/tests/hold.rs, a_design_from_the_vehicle_s_own_values_settles_faster_than_the_file_s.
    let total = |s: &Value| settling(s).iter().map(|t| t.unwrap()).sum::<f64>();
    eprintln!(
        "settling in all: {:.1} s (the file's design), {:.1} s (the fitted design)",
        total(&summary),
        total(&fsummary)
    );
}

/// The hold's topics carry their schema's fields, a setpoint at each change and each second;
/// commands go out only on change: other than stops and the selector, an output's commands
/// at least 0.2 s of vehicle time apart; each command acked.
fn check_topics_and_commands(log: &Log, out: &Path) {
    for t in Topic::HOLD {
        let ms = messages(log, t);
        assert!(!ms.is_empty(), "{}: no {}", out.display(), t.name());
        for (_, m) in &ms {
            for f in t.required_fields() {
                assert!(m.get(*f).is_some(), "{}: {m} lacks {f}", t.name());
            }
        }
    }
    let setpoints = messages(log, Topic::Setpoint);
    let depths: Vec<f64> = setpoints
        .iter()
        .map(|(_, m)| m["depth_m"].as_f64().unwrap())
        .collect();
    for d in [1.0, 2.0, 1.5] {
        assert!(depths.contains(&d), "no setpoint at {d} m: {depths:?}");
    }
    // Each second of the 600 s (and each change).
    assert!(
        (600..=610).contains(&setpoints.len()),
        "{}",
        setpoints.len()
    );
    let control = messages(log, Topic::Control);
    // 20 Hz over 600 s, from the first measurements on.
    assert!(control.len() > 11_900, "{}", control.len());
    assert_eq!(control.last().unwrap().1["mode"], "surfacing");
    // The commands of the hold itself: up to the end's safe state.
    let end_lt = logged(log, Topic::Event)
        .iter()
        .find(|(_, e)| e["text"].as_str().unwrap().starts_with("hold ended"))
        .map(|(lt, _)| *lt)
        .unwrap();
    let sent: Vec<Value> = log
        .topic(Topic::Command.name())
        .filter(|r| r.log_time < end_lt)
        .map(|r| r.json.clone().unwrap())
        .filter(|c| !c["acked"].as_bool().unwrap() && c["copy"] == 0)
        .collect();
    // A held vehicle does not flood the link: fewer than 2 commands a second in all.
    assert!(sent.len() < 1200, "{} commands in 600 s", sent.len());
    // Each output's commands in the hold's own time (/vbs/control's `t_s` and `sent`):
    // other than stops, at least 0.2 s apart; never the same value twice running.
    let mut last: std::collections::HashMap<String, (f64, f64)> = Default::default();
    let mut counts: std::collections::HashMap<String, usize> = Default::default();
    for (_, c) in &control {
        let t = c["t_s"].as_f64().unwrap();
        for x in c["sent"].as_array().unwrap() {
            let (name, pwm) = (x["name"].as_str().unwrap(), x["pwm_us"].as_f64().unwrap());
            let reason = x["reason"].as_str().unwrap();
            if let Some(&(t0, p0)) = last.get(name)
                && reason != "surface"
            {
                assert_ne!(p0, pwm, "{name}: {pwm} us twice running, at {t0} and {t} s");
                if reason == "change" && name != "selector" {
                    assert!(
                        t - t0 >= 0.2 - 1e-6,
                        "{name}: {pwm} us {} s after {p0} us",
                        t - t0
                    );
                } else {
                    assert!(reason == "stop" || name == "selector", "{x}");
                }
            }
            last.insert(name.to_string(), (t, pwm));
            *counts.entry(name.to_string()).or_default() += 1;
        }
    }
    for name in ["pump", "selector", "vent_fore", "vent_aft"] {
        assert!(
            counts.get(name).copied().unwrap_or(0) > 4,
            "{name}: {counts:?}"
        );
    }
    // Nothing lost between the controller, the link and the vehicle, whatever the host's
    // load: per output, the commands sent (first copies) are the commands made, in order, but
    // those superseded before the link's next turn (the host caught up several steps at
    // once); the answers are the commands sent, in order, but those superseded while they
    // waited (a superseded command's late ack is its own and is not logged as the new one's);
    // and the last command made, the safe state's, went out and was answered.
    let by_name = |pick: &dyn Fn(&Value) -> bool| {
        let mut m: std::collections::HashMap<String, Vec<f64>> = Default::default();
        for r in log.topic(Topic::Command.name()) {
            let c = r.json.clone().unwrap();
            if pick(&c) {
                m.entry(c["name"].as_str().unwrap().to_string())
                    .or_default()
                    .push(c["pwm_us"].as_f64().unwrap());
            }
        }
        m
    };
    let first_copies = by_name(&|c| !c["acked"].as_bool().unwrap() && c["copy"] == 0);
    let answers = by_name(&|c| c["acked"].as_bool().unwrap());
    let mut made: std::collections::HashMap<String, Vec<f64>> = Default::default();
    for (_, c) in &control {
        for x in c["sent"].as_array().unwrap() {
            made.entry(x["name"].as_str().unwrap().to_string())
                .or_default()
                .push(x["pwm_us"].as_f64().unwrap());
        }
    }
    let in_order = |sub: &[f64], of: &[f64]| {
        let mut it = of.iter();
        sub.iter().all(|x| it.any(|y| y == x))
    };
    for (name, m) in &made {
        let s = first_copies.get(name).map_or(&[][..], Vec::as_slice);
        let a = answers.get(name).map_or(&[][..], Vec::as_slice);
        assert!(in_order(s, m), "{name}: sent {s:?} not among made {m:?}");
        assert!(in_order(a, s), "{name}: answers {a:?} not among sent {s:?}");
        assert_eq!(s.last(), m.last(), "{name}: the last command made not sent");
        assert_eq!(
            a.last(),
            s.last(),
            "{name}: the last command sent not answered"
        );
    }
    let n_made: usize = made.values().map(Vec::len).sum();
    let n_answered: usize = answers.values().map(Vec::len).sum();
    eprintln!(
        "{n_made} commands made, {} sent, {n_answered} answered",
        first_copies.values().map(Vec::len).sum::<usize>()
    );
}

/// The safe state's commands in the log after the stop: the pump to 1100 µs and both vents
/// to 1900 µs, sent (and, `acked`, answered); the event naming why.
fn assert_surfaced(name: &str, log: &Log, why: &str, acked: bool) {
    let events = logged(log, Topic::Event);
    let (stop_lt, _) = events
        .iter()
        .find(|(_, e)| e["text"].as_str().unwrap().contains(why))
        .unwrap_or_else(|| panic!("{name}: no event with {why:?}: {events:?}"));
    let commands = logged(log, Topic::Command);
    let after: Vec<&Value> = commands
        .iter()
        .filter(|(lt, _)| lt >= stop_lt)
        .map(|(_, c)| c)
        .collect();
    for (output, pwm) in [
        ("pump", 1100.0),
        ("vent_fore", 1900.0),
        ("vent_aft", 1900.0),
    ] {
        let has = |a: bool| {
            after
                .iter()
                .any(|c| c["name"] == output && c["pwm_us"] == pwm && c["acked"] == a)
        };
        assert!(
            has(false),
            "{name}: {output} = {pwm} us not sent after the stop"
        );
        if acked {
            assert!(has(true), "{name}: {output} = {pwm} us not acked");
        }
    }
    let control = messages(log, Topic::Control);
    assert_eq!(control.last().unwrap().1["mode"], "surfacing", "{name}");
}

#[test]
fn the_floor_limit_a_lost_link_and_sigint_each_surface_the_vehicle_with_a_readable_log() {
    let dir = tempdir("hold-safety");
    let one_metre = strings(&["--depth", "1.0", "--pitch", "0", "--duration", "300"]);
    // The floor: a limit at the setpoint's depth, and a leak of buoyancy (0.05 N/s: the
    // tanks' whole water, about 4 N, vented after some 80 s) that sinks the vehicle past it
    // whatever the hold does (a hold alone crossed it or not as its corrections fell: a loaded
    // CI run held at 1 m for the 300 s without).
    let (sim_floor, pty_floor) = pool_vehicle_with(3, &["--leak", "0.05"]);
    let mut floor_args = one_metre.clone();
    floor_args.extend(strings(&["--max-depth", "1.0"]));
    let floor = hold(&pty_floor, &dir.join("floor.mcap"), &floor_args);
    // SIGINT and a lost link 5 s of host time in (50 s of the vehicle's: filling, diving).
    let (sim_int, pty_int) = pool_vehicle(4);
    let int = hold(&pty_int, &dir.join("sigint.mcap"), &one_metre);
    let (sim_lost, pty_lost) = pool_vehicle(5);
    let lost = hold(&pty_lost, &dir.join("lost.mcap"), &one_metre);
    std::thread::sleep(Duration::from_secs(5));
    Command::new("kill")
        .args(["-INT", &int.id().to_string()])
        .status()
        .unwrap();
    drop(sim_lost); // the vehicle gone: its pty closes

    let o = int.wait_with_output().unwrap();
    drop(sim_int);
    assert_eq!(
        o.status.code(),
        Some(0),
        "SIGINT: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (summary, log) = finished(&o, &dir.join("sigint.mcap"));
    assert_eq!(summary["hold"]["stopped"], "signal", "{summary}");
    assert_surfaced("SIGINT", &log, "hold stopped by a signal", true);

    let o = lost.wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(1),
        "lost link: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (summary, log) = finished(&o, &dir.join("lost.mcap"));
    assert_eq!(summary["hold"]["stopped"], "link_lost", "{summary}");
    assert_surfaced("lost link", &log, "the link timeout", false);

    let o = floor.wait_with_output().unwrap();
    drop(sim_floor);
    assert_eq!(
        o.status.code(),
        Some(1),
        "floor: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let (summary, log) = finished(&o, &dir.join("floor.mcap"));
    assert_eq!(summary["hold"]["stopped"], "floor", "{summary}");
    assert_surfaced("floor", &log, "below the floor limit", true);
    // It stopped at the first depth sample below the limit.
    let stopped_at = summary["hold"]["stopped_at_s"].as_f64().unwrap();
    assert!(stopped_at < 300.0, "{summary}");
    let deepest = messages(&log, Topic::Depth)
        .iter()
        .map(|(_, d)| d["depth_m"].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(deepest > 1.0, "{deepest}");
}

#[test]
fn bad_inputs_are_refused_before_the_port_is_opened() {
    let dir = tempdir("hold-bad");
    let out = dir.join("never.mcap");
    for (args, needle) in [
        (
            vec!["--depth", "3.2", "--pitch", "0", "--duration", "10"],
            "below the floor limit 3 m",
        ),
        (
            vec![
                "--depth",
                "1",
                "--pitch",
                "0",
                "--duration",
                "10",
                "--controller",
                "lqr",
            ],
            "unknown controller",
        ),
        (
            vec![
                "--depth",
                "1",
                "--pitch",
                "0",
                "--duration",
                "10",
                "--max-depth",
                "4",
            ],
            "--max-depth 4",
        ),
        (
            vec!["--depth", "1", "--pitch", "60", "--duration", "10"],
            "--pitch 60",
        ),
        (
            vec!["--depth", "1", "--pitch", "0", "--duration", "0"],
            "--duration 0",
        ),
    ] {
        let o = Command::new(bridge())
            .args(["hold", "--port", "/dev/nonexistent-vbs-port", "--out"])
            .arg(&out)
            .args(&args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?}: a log was made");
    }
}
