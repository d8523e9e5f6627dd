//! The recorder against an ArduSub-like vehicle (issue 14): the virtual prototype behaves as
//! ArduSub does (its default rates until asked, battery id 0 the main battery and 1 the
//! pump's, SERVOn_FUNCTION with the camera mount on an output, a boot banner, a backlog in
//! the pty when the recorder opens late), and the recorder asks for the rates it needs and
//! reports those achieved, records the pump's current from the battery id it is given and
//! warns when none comes, warns about an output the vehicle gives to something else, names
//! the vehicle's reason for a refused command, leaves a stale backlog undecoded and puts
//! every topic's publish_time on the vehicle's clock. In memory with a simulated clock, and
//! the binary over ptys.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use mavlink::dialects::ardupilotmega::*;
use std::collections::VecDeque;
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::rc::Rc;
use std::sync::atomic::AtomicBool;
use vbs_bridge::frame::{Encoder, FrameParser, Item};
use vbs_bridge::plan::{FailureKind, Plan};
use vbs_bridge::record::{
    Answer, Recorder, RecorderConfig, SessionOptions, Summary, Telemetry, run_session,
};
use vbs_bridge::sim_vehicle::{SimConfig, VirtualVehicle};
use vbs_model::params::Params;
use vbs_telemetry::{Log, Topic, read_log};

fn session<C: vbs_bridge::record::Connector>(
    cfg: RecorderConfig,
    clock: &FakeClock,
    conn: &mut C,
    link: C::Link,
    duration: f64,
) -> (Log, Summary, Vec<String>) {
    let file = SharedFile::default();
    let mut rec = Recorder::new(file.clone(), &meta(), cfg, EPOCH).unwrap();
    let opts = SessionOptions {
        duration_s: Some(duration),
        ..SessionOptions::default()
    };
    let mut c = clock.clone();
    let stop = AtomicBool::new(false);
    let mut notices = Vec::new();
    run_session(&mut rec, conn, link, &mut c, &opts, &stop, |s| {
        notices.extend(s.notices.iter().cloned())
    })
    .unwrap();
    let t = clock.0.get();
    let (_, summary) = rec.finish(t).unwrap();
    notices.extend(summary.status.notices.iter().cloned());
    let log = read_log(&file.bytes()).unwrap();
    assert!(!log.truncated, "{:?}", log.damage);
    (log, summary, notices)
}

fn events(log: &Log) -> Vec<String> {
    log.topic("/vbs/event")
        .map(|r| {
            r.json.as_ref().unwrap()["text"]
                .as_str()
                .unwrap()
                .to_string()
        })
        .collect()
}

fn sim(clock: &FakeClock, cfg: &SimConfig) -> SimLink {
    SimLink {
        v: VirtualVehicle::new(cfg).unwrap(),
        clock: clock.clone(),
        pending: Vec::new(),
        sent_by_vehicle: Rc::default(),
    }
}

fn never<L>() -> Never<L> {
    Never(Default::default())
}

const PUMP_PLAN: &str = "[[command]]\nt_s = 0.5\noutput = \"selector\"\nvalue = 1\n[[command]]\nt_s = 0.5\noutput = \"pump\"\nvalue = 1\n";

