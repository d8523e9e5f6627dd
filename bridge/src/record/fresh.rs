//! No stale backlog: what the vehicle sent before the recorder opened the port may still be
//! queued in the path to it (a socat and a TCP connection before the pty hold tens of
//! seconds of an ArduSub SITL's telemetry; a serial port's own input buffer is discarded at
//! the opening). Such a backlog arrives in a burst, its heartbeats milliseconds apart, where
//! live heartbeats come a heartbeat period apart. So after the opening the recorder holds
//! the decoding of what it receives (every byte is recorded raw at once) until a *fresh*
//! heartbeat: one that is not in a burst, more than a tenth of a period after the one before
//! it (or after the opening). Then either everything held is decoded (no burst of three or
//! more heartbeats was seen: it was current, or a backlog of a second or so that does not
//! matter), or nothing of it is (a burst: the backlog; it stays in the raw records only).
//! A vehicle that sends no heartbeat is decoded after a period and a half. The tenth of a
//! period keeps a vehicle faster than the recorder was told (`--speed`) from looking like a
//! burst, and three heartbeats keep one stall of the host, which hands two live heartbeats
//! over at once, from looking like one.

/// What to do with what was held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Decision {
    /// It is current: decode it all.
    Release,
    /// It was a backlog: record it raw only (everything received before the heartbeat now
    /// arriving, which is the first fresh one).
    Discard {
        /// Heartbeats in the burst.
        heartbeats: u32,
        /// Host seconds from the opening to the fresh heartbeat.
        after_s: f64,
    },
}

/// The decision after an opening.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Freshness {
    period_s: f64,
    opened_s: f64,
    last_heartbeat_s: Option<f64>,
    burst_heartbeats: u32,
    live: bool,
}

/// Heartbeats closer than this many periods are in a burst.
pub const BURST_GAP: f64 = 0.1;
/// A burst of at least this many heartbeats is a backlog.
pub const BURST_MIN: u32 = 3;
/// How long a burst may take to drain before everything held is given up [host s].
pub const MAX_DRAIN_S: f64 = 20.0;

impl Freshness {
    /// The port opened at host time `t`; the vehicle's heartbeat comes every `period_s` of
    /// host time (1 s of vehicle time).
    pub fn opened(t: f64, period_s: f64) -> Self {
        Self {
            period_s,
            opened_s: t,
            last_heartbeat_s: None,
            burst_heartbeats: 0,
            live: false,
        }
    }

    /// Already decided: everything received now is current.
    pub fn live() -> Self {
        Self {
            period_s: 1.0,
            opened_s: 0.0,
            last_heartbeat_s: None,
            burst_heartbeats: 0,
            live: true,
        }
    }

    /// Decided (what comes now is current).
    pub fn is_live(&self) -> bool {
        self.live
    }

    /// A heartbeat from the vehicle arrived at `t` while holding.
    pub fn on_heartbeat(&mut self, t: f64) -> Option<Decision> {
        if self.live {
            return None;
        }
        let previous = self.last_heartbeat_s;
        self.last_heartbeat_s = Some(t);
        let gap = t - previous.unwrap_or(self.opened_s);
        if gap < BURST_GAP * self.period_s {
            if previous.is_some() {
                // This and the one before it: (at least) two heartbeats of a burst.
                self.burst_heartbeats = self.burst_heartbeats.max(1) + 1;
            }
            return None;
        }
        self.live = true;
        Some(if self.burst_heartbeats >= BURST_MIN {
            Decision::Discard {
                heartbeats: self.burst_heartbeats,
                after_s: t - self.opened_s,
            }
        } else {
            Decision::Release
        })
    }

