//! What the recorder counts: messages by kind (for rates and the status line), the last
//! readings, signatures, and the periodic reports of CRC errors and bad signatures.

use crate::frame::ParseStats;

/// Counts of decoded messages by kind (for rates).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// ATTITUDE.
    pub attitude: u64,
    /// SCALED_PRESSURE2.
    pub pressure: u64,
    /// BATTERY_STATUS (pump supply) and PUMP_I.
    pub pump: u64,
    /// SERVO_OUTPUT_RAW.
    pub servo: u64,
    /// HEARTBEAT from the vehicle.
    pub heartbeat: u64,
    /// Every valid frame.
    pub frames: u64,
}

impl Counts {
    fn minus(&self, o: &Counts) -> Counts {
        Counts {
            attitude: self.attitude - o.attitude,
            pressure: self.pressure - o.pressure,
            pump: self.pump - o.pump,
            servo: self.servo - o.servo,
            heartbeat: self.heartbeat - o.heartbeat,
            frames: self.frames - o.frames,
        }
    }
}

/// What the log's one clock made of the vehicle's times.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Timing {
    /// Reboots of the vehicle seen (its time went back): each starts a segment of the log.
    pub reboots: u32,
    /// Vehicle messages older than the last of their topic (stale or reordered copies),
    /// recorded raw only.
    pub out_of_order: u64,
    /// Pump messages without a time before any timestamped message (nothing says when they
    /// were sent), recorded raw only.
    pub untimed: u64,
}

/// The recorder's counters.
#[derive(Debug, Clone, Default)]
pub struct Counters {
    /// Totals.
    pub counts: Counts,
    /// The last depth [m], pitch [rad] and pump current [A].
    pub last: (Option<f64>, Option<f64>, Option<f64>),
    /// Signed frames whose signature was bad.
    pub bad_signatures: u64,
    /// Frames verified with the key.
    pub verified: u64,
    /// Valid frames whose payload did not decode.
    pub undecodable: u64,
    /// Frames the vehicle sent that never arrived: the gaps in each sender's MAVLink sequence
    /// numbers (a gap of 128 or more is taken for a restart of the sender, not counted).
    pub lost: u64,
    /// Each sender's last sequence number, by (system, component).
    last_seq: std::collections::BTreeMap<(u8, u8), u8>,
    status_counts: Counts,
    status_s: f64,
    last_report_s: f64,
    reported: (u64, u64),
    reported_lost: u64,
}

impl Counters {
    /// The rates by kind since the previous call (ATTITUDE, SCALED_PRESSURE2, pump,
    /// SERVO_OUTPUT_RAW, HEARTBEAT, all frames) [1/s of host time].
    pub fn rates(&mut self, t: f64) -> [f64; 6] {
        let dt = (t - self.status_s).max(1e-9);
        let d = self.counts.minus(&self.status_counts);
        self.status_counts = self.counts;
        self.status_s = t;
        let rate = |n: u64| n as f64 / dt;
        [
            rate(d.attitude),
            rate(d.pressure),
            rate(d.pump),
            rate(d.servo),
            rate(d.heartbeat),
            rate(d.frames),
        ]
    }

    /// A report is due at `t` (every `interval` s).
    pub fn report_due(&self, t: f64, interval: f64) -> bool {
        t - self.last_report_s >= interval
    }

    /// The texts of the report at `t` of CRC errors and bad signatures since the last one
    /// (`always`: the totals even when nothing is new, as at the end).
    pub fn report(&mut self, t: f64, s: &ParseStats, always: bool) -> Vec<String> {
        self.last_report_s = t;
        let (crc0, bad0) = self.reported;
        let mut out = Vec::new();
        if s.crc_errors > crc0 || always && s.crc_errors > 0 {
            out.push(format!(
                "{} CRC errors since the last report ({} in all; {} bytes not in any valid frame in all)",
                s.crc_errors - crc0,
                s.crc_errors,
                s.junk_bytes
            ));
        }
        if self.bad_signatures > bad0 || always && self.bad_signatures > 0 {
            out.push(format!(
                "{} frames with a bad signature since the last report ({} in all)",
                self.bad_signatures - bad0,
                self.bad_signatures
            ));
        }
        if self.lost > self.reported_lost || always && self.lost > 0 {
            out.push(format!(
                "{} frames lost since the last report ({} in all, {:.2} % of what the vehicle sent: gaps in its MAVLink sequence numbers): the link does not keep up; a log with gaps is fitted on what it holds, but a lost input echo or command shifts the inputs — lower the virtual prototype's --speed, raise the baud rate or lower the --rate requests",
                self.lost - self.reported_lost,
                self.lost,
                100.0 * self.lost as f64 / (self.lost + self.counts.frames).max(1) as f64
            ));
        }
        self.reported = (s.crc_errors, self.bad_signatures);
        self.reported_lost = self.lost;
        out
    }

