//! The log's one clock: every topic's publish_time is non-decreasing in what the recorder
//! writes, whatever the arrival order, backlog, duplicates, reconnects or vehicle reboots, and
//! the fit's reader takes every such log. A regression (the first BATTERY_STATUS of a run
//! stamped ahead of those after it) and a property test over random streams.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::*;
use mavlink::dialects::ardupilotmega::*;
use proptest::prelude::*;
use std::collections::VecDeque;
use std::rc::Rc;
use std::sync::atomic::AtomicBool;
use vbs_bridge::frame::Encoder;
use vbs_bridge::record::{
    Connector, Recorder, RecorderConfig, SessionOptions, Summary, run_session,
};
use vbs_fit::LogError;
use vbs_model::params::Params;
use vbs_telemetry::{Log, Topic, read_log};

fn heartbeat() -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        mavtype: MavType::MAV_TYPE_SUBMARINE,
        autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
        mavlink_version: 3,
        ..HEARTBEAT_DATA::default()
    })
}

fn attitude(ms: u32) -> MavMessage {
    MavMessage::ATTITUDE(ATTITUDE_DATA {
        time_boot_ms: ms,
        pitch: 0.01,
        ..ATTITUDE_DATA::default()
    })
}

fn pressure(ms: u32) -> MavMessage {
    MavMessage::SCALED_PRESSURE2(SCALED_PRESSURE2_DATA {
        time_boot_ms: ms,
        press_abs: 1013.25 + 98.1,
        ..SCALED_PRESSURE2_DATA::default()
    })
}

fn battery(current_ca: i16) -> MavMessage {
    let mut voltages = [u16::MAX; 10];
    voltages[0] = 12_000;
    MavMessage::BATTERY_STATUS(BATTERY_STATUS_DATA {
        id: 1,
        current_battery: current_ca,
        voltages,
        ..BATTERY_STATUS_DATA::default()
    })
}

fn servo(us: u32) -> MavMessage {
    MavMessage::SERVO_OUTPUT_RAW(SERVO_OUTPUT_RAW_DATA {
        time_usec: us,
        servo9_raw: 1100,
        servo10_raw: 1100,
        servo11_raw: 1100,
        servo12_raw: 1100,
        ..SERVO_OUTPUT_RAW_DATA::default()
    })
}

fn record<C: Connector>(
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
    let (_, summary) = rec.finish(clock.0.get()).unwrap();
    let log = read_log(&file.bytes()).unwrap();
    assert!(!log.truncated, "{:?}", log.damage);
    (log, summary)
}

/// Every JSON topic's publish times, in file order, never go back.
fn assert_in_order(log: &Log) {
    for topic in Topic::ALL {
        let pts: Vec<u64> = log.topic(topic.name()).map(|r| r.publish_time).collect();
        if let Some(w) = pts.windows(2).find(|w| w[1] < w[0]) {
            panic!(
                "{}: publish_time goes back from {} to {} ns",
                topic.name(),
                w[0],
                w[1]
            );
        }
    }
}

