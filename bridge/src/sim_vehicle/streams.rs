//! The virtual vehicle's telemetry schedule, as ArduSub keeps it: every message at an
//! interval of its own, ArduSub's defaults (its `SRn_*` stream rates: ATTITUDE 10 Hz,
//! SCALED_PRESSURE2, SERVO_OUTPUT_RAW and SYS_STATUS 2 Hz, BATTERY_STATUS 3 Hz shared by the
//! battery monitors in turn) until a ground station asks otherwise with
//! MAV_CMD_SET_MESSAGE_INTERVAL (per message) or REQUEST_DATA_STREAM (per stream). Messages
//! go out at whole multiples of their interval since boot, so messages of one interval leave
//! together, as in ArduPilot's buckets, stamped ones (ATTITUDE, SCALED_PRESSURE2,
//! SERVO_OUTPUT_RAW) before BATTERY_STATUS: a reader places a BATTERY_STATUS, which has no
//! time, at the stamped message it follows.
// REQUEST_DATA_STREAM is MAVLink's old way (deprecated) and ArduSub still obeys it.
#![allow(deprecated)]

use mavlink::dialects::ardupilotmega::MavDataStream;

/// A message the vehicle sends on its own, in the order of one instant's burst.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    /// HEARTBEAT (1 Hz, always).
    Heartbeat,
    /// ATTITUDE.
    Attitude,
    /// SCALED_PRESSURE2.
    Pressure,
    /// SERVO_OUTPUT_RAW.
    Servo,
    /// BATTERY_STATUS of the next battery monitor in turn (and the per-pump
    /// NAMED_VALUE_FLOATs with a pump per tank, with the pump's monitor).
    Battery,
    /// SYS_STATUS.
    SysStatus,
}

/// Every stream, in the order of a burst.
pub const STREAMS: [Stream; 6] = [
    Stream::Heartbeat,
    Stream::Attitude,
    Stream::Pressure,
    Stream::Servo,
    Stream::Battery,
    Stream::SysStatus,
];

impl Stream {
    /// The MAVLink message id.
    pub fn id(self) -> u32 {
        match self {
            Stream::Heartbeat => 0,
            Stream::Attitude => 30,
            Stream::Pressure => 137,
            Stream::Servo => 36,
            Stream::Battery => 147,
            Stream::SysStatus => 1,
        }
    }

    /// Of a message id.
    pub fn of_id(id: u32) -> Option<Self> {
        STREAMS.into_iter().find(|s| s.id() == id)
    }

    /// ArduSub's default rate [Hz] (its `SRn_*` defaults for the stream it is in).
    pub fn default_hz(self) -> f64 {
        match self {
            Stream::Heartbeat => 1.0,
            Stream::Attitude => 10.0, // SR_EXTRA1
            Stream::Pressure => 2.0,  // SR_RAW_SENS
            Stream::Servo => 2.0,     // SR_RC_CHAN
            Stream::Battery => 3.0,   // SR_EXTRA3
            Stream::SysStatus => 2.0, // SR_EXT_STAT
        }
    }

    /// The ArduPilot stream it is in (None: the heartbeat, in none).
    pub fn data_stream(self) -> Option<MavDataStream> {
        Some(match self {
            Stream::Heartbeat => return None,
            Stream::Attitude => MavDataStream::MAV_DATA_STREAM_EXTRA1,
            Stream::Pressure => MavDataStream::MAV_DATA_STREAM_RAW_SENSORS,
            Stream::Servo => MavDataStream::MAV_DATA_STREAM_RC_CHANNELS,
            Stream::Battery => MavDataStream::MAV_DATA_STREAM_EXTRA3,
            Stream::SysStatus => MavDataStream::MAV_DATA_STREAM_EXTENDED_STATUS,
        })
    }
}

/// The shortest interval the vehicle keeps [s of vehicle time]: ArduSub refuses faster
/// rates than its scheduler's 400 Hz loop.
pub const MIN_INTERVAL_S: f64 = 0.0025;

/// Why a rate is refused.
#[derive(Debug, Clone, PartialEq)]
pub enum Refusal {
    /// Not a message this vehicle sends.
    Unknown,
    /// Faster than the vehicle's loop (with ArduSub's STATUSTEXT).
    TooFast(String),
    /// A negative interval other than −1, or a response target asked for.
    Bad,
}

