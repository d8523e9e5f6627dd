//! The recorder's core over in-memory links and a simulated clock (no port, no real time):
//! garbage, reconnects, plans against the virtual vehicle, signing, flushes.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use mavlink::dialects::ardupilotmega::*;
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use std::collections::VecDeque;
use std::rc::Rc;
use std::sync::atomic::AtomicBool;
use vbs_bridge::decode::LinkModel;
use vbs_bridge::frame::{Encoder, encode_v1};
use vbs_bridge::plan::Plan;
use vbs_bridge::record::{Recorder, RecorderConfig, SessionOptions, Summary, run_session};
use vbs_bridge::signing::SigningKey;
use vbs_bridge::sim_vehicle::{SimConfig, VirtualVehicle};
use vbs_model::params::Params;
use vbs_telemetry::{Log, Topic, read_log};

fn attitude(k: u32) -> MavMessage {
    MavMessage::ATTITUDE(ATTITUDE_DATA {
        time_boot_ms: k * 50,
        pitch: 0.01 * k as f32,
        ..ATTITUDE_DATA::default()
    })
}

fn heartbeat() -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        mavtype: MavType::MAV_TYPE_SUBMARINE,
        autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
        mavlink_version: 3,
        ..HEARTBEAT_DATA::default()
    })
}

fn pressure(k: u32) -> MavMessage {
    MavMessage::SCALED_PRESSURE2(SCALED_PRESSURE2_DATA {
        time_boot_ms: k * 100,
        press_abs: 1013.25 + 98.1 * (k as f32 / 100.0),
        ..SCALED_PRESSURE2_DATA::default()
    })
}

