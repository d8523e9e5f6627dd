//! Reading a log from any MCAP writer: chunks uncompressed, zstd or lz4 (decoded by the `zstd`
//! and `lz4` crates, the `mcap` crate's own), messages in chunks or not; also a log cut short
//! by a killed recording. The records are parsed by the `mcap` crate; the walk over them is
//! ours, to know which chunk and byte a problem is at.
//!
//! The rule for what is cut short and what is damaged is on [`read_log`].

use mcap::McapError;
use mcap::read::parse_record;
use mcap::records::{Record as McapRecord, op};
use std::collections::{BTreeMap, HashMap};
use std::io::Read;

/// The largest chunk read [bytes, uncompressed]: far above what MCAP writers make (1 to 8 MiB),
/// low enough that a damaged size is refused rather than allocated.
const MAX_CHUNK: u64 = 1 << 30;

/// A chunk's records, decompressed, checked against the size its header gives.
///
/// Decompressed here rather than by the `mcap` crate's chunk reader, which reads each record's
/// length from the stream as it goes and allocates it: a damaged zstd chunk aborted the process
/// on an allocation of exabytes. Here a chunk is inflated into a buffer of its stated size
/// first (bounded by [`MAX_CHUNK`]), its CRC checked, and only then its records read.
fn inflate(compression: &str, data: &[u8], size: u64) -> Result<Vec<u8>, String> {
    if size > MAX_CHUNK {
        return Err(format!(
            "it says it holds {size} bytes of records, more than this reader takes ({MAX_CHUNK})"
        ));
    }
    let reader: Box<dyn Read + '_> = match compression {
        "" => {
            if data.len() as u64 != size {
                return Err(format!(
                    "it is uncompressed but says it holds {size} bytes of records in {}",
                    data.len()
                ));
            }
            return Ok(data.to_vec());
        }
        "zstd" => Box::new(
            zstd::stream::read::Decoder::with_buffer(data)
                .map_err(|e| format!("its zstd decoder does not start: {e}"))?,
        ),
        "lz4" => Box::new(
            lz4::Decoder::new(data).map_err(|e| format!("its lz4 data does not start: {e}"))?,
        ),
        other => {
            return Err(format!(
                "its compression {other:?} is not one this reader knows (it reads none, zstd and lz4)"
            ));
        }
    };
    // size <= MAX_CHUNK: it fits a usize.
    let mut out = Vec::with_capacity(size as usize);
    reader
        .take(size + 1)
        .read_to_end(&mut out)
        .map_err(|e| format!("its {compression} data does not decompress: {e}"))?;
    match (out.len() as u64).cmp(&size) {
        std::cmp::Ordering::Equal => Ok(out),
        std::cmp::Ordering::Less => Err(format!(
            "its {compression} data decompresses to {} bytes, short of the {size} its header says (the compressed data is cut short)",
            out.len()
        )),
        std::cmp::Ordering::Greater => Err(format!(
            "its {compression} data decompresses to more than the {size} bytes its header says"
        )),
    }
}

/// Why a log cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// Not an MCAP file.
    #[error("not an MCAP file: {0}")]
    NotMcap(String),
    /// A chunk of the file cannot be read.
    #[error(
        "chunk {index} (counted from 0) at byte {offset}, {}: {problem}; the file is damaged",
        compression_label(.compression)
    )]
    BadChunk {
        /// Which chunk of the file, counted from 0.
        index: usize,
        /// Where its record starts [bytes from the start of the file].
        offset: u64,
        /// Its compression as the chunk names it (empty: none).
        compression: String,
        /// What is wrong.
        problem: String,
    },
    /// A record outside the chunks, or the layout of the file, is damaged.
    #[error("the {kind} at byte {offset}: {problem}; the file is damaged")]
    BadRecord {
        /// Where the record starts [bytes from the start of the file].
        offset: u64,
        /// What kind of record (or part of the file) it is.
        kind: String,
        /// What is wrong.
        problem: String,
    },
}

/// "uncompressed", "zstd-compressed", or the unknown name.
fn compression_label(c: &str) -> String {
    match c {
        "" => "uncompressed".into(),
        "zstd" | "lz4" => format!("{c}-compressed"),
        other => format!("compression {other:?}"),
    }
}