/// The schedule.
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    /// Each stream's interval [s] (None: not sent).
    interval: [Option<f64>; 6],
    /// The multiple of the interval each is next due at.
    k: [u64; 6],
}

impl Default for Schedule {
    fn default() -> Self {
        let mut s = Self {
            interval: [None; 6],
            k: [0; 6],
        };
        for st in STREAMS {
            s.set(0.0, st, Some(1.0 / st.default_hz()));
        }
        // The first of each at boot.
        s.k = [0; 6];
        s
    }
}

fn index(s: Stream) -> usize {
    STREAMS.iter().position(|x| *x == s).unwrap_or(0)
}

impl Schedule {
    /// The interval of `s` [s] (None: off).
    pub fn interval(&self, s: Stream) -> Option<f64> {
        self.interval[index(s)]
    }

    /// Set the interval of `s` at vehicle time `t` (None: stop it): its next message at the
    /// next multiple of the interval after `t`.
    pub fn set(&mut self, t: f64, s: Stream, interval: Option<f64>) {
        let i = index(s);
        self.interval[i] = interval;
        if let Some(dt) = interval {
            // Whole milliseconds, as ArduPilot keeps them (1e-9: 0.05 s is 50 ms).
            let dt = (dt * 1000.0 + 1e-9).floor().max(1.0) / 1000.0;
            self.interval[i] = Some(dt);
            self.k[i] = (t / dt).floor() as u64 + 1;
        }
    }

    /// MAV_CMD_SET_MESSAGE_INTERVAL at `t`: message `id`, `interval_us` (0: the default, −1:
    /// stop), `response_target` (param3, which ArduSub refuses unless 0).
    pub fn set_message_interval(
        &mut self,
        t: f64,
        id: u32,
        interval_us: f32,
        response_target: f32,
    ) -> Result<(), Refusal> {
        let s = Stream::of_id(id)
            .filter(|s| *s != Stream::Heartbeat)
            .ok_or(Refusal::Unknown)?;
        if response_target != 0.0 {
            return Err(Refusal::Bad);
        }
        let interval = match interval_us {
            0.0 => Some(1.0 / s.default_hz()),
            -1.0 => None,
            x if x < 0.0 || !x.is_finite() => return Err(Refusal::Bad),
            x => Some(f64::from(x) * 1e-6),
        };
        if interval.is_some_and(|dt| dt < MIN_INTERVAL_S) {
            return Err(Refusal::TooFast(format!(
                "Requested rate for message ID {id} too fast. Increase SCHED_LOOP_RATE"
            )));
        }
        self.set(t, s, interval);
        Ok(())
    }

    /// The interval of message `id` as MESSAGE_INTERVAL reports it [µs]: −1 not sent, 0 not
    /// a message of this vehicle.
    pub fn message_interval_us(&self, id: u32) -> i32 {
        match Stream::of_id(id) {
            None => 0,
            Some(s) => self.interval(s).map_or(-1, |dt| (dt * 1e6).round() as i32),
        }
    }

    /// REQUEST_DATA_STREAM at `t`: every message of `stream` (or of all) at `hz` (0, or
    /// `start` false: stop them).
    pub fn request_data_stream(&mut self, t: f64, stream: MavDataStream, hz: u16, start: bool) {
        for s in STREAMS {
            let Some(ds) = s.data_stream() else { continue };
            if stream == MavDataStream::MAV_DATA_STREAM_ALL || ds == stream {
                let interval = (start && hz > 0).then(|| 1.0 / f64::from(hz));
                self.set(t, s, interval);
            }
        }
    }

    /// The next message due: its stream and vehicle time (the earliest; of one instant, the
    /// first in burst order).
    pub fn next(&self) -> Option<(Stream, f64)> {
        let mut best: Option<(Stream, f64)> = None;
        for (i, s) in STREAMS.iter().enumerate() {
            if let Some(dt) = self.interval[i] {
                let at = self.k[i] as f64 * dt;
                if best.is_none_or(|(_, b)| at < b) {
                    best = Some((*s, at));
                }
            }
        }
        best
    }