    /// Time passes to `t` while holding: with no heartbeat at all a period and a half after
    /// the opening, what is held is released (a vehicle that sends none); a burst that has
    /// not ended after [`MAX_DRAIN_S`] is all given up.
    pub fn poll(&mut self, t: f64) -> Option<Decision> {
        if self.live {
            return None;
        }
        let waited = t - self.opened_s;
        if self.burst_heartbeats >= BURST_MIN {
            if waited > MAX_DRAIN_S {
                self.live = true;
                return Some(Decision::Discard {
                    heartbeats: self.burst_heartbeats,
                    after_s: waited,
                });
            }
            return None;
        }
        let since_heartbeat = t - self.last_heartbeat_s.unwrap_or(self.opened_s);
        if waited > 1.5 * self.period_s && since_heartbeat > 1.5 * self.period_s {
            self.live = true;
            return Some(Decision::Release);
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn live_heartbeats_release_a_burst_of_them_is_a_backlog() {
        // A heartbeat right at the opening may be old; the next, a period later, is fresh.
        let mut f = Freshness::opened(0.0, 1.0);
        assert_eq!(f.on_heartbeat(0.05), None);
        assert_eq!(f.on_heartbeat(1.05), Some(Decision::Release));
        assert!(f.is_live());
        // One 0.2 s after the opening is fresh at once.
        let mut f = Freshness::opened(0.0, 1.0);
        assert_eq!(f.on_heartbeat(0.2), Some(Decision::Release));
        // Two at once (a stall of the host) are no backlog.
        let mut f = Freshness::opened(0.0, 1.0);
        assert_eq!(f.on_heartbeat(0.01), None);
        assert_eq!(f.on_heartbeat(0.011), None);
        assert_eq!(f.on_heartbeat(1.0), Some(Decision::Release));
        // A vehicle twice as fast as the recorder was told: heartbeats 0.5 s apart, current.
        let mut f = Freshness::opened(0.0, 1.0);
        assert_eq!(f.on_heartbeat(0.3), Some(Decision::Release));
        // 30 heartbeats within 30 ms, then live ones: a backlog.
        let mut f = Freshness::opened(0.0, 1.0);
        for k in 0..30 {
            assert_eq!(f.on_heartbeat(0.001 * f64::from(k)), None);
        }
        assert_eq!(
            f.on_heartbeat(0.9),
            Some(Decision::Discard {
                heartbeats: 30,
                after_s: 0.9
            })
        );
        // At 10x the period is 0.1 s.
        let mut f = Freshness::opened(5.0, 0.1);
        assert_eq!(f.on_heartbeat(5.005), None);
        assert_eq!(f.on_heartbeat(5.105), Some(Decision::Release));
    }

    #[test]
    fn without_heartbeats_what_is_held_goes_through_after_a_period_and_a_half() {
        let mut f = Freshness::opened(0.0, 1.0);
        assert_eq!(f.poll(1.4), None);
        assert_eq!(f.poll(1.6), Some(Decision::Release));
        assert_eq!(f.poll(1.7), None);
        // A burst that never ends is given up.
        let mut f = Freshness::opened(0.0, 1.0);
        f.on_heartbeat(0.0);
        f.on_heartbeat(0.001);
        f.on_heartbeat(0.002);
        assert_eq!(f.poll(5.0), None);
        assert!(matches!(
            f.poll(MAX_DRAIN_S + 1.0),
            Some(Decision::Discard { .. })
        ));
    }
}

/// A frame received while holding (its raw record is written at once): its host time, its
/// bytes, and whether its answer to the link's setup was already acted on.
#[derive(Debug, Clone, PartialEq)]
pub struct Held {
    /// Host time of arrival [s].
    pub t: f64,
    /// The frame's bytes.
    pub bytes: Vec<u8>,
    /// Already acted on (an answer to the recorder's own request cannot be stale).
    pub handled: bool,
}

/// What arrives after an opening, held until its freshness is decided.
#[derive(Debug, Clone)]
pub struct Intake {
    /// The decision's state.
    pub fresh: Freshness,
    /// The vehicle's clock before anything was held (what is held is decoded from it, in
    /// order, once decided).
    pub clock_before: super::clock::VehicleClock,
    /// Held, in order.
    pub held: Vec<Held>,
    /// Frames recorded raw only, as a backlog, since the start.
    pub stale_frames: u64,
}

impl Intake {
    /// Nothing held; `fresh` decides; `clock` is the vehicle's clock now.
    pub fn new(fresh: Freshness, clock: super::clock::VehicleClock) -> Self {
        Self {
            fresh,
            clock_before: clock,
            held: Vec::new(),
            stale_frames: 0,
        }
    }
}
