//! Writing a log: schemas and channels are added on first use; [`LogWriter::flush`] closes
//! the current chunk, so a file cut off after a flush still holds every message written
//! before it. Chunks are uncompressed unless asked otherwise ([`Compression`]): then even the
//! chunk being written when a recording is killed keeps the messages that reached the disk.

use crate::FileMetadata;
use crate::topics::{RAW_RX, RAW_TX, Topic};
use mcap::records::{MessageHeader, Metadata};
use mcap::{WriteOptions, Writer};
use serde::Serialize;
use std::collections::{BTreeMap, HashMap};
use std::io::{Seek, Write};

/// Why writing failed.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The MCAP writer failed (an I/O error underneath, usually).
    #[error("writing the MCAP log: {0}")]
    Mcap(#[from] mcap::McapError),
    /// A message could not be encoded.
    #[error("encoding a {topic} message: {source}")]
    Json {
        /// The topic.
        topic: &'static str,
        /// The encoder's error.
        source: serde_json::Error,
    },
}

/// How the chunks of a log are compressed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Compression {
    /// Uncompressed chunks (the default): a recording killed mid-chunk keeps every message
    /// of that chunk that reached the disk.
    #[default]
    None,
    /// zstd (what the other MCAP tools write by default): files several times smaller; a
    /// chunk cut by a kill is lost whole, so a kill loses what came after the last flush.
    Zstd,
    /// lz4: faster, larger than zstd.
    Lz4,
}

impl Compression {
    /// All of them, in the order of their names in [`Compression::NAMES`].
    pub const ALL: [Compression; 3] = [Compression::None, Compression::Zstd, Compression::Lz4];
    /// Their names (the command line's and the chunk records' but for `none`, which MCAP
    /// writes as an empty string).
    pub const NAMES: [&'static str; 3] = ["none", "zstd", "lz4"];

    /// The name: `none`, `zstd` or `lz4`.
    pub fn name(self) -> &'static str {
        match self {
            Compression::None => "none",
            Compression::Zstd => "zstd",
            Compression::Lz4 => "lz4",
        }
    }

    fn mcap(self) -> Option<mcap::Compression> {
        match self {
            Compression::None => None,
            Compression::Zstd => Some(mcap::Compression::Zstd),
            Compression::Lz4 => Some(mcap::Compression::Lz4),
        }
    }
}

impl std::str::FromStr for Compression {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Compression::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| {
                format!(
                    "compression {s:?} is not known (allowed: {})",
                    Compression::NAMES.join(", ")
                )
            })
    }
}

/// A message a [`Tap`] asks to be written beside the one it saw: its topic, log time,
/// publish time [ns] and JSON.
pub type Extra = (Topic, u64, u64, Vec<u8>);

/// Sees every JSON message as it is written (`vbs-bridge record --live`: the live server's
/// feed, the model run beside the vehicle). What it pushes to `extra` is written right after
/// the message, and not shown to it again.
pub trait Tap: Send {
    /// `json` was just written on `topic` at `log_time_ns` (host) and `publish_time_ns`
    /// (vehicle).
    fn written(
        &mut self,
        topic: Topic,
        log_time_ns: u64,
        publish_time_ns: u64,
        json: &[u8],
        extra: &mut Vec<Extra>,
    );

    /// The log is being finished: the last messages to write (what the tap held back).
    fn finish(&mut self, _extra: &mut Vec<Extra>) {}
}

/// A log being written.
pub struct LogWriter<W: Write + Seek> {
    inner: Writer<W>,
    channels: HashMap<&'static str, u16>,
    sequence: u32,
    tap: Option<Box<dyn Tap>>,
    extra: Vec<Extra>,
}

impl<W: Write + Seek> LogWriter<W> {
    /// Start a log on `w` with its metadata record, chunks uncompressed.
    pub fn new(w: W, meta: &FileMetadata) -> Result<Self, WriteError> {
        Self::with_compression(w, meta, Compression::None)
    }

    /// Start a log on `w` with its metadata record, chunks compressed as asked.
    pub fn with_compression(
        w: W,
        meta: &FileMetadata,
        compression: Compression,
    ) -> Result<Self, WriteError> {
        // One thread: a recorder compresses little at a time, and the output is then the
        // same bytes from run to run.
        let opts = WriteOptions::new()
            .compression(compression.mcap())
            .compression_threads(0)
            .profile("")
            .chunk_size(Some(256 * 1024));
        let mut inner = opts.create(w)?;
        inner.write_metadata(&Metadata {
            name: crate::METADATA_NAME.to_string(),
            metadata: meta.to_record(),
        })?;
        Ok(Self {
            inner,
            channels: HashMap::new(),
            sequence: 0,
            tap: None,
            extra: Vec::new(),
        })
    }

