//! From an MCAP log (a pool recording or `vbs simulate --out x.mcap`, one schema) to the
//! measured signals and the input history the model is driven with.
//!
//! Times are the vehicle's: `time_boot_ms` where a message has it (depth, attitude); other
//! topics are put on the same clock by a straight-line fit of vehicle time against host log
//! time from the messages that have both (so a recording of a virtual vehicle running at
//! `--speed X` is fitted in vehicle time). Time 0 is the first depth sample.

use crate::channels::Channels;
use vbs_link::{Fractions, Link};
use vbs_model::maneuver::Inputs;
use vbs_model::params::Params;
use vbs_telemetry::{Actuators, Log, Topic};

/// A measured signal: sample times [s] and values (SI).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// Times [s], non-decreasing.
    pub t: Vec<f64>,
    /// Values.
    pub v: Vec<f64>,
}

impl Series {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Everything a fit needs from a log.
#[derive(Debug, Clone, PartialEq)]
pub struct LogData {
    /// Depth of the CB [m].
    pub depth: Series,
    /// Pitch [rad].
    pub pitch: Series,
    /// Pump current, total [A].
    pub current: Series,
    /// Inputs from t = 0 and their later changes, in time order.
    pub inputs: Vec<(f64, Inputs)>,
    /// End of the data [s].
    pub t_end: f64,
    /// The file was cut short (fitted on what it holds).
    pub truncated: bool,
    /// Where the inputs came from (`/vbs/actuators` or `/vbs/command`).
    pub input_source: &'static str,
    /// What the reading left out or split, for the fit's warnings (a reboot's segments).
    pub notes: Vec<String>,
}

impl Series {
    /// The samples at or before `t`.
    pub fn until(&self, t: f64) -> Series {
        let n = self.t.partition_point(|x| *x <= t);
        Series {
            t: self.t[..n].to_vec(),
            v: self.v[..n].to_vec(),
        }
    }
}

impl LogData {
    /// The three measured signals.
    pub fn signals(&self) -> Channels<&Series> {
        Channels::new(&self.depth, &self.pitch, &self.current)
    }

    /// The number of samples of all three signals.
    pub fn samples(&self) -> usize {
        self.depth.len() + self.pitch.len() + self.current.len()
    }

    /// The log's first `t` seconds: its samples and input changes at or before `t`.
    pub fn until(&self, t: f64) -> LogData {
        LogData {
            depth: self.depth.until(t),
            pitch: self.pitch.until(t),
            current: self.current.until(t),
            inputs: self.inputs.iter().filter(|c| c.0 <= t).copied().collect(),
            t_end: self.t_end.min(t),
            truncated: self.truncated,
            input_source: self.input_source,
            notes: self.notes.clone(),
        }
    }

    /// When a vent first opens (infinity if none does).
    pub fn first_vent_opening(&self) -> f64 {
        self.inputs
            .iter()
            .find(|(_, u)| u.vent_ratio.iter().any(|k| *k > 0.0))
            .map_or(f64::INFINITY, |c| c.0)
    }
}

/// Why a log cannot be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LogError {
    /// A topic the fit needs is absent.
    #[error(
        "{topic}: missing from the log (the fit needs /vbs/depth, /vbs/attitude, /vbs/pump and /vbs/actuators or /vbs/command)"
    )]
    MissingTopic {
        /// The topic.
        topic: String,
    },
    /// A field is not a finite number.
    #[error("{topic} at t = {t:.3} s: field {field} is {value} (a finite number is needed)")]
    NotFinite {
        /// Topic.
        topic: String,
        /// Field.
        field: String,
        /// Time [s].
        t: f64,
        /// What was found.
        value: String,
    },
    /// Time goes backwards.
    #[error(
        "{topic} at t = {t:.3} s: time goes backwards (the previous message was at {previous:.3} s)"
    )]
    TimeBackwards {
        /// Topic.
        topic: String,
        /// Time [s].
        t: f64,
        /// The previous time [s].
        previous: f64,
    },
    /// A gap over a second.
    #[error(
        "{topic}: a gap of {gap:.3} s from t = {from:.3} s (longer than 1 s: the link was lost; cut the log or fit the pieces)"
    )]
    Gap {
        /// Topic.
        topic: String,
        /// Start of the gap [s].
        from: f64,
        /// Its length [s].
        gap: f64,
    },
    /// Nothing usable.
    #[error("the log holds no usable message ({0})")]
    Empty(String),
}

