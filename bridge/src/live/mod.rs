//! Live at the pool (`vbs-bridge record --live`, `vbs-bridge replay --live`): every message the
//! log is given also goes, through a bounded queue that never waits, to a Foxglove WebSocket
//! server ([`server`]); with a parameter set, the vehicle model runs beside the vehicle on its
//! echoed inputs ([`model`], pure) and its prediction and the residuals are written to the log
//! and served alike.

pub mod divergence;
pub mod model;
pub mod server;

pub use model::LiveModel;
pub use server::{DEFAULT_ADDR, LiveError, LiveSender, LiveServer, LiveStats, Outgoing};

use vbs_telemetry::{Extra, Tap, Topic};

/// The recorder's tap: each JSON message written to the log is offered to the viewers; with a
/// model, the vehicle's messages are given to it and what it answers is written to the log
/// and offered likewise, its warnings and errors also on stderr.
pub struct LiveTap {
    sender: Option<LiveSender>,
    model: Option<LiveModel>,
    last_lt: u64,
}

impl LiveTap {
    /// A tap feeding `sender` (None: no server), with the model beside the vehicle if given.
    pub fn new(sender: Option<LiveSender>, model: Option<LiveModel>) -> Self {
        Self {
            sender,
            model,
            last_lt: 0,
        }
    }

    fn offer(&self, topic: Topic, log_time_ns: u64, json: &[u8]) {
        if let Some(s) = &self.sender {
            s.offer(Outgoing {
                topic,
                log_time_ns,
                json: json.to_vec(),
                written_ns: server::now_ns(),
            });
        }
    }

    fn pass(&self, from_model: Vec<Extra>, extra: &mut Vec<Extra>) {
        for e in from_model {
            self.offer(e.0, e.1, &e.3);
            if e.0 == Topic::Event {
                say(&e.3);
            }
            extra.push(e);
        }
    }
}

/// A model's warning or error on stderr.
fn say(json: &[u8]) {
    if let Ok(e) = serde_json::from_slice::<vbs_telemetry::Event>(json) {
        let level = match e.level {
            vbs_telemetry::Level::Info => "info",
            vbs_telemetry::Level::Warning => "warning",
            vbs_telemetry::Level::Error => "error",
        };
        eprintln!("vbs-bridge: {level}: {}", e.text);
    }
}

impl Tap for LiveTap {
    fn written(
        &mut self,
        topic: Topic,
        log_time_ns: u64,
        publish_time_ns: u64,
        json: &[u8],
        extra: &mut Vec<Extra>,
    ) {
        self.offer(topic, log_time_ns, json);
        self.last_lt = self.last_lt.max(log_time_ns);
        if let Some(m) = self.model.as_mut() {
            let out = m.on_message(topic, log_time_ns, publish_time_ns, json);
            self.pass(out, extra);
        }
    }

    fn finish(&mut self, extra: &mut Vec<Extra>) {
        if let Some(m) = self.model.as_mut() {
            let out = m.finish(self.last_lt);
            self.pass(out, extra);
        }
    }
}

/// What the live feed did, for a command's summary JSON.
#[derive(Debug, Clone, serde::Serialize)]
pub struct LiveReport {
    /// Where it served (`ws://ADDR`).
    pub live_addr: String,
    /// Messages handed to the server's viewers.
    pub live_published_messages: u64,
    /// Messages not served because the queue to the server was full (the log has them all).
    pub live_dropped_messages: u64,
    /// The longest time from a frame's arrival to its message's hand-over to the viewers [ms]:
    /// of every message, those of the first frames too, which the recorder holds after the
    /// port opens until a fresh heartbeat shows them current (1.5 heartbeat periods).
    pub live_latency_ms_max: f64,
    /// The longest time from a message's writing to the log to its hand-over to the viewers:
    /// what the live feed adds [ms].
    pub live_queue_latency_ms_max: f64,
    /// The mean of those times [ms].
    pub live_latency_ms_mean: f64,
}

/// A live session: the server, and the tap the log is given.
pub struct Live {
    server: LiveServer,
}

impl Live {
    /// Serve on `addr`; the address served is announced on stderr by the caller.
    pub fn start(addr: std::net::SocketAddr) -> Result<Self, LiveError> {
        Ok(Self {
            server: LiveServer::start(addr, "vbs-bridge")?,
        })
    }

    /// Where it serves.
    pub fn addr(&self) -> std::net::SocketAddr {
        self.server.addr()
    }

    /// The tap for the log, with the model beside the vehicle if given (once: later calls
    /// give a tap that serves nothing).
    pub fn tap(&mut self, model: Option<LiveModel>) -> Box<dyn Tap> {
        Box::new(LiveTap::new(self.server.sender(), model))
    }

    /// Stop (the queue drained to the viewers first) and report.
    pub fn finish(self) -> LiveReport {
        let addr = self.server.addr();
        let s = self.server.stop();
        use std::sync::atomic::Ordering::Relaxed;
        LiveReport {
            live_addr: format!("ws://{addr}"),
            live_published_messages: s.published.load(Relaxed),
            live_dropped_messages: s.dropped.load(Relaxed),
            live_latency_ms_max: (s.latency_ms_max() * 1000.0).round() / 1000.0,
            live_latency_ms_mean: (s.latency_ms_mean() * 1000.0).round() / 1000.0,
            live_queue_latency_ms_max: (s.queue_latency_ms_max() * 1000.0).round() / 1000.0,
        }
    }
}
