//! Reading a log, also one cut short (a killed recording): everything up to the damage is
//! returned and the log says it was truncated.

use mcap::read::{LinearReader, MessageStream, Options};
use mcap::records::Record as McapRecord;
use std::collections::BTreeMap;

/// Why a log cannot be read at all.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// Not an MCAP file.
    #[error("not an MCAP file: {0}")]
    NotMcap(String),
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
    /// The file ends early or damaged (what was read before is here).
    pub truncated: bool,
    /// What stopped the reading, if it did not reach a proper end.
    pub damage: Option<String>,
}

impl Log {
    /// The messages of a topic.
    pub fn topic<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Record> + 'a {
        self.records.iter().filter(move |r| r.topic == name)
    }
}

/// Read a whole log held in memory.
pub fn read_log(bytes: &[u8]) -> Result<Log, ReadError> {
    if bytes.len() < 8 || &bytes[..8] != mcap::MAGIC {
        return Err(ReadError::NotMcap(
            "it does not start with the MCAP magic".into(),
        ));
    }
    let mut log = Log::default();
    let complete = bytes.len() >= 16 && &bytes[bytes.len() - 8..] == mcap::MAGIC;
    // Read up to the data end either way; a file without its end magic is a cut one.
    let options = Options::IgnoreEndMagic;
    log.truncated = !complete;
    match MessageStream::new_with_options(bytes, options.into()) {
        Ok(stream) => {
            for m in stream {
                match m {
                    Ok(m) => {
                        let json = if m.channel.message_encoding == "json" {
                            serde_json::from_slice(&m.data).ok()
                        } else {
                            None
                        };
                        log.records.push(Record {
                            topic: m.channel.topic.clone(),
                            log_time: m.log_time,
                            publish_time: m.publish_time,
                            json,
                            data: m.data.into_owned(),
                        });
                    }
                    Err(e) => {
                        log.truncated = true;
                        log.damage = Some(e.to_string());
                        break;
                    }
                }
            }
        }
        Err(e) => {
            log.truncated = true;
            log.damage = Some(e.to_string());
        }
    }
    if let Ok(reader) = LinearReader::new_with_options(bytes, options.into()) {
        for r in reader {
            match r {
                Ok(McapRecord::Metadata(m)) => {
                    log.metadata.insert(m.name, m.metadata);
                }
                Ok(_) => {}
                Err(_) => break,
            }
        }
    }
    Ok(log)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topics::{Depth, Event, Level, Topic};
    use crate::writer::{FileMetadata, LogWriter};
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
