//! The link's health: the vehicle's identity, the first frame, frames arriving within the link
//! timeout or not, the port open or lost and how often it was reopened. Each change is told
//! back as the text of a `/vbs/event`.

use crate::frame::Frame;

/// A change of the link's health to record.
#[derive(Debug, Clone, PartialEq)]
pub enum HealthEvent {
    /// The first frame from the vehicle.
    FirstFrame(String),
    /// Frames again after the link was lost.
    Regained(String),
    /// No frame for the link timeout.
    Lost(String),
}

/// The link's health.
#[derive(Debug, Clone)]
pub struct LinkHealth {
    /// The vehicle's system and component id (its last heartbeat's).
    pub vehicle: Option<(u8, u8)>,
    /// When the first frame from the vehicle arrived [s].
    pub first_frame_s: Option<f64>,
    /// When the last frame arrived [s].
    pub last_rx_s: Option<f64>,
    /// A frame within the link timeout.
    pub link_up: bool,
    /// The port is open.
    pub port_open: bool,
    /// Times the port was reopened.
    pub reopens: u64,
    timeout_s: f64,
}

impl LinkHealth {
    /// A link not yet heard from, lost after `timeout_s` without frames.
    pub fn new(timeout_s: f64) -> Self {
        Self {
            vehicle: None,
            first_frame_s: None,
            last_rx_s: None,
            link_up: false,
            port_open: true,
            reopens: 0,
            timeout_s,
        }
    }

    /// A frame from the vehicle arrived at `t`.
    pub fn on_frame(&mut self, t: f64, f: &Frame<'_>, out: &mut Vec<HealthEvent>) {
        if self.first_frame_s.is_none() {
            self.first_frame_s = Some(t);
            out.push(HealthEvent::FirstFrame(format!(
                "first frame from the vehicle (system {}, MAVLink {})",
                f.system_id,
                if f.version == mavlink::MavlinkVersion::V2 {
                    2
                } else {
                    1
                }
            )));
        }
        if !self.link_up {
            if let Some(last) = self.last_rx_s {
                out.push(HealthEvent::Regained(format!(
                    "link regained after {:.1} s without frames",
                    t - last
                )));
            }
            self.link_up = true;
        }
        self.last_rx_s = Some(t);
    }

    /// Time passes to `t`: the link is lost when no frame came for the timeout.
    pub fn poll(&mut self, t: f64) -> Option<HealthEvent> {
        if self.link_up
            && let Some(last) = self.last_rx_s
            && t - last > self.timeout_s
        {
            self.link_up = false;
            return Some(HealthEvent::Lost(format!(
                "link lost: no frame from the vehicle for {:.1} s",
                self.timeout_s
            )));
        }
        None
    }

    /// A heartbeat from `(system, component)`: the text of an event when the vehicle is new.
    pub fn on_heartbeat(
        &mut self,
        id: (u8, u8),
        describe: impl FnOnce() -> String,
    ) -> Option<String> {
        if self.vehicle == Some(id) {
            return None;
        }
        self.vehicle = Some(id);
        Some(describe())
    }

    /// The port was lost.
    pub fn port_lost(&mut self) {
        self.port_open = false;
    }

    /// The port is open again.
    pub fn port_reopened(&mut self) {
        self.port_open = true;
        self.reopens += 1;
    }
}

impl HealthEvent {
    /// The event's level.
    pub fn level(&self) -> vbs_telemetry::Level {
        match self {
            HealthEvent::Lost(_) => vbs_telemetry::Level::Warning,
            _ => vbs_telemetry::Level::Info,
        }
    }

    /// The event's text.
    pub fn text(&self) -> &str {
        match self {
            HealthEvent::FirstFrame(s) | HealthEvent::Regained(s) | HealthEvent::Lost(s) => s,
        }
    }
}