/// One message.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Topic name.
    pub topic: String,
    /// Host time [ns since the Unix epoch].
    pub log_time: u64,
    /// Vehicle time [ns] (or the log time).
    pub publish_time: u64,
    /// The message's JSON (None for raw frames or undecodable JSON).
    pub json: Option<serde_json::Value>,
    /// The bytes, for raw frames.
    pub data: Vec<u8>,
}

/// A log read back.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Log {
    /// Every message, in file order.
    pub records: Vec<Record>,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// The file was cut short (what it held before the cut is here).
    pub truncated: bool,
    /// Where the file was cut, if it was.
    pub damage: Option<String>,
}

impl Log {
    /// The messages of a topic.
    pub fn topic<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Record> + 'a {
        self.records.iter().filter(move |r| r.topic == name)
    }

    /// The `vbs` file metadata record, typed (None: the log has none).
    pub fn file_metadata(&self) -> Option<crate::FileMetadata> {
        self.metadata
            .get(crate::METADATA_NAME)
            .map(crate::FileMetadata::from_record)
    }
}

/// MCAP records start with an opcode (1 byte) and the body's length (8 bytes, little-endian).
const RECORD_HEAD: usize = 9;

/// The opcode and body length of the record at `pos`, if its head is in `buf`.
fn record_head(buf: &[u8], pos: usize) -> Option<(u8, u64)> {
    let head = buf.get(pos..pos.checked_add(RECORD_HEAD)?)?;
    let len = u64::from_le_bytes(head[1..].try_into().ok()?);
    Some((head[0], len))
}

fn record_kind(opcode: u8) -> String {
    match opcode {
        op::HEADER => "header record",
        op::FOOTER => "footer record",
        op::SCHEMA => "schema record",
        op::CHANNEL => "channel record",
        op::MESSAGE => "message record",
        op::CHUNK => "chunk record",
        op::MESSAGE_INDEX => "message index record",
        op::CHUNK_INDEX => "chunk index record",
        op::ATTACHMENT => "attachment record",
        op::METADATA => "metadata record",
        op::DATA_END => "data end record",
        _ => return format!("record of opcode 0x{opcode:02x}"),
    }
    .to_string()
}

/// What an error of the `mcap` crate's record parser means for the record it came from.
fn describe(e: &McapError) -> String {
    match e {
        McapError::BadChunkLength { header, available } => {
            format!("it says it holds {header} bytes of data but has room for {available}")
        }
        McapError::BadSchemaLength { header, available } => {
            format!("it says its schema is {header} bytes long but has room for {available}")
        }
        McapError::Parse(p) => format!("it does not parse: {p}"),
        other => other.to_string(),
    }
}

/// The state of a reading: the log so far and the channels defined.
#[derive(Default)]
struct Reading {
    log: Log,
    /// Channel id → (topic, message encoding is JSON).
    channels: HashMap<u16, (String, bool)>,
}

impl Reading {
    /// Take one record: a channel, a message or metadata; others are not needed here.
    fn take(&mut self, rec: McapRecord<'_>) -> Result<(), String> {
        match rec {
            McapRecord::Channel(c) => {
                self.channels
                    .insert(c.id, (c.topic, c.message_encoding == "json"));
            }
            McapRecord::Message { header, data } => {
                let (topic, json) = self.channels.get(&header.channel_id).ok_or_else(|| {
                    format!(
                        "a message (sequence {}) is on channel {}, which no channel record before it defines",
                        header.sequence, header.channel_id
                    )
                })?;
                let json = if *json {
                    serde_json::from_slice(&data).ok()
                } else {
                    None
                };
                self.log.records.push(Record {
                    topic: topic.clone(),
                    log_time: header.log_time,
                    publish_time: header.publish_time,
                    json,
                    data: data.into_owned(),
                });
            }
            McapRecord::Metadata(m) => {
                self.log.metadata.insert(m.name, m.metadata);
            }
            _ => {}
        }
        Ok(())
    }