#[test]
fn the_recorder_asks_for_the_rates_identification_needs_and_they_are_achieved() {
    let clock = FakeClock::default();
    let scfg = SimConfig::new(Params::demo_platform().unwrap());
    let link = sim(&clock, &scfg);
    let mut cfg = RecorderConfig::new(model());
    cfg.plan = Some(Plan::parse(PUMP_PLAN, "p", &model()).unwrap());
    let (log, summary, _) = session(cfg, &clock, &mut never(), link, 8.0);
    // Every rate accepted, the vehicle's interval read back as asked.
    let asked: Vec<(Telemetry, f64)> = summary.rates.iter().map(|r| (r.msg, r.hz)).collect();
    assert_eq!(asked, vbs_bridge::record::DEFAULT_RATES.to_vec());
    for r in &summary.rates {
        assert_eq!(
            r.answer,
            Answer::Accepted {
                interval_us: Some((1e6 / r.hz).round() as i32)
            },
            "{}",
            r.msg.name()
        );
    }
    // Achieved (vehicle time, from a second after the request to the end): as asked; the
    // pump's current at half of BATTERY_STATUS' 20 Hz (ArduSub sends its two monitors in turn).
    let a = summary.achieved.clone().unwrap();
    let hz = |m: Telemetry| a.rates.iter().find(|(x, _)| *x == m).unwrap().1;
    assert!((hz(Telemetry::Attitude) - 20.0).abs() < 0.5, "{a:?}");
    assert!((hz(Telemetry::ScaledPressure2) - 10.0).abs() < 0.5, "{a:?}");
    assert!((hz(Telemetry::BatteryStatus) - 20.0).abs() < 0.5, "{a:?}");
    assert!((hz(Telemetry::SysStatus) - 2.0).abs() < 0.5, "{a:?}");
    // SERVO_OUTPUT_RAW: 10 Hz and one at each change of the outputs.
    assert!(hz(Telemetry::ServoOutputRaw) >= 10.0 - 0.5, "{a:?}");
    assert!((a.pump_hz - 10.0).abs() < 0.5, "{a:?}");
    let ev = events(&log);
    let asked = ev
        .iter()
        .find(|e| e.starts_with("stream rates asked for"))
        .unwrap();
    assert!(
        asked.contains(
            "ATTITUDE 20 Hz (SET_MESSAGE_INTERVAL accepted, the vehicle says every 50000 us)"
        ),
        "{asked}"
    );
    let got = ev
        .iter()
        .find(|e| e.starts_with("rates achieved over 4 s"))
        .unwrap();
    assert!(
        got.contains("ATTITUDE 20.0 Hz (asked 20)")
            && got.contains("pump current (BATTERY_STATUS id 1 or PUMP_I) 10.0 Hz"),
        "{got}"
    );
    assert!(!got.contains("below 80 %"), "{got}");
    // Until asked the vehicle sent ArduSub's defaults: depth at 2 Hz in the first half second.
    let first: Vec<u64> = log
        .topic("/vbs/depth")
        .map(|r| r.json.as_ref().unwrap()["time_boot_ms"].as_u64().unwrap())
        .take(2)
        .collect();
    assert_eq!(first[0], 0, "the boot's");
}

#[test]
fn without_set_message_interval_the_recorder_falls_back_to_request_data_stream() {
    // A vehicle that answers nothing: five copies of each SET_MESSAGE_INTERVAL, then its stream.
    let clock = FakeClock::default();
    let mut enc = Encoder::new(1, 1, None);
    let mut items = VecDeque::new();
    let mut t = 0.0;
    let mut k = 0u32;
    while t < 40.0 {
        items.push_back((
            t,
            enc.encode(&MavMessage::ATTITUDE(ATTITUDE_DATA {
                time_boot_ms: k * 100,
                ..ATTITUDE_DATA::default()
            })),
        ));
        t += 0.1;
        k += 1;
    }
    let sent = Rc::default();
    let link = ScriptLink {
        clock: clock.clone(),
        items,
        close_at: 1e9,
        sent: Rc::clone(&sent),
    };
    let mut cfg = RecorderConfig::new(model());
    cfg.rates = vec![
        (Telemetry::Attitude, 20.0),
        (Telemetry::ScaledPressure2, 10.0),
    ];
    let (log, summary, notices) = session(cfg, &clock, &mut never(), link, 15.0);
    assert_eq!(summary.rates[0].answer, Answer::NoAnswer);
    assert_eq!(summary.rates[1].answer, Answer::NoAnswer);
    let mut p = FrameParser::new();
    let mut out = Vec::new();
    p.push(&sent.borrow(), |it| {
        if let Item::Frame(f) = it {
            out.push(f.decode().unwrap());
        }
    });
    let set = |id: f32| {
        out.iter()
            .filter(|m| matches!(m, MavMessage::COMMAND_LONG(c) if c.command == MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL && c.param1 == id))
            .count()
    };
    assert_eq!((set(30.0), set(137.0)), (5, 5));
    #[allow(deprecated)]
    let streams: Vec<(MavDataStream, u16)> = out
        .iter()
        .filter_map(|m| match m {
            MavMessage::REQUEST_DATA_STREAM(r) => Some((r.req_stream_id, r.req_message_rate)),
            _ => None,
        })
        .collect();
    #[allow(deprecated)]
    let want = vec![
        (MavDataStream::MAV_DATA_STREAM_EXTRA1, 20),
        (MavDataStream::MAV_DATA_STREAM_EXTRA1, 20),
        (MavDataStream::MAV_DATA_STREAM_RAW_SENSORS, 10),
        (MavDataStream::MAV_DATA_STREAM_RAW_SENSORS, 10),
    ];
    assert_eq!(streams, want);
    let asked = events(&log)
        .into_iter()
        .find(|e| e.starts_with("stream rates asked for"))
        .unwrap();
    assert!(
        asked.contains("ATTITUDE 20 Hz (SET_MESSAGE_INTERVAL never answered, REQUEST_DATA_STREAM"),
        "{asked}"
    );
    assert!(
        notices
            .iter()
            .any(|n| n.starts_with("warning: stream rates asked for")),
        "{notices:?}"
    );
}

