//! The Foxglove WebSocket server (the `foxglove` crate, Foxglove's SDK) fed through a bounded
//! queue: the recorder hands each message over with a `try_send` that never waits; a
//! publisher thread logs them on the server's channels. A full queue drops the message (the
//! MCAP keeps it) and counts it; the SDK itself keeps a bounded backlog per viewer and drops a
//! slow viewer's oldest messages, never holding up the publisher.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError, sync_channel};
use std::thread::JoinHandle;
use vbs_telemetry::Topic;

/// The default address: loopback, Foxglove's default port.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";
/// Messages the queue between the recorder and the server holds (at the default rates the
/// recorder writes about 60 messages a second: 8 s of them).
pub const QUEUE: usize = 512;
/// Each viewer's backlog in the SDK (its oldest dropped beyond).
pub const VIEWER_BACKLOG: usize = 1024;

/// What the live feed did: shared by the recorder's side and the publisher.
#[derive(Debug, Default)]
pub struct LiveStats {
    /// Messages handed to the server.
    pub published: AtomicU64,
    /// Messages dropped because the queue was full.
    pub dropped: AtomicU64,
    /// The longest time from the frame's arrival (its log time) to its message's hand-over
    /// to the server's viewers [µs].
    pub latency_us_max: AtomicU64,
    /// The sum of those times [µs] (for the mean).
    pub latency_us_sum: AtomicU64,
    /// The longest time from a message's writing to the log to its hand-over to the viewers
    /// (what the live feed adds) [µs].
    pub queue_latency_us_max: AtomicU64,
}

impl LiveStats {
    /// The longest latency [ms].
    pub fn latency_ms_max(&self) -> f64 {
        self.latency_us_max.load(Ordering::Relaxed) as f64 * 1e-3
    }
    /// The longest time the live feed added [ms].
    pub fn queue_latency_ms_max(&self) -> f64 {
        self.queue_latency_us_max.load(Ordering::Relaxed) as f64 * 1e-3
    }
    /// The mean latency [ms] (0 with nothing published).
    pub fn latency_ms_mean(&self) -> f64 {
        let n = self.published.load(Ordering::Relaxed);
        if n == 0 {
            0.0
        } else {
            self.latency_us_sum.load(Ordering::Relaxed) as f64 * 1e-3 / n as f64
        }
    }
}

/// One message for the viewers: its topic, log time [ns since the epoch], JSON.
pub struct Outgoing {
    /// The topic.
    pub topic: Topic,
    /// Its log time: when its frame arrived [ns since the Unix epoch].
    pub log_time_ns: u64,
    /// The message, as the MCAP has it.
    pub json: Vec<u8>,
    /// When it was written to the log [ns since the Unix epoch].
    pub written_ns: u64,
}

/// The recorder's end of the queue: never blocks.
#[derive(Clone)]
pub struct LiveSender {
    tx: SyncSender<Outgoing>,
    stats: Arc<LiveStats>,
}

impl LiveSender {
    /// Offer a message to the viewers; dropped (and counted) if the queue is full.
    pub fn offer(&self, m: Outgoing) {
        match self.tx.try_send(m) {
            Ok(()) => {}
            Err(TrySendError::Full(_)) | Err(TrySendError::Disconnected(_)) => {
                self.stats.dropped.fetch_add(1, Ordering::Relaxed);
            }
        }
    }
}

/// A running server.
pub struct LiveServer {
    handle: Option<foxglove::WebSocketServerHandle>,
    publisher: Option<JoinHandle<()>>,
    sender: Option<LiveSender>,
    stats: Arc<LiveStats>,
    addr: SocketAddr,
    // The SDK's server and channels hold their context weakly: it lives as long as we do.
    _ctx: Arc<foxglove::Context>,
}

