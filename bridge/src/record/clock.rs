//! The vehicle's clock as the recorder knows it: the vehicle time of the last timestamped
//! message (its `time_boot_ms`, or SERVO_OUTPUT_RAW's `time_usec`) and the host time it
//! arrived, run on at the vehicle's speed between them. Every record's publish_time is on
//! this one clock: a message's own time where it has one; a BATTERY_STATUS (which has none)
//! the time of the timestamped message received just before it, as the fit places it; what
//! the host does (commands, events) the vehicle time at that host instant.

/// How long after a timestamped message a message without a time is still taken to be sent
/// with it [s of host time] (the fit's rule, fit/src/log.rs).
pub const FOLLOWS_WITHIN_S: f64 = 1.0;

/// The vehicle's clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleClock {
    speed: f64,
    last: Option<(f64, f64)>,
    first: Option<f64>,
    latest: f64,
}

impl VehicleClock {
    /// A clock not yet set, running `speed` times the host's.
    pub fn new(speed: f64) -> Self {
        Self {
            speed,
            last: None,
            first: None,
            latest: f64::NEG_INFINITY,
        }
    }

    /// A timestamped message of vehicle time `vehicle_s` arrived at host time `host_s`
    /// (`recorded`: it is decoded into the log, so it counts for the span).
    pub fn observe(&mut self, host_s: f64, vehicle_s: f64, recorded: bool) {
        self.last = Some((host_s, vehicle_s));
        if recorded {
            self.first.get_or_insert(vehicle_s);
            self.latest = self.latest.max(vehicle_s);
        }
    }

    /// The vehicle times of the first and the latest timestamped message [s].
    pub fn span(&self) -> Option<(f64, f64)> {
        self.first.map(|f| (f, self.latest.max(f)))
    }

    /// The vehicle time at host time `host_s` [s], if the clock is set.
    pub fn at(&self, host_s: f64) -> Option<f64> {
        self.last
            .map(|(h, v)| v + (host_s - h).max(0.0) * self.speed)
    }

    /// The last timestamped message: its host time and vehicle time [s].
    pub fn last(&self) -> Option<(f64, f64)> {
        self.last
    }

    /// The vehicle time at host time `host_s`, run on past the last timestamped message by
    /// at most `max_s` of vehicle time.
    pub fn run_on(&self, host_s: f64, max_s: f64) -> Option<f64> {
        self.last
            .map(|(h, v)| v + ((host_s - h).max(0.0) * self.speed).min(max_s))
    }

    /// The vehicle time of a message without a time arriving at `host_s`: that of the last
    /// timestamped message when it came within [`FOLLOWS_WITHIN_S`], else the clock's.
    pub fn untimed(&self, host_s: f64) -> Option<f64> {
        let (h, v) = self.last?;
        if host_s - h < FOLLOWS_WITHIN_S {
            Some(v)
        } else {
            self.at(host_s)
        }
    }

    /// SERVO_OUTPUT_RAW's `time_usec` (32 bits: it wraps every 71.6 min) as vehicle time
    /// [s], the wrap chosen nearest the clock's time at `host_s`.
    pub fn unwrap_usec(&self, host_s: f64, usec: u64) -> f64 {
        const WRAP: f64 = 4_294_967_296e-6;
        let t = usec as f64 * 1e-6;
        match self.at(host_s) {
            Some(now) => t + ((now - t) / WRAP).round().max(0.0) * WRAP,
            None => t,
        }
    }
}

/// Vehicle time [s] as a publish_time [ns].
pub fn ns(vehicle_s: f64) -> u64 {
    (vehicle_s.max(0.0) * 1e9).round() as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_on_at_the_vehicle_speed_and_places_untimed_messages_as_the_fit_does() {
        let mut c = VehicleClock::new(10.0);
        assert_eq!(c.at(1.0), None);
        c.observe(2.0, 30.0, true);
        assert_eq!(c.at(2.5), Some(35.0));
        assert_eq!(c.at(1.0), Some(30.0), "never before the last message");
        assert_eq!(
            c.untimed(2.9),
            Some(30.0),
            "sent with the message before it"
        );
        assert_eq!(
            c.untimed(3.5),
            Some(45.0),
            "too long after: the clock's time"
        );
        // time_usec wrapped once: 100 s after the wrap at 4294.97 s.
        c.observe(0.0, 4394.967296, false);
        assert_eq!(c.span(), Some((30.0, 30.0)), "only what is recorded counts");
        assert!((c.unwrap_usec(0.0, 100_000_000) - 4394.967296).abs() < 1e-6);
        assert_eq!(ns(1.5), 1_500_000_000);
    }
}