#[test]
fn a_rate_the_vehicle_refuses_is_logged_with_its_reason_and_asked_for_by_stream() {
    let clock = FakeClock::default();
    let link = sim(&clock, &SimConfig::new(Params::demo_platform().unwrap()));
    let mut cfg = RecorderConfig::new(model());
    // 1000 Hz is faster than ArduSub's 400 Hz loop: refused, with its STATUSTEXT.
    cfg.rates = vec![(Telemetry::Attitude, 1000.0)];
    let (_, summary, _) = session(cfg, &clock, &mut never(), link, 3.0);
    assert_eq!(
        summary.rates[0].answer,
        Answer::Refused {
            result: 2,
            reason: Some(
                "Requested rate for message ID 30 too fast. Increase SCHED_LOOP_RATE".into()
            )
        }
    );
    assert_eq!(summary.rates[0].method(), "REQUEST_DATA_STREAM");
}

#[test]
fn the_pump_current_comes_from_the_battery_id_given_and_its_absence_is_warned_about() {
    // ArduSub with only its main battery monitor (BATT2_MONITOR = 0): no id 1.
    let mut scfg = SimConfig::new(Params::demo_platform().unwrap());
    scfg.ardupilot_params = vec![("BATT2_MONITOR".into(), 0.0)];
    let clock = FakeClock::default();
    let mut cfg = RecorderConfig::new(model());
    cfg.plan = Some(Plan::parse(PUMP_PLAN, "p", &model()).unwrap());
    let (log, _, notices) = session(cfg, &clock, &mut never(), sim(&clock, &scfg), 7.0);
    assert_eq!(log.topic("/vbs/pump").count(), 0);
    let warning = notices
        .iter()
        .find(|n| n.contains("no pump current after 5 s"))
        .unwrap_or_else(|| panic!("{notices:?}"));
    assert!(
        warning.contains("BATTERY_STATUS came with id 0, none with the pump's id 1"),
        "{warning}"
    );
    assert!(warning.contains("BATT2_MONITOR id 1"), "{warning}");
    // The same vehicle recorded with --pump-battery-id 0: the main monitor's current.
    let clock = FakeClock::default();
    let mut cfg = RecorderConfig::new(model());
    cfg.plan = Some(Plan::parse(PUMP_PLAN, "p", &model()).unwrap());
    cfg.pump_battery_id = 0;
    let (log, summary, notices) = session(cfg, &clock, &mut never(), sim(&clock, &scfg), 7.0);
    assert!(
        !notices.iter().any(|n| n.contains("no pump current")),
        "{notices:?}"
    );
    let i: Vec<f64> = log
        .topic("/vbs/pump")
        .map(|r| r.json.as_ref().unwrap()["current_a"].as_f64().unwrap())
        .collect();
    assert!(i.iter().any(|&i| i > 0.1), "the pump runs: {i:?}");
    // One monitor: every BATTERY_STATUS at the 20 Hz asked is the pump's.
    assert!((summary.achieved.unwrap().pump_hz - 20.0).abs() < 0.5);
}

