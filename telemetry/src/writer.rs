//! Writing a log: schemas and channels are added on first use; chunks are uncompressed and
//! [`LogWriter::flush`] closes the current one, so a file cut off after a flush still holds
//! every message written before it.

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

/// The file metadata record `vbs` (all strings, as MCAP metadata is).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FileMetadata {
    /// Software version.
    pub version: String,
    /// Serial port (or "simulation").
    pub port: String,
    /// Baud rate.
    pub baud: String,
    /// The output map, as JSON text.
    pub output_map: String,
    /// The parameter set (its source and overrides, or its text).
    pub params: String,
    /// More keys.
    pub extra: BTreeMap<String, String>,
}

/// A log being written.
pub struct LogWriter<W: Write + Seek> {
    inner: Writer<W>,
    channels: HashMap<&'static str, u16>,
    sequence: u32,
}

impl<W: Write + Seek> LogWriter<W> {
    /// Start a log on `w` with its metadata record.
    pub fn new(w: W, meta: &FileMetadata) -> Result<Self, WriteError> {
        let opts = WriteOptions::new()
            .compression(None)
            .profile("")
            .chunk_size(Some(256 * 1024));
        let mut inner = opts.create(w)?;
        let mut m: BTreeMap<String, String> = meta.extra.clone();
        m.insert("version".into(), meta.version.clone());
        m.insert("port".into(), meta.port.clone());
        m.insert("baud".into(), meta.baud.clone());
        m.insert("output_map".into(), meta.output_map.clone());
        m.insert("params".into(), meta.params.clone());
        inner.write_metadata(&Metadata {
            name: crate::METADATA_NAME.to_string(),
            metadata: m,
        })?;
        Ok(Self {
            inner,
            channels: HashMap::new(),
            sequence: 0,
        })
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
        self.put(channel_id, log_time_ns, publish_time_ns, &data)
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
        self.inner.finish()?;
        Ok(self.inner.into_inner())
    }
}