    /// `s` was sent: its next at the following multiple.
    pub fn sent(&mut self, s: Stream) {
        self.k[index(s)] += 1;
    }

    /// The host stalled: streams due more than `max_lag` before `t` skip to `t` (better a
    /// gap than a burst).
    pub fn skip_lagging(&mut self, t: f64, max_lag: f64) {
        for i in 0..STREAMS.len() {
            if let Some(dt) = self.interval[i]
                && t - self.k[i] as f64 * dt > max_lag
            {
                self.k[i] = (t / dt).ceil() as u64;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(s: &mut Schedule, until: f64) -> [u32; 6] {
        let mut n = [0; 6];
        while let Some((st, at)) = s.next() {
            if at >= until {
                break;
            }
            n[index(st)] += 1;
            s.sent(st);
        }
        n
    }

    #[test]
    fn ardusub_s_defaults_until_asked_then_per_message_or_per_stream() {
        let mut s = Schedule::default();
        // 10 s: heartbeat 1, attitude 10, pressure 2, servo 2, battery 3, sys_status 2 Hz.
        // (3 Hz is every 333 ms, whole milliseconds as ArduPilot keeps them: 31 in [0, 10).)
        assert_eq!(count(&mut s, 10.0 - 1e-9), [10, 100, 20, 20, 31, 20]);
        let mut s = Schedule::default();
        s.set_message_interval(0.0, 30, 50_000.0, 0.0).unwrap();
        s.set_message_interval(0.0, 147, 50_000.0, 0.0).unwrap();
        s.set_message_interval(0.0, 1, -1.0, 0.0).unwrap();
        assert_eq!(s.message_interval_us(30), 50_000);
        assert_eq!(s.message_interval_us(1), -1);
        assert_eq!(s.message_interval_us(999), 0);
        // From the next multiple after the request: 0.05 s, ..., 9.95 s.
        assert_eq!(count(&mut s, 10.0 - 1e-9), [10, 199, 20, 20, 199, 0]);
        // Equal intervals leave together, stamped first: attitude then battery at each instant.
        let mut s = Schedule::default();
        s.set_message_interval(0.0, 30, 50_000.0, 0.0).unwrap();
        s.set_message_interval(0.0, 147, 50_000.0, 0.0).unwrap();
        s.set(0.0, Stream::Pressure, None);
        s.set(0.0, Stream::Servo, None);
        s.set(0.0, Stream::SysStatus, None);
        s.set(0.0, Stream::Heartbeat, None);
        for k in 0..10 {
            let (a, ta) = s.next().unwrap();
            s.sent(a);
            let (b, tb) = s.next().unwrap();
            s.sent(b);
            assert_eq!(
                (a, b, ta, tb),
                (Stream::Attitude, Stream::Battery, ta, ta),
                "{k}"
            );
            assert!((ta - 0.05 * f64::from(k + 1)).abs() < 1e-12, "{ta}");
        }
        // Refusals as ArduSub's.
        let mut s = Schedule::default();
        assert_eq!(
            s.set_message_interval(0.0, 74, 1e5, 0.0),
            Err(Refusal::Unknown)
        );
        assert!(
            matches!(s.set_message_interval(0.0, 30, 1000.0, 0.0), Err(Refusal::TooFast(t)) if t.contains("too fast"))
        );
        assert_eq!(
            s.set_message_interval(0.0, 30, -5.0, 0.0),
            Err(Refusal::Bad)
        );
        assert_eq!(s.set_message_interval(0.0, 30, 1e5, 1.0), Err(Refusal::Bad));
        // REQUEST_DATA_STREAM: the whole stream.
        s.request_data_stream(0.0, MavDataStream::MAV_DATA_STREAM_RAW_SENSORS, 10, true);
        assert_eq!(s.interval(Stream::Pressure), Some(0.1));
        s.request_data_stream(0.0, MavDataStream::MAV_DATA_STREAM_ALL, 0, true);
        assert_eq!(s.interval(Stream::Attitude), None);
        assert_eq!(
            s.interval(Stream::Heartbeat),
            Some(1.0),
            "the heartbeat is in no stream"
        );
    }
}