#[test]
fn a_taken_output_is_warned_about_by_name_and_its_refusal_names_the_vehicle_s_reason() {
    // Stock ArduSub: the camera mount's tilt on output 10, the selector's.
    let mut scfg = SimConfig::new(Params::demo_platform().unwrap());
    scfg.ardupilot_params = vec![("SERVO10_FUNCTION".into(), 7.0)];
    let clock = FakeClock::default();
    let mut cfg = RecorderConfig::new(model());
    cfg.plan = Some(Plan::parse(PUMP_PLAN, "p", &model()).unwrap());
    let (log, summary, notices) = session(cfg, &clock, &mut never(), sim(&clock, &scfg), 4.0);
    let ev = events(&log);
    let taken = ev
        .iter()
        .position(|e| {
            e.starts_with(
                "output 10 (selector): SERVO10_FUNCTION = 7 (MountTilt): taken by another function",
            )
        })
        .unwrap_or_else(|| panic!("{ev:?}"));
    let free = ev
        .iter()
        .position(|e| e.starts_with("output 9 (pump): SERVO9_FUNCTION = 0 (Disabled): free"))
        .unwrap();
    let refused = ev
        .iter()
        .position(|e| e.contains("refused by the vehicle"))
        .unwrap();
    assert!(
        taken < refused && free < refused,
        "warned before the plan: {ev:?}"
    );
    assert!(
        ev[refused].ends_with("refused by the vehicle: MAV_RESULT 4 (FAILED): \"ServoRelayEvent: Channel 10 is already in use\""),
        "{}",
        ev[refused]
    );
    assert_eq!(summary.failed.len(), 1);
    assert_eq!(summary.failed[0].command.servo, 10);
    assert_eq!(
        summary.failed[0].kind,
        FailureKind::Refused {
            result: 4,
            reason: Some("ServoRelayEvent: Channel 10 is already in use".into())
        }
    );
    assert!(
        notices
            .iter()
            .any(|n| n.starts_with("warning: output 10 (selector)")),
        "{notices:?}"
    );
    assert!(
        notices
            .iter()
            .any(|n| n.contains("Channel 10 is already in use")),
        "{notices:?}"
    );
}

/// A vehicle's frames: ATTITUDE at 10 Hz and HEARTBEAT at 1 Hz of vehicle time `from..to`
/// [s], and a STATUSTEXT at `text_at`.
fn vehicle_frames(enc: &mut Encoder, from: f64, to: f64, text_at: f64) -> Vec<(f64, Vec<u8>)> {
    let mut out = Vec::new();
    let mut k = (from * 10.0).round() as u32;
    loop {
        let v = f64::from(k) * 0.1;
        if v >= to {
            break;
        }
        let mut b = enc.encode(&MavMessage::ATTITUDE(ATTITUDE_DATA {
            time_boot_ms: k * 100,
            ..ATTITUDE_DATA::default()
        }));
        if k.is_multiple_of(10) {
            b.extend(enc.encode(&MavMessage::HEARTBEAT(HEARTBEAT_DATA {
                mavtype: MavType::MAV_TYPE_SUBMARINE,
                autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
                mavlink_version: 3,
                ..HEARTBEAT_DATA::default()
            })));
        }
        if (v - text_at).abs() < 0.05 {
            b.extend(enc.encode(&MavMessage::STATUSTEXT(STATUSTEXT_DATA {
                severity: MavSeverity::MAV_SEVERITY_INFO,
                text: "old news".into(),
                ..STATUSTEXT_DATA::default()
            })));
        }
        out.push((v, b));
        k += 1;
    }
    out
}

