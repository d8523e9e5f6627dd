//! The `vbs-bridge` binary as the pool team runs it: over pseudo-terminals made in-process (no
//! hardware, no socat), over a socat pty against an independent pymavlink peer, with the port
//! pulled mid-run, with the recorder killed by SIGKILL, and with bad inputs. The logs are read
//! back with the Rust reader and with the Python `mcap` package (tests/bridge/read_mcap.py).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use mavlink::dialects::ardupilotmega::*;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use serde_json::Value;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};
use vbs_bridge::frame::Encoder;
use vbs_bridge::port::{open_serial, pty_pair, slave_path};
use vbs_telemetry::{Topic, read_log};

/// A child process killed when the test ends, however it ends.
struct Guard(Child);

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn sigterm(c: &Child) {
    Command::new("kill")
        .args(["-TERM", &c.id().to_string()])
        .status()
        .unwrap();
}

/// Start the virtual vehicle on a pty; its path.
fn sim_vehicle(extra: &[&str]) -> (Guard, String) {
    let mut c = Command::new(bridge())
        .args(["sim-vehicle", "--pty", "--quiet"])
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

fn record(args: &[&str]) -> Output {
    Command::new(bridge())
        .arg("record")
        .args(args)
        .output()
        .unwrap()
}

fn py_read(path: &Path, non_seeking: bool) -> Value {
    let mut c = Command::new(python());
    c.arg(repo().join("tests/bridge/read_mcap.py")).arg(path);
    if non_seeking {
        c.arg("--non-seeking");
    }
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "read_mcap.py: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn stdout_json(o: &Output) -> Value {
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| {
        panic!(
            "stdout not JSON ({e}): {}\nstderr: {}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        )
    })
}

const PLAN: &str = r#"
[[command]]
t_s = 0.2
output = "selector"
value = 1
[[command]]
t_s = 0.4
output = "pump"
value = 1.0
[[command]]
t_s = 2.0
output = "pump"
value = 0
[[command]]
t_s = 2.2
output = 11
pwm_us = 1500
"#;

#[test]
fn a_full_session_sim_vehicle_and_record_over_a_pty_read_back_in_rust_and_python() {
    let dir = tempdir("session");
    let plan = dir.join("plan.toml");
    std::fs::write(&plan, PLAN).unwrap();
    let out = dir.join("run.mcap");
    let (mut sim, pty) = sim_vehicle(&["--speed", "2", "--seed", "3"]);
    let o = record(&[
        "--port",
        &pty,
        "--out",
        out.to_str().unwrap(),
        "--duration",
        "3.5",
        "--script",
        plan.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "stderr: {stderr}");
    let j = stdout_json(&o);
    assert_eq!(j["commands"]["acked"], 4, "{j}");
    assert_eq!(j["crc_errors"], 0);
    assert!(
        stderr.contains("link ok") && stderr.contains("cmds 4/4 acked"),
        "{stderr}"
    );
    sigterm(&sim.0);
    let status = sim.0.wait().unwrap();
    assert!(
        status.success(),
        "the virtual vehicle ends cleanly on SIGTERM: {status}"
    );

    // Rust reader: every topic, with the fields of docs/interfaces.md §7.2.
    let log = read_log(&std::fs::read(&out).unwrap()).unwrap();
    assert!(!log.truncated, "{:?}", log.damage);
    for t in Topic::ALL {
        assert!(log.topic(t.name()).count() > 0, "{} missing", t.name());
        for r in log.topic(t.name()) {
            let m = r.json.as_ref().unwrap();
            for f in t.required_fields() {
                assert!(m.get(*f).is_some(), "{} lacks {f}", t.name());
            }
        }
    }
    // Rates: 3.5 s of wall time at speed 2 is 7 s of vehicle time: ~140 ATTITUDE, ~70 depth.
    let n_att = log.topic("/vbs/attitude").count();
    assert!((120..=150).contains(&n_att), "{n_att}");
    let n_dep = log.topic("/vbs/depth").count();
    assert!((60..=75).contains(&n_dep), "{n_dep}");
    assert!(log.topic("/mavlink/raw_tx").count() >= 4 + 3);
    let meta = &log.metadata["vbs"];
    assert_eq!(meta["port"], pty);
    assert_eq!(meta["baud"], "57600");
    assert!(meta["output_map"].contains("\"9\":\"pump\""));
    assert!(meta["params"].contains("demo platform"));
    assert!(meta["version"].starts_with("vbs-bridge"));

    // Python reader: the same counts, the same fields, the metadata.
    let py = py_read(&out, false);
    assert!(py["error"].is_null(), "{}", py["error"]);
    for t in Topic::ALL {
        assert_eq!(
            py["topics"][t.name()].as_u64().unwrap() as usize,
            log.topic(t.name()).count(),
            "{}",
            t.name()
        );
        let fields: Vec<&str> = py["fields"][t.name()]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        for f in t.required_fields() {
            assert!(fields.contains(f), "python: {} lacks {f}", t.name());
        }
    }
    assert_eq!(
        py["topics"]["/mavlink/raw"].as_u64().unwrap() as usize,
        log.topic("/mavlink/raw").count()
    );
    for k in ["version", "port", "baud", "output_map", "params"] {
        assert!(py["metadata"]["vbs"][k].is_string(), "python metadata {k}");
    }
    let acked = py["commands"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["acked"] == true)
        .count();
    assert_eq!(acked, 4);
}

#[test]
fn signing_on_both_ends_marks_every_message_and_an_unsigned_bridge_is_not_obeyed() {
    let dir = tempdir("signing");
    let key = dir.join("key");
    std::fs::write(&key, "pool test passphrase\n").unwrap();
    let plan = dir.join("plan.toml");
    std::fs::write(
        &plan,
        "[[command]]\nt_s = 0.3\noutput = \"pump\"\nvalue = 0.5\n",
    )
    .unwrap();
    let (_sim, pty) = sim_vehicle(&["--speed", "2", "--signing-key", key.to_str().unwrap()]);
    let out = dir.join("signed.mcap");
    let o = record(&[
        "--port",
        &pty,
        "--out",
        out.to_str().unwrap(),
        "--duration",
        "2",
        "--script",
        plan.to_str().unwrap(),
        "--signing-key",
        key.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let py = py_read(&out, false);
    for t in ["/vbs/depth", "/vbs/attitude", "/vbs/pump", "/vbs/actuators"] {
        let s = &py["signed"][t];
        assert!(s[0].as_u64().unwrap() > 0 && s[1] == 0, "{t}: {s}");
    }
    assert_eq!(py["signed"]["/vbs/command"][0], 1, "the ack, signed");
    assert_eq!(py["metadata"]["vbs"]["signing"], "on");
    assert!(stdout_json(&o)["verified_frames"].as_u64().unwrap() > 50);
    // Without the key: the vehicle ignores the commands; never acked is exit 1, named.
    let out2 = dir.join("unsigned.mcap");
    let o = record(&[
        "--port",
        &pty,
        "--out",
        out2.to_str().unwrap(),
        "--duration",
        "3.3",
        "--script",
        plan.to_str().unwrap(),
        "--quiet",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("command 1") && stderr.contains("never acked"),
        "{stderr}"
    );
    let py = py_read(&out2, false);
    assert_eq!(py["topics"]["/vbs/command"], 5, "five copies, no ack");
    assert!(
        py["events"]
            .as_array()
            .unwrap()
            .iter()
            .any(|e| e.as_str().unwrap().contains("never acked"))
    );
}

#[test]
fn an_independent_pymavlink_peer_on_a_socat_pty_is_recorded_message_for_message() {
    let dir = tempdir("peer");
    let (a, b) = (dir.join("a"), dir.join("b"));
    let _socat = Guard(
        Command::new(socat())
            .arg(format!("pty,raw,echo=0,link={}", a.display()))
            .arg(format!("pty,raw,echo=0,link={}", b.display()))
            .spawn()
            .unwrap(),
    );
    let t0 = Instant::now();
    while !(a.exists() && b.exists()) {
        assert!(t0.elapsed() < Duration::from_secs(5), "socat made no ptys");
        std::thread::sleep(Duration::from_millis(20));
    }
    let plan = dir.join("plan.toml");
    std::fs::write(&plan, "[[command]]\nt_s = 0.5\noutput = \"pump\"\nvalue = 1\n[[command]]\nt_s = 1.5\noutput = \"pump\"\nvalue = 0\n").unwrap();
    let out = dir.join("peer.mcap");
    let rec = Command::new(bridge())
        .args([
            "record",
            "--port",
            b.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args([
            "--duration",
            "4",
            "--quiet",
            "--script",
            plan.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(500));
    let peer = Command::new(python())
        .arg(repo().join("tests/bridge/peer_ardusub.py"))
        .arg(&a)
        .arg("2.5")
        .output()
        .unwrap();
    assert!(
        peer.status.success(),
        "peer: {}",
        String::from_utf8_lossy(&peer.stderr)
    );
    let peer: Value = serde_json::from_slice(&peer.stdout).unwrap();
    let o = rec.wait_with_output().unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let sent = |k: &str| peer["sent"][k].as_u64().unwrap_or(0);
    let total: u64 = peer["sent"]
        .as_object()
        .unwrap()
        .values()
        .map(|v| v.as_u64().unwrap())
        .sum();
    assert_eq!(peer["commands"].as_array().unwrap().len(), 2, "{peer}");
    let log = read_log(&std::fs::read(&out).unwrap()).unwrap();
    let n = |t: &str| log.topic(t).count() as u64;
    assert_eq!(n("/mavlink/raw"), total, "every frame the peer sent, raw");
    assert_eq!(n("/vbs/attitude"), sent("ATTITUDE"));
    assert_eq!(n("/vbs/depth"), sent("SCALED_PRESSURE2"));
    assert_eq!(
        n("/vbs/pump"),
        sent("BATTERY_STATUS") + sent("NAMED_VALUE_FLOAT")
    );
    assert_eq!(n("/vbs/actuators"), sent("SERVO_OUTPUT_RAW"));
    let acks = log
        .topic("/vbs/command")
        .filter(|r| r.json.as_ref().unwrap()["acked"] == true)
        .count() as u64;
    assert_eq!(acks, sent("COMMAND_ACK"));
    let py = py_read(&out, false);
    assert_eq!(py["topics"]["/mavlink/raw"].as_u64().unwrap(), total);
    assert_eq!(
        py["topics"]["/vbs/attitude"].as_u64().unwrap(),
        sent("ATTITUDE")
    );
    assert!(
        py["events"]
            .as_array()
            .unwrap()
            .iter()
            .any(|e| e == "vehicle: ArduSub peer ready")
    );
}

/// Frames of a test vehicle: ATTITUDE `k` (time_boot_ms = 10 k), garbage in between when
/// `garbage`.
fn frame(enc: &mut Encoder, rng: &mut ChaCha8Rng, k: u32, garbage: bool) -> Vec<u8> {
    let mut v = Vec::new();
    if garbage {
        for _ in 0..rng.next_u32() % 8 {
            v.push(match rng.next_u32() % 3 {
                0 => 0xFD,
                1 => 0xFE,
                _ => rng.next_u32() as u8,
            });
        }
    }
    v.extend(enc.encode(&MavMessage::ATTITUDE(ATTITUDE_DATA {
        time_boot_ms: 10 * k,
        ..ATTITUDE_DATA::default()
    })));
    v
}

#[test]
fn the_port_pulled_mid_run_is_reopened_and_garbage_loses_no_frame() {
    let dir = tempdir("reopen");
    let link = dir.join("ttyVBS");
    let (mut m1, s1) = pty_pair().unwrap();
    std::os::unix::fs::symlink(slave_path(&s1).unwrap(), &link).unwrap();
    let out = dir.join("reopen.mcap");
    let rec = Command::new(bridge())
        .args([
            "record",
            "--port",
            link.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .args(["--duration", "4.5", "--quiet"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut rec = Guard(rec);
    std::thread::sleep(Duration::from_millis(300));
    let mut enc = Encoder::new(1, 1, None);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut k = 0;
    for _ in 0..60 {
        m1.write_all(&frame(&mut enc, &mut rng, k, true)).unwrap();
        k += 1;
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    // Unplug: the pty goes away, and so does the path.
    drop(m1);
    drop(s1);
    std::fs::remove_file(&link).unwrap();
    std::thread::sleep(Duration::from_millis(700));
    // Plug in again (a new device behind the same path).
    let (mut m2, s2) = pty_pair().unwrap();
    std::os::unix::fs::symlink(slave_path(&s2).unwrap(), &link).unwrap();
    for _ in 0..60 {
        m2.write_all(&frame(&mut enc, &mut rng, k, true)).unwrap();
        k += 1;
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = rec.0.wait_with_output_ref();
    assert_eq!(o.0, Some(0), "{}", o.1);
    let log = read_log(&std::fs::read(&out).unwrap()).unwrap();
    let ms: Vec<u64> = log
        .topic("/vbs/attitude")
        .map(|r| r.json.as_ref().unwrap()["time_boot_ms"].as_u64().unwrap())
        .collect();
    assert_eq!(
        ms,
        (0..k as u64).map(|k| 10 * k).collect::<Vec<_>>(),
        "every frame, in order"
    );
    let ev: Vec<String> = log
        .topic("/vbs/event")
        .map(|r| {
            r.json.as_ref().unwrap()["text"]
                .as_str()
                .unwrap()
                .to_string()
        })
        .collect();
    assert!(ev.iter().any(|e| e.starts_with("port lost")), "{ev:?}");
    assert!(
        ev.iter()
            .any(|e| e.starts_with("port reopened after a gap")),
        "{ev:?}"
    );
    drop(m2);
    drop(s2);
}

trait WaitRef {
    fn wait_with_output_ref(&mut self) -> (Option<i32>, String);
}

impl WaitRef for Child {
    fn wait_with_output_ref(&mut self) -> (Option<i32>, String) {
        let status = self.wait().unwrap();
        let mut err = String::new();
        if let Some(mut e) = self.stderr.take() {
            use std::io::Read;
            e.read_to_string(&mut err).unwrap();
        }
        (status.code(), err)
    }
}

#[test]
fn a_recording_killed_with_sigkill_keeps_every_message_older_than_the_last_flush() {
    let dir = tempdir("kill");
    let (mut m, s) = pty_pair().unwrap();
    let path = slave_path(&s).unwrap();
    let out = dir.join("killed.mcap");
    let rec = Command::new(bridge())
        .args([
            "record",
            "--port",
            &path,
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut rec = Guard(rec);
    std::thread::sleep(Duration::from_millis(300));
    let mut enc = Encoder::new(1, 1, None);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let start = Instant::now();
    let mut sent: Vec<(u32, Duration)> = Vec::new();
    let mut k = 0;
    while start.elapsed() < Duration::from_millis(2700) {
        m.write_all(&frame(&mut enc, &mut rng, k, false)).unwrap();
        sent.push((k, start.elapsed()));
        k += 1;
        std::thread::sleep(Duration::from_millis(10));
    }
    let killed_at = start.elapsed();
    rec.0.kill().unwrap(); // SIGKILL
    rec.0.wait().unwrap();
    drop(s);
    let bytes = std::fs::read(&out).unwrap();
    // Flushes come every 0.5 s: everything sent more than 1 s before the kill is in the file.
    let must = sent
        .iter()
        .filter(|(_, t)| *t + Duration::from_millis(1000) < killed_at)
        .count();
    assert!(must > 100);
    let py = py_read(&out, true);
    let got: Vec<u64> = py["attitude_ms"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    assert!(
        got.len() >= must,
        "python read {} of the {must} messages flushed",
        got.len()
    );
    assert_eq!(
        got,
        (0..got.len() as u64).map(|k| 10 * k).collect::<Vec<_>>(),
        "a prefix, in order"
    );
    let log = read_log(&bytes).unwrap();
    assert!(log.truncated);
    assert!(log.topic("/vbs/attitude").count() >= must);
}

fn fails_with_2(args: &[&str], want: &[&str]) {
    let o = Command::new(bridge()).args(args).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    for w in want {
        assert!(e.contains(w), "{args:?}: {e:?} lacks {w:?}");
    }
}

#[test]
fn bad_plans_ports_keys_and_values_are_exit_2_with_a_clear_message() {
    let dir = tempdir("bad");
    let d = |n: &str| dir.join(n).to_str().unwrap().to_string();
    std::fs::write(
        d("bad.toml"),
        "[[command]]\nt_s = 1\noutput = \"pump_fore\"\nvalue = 1\n",
    )
    .unwrap();
    std::fs::write(d("empty.key"), "  \n").unwrap();
    let out = d("x.mcap");
    let rec = |extra: &[&str]| {
        let mut v = vec!["record", "--port", "/dev/does-not-exist-vbs", "--out", &out];
        v.extend_from_slice(extra);
        v.iter().map(|s| s.to_string()).collect::<Vec<_>>()
    };
    let run = |args: Vec<String>, want: &[&str]| {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        fails_with_2(&a, want);
    };
    run(
        rec(&["--script", &d("bad.toml")]),
        &[
            "--script",
            "pump_fore",
            "allowed: pump, selector, vent_fore, vent_aft",
        ],
    );
    run(
        rec(&["--script", &d("missing.toml")]),
        &["--script", "cannot read"],
    );
    run(
        rec(&[]),
        &["--port /dev/does-not-exist-vbs", "no such device"],
    );
    run(
        rec(&["--signing-key", &d("empty.key")]),
        &["--signing-key", "empty", "64 hex digits"],
    );
    run(
        rec(&["--params", &d("nope.toml")]),
        &["--params", "cannot read"],
    );
    run(
        rec(&["--set", "actuator.colour=3"]),
        &["colour", "unknown key"],
    );
    run(rec(&["--duration", "-1"]), &["--duration -1", "allowed"]);
    let mut no_dir = rec(&[]);
    no_dir[2] = "/dev/null".into();
    run(no_dir, &["--port /dev/null", "not a serial port"]);
    // A port another process holds (this test holds it, as QGroundControl would).
    let (_m, s) = pty_pair().unwrap();
    let path = slave_path(&s).unwrap();
    let _held = open_serial(&path, 57600).unwrap();
    let mut busy = rec(&[]);
    busy[2] = path.clone();
    run(
        busy,
        &[
            "busy",
            "held by another process",
            &format!("PID {}", std::process::id()),
        ],
    );
    // The output cannot be created.
    let (_m2, s2) = pty_pair().unwrap();
    let p2 = slave_path(&s2).unwrap();
    fails_with_2(
        &["record", "--port", &p2, "--out", "/nonexistent-dir/x.mcap"],
        &["--out /nonexistent-dir/x.mcap", "cannot create"],
    );
    fails_with_2(
        &["sim-vehicle", "--pty", "--speed", "0"],
        &["--speed 0", "allowed"],
    );
    fails_with_2(
        &["sim-vehicle", "--pty", "--initial-fill", "1.5"],
        &["--initial-fill 1.5", "0-1"],
    );
    fails_with_2(&["sim-vehicle"], &["--pty"]);
    fails_with_2(
        &["sim-vehicle", "--port", "/dev/does-not-exist-vbs"],
        &["no such device"],
    );
    // Issue 20 item 5: one rule for a start's depth (the same as `vbs simulate`'s), the output
    // named as what it is, and numbers refused naming their unit.
    fails_with_2(
        &["sim-vehicle", "--pty", "--initial-depth", "-200"],
        &[
            "--initial-depth -200 m",
            "the vehicle's length above the water",
            "1000 m",
        ],
    );
    run(
        {
            let mut v = rec(&[]);
            v[4] = d("w.csv");
            v
        },
        &["--out", "w.csv", "writes MCAP", ".mcap"],
    );
    run(
        rec(&["--duration", "60s"]),
        &["60s", "expected seconds", "no unit"],
    );
    assert!(
        !dir.join("w.csv").exists(),
        "nothing written under a .csv name"
    );
    assert!(
        !PathBuf::from(&out).exists(),
        "no file is made when the inputs are bad"
    );
}

/// The mean depth of a short recording of `sim-vehicle` started with `extra`.
fn recorded_depth(dir: &Path, name: &str, extra: &[&str]) -> f64 {
    let (_sim, pty) = sim_vehicle(extra);
    let out = dir.join(format!("{name}.mcap"));
    let o = record(&[
        "--port",
        &pty,
        "--out",
        out.to_str().unwrap(),
        "--duration",
        "1.5",
        "--quiet",
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let log = read_log(&std::fs::read(&out).unwrap()).unwrap();
    let d: Vec<f64> = log
        .topic("/vbs/depth")
        .map(|r| r.json.as_ref().unwrap()["depth_m"].as_f64().unwrap())
        .collect();
    assert!(d.len() >= 5, "{} depth samples", d.len());
    d.iter().sum::<f64>() / d.len() as f64
}

#[test]
fn the_virtual_prototype_starts_floating_unless_given_a_depth_and_refuses_to_float_heavy() {
    let dir = tempdir("float");
    // The demo platform at its params' fills (0.4 both) floats with its CB 33.7 mm deep
    // (vbs_model's floating equilibrium); the sensor at the CB reads that depth (noise
    // sigma 2 mm per sample).
    let d = recorded_depth(&dir, "float", &["--speed", "2"]);
    assert!((d - 0.0337).abs() < 0.003, "floating depth {d}");
    let d = recorded_depth(&dir, "deep", &["--speed", "2", "--initial-depth", "1.0"]);
    assert!((d - 1.0).abs() < 0.01, "depth {d}");
    fails_with_2(
        &["sim-vehicle", "--pty", "--initial-fill", "0.9"],
        &[
            "--initial-depth float at fills 0.9000 fore",
            "W - B = 0.4675",
            "no floating equilibrium",
        ],
    );
    fails_with_2(
        &["sim-vehicle", "--pty", "--initial-depth", "deep"],
        &["--initial-depth deep", "neither `float` nor a number"],
    );
    // Deeper than the model's 1000 m limit (vbs_model::scenario::MAX_INITIAL_DEPTH_M): the
    // same rule and message as `vbs simulate`.
    fails_with_2(
        &["sim-vehicle", "--pty", "--initial-depth", "2000"],
        &["--initial-depth 2000 m", "to 1000 m"],
    );
}

#[test]
fn the_virtual_prototype_refuses_a_pool_shallower_than_its_start() {
    // A pool (its floor, issue 20 item 7) shallower than the start: refused, saying how deep
    // it must be; the default pool is the params' 3.35 m.
    fails_with_2(
        &["sim-vehicle", "--pty", "--initial-depth", "3.32"],
        &[
            "--pool-depth 3.35 m is shallower than the start",
            "a pool deeper than 3.374 m, or a start at most 3.296 m deep",
        ],
    );
    fails_with_2(
        &[
            "sim-vehicle",
            "--pty",
            "--initial-depth",
            "1.0",
            "--pool-depth",
            "1",
        ],
        &["--pool-depth 1 m is shallower than the start"],
    );
    fails_with_2(
        &["sim-vehicle", "--pty", "--pool-depth", "0"],
        &["--pool-depth 0: out of range (allowed: a depth of its floor in m, > 0)"],
    );
    fails_with_2(
        &["sim-vehicle", "--pty", "--pool-depth", "3m"],
        &["expected metres, a plain number"],
    );
}

#[test]
fn a_recording_says_how_it_was_made_in_both_clocks_and_a_closed_stdout_is_a_quiet_exit() {
    let dir = tempdir("selfdescribing");
    let plan = dir.join("plan.toml");
    let plan_text = "# a pump pulse\n[[command]]\nt_s = 0.5\noutput = \"pump\"\nvalue = 0.5\n";
    std::fs::write(&plan, plan_text).unwrap();
    let (_sim, pty) = sim_vehicle(&["--speed", "2", "--set", "actuator.supply_voltage=12.6"]);
    let out = dir.join("run.mcap");
    // stdout closed before the recorder writes its summary to it (as `| head -c0`).
    let mut child = Command::new(bridge())
        .args([
            "record",
            "--port",
            &pty,
            "--speed",
            "2",
            "--duration",
            "3",
            "--quiet",
        ])
        .args(["--set", "actuator.supply_voltage=12.6"])
        .arg("--out")
        .arg(&out)
        .arg("--script")
        .arg(&plan)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let log = read_log(&std::fs::read(&out).unwrap()).unwrap();
    assert!(!log.truncated, "the file is whole");
    let meta = &log.metadata["vbs"];
    // The parameters as used: the file with the --set, read back to the same set.
    let used = vbs_model::params::Params::parse(&meta["params_toml"], "metadata").unwrap();
    assert_eq!(used.get("actuator.supply_voltage").unwrap(), 12.6);
    let demo = vbs_model::params::Params::demo_platform().unwrap();
    assert_eq!(
        used.get("actuator.tank_volume").unwrap(),
        demo.get("actuator.tank_volume").unwrap()
    );
    assert_eq!(meta["plan_toml"], plan_text, "the plan's text");
    assert!(
        !meta.contains_key("initial_state"),
        "a recorder cannot know the vehicle's start"
    );
    // Both clocks, each labelled: 3 s of vehicle time at 2x is 1.5 s of host time.
    let o = Command::new(bridge())
        .args([
            "record",
            "--port",
            &pty,
            "--speed",
            "2",
            "--duration",
            "3",
            "--quiet",
        ])
        .arg("--out")
        .arg(dir.join("run2.mcap"))
        .output()
        .unwrap();
    let j = stdout_json(&o);
    let host = j["duration_host_s"].as_f64().unwrap();
    let vehicle = j["duration_vehicle_s"].as_f64().unwrap();
    assert!((host - 1.5).abs() < 0.1, "{j}");
    assert!((2.5..=3.05).contains(&vehicle), "{j}");
    assert!(
        j.get("duration_s").is_none(),
        "no duration without its clock"
    );
    // The help, into a closed pipe: no panic.
    let mut child = Command::new(bridge())
        .arg("--help")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert!(!String::from_utf8_lossy(&o.stderr).contains("panicked"));
    // sim-vehicle without a link names both.
    fails_with_2(&["sim-vehicle"], &["--pty", "--port"]);
}