    /// Read a whole chunk record (`body`, at byte `offset`): every record in it, or an error.
    fn chunk(&mut self, index: usize, offset: u64, body: &[u8]) -> Result<(), ReadError> {
        let bad = |compression: &str, problem: String| ReadError::BadChunk {
            index,
            offset,
            compression: compression.to_string(),
            problem,
        };
        let (header, data) = match parse_record(op::CHUNK, body) {
            Ok(McapRecord::Chunk { header, data }) => (header, data),
            Ok(_) => return Err(bad("", "it is not a chunk".into())),
            Err(e) => {
                let compression = chunk_prefix(body).map_or("", |(c, _)| c);
                return Err(bad(compression, describe(&e)));
            }
        };
        let c = header.compression.as_str();
        let records = inflate(c, &data, header.uncompressed_size).map_err(|p| bad(c, p))?;
        let (saved, calculated) = (header.uncompressed_crc, crc32fast::hash(&records));
        if saved != 0 && saved != calculated {
            return Err(bad(
                c,
                format!(
                    "its CRC does not match its records (stored {saved:08x}, computed {calculated:08x})"
                ),
            ));
        }
        let mut pos = 0;
        while pos < records.len() {
            let whole = record_head(&records, pos).and_then(|(opcode, len)| {
                let at = pos + RECORD_HEAD;
                let body = records.get(at..at.checked_add(usize::try_from(len).ok()?)?)?;
                Some((opcode, body))
            });
            let Some((opcode, rbody)) = whole else {
                return Err(bad(
                    c,
                    format!(
                        "its records do not line up: the one at byte {pos} of its {} runs past its end",
                        records.len()
                    ),
                ));
            };
            let rec = parse_record(opcode, rbody).map_err(|e| {
                bad(
                    c,
                    format!(
                        "its {} at byte {pos}: {}",
                        record_kind(opcode),
                        describe(&e)
                    ),
                )
            })?;
            self.take(rec).map_err(|p| bad(c, p))?;
            pos += RECORD_HEAD + rbody.len();
        }
        Ok(())
    }

    /// The chunk cut by the end of the file (`body`: what there is of it): its whole records
    /// if it is uncompressed. Says what was kept.
    fn cut_chunk(&mut self, body: &[u8]) -> String {
        let Some((compression, records_at)) = chunk_prefix(body) else {
            return "its header is cut: nothing of it is kept".into();
        };
        if !compression.is_empty() {
            return format!(
                "{}: its messages are lost (a compressed chunk is read whole or not at all)",
                compression_label(compression)
            );
        }
        let data = &body[records_at..];
        let before = self.log.records.len();
        let mut pos = 0;
        while let Some((opcode, len)) = record_head(data, pos) {
            let at = pos + RECORD_HEAD;
            let Some(rbody) = usize::try_from(len)
                .ok()
                .and_then(|l| data.get(at..at.checked_add(l)?))
            else {
                break;
            };
            let Ok(rec) = parse_record(opcode, rbody) else {
                break;
            };
            if self.take(rec).is_err() {
                break;
            }
            pos = at + rbody.len();
        }
        format!(
            "uncompressed: its {} whole messages are kept",
            self.log.records.len() - before
        )
    }
}

/// The compression and where the records start, from the head of a chunk record's body
/// (start and end time, uncompressed size and CRC, then the compression string), if it is
/// whole.
fn chunk_prefix(body: &[u8]) -> Option<(&str, usize)> {
    const FIXED: usize = 8 + 8 + 8 + 4;
    let n = u32::from_le_bytes(body.get(FIXED..FIXED + 4)?.try_into().ok()?) as usize;
    let name_at = FIXED + 4;
    let name = std::str::from_utf8(body.get(name_at..name_at.checked_add(n)?)?).ok()?;
    let records_at = name_at + n + 8; // and the compressed size
    (body.len() >= records_at).then_some((name, records_at))
}

