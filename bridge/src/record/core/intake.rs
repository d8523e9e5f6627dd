//! What arrives after the port opens: recorded raw at once, decoded once its freshness is
//! decided (see [`crate::record::Freshness`]), answers to the recorder's own requests acted on
//! at once.

use super::{Recorder, stamp_ns};
use crate::frame::{Item, frame_of};
use crate::record::fresh::{Decision, Held};
use mavlink::dialects::ardupilotmega::{MavMessage, MavType};
use std::io::{Seek, Write};
use vbs_telemetry::Level;

impl<W: Write + Seek> Recorder<W> {
    pub(super) fn on_item(&mut self, t: f64, item: Item<'_>) {
        if self.intake.fresh.is_live() {
            self.process(t, item);
            return;
        }
        // Every byte goes to /mavlink/raw at once (a kill keeps it); decoding waits.
        let lt = self.ns(t);
        let (bytes, frame) = match item {
            Item::Junk(j) => (j, None),
            Item::Frame(f) => (f.bytes, Some(f)),
        };
        let r = self.log.write_raw(true, lt, bytes);
        self.keep(r);
        let Some(f) = frame.filter(|f| !Self::ours(f)) else {
            return;
        };
        self.setup.offer((f.system_id, f.component_id));
        let mut handled = false;
        let mut decision = None;
        if let Ok(msg) = f.decode() {
            // The vehicle's latest time, for the publish times of what is logged meanwhile
            // (not for the span of the recording: it may be a backlog's).
            if let Some(raw) = stamp_ns(&self.clock, &msg) {
                self.clock.observe(t, raw, false);
            }
            if let MavMessage::HEARTBEAT(h) = &msg
                && h.mavtype != MavType::MAV_TYPE_GCS
            {
                decision = self.intake.fresh.on_heartbeat(t);
            }
            // Answers to what we asked since the opening cannot be stale: act on them now
            // (with a key, only once their signature is checked, in order).
            if self.verifier.is_none()
                && let Some(d) = crate::decode::reply(&msg)
            {
                handled = self.reply(t, d);
            }
        }
        self.intake.held.push(Held {
            t,
            bytes: bytes.to_vec(),
            handled,
        });
        if let Some(d) = decision {
            self.decide(t, d);
        }
    }

    /// What was held is decided at `t`: decoded (current) or left raw only (a backlog).
    pub(super) fn decide(&mut self, t: f64, d: Decision) {
        let held = std::mem::take(&mut self.intake.held);
        // What was held is decoded in the order it came, on the clock as it was before it
        // came: a message must not take its time from one that came after it.
        let provisional = self.clock;
        self.clock = self.intake.clock_before;
        let keep_from = match d {
            Decision::Release => 0,
            // The fresh heartbeat (the last held) and what follows are current.
            Decision::Discard { .. } => held.len().saturating_sub(1),
        };
        if let Decision::Discard {
            heartbeats,
            after_s,
        } = d
        {
            let (mut v0, mut v1) = (f64::INFINITY, f64::NEG_INFINITY);
            for h in &held[..keep_from] {
                if let Some(v) = frame_of(&h.bytes)
                    .and_then(|f| f.decode().ok())
                    .as_ref()
                    .and_then(|m| stamp_ns(&provisional, m))
                {
                    v0 = v0.min(v as f64 * 1e-9);
                    v1 = v1.max(v as f64 * 1e-9);
                }
            }
            let stale = keep_from as u64;
            self.intake.stale_frames += stale;
            let span = if v0 <= v1 {
                format!(", vehicle time {v0:.1}-{v1:.1} s")
            } else {
                String::new()
            };
            let text = format!(
                "discarded a stale backlog: {stale} frames received before the first fresh heartbeat ({heartbeats} heartbeats in a burst within {after_s:.2} s of the port opening{span}), recorded raw only"
            );
            self.event(t, Level::Warning, &text, None);
        }
        for h in &held[keep_from..] {
            if let Some(f) = frame_of(&h.bytes) {
                let lt = self.ns(h.t);
                self.on_frame(h.t, lt, &f, h.handled);
            }
        }
    }
}