/// The longest gap tolerated in a signal [s].
pub const MAX_GAP: f64 = 1.0;

fn field(topic: &str, j: &serde_json::Value, name: &str, t: f64) -> Result<f64, LogError> {
    match j.get(name) {
        Some(serde_json::Value::Number(n)) => {
            n.as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| LogError::NotFinite {
                    topic: topic.into(),
                    field: name.into(),
                    t,
                    value: n.to_string(),
                })
        }
        other => Err(LogError::NotFinite {
            topic: topic.into(),
            field: name.into(),
            t,
            value: other.map_or("absent".into(), |v| v.to_string()),
        }),
    }
}

/// Host log time [ns] → vehicle time [s], from the messages that carry `time_boot_ms`.
struct Clock {
    a: f64,
    b: f64,
}

impl Clock {
    /// `vehicle = a + b host` (both in s) by least squares, robustly: points more than three
    /// robust standard deviations off the line are dropped and the line fitted again — the
    /// backlog a recorder reads when it opens a port that has been buffering telemetry
    /// arrives at one host instant with vehicle times seconds apart. A rate of 1 unless the
    /// points span some host time.
    fn fit(pairs: &[(f64, f64)]) -> Self {
        let line = |pts: &[(f64, f64)]| -> Option<(f64, f64)> {
            let n = pts.len() as f64;
            if pts.is_empty() {
                return None;
            }
            let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
            let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
            let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
            let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
            let b = if sxx > 1e-6 && (sxy / sxx).is_finite() && sxy / sxx > 0.0 {
                sxy / sxx
            } else {
                1.0
            };
            Some((my - b * mx, b))
        };
        let Some((mut a, mut b)) = line(pairs) else {
            return Self { a: 0.0, b: 1.0 };
        };
        let mut kept: Vec<(f64, f64)> = pairs.to_vec();
        for _ in 0..5 {
            let mut dev: Vec<f64> = pairs.iter().map(|p| (p.1 - a - b * p.0).abs()).collect();
            dev.sort_by(f64::total_cmp);
            let scale = (1.4826 * dev[dev.len() / 2]).max(1e-3);
            let next: Vec<(f64, f64)> = pairs
                .iter()
                .copied()
                .filter(|p| (p.1 - a - b * p.0).abs() <= 3.0 * scale)
                .collect();
            if next.len() == kept.len() || next.len() < 2 {
                break;
            }
            kept = next;
            if let Some((a2, b2)) = line(&kept) {
                (a, b) = (a2, b2);
            }
        }
        Self { a, b }
    }
    fn at(&self, host_s: f64) -> f64 {
        self.a + self.b * host_s
    }
}

/// A recorder shifts a later segment's publish times to continue the log's clock: the
/// vehicle's own times are those less the shift [ns].
fn publish_shift_ns(log: &Log) -> u64 {
    log.topic(Topic::Depth.name())
        .find_map(|r| {
            let ms = r.json.as_ref()?.get("time_boot_ms")?.as_u64()?;
            let own = ms.checked_mul(1_000_000)?;
            (r.publish_time != r.log_time && r.publish_time >= own).then(|| r.publish_time - own)
        })
        .unwrap_or(0)
}

/// Host times relative to the first message [s], subtracted in integers: epoch nanoseconds
/// (1.7e18) do not fit an f64 to the nanosecond.
#[derive(Clone, Copy)]
struct HostClock {
    ns_ref: u64,
}

impl HostClock {
    fn at(self, ns: u64) -> f64 {
        (ns as i128 - self.ns_ref as i128) as f64 * 1e-9
    }
}