/// Why the server did not start.
#[derive(Debug, thiserror::Error)]
pub enum LiveError {
    /// The address could not be bound.
    #[error("--live {addr}: cannot serve there: {why}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// The SDK's reason.
        why: String,
    },
}

/// The host's time [ns since the Unix epoch].
pub fn now_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0)
}

impl LiveServer {
    /// Serve every topic of [`Topic::EVERY`] on `addr` (port 0: any free port), each with the
    /// schema the MCAP writes ([`Topic::schema`]: one definition for both).
    pub fn start(addr: SocketAddr, name: &str) -> Result<Self, LiveError> {
        let ctx = foxglove::Context::new();
        let mut channels = HashMap::new();
        for t in Topic::EVERY {
            let schema = serde_json::to_vec(&t.schema()).unwrap_or_default();
            let ch = ctx
                .channel_builder(t.name())
                .message_encoding("json")
                .schema(foxglove::Schema::new(t.schema_name(), "jsonschema", schema))
                .build_raw()
                .map_err(|e| LiveError::Bind {
                    addr,
                    why: e.to_string(),
                })?;
            channels.insert(t, ch);
        }
        let handle = ctx
            .websocket_server()
            .name(name)
            .bind(addr.ip().to_string(), addr.port())
            .message_backlog_size(VIEWER_BACKLOG)
            .start_blocking()
            .map_err(|e| LiveError::Bind {
                addr,
                why: e.to_string(),
            })?;
        let addr = SocketAddr::new(addr.ip(), handle.port());
        let stats = Arc::new(LiveStats::default());
        let (tx, rx) = sync_channel(QUEUE);
        let publisher = {
            let stats = Arc::clone(&stats);
            std::thread::Builder::new()
                .name("vbs-live".into())
                .spawn(move || publish(rx, channels, &stats))
                .map_err(|e| LiveError::Bind {
                    addr,
                    why: format!("cannot start the publisher thread: {e}"),
                })?
        };
        Ok(Self {
            handle: Some(handle),
            publisher: Some(publisher),
            sender: Some(LiveSender {
                tx,
                stats: Arc::clone(&stats),
            }),
            stats,
            addr,
            _ctx: ctx,
        })
    }

    /// Where it serves.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The recorder's end of the queue.
    pub fn sender(&mut self) -> Option<LiveSender> {
        self.sender.take()
    }

    /// Its counts.
    pub fn stats(&self) -> Arc<LiveStats> {
        Arc::clone(&self.stats)
    }

    /// Viewers connected now.
    pub fn viewers(&self) -> usize {
        self.handle.as_ref().map_or(0, |h| h.client_count())
    }

    /// Stop: the queue drained to the viewers, then the server closed.
    pub fn stop(mut self) -> Arc<LiveStats> {
        self.sender = None;
        if let Some(p) = self.publisher.take() {
            let _ = p.join();
        }
        if let Some(h) = self.handle.take() {
            h.stop().wait_blocking();
        }
        Arc::clone(&self.stats)
    }
}

fn publish(
    rx: Receiver<Outgoing>,
    channels: HashMap<Topic, Arc<foxglove::RawChannel>>,
    stats: &LiveStats,
) {
    // Ends when every sender is gone (the recording over).
    while let Ok(m) = rx.recv() {
        let Some(ch) = channels.get(&m.topic) else {
            continue;
        };
        ch.log_with_meta(
            &m.json,
            foxglove::PartialMetadata {
                log_time: Some(m.log_time_ns),
            },
        );
        let us = now_ns().saturating_sub(m.log_time_ns) / 1000;
        let queued_us = now_ns().saturating_sub(m.written_ns) / 1000;
        stats
            .queue_latency_us_max
            .fetch_max(queued_us, Ordering::Relaxed);
        stats.published.fetch_add(1, Ordering::Relaxed);
        stats.latency_us_sum.fetch_add(us, Ordering::Relaxed);
        stats.latency_us_max.fetch_max(us, Ordering::Relaxed);
    }
}