    /// A frame of sender `id` with sequence number `seq` arrived: the frames lost since the
    /// sender's previous one are counted.
    pub fn sequence(&mut self, id: (u8, u8), seq: u8) {
        if let Some(prev) = self.last_seq.insert(id, seq) {
            let gap = seq.wrapping_sub(prev).wrapping_sub(1);
            if gap < 128 {
                self.lost += u64::from(gap);
            }
        }
    }
}

/// What the status line shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Status {
    /// Seconds since the start.
    pub elapsed_s: f64,
    /// Messages per second over the last interval, by kind.
    pub rates: [f64; 6],
    /// Totals.
    pub totals: Counts,
    /// Last depth [m].
    pub depth_m: Option<f64>,
    /// Last pitch [rad].
    pub pitch_rad: Option<f64>,
    /// Last pump current [A].
    pub current_a: Option<f64>,
    /// Parser counters (CRC errors, junk bytes, …).
    pub parse: ParseStats,
    /// Signed frames whose signature was bad.
    pub bad_signatures: u64,
    /// Frames verified with the key.
    pub verified: u64,
    /// The link is up (a frame within the link timeout).
    pub link_up: bool,
    /// The port is open.
    pub port_open: bool,
    /// Times the port was reopened.
    pub reopens: u64,
    /// Plan commands acked, failed, in all.
    pub commands: (usize, usize, usize),
    /// Warnings and errors recorded since the previous status (for stderr).
    pub notices: Vec<String>,
}

impl Status {
    /// The one-line form of the status.
    pub fn line(&self) -> String {
        let opt =
            |v: Option<f64>, f: &dyn Fn(f64) -> String| v.map(f).unwrap_or_else(|| "-".into());
        let r = &self.rates;
        let mut s = format!(
            "{:7.1} s | {} | rx {:.0}/s (att {:.0} prs {:.0} bat {:.0} srv {:.0} hb {:.0}) | depth {} m pitch {}° I {} A | crc {} junk {} B",
            self.elapsed_s,
            if !self.port_open {
                "PORT LOST"
            } else if self.link_up {
                "link ok"
            } else {
                "NO LINK"
            },
            r[5],
            r[0],
            r[1],
            r[2],
            r[3],
            r[4],
            opt(self.depth_m, &|v| format!("{v:.3}")),
            opt(self.pitch_rad, &|v| format!("{:.1}", v.to_degrees())),
            opt(self.current_a, &|v| format!("{v:.2}")),
            self.parse.crc_errors,
            self.parse.junk_bytes,
        );
        if self.verified > 0 || self.bad_signatures > 0 {
            s += &format!(" | signed {} bad {}", self.verified, self.bad_signatures);
        }
        if self.reopens > 0 {
            s += &format!(" | reopened {}", self.reopens);
        }
        let (acked, failed, all) = self.commands;
        if all > 0 {
            s += &format!(" | cmds {acked}/{all} acked");
            if failed > 0 {
                s += &format!(" {failed} FAILED");
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sequence_gaps_count_the_frames_lost_per_sender_across_the_wrap() {
        let mut c = Counters::default();
        for seq in [250u8, 251, 253, 0, 1] {
            c.sequence((1, 1), seq);
        }
        // 252 and 254, 255 lost; another sender's numbers are its own.
        assert_eq!(c.lost, 3);
        c.sequence((1, 2), 10);
        c.sequence((1, 2), 11);
        assert_eq!(c.lost, 3);
        // A duplicate (gap 255) or a sender restarting (a jump of 128 or more) is no loss.
        c.sequence((1, 1), 1);
        c.sequence((1, 1), 140);
        assert_eq!(c.lost, 3);
        let s = ParseStats::default();
        let r = c.report(1.0, &s, true);
        assert!(r.iter().any(|t| t.starts_with("3 frames lost")), "{r:?}");
    }
}