/// The vehicle clock against the host's, from depth and attitude; an empty log refused.
fn vehicle_clock(log: &Log, host: HostClock) -> Result<Clock, LogError> {
    let mut pairs = Vec::new();
    for topic in [Topic::Depth, Topic::Attitude] {
        for r in log.topic(topic.name()) {
            if let Some(ms) = r
                .json
                .as_ref()
                .and_then(|j| j.get("time_boot_ms"))
                .and_then(|v| v.as_f64())
            {
                pairs.push((host.at(r.log_time), ms * 1e-3));
            }
        }
    }
    if pairs.is_empty() && log.records.is_empty() {
        return Err(LogError::Empty(if log.truncated {
            "the file is cut before its first message".into()
        } else {
            "no messages".into()
        }));
    }
    Ok(Clock::fit(&pairs))
}

/// A `/vbs/` record's own vehicle time [s]: its time_boot_ms; else its publish time where the
/// recorder set one from the vehicle (/vbs/actuators has SERVO_OUTPUT_RAW's time_usec,
/// /vbs/pump a NAMED_VALUE_FLOAT's time_boot_ms: a publish time apart from the log time).
fn stamped(r: &vbs_telemetry::Record, shift_ns: u64) -> Option<f64> {
    if !r.topic.starts_with("/vbs/") {
        return None;
    }
    match r
        .json
        .as_ref()
        .and_then(|j| j.get("time_boot_ms"))
        .and_then(|v| v.as_f64())
    {
        Some(ms) => Some(ms * 1e-3),
        None if (r.topic == Topic::Actuators.name() || r.topic == Topic::Pump.name())
            && r.publish_time != r.log_time =>
        {
            Some(r.publish_time.saturating_sub(shift_ns) as f64 * 1e-9)
        }
        None => None,
    }
}

/// Each record's vehicle time, by the record (its address in the log): in the vehicle's
/// stream order (telemetry and acks) and by the host clock (what the host itself did: the
/// commands it sent).
struct RecordTimes {
    by_stream: std::collections::HashMap<usize, f64>,
    by_host: std::collections::HashMap<usize, f64>,
}

/// A record's key in [`RecordTimes`].
fn key(r: &vbs_telemetry::Record) -> usize {
    r as *const vbs_telemetry::Record as usize
}

/// A message's vehicle time: its own (see [`stamped`]); else the host log time is that of the
/// timestamped vehicle message received just before it (telemetry leaves the vehicle in time
/// order; a host clock cannot do better: one read's messages share a host instant, and at a
/// virtual vehicle's --speed 10 reads are 0.1 s of vehicle time apart); failing one within a
/// second, the host log time put on the vehicle clock, kept between the vehicle times of the
/// timestamped messages around it in the file. Commands and events are the host's.
fn record_times(log: &Log, clock: &Clock, host: HostClock, shift_ns: u64) -> RecordTimes {
    let own: Vec<Option<f64>> = log.records.iter().map(|r| stamped(r, shift_ns)).collect();
    let mut before = vec![f64::NEG_INFINITY; own.len()];
    let mut after = vec![f64::INFINITY; own.len()];
    // The last timestamped message before each (its host and vehicle times).
    let mut last_before: Vec<Option<(u64, f64)>> = vec![None; own.len()];
    let mut last = f64::NEG_INFINITY;
    let mut last_stamped: Option<(u64, f64)> = None;
    for (k, t) in own.iter().enumerate() {
        before[k] = last;
        last_before[k] = last_stamped;
        if let Some(t) = t {
            last = last.max(*t);
            last_stamped = Some((log.records[k].log_time, *t));
        }
    }
    let mut next = f64::INFINITY;
    for (k, t) in own.iter().enumerate().rev() {
        after[k] = next;
        if let Some(t) = t {
            next = next.min(*t);
        }
    }
    let mut times = RecordTimes {
        by_stream: std::collections::HashMap::with_capacity(own.len()),
        by_host: std::collections::HashMap::with_capacity(own.len()),
    };
    for (k, r) in log.records.iter().enumerate() {
        let host_t = own[k].unwrap_or_else(|| {
            let t = clock.at(host.at(r.log_time));
            if before[k] <= after[k] {
                t.clamp(before[k], after[k])
            } else {
                t
            }
        });
        // Only what the vehicle sends without a time (the pump current, acks) follows the
        // stream; an echo without a vehicle time (a writer that left publish_time at the
        // log time) keeps the host's.
        let follows_stream = r.topic == Topic::Pump.name() || r.topic == Topic::Command.name();
        let stream_t = match (own[k], last_before[k]) {
            (Some(t), _) => t,
            // Sent after the stamped message before it, received within a second.
            (None, Some((lt, tv)))
                if follows_stream && r.log_time.saturating_sub(lt) < 1_000_000_000 =>
            {
                tv
            }
            _ => host_t,
        };
        times.by_stream.insert(key(r), stream_t);
        times.by_host.insert(key(r), host_t);
    }
    times
}

