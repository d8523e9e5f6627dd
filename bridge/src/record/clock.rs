//! The vehicle's clock as the recorder knows it, and the log's one clock built on it.
//!
//! The vehicle stamps its messages with its time since boot (`time_boot_ms`, SERVO_OUTPUT_RAW's
//! `time_usec`). The recorder keeps the latest such time and the host instant it arrived, and
//! runs it on at the vehicle's speed between messages. Every record's publish_time is on the
//! **log's clock**: the vehicle's time, continued across reboots. A vehicle time that goes back
//! by more than [`REBOOT_BACK_S`] is a reboot: a new *segment* starts, whose times are shifted
//! (by [`Reboot::offset_ns`]) to continue from the latest time of the one before, so that the
//! log's clock never runs back; the messages keep the vehicle's own times in their fields.
//!
//! A message's publish time: its own time (on the log's clock); a BATTERY_STATUS (which has
//! none) the latest vehicle time received before it, when that came within
//! [`FOLLOWS_WITHIN_S`] (as the fit places it); what the host does (commands, events) the
//! vehicle's time at that host instant.

pub use vbs_telemetry::REBOOT_BACK_S;

/// How long after a timestamped message a message without a time is still taken to be sent
/// with it [s of host time] (the fit's rule, fit/src/log.rs).
pub const FOLLOWS_WITHIN_S: f64 = 1.0;

/// A reboot of the vehicle, seen as its time going back.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reboot {
    /// The latest vehicle time of the segment before [s of vehicle time since its boot].
    pub from_s: f64,
    /// The vehicle time that went back [s since the new boot].
    pub to_s: f64,
    /// The new segment's shift: its publish times are its vehicle times plus this [ns].
    pub offset_ns: u64,
    /// The new segment's number (the recording's first is 0).
    pub segment: u32,
}

/// The vehicle's clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleClock {
    speed: f64,
    /// The latest timestamped message: host time [s] and time on the log's clock [ns].
    last: Option<(f64, u64)>,
    /// The first and the latest recorded time on the log's clock [ns].
    first: Option<u64>,
    latest: u64,
    /// This segment's shift [ns], and the vehicle's own latest time in it [ns].
    offset_ns: u64,
    latest_raw: Option<u64>,
    segment: u32,
}

impl VehicleClock {
    /// A clock not yet set, running `speed` times the host's.
    pub fn new(speed: f64) -> Self {
        Self {
            speed,
            last: None,
            first: None,
            latest: 0,
            offset_ns: 0,
            latest_raw: None,
            segment: 0,
        }
    }

    /// A timestamped message of vehicle time `raw_ns` (since its boot) arrived at host time
    /// `host_s` (`recorded`: it is decoded into the log, so it counts for the span). Returns
    /// its time on the log's clock [ns], and the reboot it reveals, if its time went back by
    /// more than [`REBOOT_BACK_S`]. A time a little behind the latest (telemetry of another
    /// stream sampled a moment earlier) leaves the clock at the latest.
    pub fn observe(&mut self, host_s: f64, raw_ns: u64, recorded: bool) -> (u64, Option<Reboot>) {
        let mut reboot = None;
        if let Some(prev) = self.latest_raw
            && (raw_ns as f64) < prev as f64 - REBOOT_BACK_S * 1e9
        {
            let continued = prev + self.offset_ns;
            self.offset_ns = continued - raw_ns;
            self.segment += 1;
            self.latest_raw = None;
            reboot = Some(Reboot {
                from_s: prev as f64 / 1e9,
                to_s: raw_ns as f64 / 1e9,
                offset_ns: self.offset_ns,
                segment: self.segment,
            });
        }
        let v = raw_ns + self.offset_ns;
        if self.latest_raw.is_none_or(|p| raw_ns >= p) {
            self.latest_raw = Some(raw_ns);
            self.last = Some((host_s, v));
        }
        if recorded {
            self.first.get_or_insert(v);
            self.latest = self.latest.max(v);
        }
        (v, reboot)
    }

    /// A message's own vehicle time `raw_ns` on the log's clock [ns] (this segment's).
    pub fn continued(&self, raw_ns: u64) -> u64 {
        raw_ns + self.offset_ns
    }

    /// The segment now (0 until the first reboot).
    pub fn segment(&self) -> u32 {
        self.segment
    }

    /// The log-clock times of the first and the latest recorded timestamped message [s].
    pub fn span(&self) -> Option<(f64, f64)> {
        self.first
            .map(|f| (f as f64 / 1e9, self.latest.max(f) as f64 / 1e9))
    }

    /// The time on the log's clock at host time `host_s` [s], if the clock is set.
    pub fn at(&self, host_s: f64) -> Option<f64> {
        self.last
            .map(|(h, v)| v as f64 / 1e9 + (host_s - h).max(0.0) * self.speed)
    }

    /// The latest timestamped message: its host time and time on the log's clock [s].
    pub fn last(&self) -> Option<(f64, f64)> {
        self.last.map(|(h, v)| (h, v as f64 / 1e9))
    }

    /// The time on the log's clock at host time `host_s`, run on past the latest timestamped
    /// message by at most `max_s` of vehicle time.
    pub fn run_on(&self, host_s: f64, max_s: f64) -> Option<f64> {
        self.last
            .map(|(h, v)| v as f64 / 1e9 + ((host_s - h).max(0.0) * self.speed).min(max_s))
    }

    /// The publish time of a message without a time arriving at `host_s` [ns]: the latest
    /// vehicle time received before it when that came within [`FOLLOWS_WITHIN_S`], else the
    /// clock's; None before the first timestamped message (nothing says when it was sent).
    pub fn untimed(&self, host_s: f64) -> Option<u64> {
        let (h, v) = self.last?;
        if host_s - h < FOLLOWS_WITHIN_S {
            Some(v)
        } else {
            self.at(host_s).map(ns)
        }
    }