    /// Show every JSON message written from now on to `tap` (see [`Tap`]).
    pub fn set_tap(&mut self, tap: Box<dyn Tap>) {
        self.tap = Some(tap);
    }

    /// The tap, taken back.
    pub fn take_tap(&mut self) -> Option<Box<dyn Tap>> {
        self.tap.take()
    }

    /// A JSON message written: shown to the tap, and what it asks for written after it.
    fn tapped(
        &mut self,
        topic: Topic,
        log_time_ns: u64,
        publish_time_ns: u64,
        json: &[u8],
    ) -> Result<(), WriteError> {
        let Some(tap) = self.tap.as_mut() else {
            return Ok(());
        };
        let mut extra = std::mem::take(&mut self.extra);
        tap.written(topic, log_time_ns, publish_time_ns, json, &mut extra);
        let mut r = Ok(());
        for (t, lt, pt, data) in extra.drain(..) {
            if r.is_ok() {
                r = self.channel(t).and_then(|id| self.put(id, lt, pt, &data));
            }
        }
        self.extra = extra;
        r
    }

    fn channel(&mut self, topic: Topic) -> Result<u16, WriteError> {
        if let Some(&id) = self.channels.get(topic.name()) {
            return Ok(id);
        }
        let schema = serde_json::to_vec(&topic.schema()).map_err(|source| WriteError::Json {
            topic: topic.name(),
            source,
        })?;
        let sid = self
            .inner
            .add_schema(topic.schema_name(), "jsonschema", &schema)?;
        let id = self
            .inner
            .add_channel(sid, topic.name(), "json", &BTreeMap::new())?;
        self.channels.insert(topic.name(), id);
        Ok(id)
    }

    fn raw_channel(&mut self, topic: &'static str, direction: &str) -> Result<u16, WriteError> {
        if let Some(&id) = self.channels.get(topic) {
            return Ok(id);
        }
        let meta = BTreeMap::from([("direction".to_string(), direction.to_string())]);
        let id = self.inner.add_channel(0, topic, "mavlink", &meta)?;
        self.channels.insert(topic, id);
        Ok(id)
    }

    /// Write a JSON message. `publish_time_ns`: the vehicle's time where the message has one,
    /// else the log time.
    pub fn write<T: Serialize>(
        &mut self,
        topic: Topic,
        log_time_ns: u64,
        publish_time_ns: u64,
        msg: &T,
    ) -> Result<(), WriteError> {
        let data = serde_json::to_vec(msg).map_err(|source| WriteError::Json {
            topic: topic.name(),
            source,
        })?;
        let channel_id = self.channel(topic)?;
        self.put(channel_id, log_time_ns, publish_time_ns, &data)?;
        self.tapped(topic, log_time_ns, publish_time_ns, &data)
    }

    /// Write a message already encoded as JSON (a copy of another log's message, byte for
    /// byte). The bytes are written as they are: they must be the topic's JSON.
    pub fn write_json_bytes(
        &mut self,
        topic: Topic,
        log_time_ns: u64,
        publish_time_ns: u64,
        json: &[u8],
    ) -> Result<(), WriteError> {
        let channel_id = self.channel(topic)?;
        self.put(channel_id, log_time_ns, publish_time_ns, json)?;
        self.tapped(topic, log_time_ns, publish_time_ns, json)
    }

    /// Write a raw MAVLink frame, received (`rx`) or sent.
    pub fn write_raw(
        &mut self,
        rx: bool,
        log_time_ns: u64,
        frame: &[u8],
    ) -> Result<(), WriteError> {
        let channel_id = if rx {
            self.raw_channel(RAW_RX, "rx")?
        } else {
            self.raw_channel(RAW_TX, "tx")?
        };
        self.put(channel_id, log_time_ns, log_time_ns, frame)
    }

    fn put(
        &mut self,
        channel_id: u16,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) -> Result<(), WriteError> {
        self.sequence = self.sequence.wrapping_add(1);
        self.inner.write_to_known_channel(
            &MessageHeader {
                channel_id,
                sequence: self.sequence,
                log_time,
                publish_time,
            },
            data,
        )?;
        Ok(())
    }

    /// Close the current chunk and flush it to the underlying writer.
    pub fn flush(&mut self) -> Result<(), WriteError> {
        self.inner.flush()?;
        Ok(())
    }

    /// Finish the file (summary, footer) and give the writer back.
    pub fn finish(mut self) -> Result<W, WriteError> {
        if let Some(mut tap) = self.tap.take() {
            let mut extra = Vec::new();
            tap.finish(&mut extra);
            for (t, lt, pt, data) in extra {
                let id = self.channel(t)?;
                self.put(id, lt, pt, &data)?;
            }
        }
        self.inner.finish()?;
        Ok(self.inner.into_inner())
    }
}