#[test]
fn a_stale_backlog_is_recorded_raw_only_and_the_plan_starts_at_the_first_fresh_frame() {
    // 30 s of vehicle time queued before the recorder opened, delivered within 10 ms; then
    // the live stream from vehicle time 30 s, host time 0.4 s on.
    let clock = FakeClock::default();
    let mut enc = Encoder::new(1, 1, None);
    let backlog = vehicle_frames(&mut enc, 0.0, 30.0, 5.0);
    // 300 attitudes, 30 heartbeats and the text.
    let n_backlog = 331;
    let mut items: VecDeque<(f64, Vec<u8>)> = backlog
        .into_iter()
        .enumerate()
        .map(|(i, (_, b))| (0.001 + 0.00003 * i as f64, b))
        .collect();
    for (v, b) in vehicle_frames(&mut enc, 30.0, 40.0, -1.0) {
        items.push_back((0.4 + (v - 30.0) + 0.05, b));
    }
    let stream: Vec<u8> = items.iter().flat_map(|(_, b)| b.clone()).collect();
    let backlog_bytes: usize = items
        .iter()
        .filter(|(t, _)| *t < 0.1)
        .map(|(_, b)| b.len())
        .sum();
    let link = ScriptLink {
        clock: clock.clone(),
        items,
        close_at: 1e9,
        sent: Rc::default(),
    };
    let mut cfg = RecorderConfig::new(model());
    cfg.discard_backlog = true;
    cfg.rates = vec![];
    cfg.plan = Some(
        Plan::parse(
            "[[command]]\nt_s = 0.5\noutput = \"pump\"\nvalue = 1\n",
            "p",
            &model(),
        )
        .unwrap(),
    );
    let (log, summary, notices) = session(cfg, &clock, &mut never(), link, 3.0);
    // Nothing of the backlog decoded, all of it raw.
    let ms: Vec<u64> = log
        .topic("/vbs/attitude")
        .map(|r| r.json.as_ref().unwrap()["time_boot_ms"].as_u64().unwrap())
        .collect();
    assert!(!ms.is_empty());
    assert!(
        ms[0] >= 30_000,
        "the first attitude decoded is live: {}",
        ms[0]
    );
    let raw: Vec<u8> = log
        .topic("/mavlink/raw")
        .flat_map(|r| r.data.clone())
        .collect();
    assert!(
        raw.len() > backlog_bytes && stream.starts_with(&raw),
        "every byte received raw, in order (the backlog's {backlog_bytes} and more)"
    );
    let ev = events(&log);
    assert!(!ev.iter().any(|e| e.contains("old news")), "{ev:?}");
    let d = ev
        .iter()
        .find(|e| e.starts_with("discarded a stale backlog"))
        .unwrap();
    // Everything received before the first fresh heartbeat: the backlog, and the live
    // attitude sent just before that heartbeat (vehicle time 30.0 s).
    assert!(d.contains(&format!("{} frames", n_backlog + 1)), "{d}");
    assert!(d.contains("30 heartbeats in a burst"), "{d}");
    assert!(d.contains("vehicle time 0.0-30.0 s"), "{d}");
    assert_eq!(summary.stale_frames as usize, n_backlog + 1);
    assert_eq!(
        ms[0], 30_100,
        "the first attitude after the fresh heartbeat"
    );
    assert!(
        notices
            .iter()
            .any(|n| n.starts_with("warning: discarded a stale backlog"))
    );
    // The plan's clock starts at the first fresh frame (the heartbeat at host 0.45 s).
    let first_copy = log.topic("/vbs/command").next().unwrap().log_time;
    let fresh = 0.45;
    let at = (first_copy - EPOCH) as f64 * 1e-9;
    assert!((at - (fresh + 0.5)).abs() < 0.06, "first copy at {at} s");
}

#[test]
fn every_topic_s_publish_time_is_on_the_vehicle_s_clock() {
    let clock = FakeClock::default();
    let scfg = SimConfig::new(Params::demo_platform().unwrap());
    let link = sim(&clock, &scfg);
    let mut cfg = RecorderConfig::new(model());
    cfg.plan = Some(Plan::parse(PUMP_PLAN, "p", &model()).unwrap());
    let (log, _, _) = session(cfg, &clock, &mut never(), link, 6.0);
    // The vehicle's time of each record from its own stamp where it has one; the recorder's
    // clock for the others: the stamped record before it, run on to its log time.
    let mut last: Option<(u64, u64)> = None; // (log_time, publish_time) of the last stamped
    let mut checked = [0usize; 3];
    for r in &log.records {
        if !r.topic.starts_with("/vbs/") {
            continue;
        }
        let j = r.json.as_ref().unwrap();
        let own = j
            .get("time_boot_ms")
            .and_then(|v| v.as_u64())
            .map(|ms| ms * 1_000_000);
        if let Some(own) = own {
            assert_eq!(r.publish_time, own, "{}", r.topic);
        }
        let stamped = own.is_some() || r.topic == Topic::Actuators.name();
        if stamped {
            last = Some((r.log_time, r.publish_time));
            checked[0] += 1;
            continue;
        }
        let Some((lt, pt)) = last else {
            assert_eq!(
                r.publish_time, 0,
                "before the vehicle's clock is known: {}",
                r.topic
            );
            continue;
        };
        if r.topic == Topic::Pump.name() {
            // BATTERY_STATUS: at the stamped message it came right after (the fit's rule).
            assert_eq!(r.publish_time, pt);
            checked[1] += 1;
        } else {
            let want = pt as f64 + (r.log_time - lt) as f64;
            assert!(
                (r.publish_time as f64 - want).abs() < 1e6,
                "{} at {} ns, the clock says {want}",
                r.topic,
                r.publish_time
            );
            checked[2] += 1;
        }
    }
    assert!(checked.iter().all(|&n| n > 5), "{checked:?}");
    // And the vehicle's times are the vehicle's: 6 s of it, not the host's epoch.
    let max = log
        .records
        .iter()
        .filter(|r| r.topic.starts_with("/vbs/"))
        .map(|r| r.publish_time)
        .max()
        .unwrap();
    assert!(max < 7_000_000_000, "{max}");
}