/// Run a session with `cfg` over `link`, reopening through `conn`, for `duration` s.
fn session<C: vbs_bridge::record::Connector>(
    cfg: RecorderConfig,
    clock: &FakeClock,
    conn: &mut C,
    link: C::Link,
    duration: f64,
) -> (Log, Summary) {
    let file = SharedFile::default();
    let mut rec = Recorder::new(file.clone(), &meta(), cfg, EPOCH).unwrap();
    let opts = SessionOptions {
        duration_s: Some(duration),
        ..SessionOptions::default()
    };
    let mut c = clock.clone();
    let stop = AtomicBool::new(false);
    run_session(&mut rec, conn, link, &mut c, &opts, &stop, |_| {}).unwrap();
    let t = clock.0.get();
    let (_, summary) = rec.finish(t).unwrap();
    let log = read_log(&file.bytes()).unwrap();
    assert!(!log.truncated, "{:?}", log.damage);
    (log, summary)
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

#[test]
fn garbage_between_frames_loses_no_valid_frame_and_every_byte_is_kept() {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let mut enc = Encoder::new(1, 1, None);
    let mut stream = Vec::new();
    let (mut n_att, mut n_prs, mut n_v1) = (0, 0, 0);
    for k in 0..3000u32 {
        // Garbage: random bytes, rich in stray markers.
        let g = rng.next_u32() % 12;
        for _ in 0..g {
            let b = match rng.next_u32() % 4 {
                0 => 0xFD,
                1 => 0xFE,
                _ => rng.next_u32() as u8,
            };
            stream.push(b);
        }
        match k % 5 {
            0..=2 => {
                stream.extend(enc.encode(&attitude(k)));
                n_att += 1;
            }
            3 => {
                stream.extend(enc.encode(&pressure(k)));
                n_prs += 1;
            }
            _ => {
                stream.extend(encode_v1(1, 1, k as u8, &attitude(k)));
                n_att += 1;
                n_v1 += 1;
            }
        }
        if k % 97 == 0 {
            // A frame cut short by a glitch (its tail lost).
            let f = enc.encode(&attitude(k));
            stream.extend_from_slice(&f[..f.len() / 2]);
        }
    }
    // Deliver in random chunks over ~10 s.
    let clock = FakeClock::default();
    let mut items = VecDeque::new();
    let mut at = 0.0;
    let mut i = 0;
    while i < stream.len() {
        let n = (1 + rng.next_u32() as usize % 300).min(stream.len() - i);
        items.push_back((at, stream[i..i + n].to_vec()));
        i += n;
        at += 0.003;
    }
    let link = ScriptLink {
        clock: clock.clone(),
        items,
        close_at: 1e9,
        sent: Rc::default(),
    };
    let cfg = RecorderConfig::new(model());
    let (log, summary) = session(cfg, &clock, &mut Never(Default::default()), link, at + 1.0);
    assert_eq!(
        log.topic(Topic::Attitude.name()).count(),
        n_att,
        "every ATTITUDE decoded"
    );
    assert_eq!(log.topic(Topic::Depth.name()).count(), n_prs);
    assert_eq!(summary.status.parse.frames_v1, n_v1 as u64);
    let raw: Vec<u8> = log
        .topic("/mavlink/raw")
        .flat_map(|r| r.data.clone())
        .collect();
    assert_eq!(raw.len(), stream.len());
    assert!(
        raw == stream,
        "the raw records concatenated are the byte stream exactly"
    );
    let s = summary.status.parse;
    assert!(s.crc_errors > 0 && s.junk_bytes > 0, "{s:?}");
    assert!(
        events(&log).iter().any(|e| e.contains("CRC errors")),
        "{:?}",
        events(&log)
    );
    // Attitudes in order, none twice.
    let ms: Vec<u64> = log
        .topic(Topic::Attitude.name())
        .map(|r| r.json.as_ref().unwrap()["time_boot_ms"].as_u64().unwrap())
        .collect();
    assert!(ms.windows(2).all(|w| w[0] < w[1]));
}

fn frames_at(enc: &mut Encoder, from: f64, to: f64, k0: u32) -> VecDeque<(f64, Vec<u8>)> {
    let mut v = VecDeque::new();
    let mut k = k0;
    let mut t = from;
    while t < to {
        let mut b = enc.encode(&attitude(k));
        if k.is_multiple_of(20) {
            b.extend(enc.encode(&heartbeat()));
        }
        v.push_back((t, b));
        k += 1;
        t += 0.05;
    }
    v
}

#[test]
fn a_lost_port_is_reopened_with_backoff_and_recording_goes_on() {
    let clock = FakeClock::default();
    let mut enc = Encoder::new(1, 1, None);
    let first = frames_at(&mut enc, 0.0, 2.0, 0);
    let second = frames_at(&mut enc, 5.5, 8.0, 1000);
    let (n1, n2) = (first.len(), second.len());
    let link1 = ScriptLink {
        clock: clock.clone(),
        items: first,
        close_at: 2.0,
        sent: Rc::default(),
    };
    let link2 = ScriptLink {
        clock: clock.clone(),
        items: second,
        close_at: 1e9,
        sent: Rc::default(),
    };
    let mut conn = ScriptConnector {
        clock: clock.clone(),
        links: VecDeque::from([(5.0, link2)]),
        attempts: 0,
    };
    let (log, summary) = session(RecorderConfig::new(model()), &clock, &mut conn, link1, 8.5);
    assert_eq!(log.topic(Topic::Attitude.name()).count(), n1 + n2);
    let ev = events(&log);
    assert!(
        ev.iter().any(|e| e.starts_with("port lost: end of file")),
        "{ev:?}"
    );
    let gap = ev
        .iter()
        .find(|e| e.starts_with("port reopened after a gap of"))
        .unwrap();
    assert!(
        conn.attempts >= 3,
        "backoff: several attempts ({})",
        conn.attempts
    );
    assert!(gap.contains("attempts"), "{gap}");
    assert!(ev.iter().any(|e| e.starts_with("link lost")), "{ev:?}");
    assert!(ev.iter().any(|e| e.starts_with("link regained")), "{ev:?}");
    assert_eq!(summary.status.reopens, 1);
}

const PLAN: &str = r#"
[[command]]
t_s = 0.2
output = "selector"
value = 1
[[command]]
t_s = 0.5
output = "pump"
value = 1.0
[[command]]
t_s = 3.0
output = "pump"
value = 0
[[command]]
t_s = 3.2
output = "vent_fore"
value = 0.5
"#;

fn sim_link(clock: &FakeClock, key: Option<SigningKey>) -> SimLink {
    let mut cfg = SimConfig::new(Params::demo_platform().unwrap());
    cfg.signing = key;
    SimLink {
        v: VirtualVehicle::new(&cfg).unwrap(),
        clock: clock.clone(),
        pending: Vec::new(),
        sent_by_vehicle: Rc::default(),
    }
}

#[test]
fn a_plan_runs_against_the_virtual_vehicle_every_command_acked() {
    let clock = FakeClock::default();
    let link = sim_link(&clock, None);
    let mut cfg = RecorderConfig::new(model());
    cfg.plan = Some(Plan::parse(PLAN, "plan", &model()).unwrap());
    let (log, summary) = session(cfg, &clock, &mut Never(Default::default()), link, 6.0);
    assert!(summary.failures.is_empty(), "{:?}", summary.failures);
    assert_eq!(summary.status.commands, (4, 0, 4));
    for t in Topic::ALL {
        let n = log.topic(t.name()).count();
        assert!(n > 0, "{} missing", t.name());
        for r in log.topic(t.name()) {
            let j = r.json.as_ref().unwrap();
            for f in t.required_fields() {
                assert!(j.get(*f).is_some(), "{} lacks {f}: {j}", t.name());
            }
            assert!(j.get("signed").is_none(), "no key: no signed field");
        }
    }
    let cmds: Vec<_> = log
        .topic("/vbs/command")
        .map(|r| r.json.clone().unwrap())
        .collect();
    assert_eq!(cmds.iter().filter(|c| c["acked"] == true).count(), 4);
    assert_eq!(
        cmds.iter().filter(|c| c["acked"] == false).count(),
        4,
        "one copy each"
    );
    // While the pump runs on the fore tank: the fore voltage is the supply, the current flows.
    let supply = model().supply_v;
    let act: Vec<_> = log
        .topic("/vbs/actuators")
        .map(|r| r.json.clone().unwrap())
        .collect();
    assert!(
        act.iter()
            .any(|a| a["voltage_fore_v"] == supply && a["voltage_aft_v"] == 0.0)
    );
    let last = act.last().unwrap();
    assert_eq!(last["voltage_fore_v"], 0.0);
    assert_eq!(last["vent_fore"], 0.5);
    assert!((last["vent_ratio_fore"].as_f64().unwrap() - 0.5 * 3e-4).abs() < 1e-12);
    let imax = log
        .topic("/vbs/pump")
        .map(|r| r.json.as_ref().unwrap()["current_a"].as_f64().unwrap())
        .fold(0.0, f64::max);
    assert!(imax > 0.1, "pump current {imax}");
    // publish_time is the vehicle's time_boot_ms; log_time the host's.
    for r in log.topic("/vbs/depth") {
        let ms = r.json.as_ref().unwrap()["time_boot_ms"].as_u64().unwrap();
        assert_eq!(r.publish_time, ms * 1_000_000);
        assert!(r.log_time >= EPOCH);
    }
    // The GCS heartbeat goes out at 1 Hz; every frame sent is recorded.
    let tx: Vec<_> = log.topic("/mavlink/raw_tx").collect();
    assert!(tx.len() >= 6 + 4, "{}", tx.len());
    let meta = &log.metadata["vbs"];
    for k in ["version", "port", "baud", "output_map", "params"] {
        assert!(meta.contains_key(k), "metadata lacks {k}");
    }
}

#[test]
fn a_command_never_acked_is_sent_five_times_then_fails() {
    let clock = FakeClock::default();
    let mut enc = Encoder::new(1, 1, None);
    let link = ScriptLink {
        clock: clock.clone(),
        items: frames_at(&mut enc, 0.0, 6.0, 0),
        close_at: 1e9,
        sent: Rc::default(),
    };
    let mut cfg = RecorderConfig::new(model());
    cfg.plan = Some(
        Plan::parse(
            "[[command]]\nt_s = 0.5\noutput = \"pump\"\nvalue = 1",
            "p",
            &model(),
        )
        .unwrap(),
    );
    let (log, summary) = session(cfg, &clock, &mut Never(Default::default()), link, 6.0);
    assert_eq!(summary.failures.len(), 1);
    assert!(
        summary.failures[0].contains("never acked"),
        "{:?}",
        summary.failures
    );
    let copies: Vec<f64> = log
        .topic("/vbs/command")
        .map(|r| r.log_time as f64 * 1e-9 - EPOCH as f64 * 1e-9)
        .collect();
    assert_eq!(copies.len(), 5);
    for w in copies.windows(2) {
        assert!((w[1] - w[0] - 0.5).abs() < 0.06, "{copies:?}");
    }
    assert!(events(&log).iter().any(|e| e.contains("never acked")));
}

#[test]
fn with_a_key_every_message_says_signed_and_bad_signatures_are_counted() {
    let key = SigningKey::from_text("pool").unwrap();
    let plan = Plan::parse(PLAN, "plan", &model()).unwrap();
    // Same key on both ends.
    let clock = FakeClock::default();
    let link = sim_link(&clock, Some(key.clone()));
    let mut cfg = RecorderConfig::new(model());
    cfg.plan = Some(plan.clone());
    cfg.signing = Some(key.clone());
    let (log, summary) = session(cfg, &clock, &mut Never(Default::default()), link, 5.0);
    assert!(summary.failures.is_empty(), "{:?}", summary.failures);
    for t in [Topic::Depth, Topic::Attitude, Topic::Pump, Topic::Actuators] {
        assert!(log.topic(t.name()).count() > 0);
        for r in log.topic(t.name()) {
            assert_eq!(r.json.as_ref().unwrap()["signed"], true, "{}", t.name());
        }
    }
    assert!(
        log.topic("/vbs/command")
            .any(|r| r.json.as_ref().unwrap()["signed"] == true)
    );
    assert_eq!(summary.status.bad_signatures, 0);
    // The vehicle has another key: nothing verifies, it obeys nothing.
    let clock = FakeClock::default();
    let link = sim_link(&clock, Some(SigningKey::from_text("other").unwrap()));
    let mut cfg = RecorderConfig::new(model());
    cfg.plan = Some(plan);
    cfg.signing = Some(key);
    let (log, summary) = session(cfg, &clock, &mut Never(Default::default()), link, 5.0);
    assert_eq!(summary.failures.len(), 4, "{:?}", summary.failures);
    assert!(summary.status.bad_signatures > 100);
    for r in log.topic(Topic::Attitude.name()) {
        assert_eq!(r.json.as_ref().unwrap()["signed"], false);
    }
    assert!(events(&log).iter().any(|e| e.contains("bad signature")));
}

#[test]
fn a_file_cut_after_a_flush_keeps_everything_received_before_it() {
    let file = SharedFile::default();
    let mut rec =
        Recorder::new(file.clone(), &meta(), RecorderConfig::new(model()), EPOCH).unwrap();
    let mut enc = Encoder::new(1, 1, None);
    let mut t = 0.0;
    let mut k = 0;
    let mut checked = 0;
    while t < 5.0 {
        rec.receive(t, &enc.encode(&attitude(k))).unwrap();
        k += 1;
        let before = file.bytes().len();
        rec.poll(t).unwrap();
        if file.bytes().len() != before {
            // Something was flushed: a copy of the file as it is now (a kill -9 here) holds
            // every attitude received so far.
            let log = read_log(&file.bytes()).unwrap();
            assert!(log.truncated);
            assert_eq!(
                log.topic(Topic::Attitude.name()).count(),
                k as usize,
                "t = {t}"
            );
            checked += 1;
        }
        t += 0.01;
    }
    assert!(checked >= 9, "flushed every 0.5 s ({checked})");
    let (_, _) = rec.finish(t).unwrap();
}

#[test]
fn a_silent_gcs_trips_the_vehicle_failsafe_and_the_log_says_so() {
    // Heartbeats every 10 s: the virtual vehicle's 3 s failsafe trips between them.
    let clock = FakeClock::default();
    let link = sim_link(&clock, None);
    let mut cfg = RecorderConfig::new(model());
    cfg.heartbeat_interval_s = 10.0;
    cfg.plan = Some(
        Plan::parse(
            "[[command]]\nt_s = 0.5\noutput = \"pump\"\nvalue = 1\n",
            "p",
            &model(),
        )
        .unwrap(),
    );
    let (log, summary) = session(cfg, &clock, &mut Never(Default::default()), link, 12.0);
    assert!(summary.failures.is_empty());
    let ev = events(&log);
    let fs = ev
        .iter()
        .position(|e| e.contains("Failsafe: GCS heartbeat lost"))
        .unwrap();
    let back = ev
        .iter()
        .position(|e| e.contains("failsafe cleared"))
        .unwrap();
    assert!(fs < back, "{ev:?}");
    // The pump ran, then the failsafe stopped it: the last outputs are off.
    let act: Vec<_> = log
        .topic("/vbs/actuators")
        .map(|r| r.json.clone().unwrap())
        .collect();
    assert!(act.iter().any(|a| a["pump_throttle"] == 1.0));
    assert_eq!(act.last().unwrap()["pump_throttle"], 0.0);
}

#[test]
fn a_pump_per_tank_vehicle_reports_each_pump() {
    let p = Params::notional().unwrap();
    let m = LinkModel::from_params(&p, None);
    let clock = FakeClock::default();
    let mut scfg = SimConfig::new(p.clone());
    scfg.initial_depth = 5.0;
    // A pool deeper than the 5 m start (the virtual prototype's default is the 3.35 m pool).
    scfg.pool_depth = 10.0;
    let link = SimLink {
        v: VirtualVehicle::new(&scfg).unwrap(),
        clock: clock.clone(),
        pending: Vec::new(),
        sent_by_vehicle: Rc::default(),
    };
    let mut cfg = RecorderConfig::new(m.clone());
    let plan = "[[command]]\nt_s = 0.2\noutput = \"pump_fore\"\nvalue = 1\n[[command]]\nt_s = 0.4\noutput = \"pump_aft\"\nvalue = 0.5\n";
    cfg.plan = Some(Plan::parse(plan, "p", &m).unwrap());
    let (log, summary) = session(cfg, &clock, &mut Never(Default::default()), link, 3.0);
    assert!(summary.failures.is_empty(), "{:?}", summary.failures);
    let a = log
        .topic("/vbs/actuators")
        .last()
        .unwrap()
        .json
        .clone()
        .unwrap();
    assert_eq!(a["voltage_fore_v"], m.supply_v);
    assert_eq!(a["voltage_aft_v"], 0.5 * m.supply_v);
    assert_eq!(
        (a["pump_fore"].as_f64(), a["pump_aft"].as_f64()),
        (Some(1.0), Some(0.5))
    );
    assert!(a.get("selector").is_none());
    let pump = log.topic("/vbs/pump").last().unwrap().json.clone().unwrap();
    let (f, b, total) = (
        pump["current_fore_a"].as_f64().unwrap(),
        pump["current_aft_a"].as_f64().unwrap(),
        pump["current_a"].as_f64().unwrap(),
    );
    assert!(f > 0.0 && b > 0.0);
    assert!((f + b - total).abs() < 0.1, "{f} + {b} vs {total}");
}