/// Read a whole log held in memory: every message in file order and the metadata, or why not.
///
/// # Cut short or damaged
///
/// A recording killed mid-write ends without its summary, footer and end magic, and its last
/// record (the chunk being written, or one cut by the kill) runs past the end of the file. Such
/// a file is *cut short*: every record before that last one is read, [`Log::truncated`] is set
/// and [`Log::damage`] says where the cut is. Of a cut uncompressed chunk, the records that are
/// whole are kept as well (its CRC cannot be checked: the writer had not written it yet); a cut
/// compressed chunk is lost whole. A file that ends without its end magic is always
/// `truncated`, even when every message was read (it was cut in its summary).
///
/// Anything else is *damage*, a [`ReadError`] naming the chunk or record: a chunk lying wholly
/// inside the file whose CRC does not match its records, whose data does not decompress (or
/// decompresses short), whose compression is unknown, or whose records do not line up; a
/// message on a channel never defined; and, in a complete file (ending in the end magic), any
/// record running past the end, a data section without its end record, or a data section
/// whose CRC does not match. A kill only ever takes the end of a file, so a bad record before
/// the last is not a cut: reading on past it would silently fit a run with a hole in it, and
/// stopping there would pass a part of the run off as the whole.
pub fn read_log(bytes: &[u8]) -> Result<Log, ReadError> {
    let magic = mcap::MAGIC;
    if bytes.len() < magic.len() || &bytes[..magic.len()] != magic {
        return Err(ReadError::NotMcap(
            "it does not start with the MCAP magic".into(),
        ));
    }
    let complete = bytes.len() >= 2 * magic.len() && bytes.ends_with(magic);
    let end = if complete {
        bytes.len() - magic.len()
    } else {
        bytes.len()
    };
    let mut r = Reading::default();
    r.log.truncated = !complete;
    let mut pos = magic.len();
    let mut chunks = 0;
    loop {
        let offset = pos as u64;
        let Some((opcode, len)) = record_head(&bytes[..end], pos) else {
            let problem = if pos == end {
                "the file ends after a whole record, before the end of its data section".into()
            } else if bytes[pos] == op::CHUNK {
                format!("the file ends inside the head of chunk {chunks}")
            } else {
                format!(
                    "the file ends inside the head of a {}",
                    record_kind(bytes[pos])
                )
            };
            if complete {
                return Err(ReadError::BadRecord {
                    offset,
                    kind: "end of the data section".into(),
                    problem: format!("{problem}, yet it ends with the end magic"),
                });
            }
            r.log.damage = Some(format!("cut at byte {offset}: {problem}"));
            break;
        };
        let at = pos + RECORD_HEAD;
        let room = (end - at) as u64;
        if len > room {
            if complete {
                let problem = format!(
                    "it says it is {len} bytes long, but the file ends {room} bytes later (before its end magic)"
                );
                return Err(if opcode == op::CHUNK {
                    ReadError::BadChunk {
                        index: chunks,
                        offset,
                        compression: chunk_prefix(&bytes[at..end])
                            .map_or("", |(c, _)| c)
                            .to_string(),
                        problem,
                    }
                } else {
                    ReadError::BadRecord {
                        offset,
                        kind: record_kind(opcode),
                        problem,
                    }
                });
            }
            let what = if opcode == op::CHUNK {
                format!("in chunk {chunks}, {}", r.cut_chunk(&bytes[at..end]))
            } else {
                format!("in a {}", record_kind(opcode))
            };
            r.log.damage = Some(format!(
                "cut at byte {} {what} (the record starts at byte {offset})",
                bytes.len()
            ));
            break;
        }
        // len <= room, which is a usize.
        let next = at + len as usize;
        let body = &bytes[at..next];
        match opcode {
            op::CHUNK => {
                r.chunk(chunks, offset, body)?;
                chunks += 1;
            }
            op::DATA_END => {
                check_data_crc(bytes, pos, body)?;
                if !complete {
                    r.log.damage = Some(format!(
                        "cut at byte {} in the summary, after the data section: every message is here",
                        bytes.len()
                    ));
                }
                break;
            }
            op::SCHEMA | op::CHANNEL | op::MESSAGE | op::METADATA => {
                let rec = parse_record(opcode, body).map_err(|e| ReadError::BadRecord {
                    offset,
                    kind: record_kind(opcode),
                    problem: describe(&e),
                })?;
                r.take(rec).map_err(|problem| ReadError::BadRecord {
                    offset,
                    kind: record_kind(opcode),
                    problem,
                })?;
            }
            // The header, indexes, attachments and private records carry nothing read here.
            _ => {}
        }
        pos = next;
    }
    Ok(r.log)
}