struct Guard(Child);

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn sim_vehicle(extra: &[&str]) -> (Guard, String) {
    let mut c = Command::new(bridge())
        .args(["sim-vehicle", "--pty", "--quiet"])
        .args(extra)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(c.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    (Guard(c), line.trim().to_string())
}

#[test]
fn the_binary_leaves_the_pty_s_backlog_undecoded_and_names_a_refusal_s_reason_on_stderr() {
    let dir = tempdir("ardusub");
    // The vehicle boots, sends for 2 s (10 s of its time) with nobody reading: its oldest
    // telemetry waits in the pty.
    let (_sim, pty) = sim_vehicle(&["--speed", "5", "--param", "SERVO10_FUNCTION=7"]);
    std::thread::sleep(std::time::Duration::from_secs(2));
    let plan = dir.join("plan.toml");
    std::fs::write(&plan, PUMP_PLAN).unwrap();
    let out = dir.join("late.mcap");
    let o = Command::new(bridge())
        .args([
            "record",
            "--port",
            &pty,
            "--speed",
            "5",
            "--duration",
            "6",
            "--quiet",
        ])
        .arg("--out")
        .arg(&out)
        .arg("--script")
        .arg(&plan)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(1),
        "the selector is refused: {stderr}"
    );
    assert!(
        stderr.contains("warning: output 10 (selector): SERVO10_FUNCTION = 7 (MountTilt): taken"),
        "{stderr}"
    );
    assert!(stderr.contains("refused by the vehicle: MAV_RESULT 4 (FAILED): \"ServoRelayEvent: Channel 10 is already in use\""), "{stderr}");
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        j["junk_bytes"], 0,
        "the boot banner waited in the pty and was discarded: {j}"
    );
    let log = read_log(&std::fs::read(&out).unwrap()).unwrap();
    let first = log
        .topic("/vbs/attitude")
        .next()
        .unwrap()
        .json
        .as_ref()
        .unwrap()["time_boot_ms"]
        .as_u64()
        .unwrap();
    assert!(
        first >= 9_000,
        "the first attitude is current (10 s of vehicle time had passed): {first} ms"
    );
    assert!(
        !events(&log)
            .iter()
            .any(|e| e.contains("VBS virtual prototype booted")),
        "no stale STATUSTEXT"
    );
    // Read as it comes (--keep-backlog), the same late opening decodes the boot's telemetry.
    let (_sim2, pty2) = sim_vehicle(&["--speed", "5"]);
    std::thread::sleep(std::time::Duration::from_secs(2));
    let out2 = dir.join("backlog.mcap");
    let o = Command::new(bridge())
        .args([
            "record",
            "--port",
            &pty2,
            "--speed",
            "5",
            "--duration",
            "1",
            "--quiet",
            "--keep-backlog",
        ])
        .arg("--out")
        .arg(&out2)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        j["junk_bytes"].as_u64().unwrap() >= vbs_bridge::sim_vehicle::BOOT_BANNER.len() as u64,
        "{j}"
    );
    let log = read_log(&std::fs::read(&out2).unwrap()).unwrap();
    let first = log
        .topic("/vbs/attitude")
        .next()
        .unwrap()
        .json
        .as_ref()
        .unwrap()["time_boot_ms"]
        .as_u64()
        .unwrap();
    assert!(first < 1_000, "the backlog, from boot: {first} ms");
    assert!(
        events(&log)
            .iter()
            .any(|e| e == "vehicle: VBS virtual prototype booted")
    );
}