fn text_events(log: &Log) -> Vec<String> {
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
fn the_first_pump_current_held_at_the_opening_is_not_stamped_ahead_of_those_after_it() {
    // What the recorder met at `--speed 2`: at the opening it holds the decoding until a fresh
    // heartbeat; the first frame it got was a BATTERY_STATUS (its pressure lost in the
    // opening), then 0.5 s of vehicle time in a quarter of a second. Replayed, that first
    // current used to take the time of the latest message held (0.550 s) and the next the
    // 0.100 s of the pressure before it: "/vbs/pump at t = 0.100 s: time goes backwards".
    let clock = FakeClock::default();
    let mut enc = Encoder::new(1, 1, None);
    let mut items = VecDeque::new();
    items.push_back((0.001, enc.encode(&battery(0))));
    for k in 0..=9u32 {
        let ms = 100 + 50 * k;
        let host = 0.005 + 0.025 * f64::from(k);
        let mut b = enc.encode(&attitude(ms));
        if k % 2 == 0 {
            b.extend(enc.encode(&pressure(ms)));
            b.extend(enc.encode(&battery(10 * k as i16)));
            b.extend(enc.encode(&servo(ms * 1000)));
        }
        items.push_back((host, b));
    }
    // The first fresh heartbeat, then the live stream at --speed 2.
    for k in 0..40u32 {
        let ms = 600 + 50 * k;
        let host = 0.3 + 0.025 * f64::from(k);
        let mut b = Vec::new();
        if k % 20 == 0 {
            b.extend(enc.encode(&heartbeat()));
        }
        b.extend(enc.encode(&attitude(ms)));
        if k % 2 == 0 {
            b.extend(enc.encode(&pressure(ms)));
            b.extend(enc.encode(&battery(100)));
            b.extend(enc.encode(&servo(ms * 1000)));
        }
        items.push_back((host, b));
    }
    let link = ScriptLink {
        clock: clock.clone(),
        items,
        close_at: 1e9,
        sent: Rc::default(),
    };
    let mut cfg = RecorderConfig::new(model());
    cfg.discard_backlog = true;
    cfg.vehicle_speed = 2.0;
    cfg.rates = vec![];
    let (log, summary) = record(cfg, &clock, &mut never(), link, 1.5);
    assert_in_order(&log);
    let pump: Vec<u64> = log
        .topic(Topic::Pump.name())
        .map(|r| r.publish_time)
        .collect();
    assert_eq!(
        pump.first().copied(),
        Some(100_000_000),
        "the first current placed at the pressure sent with it"
    );
    assert_eq!(
        summary.timing.untimed, 1,
        "the current before any vehicle time: raw only"
    );
    let params = Params::demo_platform().unwrap();
    let data = vbs_fit::extract(&log, &params).expect("the fit reads the log");
    assert_eq!(data.current.len(), pump.len());
}

/// A vehicle's stream: its segments (a reboot between two), each from a boot time over a span
/// of vehicle time, messages at ArduSub's rates with a pressure a few ms behind the attitude.
#[derive(Debug, Clone)]
struct Stream {
    /// (vehicle time at the segment's start [ms], its length [ms]).
    segments: Vec<(u32, u32)>,
    /// Host seconds per vehicle second.
    slowness: f64,
    /// Latency per frame [s], added to a running host time that never goes back.
    latency: Vec<f64>,
    /// Frames sent twice (indices modulo the count).
    duplicates: Vec<usize>,
    /// Adjacent frames swapped (indices modulo the count).
    swaps: Vec<usize>,
    /// Split the byte stream into reads at these byte offsets (modulo its length).
    splits: Vec<usize>,
    /// A backlog of this many seconds of an earlier boot delivered at once at the opening.
    backlog_s: u32,
    /// The BATTERY_STATUS before its pressure rather than after.
    battery_first: bool,
    discard_backlog: bool,
    /// Reads only at the random splits (many frames in one read, at one host instant), not
    /// at each frame's time.
    whole_reads: bool,
    /// Random bytes put between frames (indices modulo the count): line noise, half frames.
    garbage: Vec<(usize, Vec<u8>)>,
}

fn frames(s: &Stream) -> Vec<(f64, Vec<u8>)> {
    let mut enc = Encoder::new(1, 1, None);
    let mut out: Vec<(f64, Vec<u8>)> = Vec::new();
    let mut host = 0.05;
    if s.backlog_s > 0 {
        for k in 0..(s.backlog_s * 20) {
            let ms = 1000 + 50 * k;
            let mut b = enc.encode(&attitude(ms));
            if k % 20 == 0 {
                b.extend(enc.encode(&heartbeat()));
            }
            out.push((0.001 + 1e-5 * f64::from(k), b));
        }
        host = 0.4;
    }
    let mut n = 0usize;
    for (seg, &(start_ms, len_ms)) in s.segments.iter().enumerate() {
        if seg > 0 {
            host += 2.0; // the boot
        }
        let mut k = 0u32;
        while 10 * k <= len_ms {
            let ms = start_ms + 10 * k;
            let mut msgs = Vec::new();
            if k.is_multiple_of(100) {
                msgs.push(heartbeat());
            }
            if k.is_multiple_of(5) {
                msgs.push(attitude(ms));
            }
            if k % 10 == 3 {
                // Sampled a few ms before it is sent, after an attitude of a later time.
                let p = pressure(ms - 2);
                let b = battery(50);
                if s.battery_first {
                    msgs.extend([b, p]);
                } else {
                    msgs.extend([p, b]);
                }
            }
            if k % 20 == 7 {
                msgs.push(servo(ms * 1000));
            }
            for m in msgs {
                host += s.latency[n % s.latency.len()] * 1e-3;
                out.push((host, enc.encode(&m)));
                n += 1;
            }
            host += 0.01 * s.slowness;
            k += 1;
        }
    }
    let count = out.len();
    for &d in &s.duplicates {
        let i = d % count;
        let copy = out[i].clone();
        out.insert(i + 1, copy);
    }
    for &w in &s.swaps {
        let i = w % (out.len() - 1);
        let (a, b) = (out[i].1.clone(), out[i + 1].1.clone());
        out[i].1 = b;
        out[i + 1].1 = a;
    }
    for (at, junk) in &s.garbage {
        let i = at % out.len();
        out[i].1.splice(0..0, junk.iter().copied());
    }
    out
}

fn stream() -> impl Strategy<Value = Stream> {
    (
        prop::collection::vec((0u32..120_000, 1_500u32..5_000), 1..=3),
        0.1f64..2.0,
        prop::collection::vec(0.0f64..30.0, 1..8),
        prop::collection::vec(any::<usize>(), 0..6),
        prop::collection::vec(any::<usize>(), 0..6),
        prop::collection::vec(any::<usize>(), 0..20),
        prop_oneof![Just(0u32), 1u32..4],
        any::<bool>(),
        any::<bool>(),
        prop::bool::weighted(0.2),
        prop::collection::vec(
            (any::<usize>(), prop::collection::vec(any::<u8>(), 1..40)),
            0..6,
        ),
    )
        .prop_map(
            |(
                segments,
                slowness,
                latency,
                duplicates,
                swaps,
                splits,
                backlog_s,
                bf,
                d,
                whole,
                garbage,
            )| {
                Stream {
                    segments,
                    slowness,
                    latency,
                    duplicates,
                    swaps,
                    splits,
                    backlog_s,
                    battery_first: bf,
                    discard_backlog: d,
                    whole_reads: whole,
                    garbage,
                }
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn every_topic_stays_in_order_and_every_reboot_is_a_segment(s in stream()) {
        let clock = FakeClock::default();
        let fr = frames(&s);
        // Reads at each frame's host time and split at random byte offsets, each piece at the
        // host time of its last byte.
        let bytes: Vec<(f64, u8)> = fr.iter().flat_map(|(t, b)| b.iter().map(|x| (*t, *x))).collect();
        let mut cuts: Vec<usize> = s.splits.iter().map(|c| c % bytes.len()).collect();
        if !s.whole_reads {
            cuts.extend(fr.iter().scan(0, |n, (_, b)| { *n += b.len(); Some(*n) }));
        }
        cuts.sort_unstable();
        let mut items = VecDeque::new();
        let mut from = 0;
        for c in cuts.into_iter().chain([bytes.len()]) {
            if c > from {
                let t = bytes[c - 1].0;
                items.push_back((t, bytes[from..c].iter().map(|(_, x)| *x).collect::<Vec<u8>>()));
                from = c;
            }
        }
        let end = fr.last().map_or(1.0, |f| f.0) + 0.5;
        let link = ScriptLink { clock: clock.clone(), items, close_at: 1e9, sent: Rc::default() };
        let mut cfg = RecorderConfig::new(model());
        cfg.discard_backlog = s.discard_backlog;
        cfg.rates = vec![];
        let (log, summary) = record(cfg, &clock, &mut never(), link, end);
        assert_in_order(&log);
        // A reboot wherever a segment starts more than a second before the last one's end
        // (time going back by less is a stream sampled a moment earlier, not a reboot).
        let expected = s.segments.windows(2)
            .filter(|w| w[1].0 + 1_050 < w[0].0 + w[0].1)
            .count() as u32;
        let told = text_events(&log).iter().filter(|e| e.starts_with("vehicle rebooted")).count() as u32;
        prop_assert_eq!(told, summary.timing.reboots);
        prop_assert!(summary.timing.reboots >= expected, "{} reboots told, {} made", summary.timing.reboots, expected);
        // The fit reads it: never "time goes backwards".
        let params = Params::demo_platform().unwrap();
        if let Err(LogError::TimeBackwards { topic, t, previous }) = vbs_fit::extract(&log, &params) {
            prop_assert!(false, "{topic}: {t} after {previous}");
        }
    }
}

fn never<L>() -> Never<L> {
    Never(Default::default())
}

/// A vehicle that rebooted mid-recording: one event, the log's clock continued, and `vbs fit`
/// fits the longest run and says what it dropped.
#[test]
fn a_reboot_is_an_event_and_a_new_segment_and_the_fit_keeps_the_longest_run() {
    let s = Stream {
        segments: vec![(7_521, 3_000), (0, 1_500)],
        slowness: 0.1,
        latency: vec![0.0],
        duplicates: vec![],
        swaps: vec![],
        splits: vec![],
        backlog_s: 0,
        battery_first: false,
        discard_backlog: false,
        whole_reads: false,
        garbage: vec![],
    };
    let clock = FakeClock::default();
    let fr = frames(&s);
    let end = fr.last().map_or(1.0, |f| f.0) + 0.5;
    let link = ScriptLink {
        clock: clock.clone(),
        items: fr.into_iter().collect(),
        close_at: 1e9,
        sent: Rc::default(),
    };
    let mut cfg = RecorderConfig::new(model());
    cfg.rates = vec![];
    let (log, summary) = record(cfg, &clock, &mut never(), link, end);
    assert_in_order(&log);
    assert_eq!(summary.timing.reboots, 1);
    let ev = text_events(&log);
    let reboot = ev
        .iter()
        .find(|e| e.starts_with("vehicle rebooted"))
        .unwrap();
    assert!(
        reboot.contains("from 10.521 s to 0.000 s") && reboot.contains("segment 1"),
        "{reboot}"
    );
    // The second segment's depth continues the log's clock from the first's last time.
    let pts: Vec<u64> = log
        .topic(Topic::Depth.name())
        .map(|r| r.publish_time)
        .collect();
    let first_after = log
        .topic(Topic::Depth.name())
        .find(|r| r.json.as_ref().unwrap()["time_boot_ms"].as_u64().unwrap() < 5_000)
        .unwrap();
    assert_eq!(first_after.publish_time, 10_521_000_000 + 28_000_000);
    assert!(pts.windows(2).all(|w| w[0] <= w[1]));
    let data = vbs_fit::extract(&log, &Params::demo_platform().unwrap()).unwrap();
    assert_eq!(data.depth.len(), 30, "the first run's 3 s at 10 Hz");
    assert!(
        data.notes
            .iter()
            .any(|n| n.contains("rebooted") && n.contains("dropped segment 1")),
        "{:?}",
        data.notes
    );
}