/// The data end record at `pos` holds the CRC of every byte before it (0: not computed).
fn check_data_crc(bytes: &[u8], pos: usize, body: &[u8]) -> Result<(), ReadError> {
    let bad = |problem: String| ReadError::BadRecord {
        offset: pos as u64,
        kind: "data end record".into(),
        problem,
    };
    let saved = body
        .get(..4)
        .and_then(|b| b.try_into().ok())
        .map(u32::from_le_bytes)
        .ok_or_else(|| bad("it is shorter than its CRC".into()))?;
    let calculated = crc32fast::hash(&bytes[..pos]);
    if saved != 0 && saved != calculated {
        return Err(bad(format!(
            "the CRC of the data section before it does not match (stored {saved:08x}, computed {calculated:08x}): a record outside the chunks, or a chunk's header, is damaged"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::FileMetadata;
    use crate::topics::{Depth, Event, Level, Topic};
    use crate::writer::LogWriter;
    use std::cell::RefCell;
    use std::io::{Cursor, Seek, SeekFrom, Write};
    use std::rc::Rc;

    /// A cursor the test can look into while the writer owns it.
    #[derive(Clone, Default)]
    struct Shared(Rc<RefCell<Cursor<Vec<u8>>>>);
    impl Write for Shared {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            self.0.borrow_mut().write(b)
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    impl Seek for Shared {
        fn seek(&mut self, p: SeekFrom) -> std::io::Result<u64> {
            self.0.borrow_mut().seek(p)
        }
    }

    /// A log of `n` depth messages (and events, raw frames), flushed every `flush_every`;
    /// also the file length after each flush.
    fn sample_log(n: u64, flush_every: u64) -> (Vec<u8>, Vec<u64>) {
        let meta = FileMetadata {
            version: "test".into(),
            port: "/dev/null".into(),
            baud: "57600".into(),
            output_map: "{}".into(),
            params: "none".into(),
            ..FileMetadata::default()
        };
        let file = Shared::default();
        let mut w = LogWriter::new(file.clone(), &meta).unwrap();
        let mut flushed = Vec::new();
        for k in 0..n {
            let d = Depth {
                time_boot_ms: k * 100,
                pressure_pa: 1e5 + k as f64,
                depth_m: k as f64 * 0.01,
                signed: None,
            };
            w.write(
                Topic::Depth,
                1_000_000_000 + k * 100_000_000,
                k * 100_000_000,
                &d,
            )
            .unwrap();
            if k % 10 == 0 {
                w.write(
                    Topic::Event,
                    1_000_000_000 + k,
                    1_000_000_000 + k,
                    &Event {
                        level: Level::Info,
                        text: format!("k={k}"),
                    },
                )
                .unwrap();
            }
            w.write_raw(true, 5 + k, &[0xFD, k as u8, 1, 2]).unwrap();
            if flush_every > 0 && (k + 1) % flush_every == 0 {
                w.flush().unwrap();
                flushed.push(file.0.borrow().get_ref().len() as u64);
            }
        }
        w.finish().unwrap();
        let bytes = file.0.borrow().get_ref().clone();
        (bytes, flushed)
    }

    #[test]
    fn round_trip() {
        let (bytes, _) = sample_log(100, 0);
        let log = read_log(&bytes).unwrap();
        assert!(!log.truncated, "{:?}", log.damage);
        assert_eq!(log.topic("/vbs/depth").count(), 100);
        assert_eq!(log.topic("/vbs/event").count(), 10);
        assert_eq!(log.topic("/mavlink/raw").count(), 100);
        let d: Depth = serde_json::from_value(
            log.topic("/vbs/depth")
                .nth(7)
                .unwrap()
                .json
                .clone()
                .unwrap(),
        )
        .unwrap();
        assert_eq!(d.time_boot_ms, 700);
        assert_eq!(
            log.topic("/vbs/depth").nth(7).unwrap().publish_time,
            700_000_000
        );
        assert_eq!(log.metadata["vbs"]["baud"], "57600");
        assert_eq!(
            log.topic("/mavlink/raw").nth(3).unwrap().data,
            vec![0xFD, 3, 1, 2]
        );
    }

    #[test]
    fn a_cut_log_keeps_what_was_flushed() {
        let (bytes, flushed) = sample_log(100, 20);
        // Cut anywhere: every message flushed before the cut is there, in order.
        for cut in (16..bytes.len()).step_by(97).chain([bytes.len() - 1]) {
            let log = read_log(&bytes[..cut]).unwrap();
            assert!(log.truncated);
            let n = log.topic("/vbs/depth").count() as u64;
            let must = 20 * flushed.iter().filter(|&&f| f <= cut as u64).count() as u64;
            assert!(
                n >= must,
                "cut at {cut}: {n} depth messages, {must} flushed before"
            );
            for (k, r) in log.topic("/vbs/depth").enumerate() {
                assert_eq!(r.publish_time, k as u64 * 100_000_000);
            }
        }
        assert!(read_log(b"not an mcap file").is_err());
    }
}