/// The series of `field` (times `vt`) on `topic`: refused where a sample is undecodable or
/// its time not finite, or the topic missing.
fn read_series(
    log: &Log,
    topic: Topic,
    name: &str,
    vt: &dyn Fn(&vbs_telemetry::Record) -> f64,
) -> Result<Series, LogError> {
    let mut s = Series::default();
    let mut any = false;
    for r in log.topic(topic.name()) {
        any = true;
        let t = vt(r);
        let Some(j) = &r.json else {
            return Err(LogError::NotFinite {
                topic: topic.name().into(),
                field: name.into(),
                t,
                value: "undecodable JSON".into(),
            });
        };
        if !t.is_finite() {
            return Err(LogError::NotFinite {
                topic: topic.name().into(),
                field: "time".into(),
                t,
                value: t.to_string(),
            });
        }
        s.t.push(t);
        s.v.push(field(topic.name(), j, name, t)?);
    }
    if !any {
        return Err(LogError::MissingTopic {
            topic: topic.name().into(),
        });
    }
    Ok(s)
}

/// Read the fit's data from a log, with the params giving the topology, supply voltage and
/// valve range (for logs whose inputs come from commands).
pub fn extract(log: &Log, params: &Params) -> Result<LogData, LogError> {
    let (segment, notes) = longest_segment(log);
    let log = segment.as_ref().unwrap_or(log);
    let shift_ns = publish_shift_ns(log);
    let host = HostClock {
        ns_ref: log.records.iter().map(|r| r.log_time).min().unwrap_or(0),
    };
    let clock = vehicle_clock(log, host)?;
    let times = record_times(log, &clock, host, shift_ns);
    let vt = |r: &vbs_telemetry::Record| -> f64 {
        times
            .by_stream
            .get(&key(r))
            .copied()
            .unwrap_or_else(|| clock.at(host.at(r.log_time)))
    };
    let vt_host = |r: &vbs_telemetry::Record| -> f64 {
        times
            .by_host
            .get(&key(r))
            .copied()
            .unwrap_or_else(|| clock.at(host.at(r.log_time)))
    };
    let mut depth = read_series(log, Topic::Depth, "depth_m", &vt)?;
    let mut pitch = read_series(log, Topic::Attitude, "pitch_rad", &vt)?;
    let mut current = read_series(log, Topic::Pump, "current_a", &vt)?;
    let t0 = depth
        .t
        .first()
        .copied()
        .ok_or_else(|| LogError::Empty("no /vbs/depth sample".into()))?;
    for (name, s) in [
        ("/vbs/depth", &mut depth),
        ("/vbs/attitude", &mut pitch),
        ("/vbs/pump", &mut current),
    ] {
        for t in &mut s.t {
            *t -= t0;
        }
        check_times(name, &s.t)?;
    }
    let inputs_from_actuators = actuator_inputs(log, params, &vt, t0)?;
    let (inputs, input_source) = match inputs_from_actuators {
        Some(i) => (i, "/vbs/actuators"),
        None => (command_inputs(log, params, &vt_host, t0)?, "/vbs/command"),
    };
    let t_end = depth
        .t
        .last()
        .copied()
        .unwrap_or(0.0)
        .min(pitch.t.last().copied().unwrap_or(0.0));
    Ok(LogData {
        depth,
        pitch,
        current,
        inputs,
        t_end,
        truncated: log.truncated,
        input_source,
        notes,
    })
}