    /// SERVO_OUTPUT_RAW's `time_usec` (32 bits: it wraps every 71.6 min) as the vehicle's time
    /// since its boot [ns], the wrap chosen nearest the vehicle's latest time.
    pub fn unwrap_usec(&self, usec: u64) -> u64 {
        const WRAP_NS: u64 = 4_294_967_296_000;
        let t = usec * 1000;
        match self.latest_raw {
            Some(now) if now > t => {
                t + ((now - t) as f64 / WRAP_NS as f64).round() as u64 * WRAP_NS
            }
            _ => t,
        }
    }
}

/// Vehicle time [s] as a publish_time [ns].
pub fn ns(vehicle_s: f64) -> u64 {
    (vehicle_s.max(0.0) * 1e9).round() as u64
}

/// The log's topics, each kept in time order: the publish time last written on each.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TopicClocks {
    last: [u64; vbs_telemetry::Topic::EVERY.len()],
}

impl TopicClocks {
    fn slot(topic: vbs_telemetry::Topic) -> usize {
        vbs_telemetry::Topic::EVERY
            .iter()
            .position(|t| *t == topic)
            .unwrap_or(0)
    }

    /// The publish time of something the host did (a command, an event) estimated at `pt`
    /// [ns]: never before the topic's last (an estimate of the vehicle's time may run ahead of
    /// the next message's own).
    pub fn host(&mut self, topic: vbs_telemetry::Topic, pt: u64) -> u64 {
        let s = &mut self.last[Self::slot(topic)];
        *s = (*s).max(pt);
        *s
    }

    /// A vehicle message of time `pt` [ns] on `topic`: Some(pt) if it is in order (at or after
    /// the topic's last), None if it is older (a stale or reordered copy: recorded raw only).
    pub fn vehicle(&mut self, topic: vbs_telemetry::Topic, pt: u64) -> Option<u64> {
        let s = &mut self.last[Self::slot(topic)];
        if pt < *s {
            return None;
        }
        *s = pt;
        Some(pt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vbs_telemetry::Topic;

    const S: u64 = 1_000_000_000;

    #[test]
    fn runs_on_at_the_vehicle_speed_and_places_untimed_messages_as_the_fit_does() {
        let mut c = VehicleClock::new(10.0);
        assert_eq!(c.at(1.0), None);
        assert_eq!(c.untimed(1.0), None, "nothing says when it was sent");
        assert_eq!(c.observe(2.0, 30 * S, true), (30 * S, None));
        assert_eq!(c.at(2.5), Some(35.0));
        assert_eq!(c.at(1.0), Some(30.0), "never before the last message");
        assert_eq!(
            c.untimed(2.9),
            Some(30 * S),
            "sent with the message before it"
        );
        assert_eq!(
            c.untimed(3.5),
            Some(45 * S),
            "too long after: the clock's time"
        );
        // Another stream's message sampled a moment earlier: the clock stays at the latest.
        assert_eq!(
            c.observe(2.1, 30 * S - 5_000_000, true),
            (30 * S - 5_000_000, None)
        );
        assert_eq!(
            c.untimed(2.1),
            Some(30 * S),
            "the latest time received, not the last"
        );
        assert_eq!(c.span(), Some((30.0, 30.0)));
        // time_usec wrapped once: 100 s after the wrap at 4294.97 s.
        let mut w = VehicleClock::new(1.0);
        w.observe(0.0, 4_394_967_296_000, false);
        assert_eq!(w.span(), None, "only what is recorded counts");
        assert_eq!(w.unwrap_usec(100_000_000), 4_394_967_296_000);
        assert_eq!(ns(1.5), 1_500_000_000);
    }

    #[test]
    fn a_time_going_back_is_a_reboot_and_the_log_s_clock_runs_on_from_the_segment_before() {
        let mut c = VehicleClock::new(1.0);
        c.observe(0.0, 100 * S, true);
        c.observe(1.0, 101 * S, true);
        // Back by less than the threshold: not a reboot, and the clock does not go back.
        let (v, r) = c.observe(1.1, 101 * S - S / 2, true);
        assert_eq!((v, r), (101 * S - S / 2, None));
        assert_eq!(c.last(), Some((1.0, 101.0)));
        // The vehicle booted again: its time is 0.2 s.
        let (v, r) = c.observe(5.0, S / 5, true);
        let r = r.expect("a reboot");
        assert_eq!(r.segment, 1);
        assert_eq!((r.from_s, r.to_s), (101.0, 0.2));
        assert_eq!(
            v,
            101 * S,
            "the new segment starts where the last one ended"
        );
        assert_eq!(c.continued(S), 101 * S + 4 * S / 5);
        let (v, r) = c.observe(6.0, 2 * S, true);
        assert_eq!((v, r), (101 * S + 9 * S / 5, None));
        assert_eq!(c.segment(), 1);
        assert_eq!(c.span(), Some((100.0, 102.8)));
    }

    #[test]
    fn topics_stay_in_order_host_estimates_are_held_back_vehicle_copies_refused() {
        let mut k = TopicClocks::default();
        assert_eq!(k.host(Topic::Event, 5), 5);
        assert_eq!(k.host(Topic::Event, 3), 5, "an estimate never runs back");
        assert_eq!(k.vehicle(Topic::Depth, 10), Some(10));
        assert_eq!(
            k.vehicle(Topic::Depth, 10),
            Some(10),
            "equal times are in order"
        );
        assert_eq!(k.vehicle(Topic::Depth, 9), None);
        assert_eq!(k.vehicle(Topic::Attitude, 9), Some(9), "each topic its own");
    }
}
