//! The telemetry rates achieved, in vehicle time: counted from a second after the rates were
//! asked for (the vehicle has switched by then), over a first window of 4 s for an event,
//! and to the end for the summary.

use super::setup::Telemetry;

/// The first window [s of vehicle time].
pub const WINDOW_S: f64 = 4.0;
/// Its start after the rates were settled [s of vehicle time].
pub const SETTLE_S: f64 = 1.0;

#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Tally {
    counts: [u64; 5],
    pump: u64,
}

impl Tally {
    fn add(&mut self, msg: Option<Telemetry>, pump: bool) {
        if let Some(k) = msg.and_then(|msg| Telemetry::ALL.iter().position(|m| *m == msg)) {
            self.counts[k] += 1;
        }
        if pump {
            self.pump += 1;
        }
    }
}

/// Rates achieved [Hz of vehicle time]: each message's, and the pump's current's.
#[derive(Debug, Clone, PartialEq)]
pub struct Achieved {
    /// Over this many seconds of vehicle time.
    pub span_s: f64,
    /// By message.
    pub rates: Vec<(Telemetry, f64)>,
    /// `/vbs/pump` records (the pump's battery id, or PUMP_I).
    pub pump_hz: f64,
}

/// Counts messages by kind against the vehicle's clock.
#[derive(Debug, Clone, Default)]
pub struct RateMeter {
    from: Option<f64>,
    window: Tally,
    total: Tally,
    last: f64,
    reported: bool,
}

impl RateMeter {
    /// The rates were asked for by vehicle time `v`: count from a second later.
    pub fn settled(&mut self, v: f64) {
        self.from.get_or_insert(v + SETTLE_S);
    }

    /// A message received at vehicle time `v` (`pump`: it gave `/vbs/pump` a record).
    pub fn on_message(&mut self, v: f64, msg: Telemetry, pump: bool) {
        self.count(v, Some(msg), pump);
    }

    /// A pump record from a message that is no telemetry asked for (NAMED_VALUE_FLOAT
    /// `PUMP_I`) at vehicle time `v`.
    pub fn on_pump(&mut self, v: f64) {
        self.count(v, None, true);
    }

    fn count(&mut self, v: f64, msg: Option<Telemetry>, pump: bool) {
        let Some(from) = self.from else {
            return;
        };
        if v < from {
            return;
        }
        self.last = self.last.max(v);
        self.total.add(msg, pump);
        if v < from + WINDOW_S {
            self.window.add(msg, pump);
        }
    }

    fn achieved(t: &Tally, span_s: f64) -> Achieved {
        let hz = |n: u64| if span_s > 0.0 { n as f64 / span_s } else { 0.0 };
        Achieved {
            span_s,
            rates: Telemetry::ALL
                .iter()
                .zip(t.counts)
                .map(|(m, n)| (*m, hz(n)))
                .collect(),
            pump_hz: hz(t.pump),
        }
    }

    /// Once, when the first window is over at vehicle time `v`: the rates over it.
    pub fn window_over(&mut self, v: f64) -> Option<Achieved> {
        let from = self.from?;
        if self.reported || v < from + WINDOW_S {
            return None;
        }
        self.reported = true;
        Some(Self::achieved(&self.window, WINDOW_S))
    }

    /// The rates from the start of the counting to the last message counted.
    pub fn total(&self) -> Option<Achieved> {
        let from = self.from?;
        let span = self.last - from;
        (span > 0.0).then(|| Self::achieved(&self.total, span))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_in_vehicle_time_from_a_second_after_the_rates_were_settled() {
        let mut m = RateMeter::default();
        m.on_message(0.5, Telemetry::Attitude, false);
        assert_eq!(m.total(), None, "not settled");
        m.settled(1.0);
        // 20 Hz of attitude from 0 to 10 s, a pump record with every other one.
        for k in 0..200 {
            let v = 0.05 * f64::from(k);
            m.on_message(v, Telemetry::Attitude, false);
            m.on_message(v, Telemetry::BatteryStatus, k % 2 == 0);
        }
        assert!(
            m.window_over(5.9).is_none(),
            "the window [2, 6) is not over"
        );
        let w = m.window_over(6.0).unwrap();
        // [2, 6): 80 attitudes, 40 pump records in 4 s.
        assert_eq!((w.rates[0].1, w.pump_hz), (20.0, 10.0));
        assert!(m.window_over(9.0).is_none(), "told once");
        let t = m.total().unwrap();
        assert!((t.span_s - 7.95).abs() < 1e-9);
        // 160 attitudes in [2, 9.95]: 20.1 Hz over the span of 7.95 s (a count over its span).
        assert!((t.rates[0].1 - 160.0 / 7.95).abs() < 1e-9, "{:?}", t.rates);
        assert!((t.pump_hz - 80.0 / 7.95).abs() < 1e-9);
        let mut m3 = RateMeter::default();
        m3.settled(0.0);
        for k in 0..120 {
            m3.on_message(0.05 * f64::from(k), Telemetry::ScaledPressure2, true);
        }
        let w = m3.window_over(5.0).unwrap();
        // [1, 5): 80 messages in 4 s.
        assert_eq!(w.rates[1], (Telemetry::ScaledPressure2, 20.0));
        assert_eq!(w.pump_hz, 20.0);
    }

    #[test]
    fn pump_records_of_no_stream_asked_for_count_as_the_pumps_only() {
        // NAMED_VALUE_FLOAT PUMP_I at 10 Hz beside 20 Hz of attitude (the SITL physics'
        // component): the pump's rate 10 Hz, no message's rate changed.
        let mut m = RateMeter::default();
        m.on_pump(0.5);
        m.settled(0.0);
        for k in 0..200 {
            let v = 0.05 * f64::from(k);
            m.on_message(v, Telemetry::Attitude, false);
            if k % 2 == 0 {
                m.on_pump(v);
            }
        }
        let w = m.window_over(5.0).unwrap();
        assert_eq!(w.pump_hz, 10.0);
        assert_eq!(w.rates[0], (Telemetry::Attitude, 20.0));
        assert!(
            w.rates[1..].iter().all(|(_, hz)| *hz == 0.0),
            "{:?}",
            w.rates
        );
    }
}