/// A log whose vehicle rebooted (its `time_boot_ms` on `/vbs/depth` or `/vbs/attitude` going
/// back by more than [`vbs_telemetry::REBOOT_BACK_S`]) holds several runs: the longest (most
/// depth samples) is kept, with a note naming what was dropped. None: one segment, the log as
/// it is.
fn longest_segment(log: &Log) -> (Option<Log>, Vec<String>) {
    // Where each segment starts (an index into the records, in file order: the order they
    // came in, which one read's messages sharing a host instant cannot give), and each one's
    // vehicle time span.
    let mut starts: Vec<usize> = vec![0];
    let mut spans: Vec<(f64, f64)> = vec![(f64::INFINITY, f64::NEG_INFINITY)];
    let mut latest: Option<f64> = None;
    for (k, r) in log.records.iter().enumerate() {
        if r.topic != Topic::Depth.name() && r.topic != Topic::Attitude.name() {
            continue;
        }
        let Some(v) = r
            .json
            .as_ref()
            .and_then(|j| j.get("time_boot_ms"))
            .and_then(|v| v.as_f64())
            .map(|ms| ms * 1e-3)
        else {
            continue;
        };
        if latest.is_some_and(|l| v < l - vbs_telemetry::REBOOT_BACK_S) {
            starts.push(k);
            spans.push((f64::INFINITY, f64::NEG_INFINITY));
            latest = None;
        }
        latest = Some(latest.map_or(v, |l| l.max(v)));
        if let Some(s) = spans.last_mut() {
            *s = (s.0.min(v), s.1.max(v));
        }
    }
    if starts.len() < 2 {
        return (None, Vec::new());
    }
    let window = |k: usize| starts[k]..starts.get(k + 1).copied().unwrap_or(log.records.len());
    let depth_count = |k: usize| {
        log.records[window(k)]
            .iter()
            .filter(|r| r.topic == Topic::Depth.name())
            .count()
    };
    let best = (0..starts.len())
        .max_by_key(|k| (depth_count(*k), std::cmp::Reverse(*k)))
        .unwrap_or(0);
    let describe = |k: usize| {
        let (a, b) = spans[k];
        format!(
            "segment {k}: vehicle time {a:.1}-{b:.1} s, {} depth samples",
            depth_count(k)
        )
    };
    let dropped: Vec<String> = (0..starts.len())
        .filter(|k| *k != best)
        .map(describe)
        .collect();
    let note = format!(
        "the vehicle rebooted during the log ({} time(s): its time went back): fitted the longest run, {}; dropped {}",
        starts.len() - 1,
        describe(best),
        dropped.join("; ")
    );
    (
        Some(Log {
            records: log.records[window(best)].to_vec(),
            metadata: log.metadata.clone(),
            truncated: log.truncated && best + 1 == starts.len(),
            damage: log.damage.clone(),
        }),
        vec![note],
    )
}

fn check_times(topic: &str, t: &[f64]) -> Result<(), LogError> {
    for w in t.windows(2) {
        if w[1] < w[0] {
            return Err(LogError::TimeBackwards {
                topic: topic.into(),
                t: w[1],
                previous: w[0],
            });
        }
        if w[1] - w[0] > MAX_GAP {
            return Err(LogError::Gap {
                topic: topic.into(),
                from: w[0],
                gap: w[1] - w[0],
            });
        }
    }
    Ok(())
}