#[test]
fn data_ardusub_vbs_parm_loaded_into_a_stock_vehicle_frees_the_outputs_and_the_pump_monitor() {
    // Stock ArduSub: the mount on output 10, lights on 9, no second battery monitor.
    let mut scfg = SimConfig::new(Params::demo_platform().unwrap());
    scfg.ardupilot_params = vec![
        ("SERVO9_FUNCTION".into(), 59.0),
        ("SERVO10_FUNCTION".into(), 7.0),
        ("BATT2_MONITOR".into(), 0.0),
    ];
    let mut v = VirtualVehicle::new(&scfg).unwrap();
    // `param load data/ardusub_vbs.parm`, as MAVProxy does it: a PARAM_SET for every
    // parameter the vehicle has (MAVProxy skips the names it does not know).
    let text = std::fs::read_to_string(repo().join("data/ardusub_vbs.parm")).unwrap();
    let mut g = Encoder::new(255, 190, None);
    let mut set = 0;
    for line in text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
    {
        let mut f = line.split_whitespace();
        let (name, value) = (f.next().unwrap(), f.next().unwrap().parse::<f32>().unwrap());
        assert!(name.len() <= 16, "{name}");
        if v.params().find(name).is_none() {
            continue;
        }
        set += 1;
        v.receive(
            0.1,
            &g.encode(&MavMessage::PARAM_SET(PARAM_SET_DATA {
                param_value: value,
                target_system: 1,
                target_component: 1,
                param_id: name.into(),
                param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
            })),
        )
        .unwrap();
    }
    assert!(set >= 8, "{set} parameters of the file are the vehicle's");
    for n in 9..=12 {
        assert_eq!(v.params().servo_function(n), 0, "output {n} free");
    }
    assert_eq!(
        v.params().monitor(1),
        4,
        "the pump's monitor measures voltage and current"
    );
    // Recorded so: the selector is acked, the pump's current comes as id 1.
    let clock = FakeClock::default();
    let link = SimLink {
        v,
        clock: clock.clone(),
        pending: Vec::new(),
        sent_by_vehicle: Rc::default(),
    };
    let mut cfg = RecorderConfig::new(model());
    cfg.plan = Some(Plan::parse(PUMP_PLAN, "p", &model()).unwrap());
    let (log, summary, notices) = session(cfg, &clock, &mut never(), link, 7.0);
    assert!(summary.failures.is_empty(), "{:?}", summary.failures);
    assert!(
        !notices
            .iter()
            .any(|n| n.contains("taken") || n.contains("no pump current")),
        "{notices:?}"
    );
    assert!(log.topic("/vbs/pump").count() > 20);
}

#[test]
fn bad_rates_battery_ids_and_vehicle_parameters_are_exit_2_naming_them() {
    let fails = |args: &[&str], want: &[&str]| {
        let o = Command::new(bridge()).args(args).output().unwrap();
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        for w in want {
            assert!(e.contains(w), "{args:?}: {e} lacks {w:?}");
        }
    };
    let rec = [
        "record",
        "--port",
        "/dev/does-not-exist-vbs",
        "--out",
        "/tmp/never.mcap",
    ];
    let with = |extra: &[&'static str]| [&rec[..], extra].concat();
    fails(
        &with(&["--rate", "GPS_RAW_INT=5"]),
        &[
            "--rate GPS_RAW_INT=5",
            "not a message asked for",
            "ATTITUDE, SCALED_PRESSURE2",
        ],
    );
    fails(&with(&["--rate", "ATTITUDE=fast"]), &["HZ is not a number"]);
    fails(
        &with(&["--rate", "ATTITUDE=1000"]),
        &["out of range (0-400)"],
    );
    fails(&with(&["--pump-battery-id", "300"]), &["--pump-battery-id"]);
    fails(
        &["sim-vehicle", "--pty", "--param", "ACT_TANK_VOL=0.001"],
        &["--param ACT_TANK_VOL=0.001", "read-only", "--set"],
    );
    fails(
        &["sim-vehicle", "--pty", "--param", "NO_SUCH=1"],
        &["--param NO_SUCH: not a parameter of this vehicle"],
    );
    fails(
        &["sim-vehicle", "--pty", "--param", "SERVO10_FUNCTION=7.5"],
        &["not a servo function"],
    );
    fails(
        &["sim-vehicle", "--pty", "--param", "BATT2_MONITOR"],
        &["not NAME=VALUE"],
    );
}