fn collapse(changes: Vec<(f64, Inputs)>) -> Vec<(f64, Inputs)> {
    // Of several messages at one instant the last holds; then drop repeats.
    let mut merged: Vec<(f64, Inputs)> = Vec::with_capacity(changes.len());
    for c in changes {
        match merged.last_mut() {
            Some(last) if last.0 == c.0 => *last = c,
            _ => merged.push(c),
        }
    }
    let mut changes = merged;
    changes.dedup_by(|b, a| a.1 == b.1);
    // The first inputs seen hold from the start of the log.
    if let Some(first) = changes.first_mut() {
        first.0 = 0.0;
    }
    changes
}

fn actuator_inputs(
    log: &Log,
    params: &Params,
    vt: &dyn Fn(&vbs_telemetry::Record) -> f64,
    t0: f64,
) -> Result<Option<Vec<(f64, Inputs)>>, LogError> {
    let topic = Topic::Actuators.name();
    let link = Link::from_params(params);
    // Acknowledged commands: an input change first seen in a sampled echo (ArduSub streams
    // SERVO_OUTPUT_RAW at a few Hz) happened at the latest ack since the previous echo, if
    // that ack is earlier than the echo (an ack is placed at the vehicle time of the message
    // received before it: within one telemetry period before the change); an echo sent at
    // the change itself (as the virtual prototype sends one) keeps its own, exact, time.
    let acks: Vec<f64> = log
        .topic(Topic::Command.name())
        .filter(|r| {
            r.json
                .as_ref()
                .and_then(|j| j.get("acked"))
                .and_then(|v| v.as_bool())
                == Some(true)
        })
        .map(|r| vt(r) - t0)
        .collect();
    let mut changes: Vec<(f64, Inputs)> = Vec::new();
    let mut last_t = f64::NEG_INFINITY;
    let mut current = Inputs::default();
    for r in log.topic(topic) {
        let t = vt(r) - t0;
        let Some(j) = &r.json else { continue };
        if t < last_t {
            return Err(LogError::TimeBackwards {
                topic: topic.into(),
                t,
                previous: last_t,
            });
        }
        last_t = t;
        let get = |n: &str| field(topic, j, n, t);
        let echo = Actuators {
            voltage_fore_v: get("voltage_fore_v")?,
            voltage_aft_v: get("voltage_aft_v")?,
            vent_ratio_fore: get("vent_ratio_fore")?,
            vent_ratio_aft: get("vent_ratio_aft")?,
            ..Actuators::default()
        };
        let u = link.inputs_of_echo(&echo, &current);
        if u.voltage.iter().any(|v| *v < 0.0)
            || u.vent_ratio.iter().any(|k| !(0.0..1.0).contains(k))
        {
            return Err(LogError::NotFinite {
                topic: topic.into(),
                field: "voltage or vent_ratio".into(),
                t,
                value: format!("{u:?}"),
            });
        }
        let previous_echo = changes.last().map_or(f64::NEG_INFINITY, |c| c.0);
        let when = if changes.last().is_some_and(|c| c.1 != u) {
            acks.iter()
                .copied()
                .filter(|a| *a > previous_echo && *a < t)
                .fold(t, |_, a| a)
        } else {
            t
        };
        current = u;
        changes.push((when.max(0.0), u));
    }
    Ok(if changes.is_empty() {
        None
    } else {
        Some(collapse(changes))
    })
}

fn command_inputs(
    log: &Log,
    params: &Params,
    vt: &dyn Fn(&vbs_telemetry::Record) -> f64,
    t0: f64,
) -> Result<Vec<(f64, Inputs)>, LogError> {
    let topic = Topic::Command.name();
    let link = Link::from_params(params);
    let mut f = Fractions::default();
    let mut changes = vec![(0.0, link.inputs(&f))];
    let mut any = false;
    for r in log.topic(topic) {
        any = true;
        let Some(j) = &r.json else { continue };
        if j.get("acked").and_then(|v| v.as_bool()) != Some(true) {
            continue;
        }
        let t = (vt(r) - t0).max(0.0);
        let servo = field(topic, j, "output", t)? as u32;
        if !link.set_servo(&mut f, servo, field(topic, j, "pwm_us", t)?) {
            continue;
        }
        let u = link.inputs(&f);
        changes.push((t, u));
    }
    if !any {
        return Err(LogError::MissingTopic {
            topic: "/vbs/actuators".into(),
        });
    }
    Ok(collapse(changes))
}

/// A robust estimate of a signal's white-noise standard deviation from its second
/// differences `d` (insensitive to slopes and curvature; a step spoils only two of them):
/// the median of |d| over 0.6745 √6 gives a first scale; then the mean square of the `d`
/// within 4.5 of those scales, over 6, twice — a median alone is off for a quantised signal
/// (a current sent in steps of 10 mA comes out 40 % low).
pub fn noise_sigma(s: &Series) -> f64 {
    if s.len() < 5 {
        return 0.0;
    }
    let d: Vec<f64> = s.v.windows(3).map(|w| w[2] - 2.0 * w[1] + w[0]).collect();
    let mut a: Vec<f64> = d.iter().map(|x| x.abs()).collect();
    a.sort_by(f64::total_cmp);
    let mut sigma = a[a.len() / 2] / (0.674_489_750_196_081_7 * 6f64.sqrt());
    if sigma == 0.0 {
        // Over half the differences are exactly zero (a quantised, mostly constant signal):
        // start from the smallest step seen.
        sigma = a.iter().copied().find(|x| *x > 0.0).unwrap_or(0.0) / 6f64.sqrt();
    }
    for _ in 0..2 {
        let limit = 4.5 * 6f64.sqrt() * sigma;
        let kept: Vec<f64> = d.iter().copied().filter(|x| x.abs() <= limit).collect();
        if kept.is_empty() {
            break;
        }
        sigma = (kept.iter().map(|x| x * x).sum::<f64>() / kept.len() as f64 / 6.0).sqrt();
    }
    sigma
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_estimate_sees_white_noise_not_the_slope() {
        let mut rng = 1u64;
        let mut gauss = move || {
            // Box–Muller on a xorshift.
            let mut u = || {
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                (rng >> 11) as f64 / (1u64 << 53) as f64
            };
            let (a, b) = (u().max(1e-300), u());
            (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
        };
        let t: Vec<f64> = (0..4000).map(|k| k as f64 * 0.05).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|t| 3.0 + 0.2 * t + 0.5 * (0.1 * t).sin() + 0.01 * gauss())
            .collect();
        let s = noise_sigma(&Series { t, v });
        assert!((s - 0.01).abs() < 0.001, "{s}");
    }

    #[test]
    fn noise_estimate_holds_for_a_quantised_signal() {
        // 10 mA of noise sent in steps of 10 mA (BATTERY_STATUS' cA), on a mostly-zero current
        // with a few pump runs: the estimate is the noise and the quantisation together,
        // sqrt(0.01² + 0.01²/12) = 0.0104 A.
        let mut rng = 7u64;
        let mut gauss = move || {
            let mut u = || {
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                ((rng >> 11) as f64 + 0.5) / (1u64 << 53) as f64
            };
            let (a, b) = (u(), u());
            (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
        };
        let t: Vec<f64> = (0..6000).map(|k| k as f64 * 0.1).collect();
        let v: Vec<f64> = t
            .iter()
            .map(|t| {
                let i = if (t % 60.0) < 5.0 {
                    0.8 + 0.05 * (t % 60.0)
                } else {
                    0.0
                };
                ((i + 0.01 * gauss()) * 100.0).round() / 100.0
            })
            .collect();
        let s = noise_sigma(&Series { t, v });
        assert!((s - 0.0104).abs() < 0.0008, "{s}");
    }

    #[test]
    fn gaps_and_backwards_time_are_refused() {
        assert!(matches!(
            check_times("x", &[0.0, 0.5, 2.0]),
            Err(LogError::Gap { .. })
        ));
        assert!(matches!(
            check_times("x", &[0.0, 0.5, 0.4]),
            Err(LogError::TimeBackwards { .. })
        ));
        assert!(check_times("x", &[0.0, 0.5, 1.4]).is_ok());
    }
}
