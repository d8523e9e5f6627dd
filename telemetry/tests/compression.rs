//! Logs of any chunk compression read alike; a file cut short keeps what it holds, a damaged
//! one is an error naming the chunk (see the reader's rule: only the last record of a file
//! without its end magic is taken for a cut).
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::io::{Cursor, Seek, SeekFrom, Write};
use std::rc::Rc;
use vbs_telemetry::{
    Compression, Depth, Event, FileMetadata, Level, Log, LogWriter, ReadError, Topic, read_log,
};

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

/// A log of `n` depth messages, an event every 10 and a raw frame each, flushed every
/// `flush_every` (0: never); also the file's length and the message count at each flush.
fn sample(c: Compression, n: u64, flush_every: u64) -> (Vec<u8>, Vec<(usize, usize)>) {
    let meta = FileMetadata {
        version: "test".into(),
        port: "/dev/null".into(),
        baud: "57600".into(),
        output_map: "{}".into(),
        params: "none".into(),
        ..FileMetadata::default()
    };
    let file = Shared::default();
    let mut w = LogWriter::with_compression(file.clone(), &meta, c).unwrap();
    let mut flushed = Vec::new();
    let mut messages = 0;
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
        messages += 1;
        if k % 10 == 0 {
            let e = Event {
                level: Level::Info,
                text: format!("k={k}"),
            };
            w.write(Topic::Event, 1_000_000_000 + k, 1_000_000_000 + k, &e)
                .unwrap();
            messages += 1;
        }
        w.write_raw(true, 5 + k, &[0xFD, k as u8, 1, 2]).unwrap();
        messages += 1;
        if flush_every > 0 && (k + 1) % flush_every == 0 {
            w.flush().unwrap();
            flushed.push((file.0.borrow().get_ref().len(), messages));
        }
    }
    w.finish().unwrap();
    let bytes = file.0.borrow().get_ref().clone();
    (bytes, flushed)
}

/// A chunk record of a file: where it starts, its length field, its compression, where its
/// data starts and how long that is (from the MCAP format: opcode 0x06, u64 length; header
/// of three u64, a u32 CRC, the compression string, the u64 compressed size).
#[derive(Debug, Clone)]
struct ChunkAt {
    offset: usize,
    len: u64,
    compression: String,
    data_at: usize,
    data_len: usize,
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().unwrap())
}

fn chunks(b: &[u8]) -> Vec<ChunkAt> {
    let mut out = Vec::new();
    let mut pos = 8;
    while pos + 9 <= b.len() - 8 && b[pos] != 0x0F {
        let len = u64_at(b, pos + 1);
        if b[pos] == 0x06 {
            let body = pos + 9;
            let n = u32::from_le_bytes(b[body + 28..body + 32].try_into().unwrap()) as usize;
            let compression = String::from_utf8(b[body + 32..body + 32 + n].to_vec()).unwrap();
            let data_at = body + 32 + n + 8;
            let data_len = u64_at(b, data_at - 8) as usize;
            out.push(ChunkAt {
                offset: pos,
                len,
                compression,
                data_at,
                data_len,
            });
        }
        pos += 9 + len as usize;
    }
    out
}

fn mcap_name(c: Compression) -> &'static str {
    match c {
        Compression::None => "",
        other => other.name(),
    }
}

/// The messages of a log as (topic, log time, publish time, bytes), in file order.
fn messages(log: &Log) -> Vec<(String, u64, u64, Vec<u8>)> {
    log.records
        .iter()
        .map(|r| (r.topic.clone(), r.log_time, r.publish_time, r.data.clone()))
        .collect()
}

fn bad_chunk(r: Result<Log, ReadError>) -> (usize, u64, String, String, String) {
    match r {
        Err(e @ ReadError::BadChunk { .. }) => {
            let text = e.to_string();
            let ReadError::BadChunk {
                index,
                offset,
                compression,
                problem,
            } = e
            else {
                unreachable!()
            };
            (index, offset, compression, problem, text)
        }
        other => panic!("expected a damaged chunk, got {other:?}"),
    }
}

#[test]
fn every_compression_reads_back_the_same_messages_and_metadata() {
    let (plain, _) = sample(Compression::None, 6000, 500);
    let want = read_log(&plain).unwrap();
    assert!(!want.truncated, "{:?}", want.damage);
    assert_eq!(want.records.len(), 6000 + 600 + 6000);
    for c in Compression::ALL {
        let (bytes, _) = sample(c, 6000, 500);
        let cs = chunks(&bytes);
        // A flush every 500 samples (about 70 kB): 12 chunks, each compressed as asked.
        assert_eq!(cs.len(), 12, "{c:?}");
        assert!(cs.iter().all(|k| k.compression == mcap_name(c)), "{cs:?}");
        let log = read_log(&bytes).unwrap();
        assert!(!log.truncated, "{c:?}: {:?}", log.damage);
        assert_eq!(messages(&log), messages(&want), "{c:?}");
        assert_eq!(log.metadata, want.metadata);
        assert_eq!(log.metadata["vbs"]["baud"], "57600");
        if c != Compression::None {
            // JSON of slowly changing numbers and short frames: at least 2 times smaller.
            assert!(
                bytes.len() * 2 < plain.len(),
                "{c:?}: {} vs {}",
                bytes.len(),
                plain.len()
            );
        }
    }
}

#[test]
fn a_cut_log_keeps_every_chunk_before_the_cut_whatever_its_compression() {
    for c in Compression::ALL {
        let (bytes, flushed) = sample(c, 600, 50);
        let cs = chunks(&bytes);
        let full = read_log(&bytes).unwrap();
        let mut inside_a_chunk_gained = false;
        for cut in (16..bytes.len()).step_by(331).chain([bytes.len() - 1]) {
            let log = read_log(&bytes[..cut]).unwrap();
            assert!(log.truncated, "{c:?} cut at {cut}");
            assert!(log.damage.is_some());
            let n = log.records.len();
            // Every message flushed before the cut is there, and they are the file's first.
            let must = flushed
                .iter()
                .filter(|(len, _)| *len <= cut)
                .map(|(_, m)| *m)
                .max()
                .unwrap_or(0);
            assert!(
                n >= must,
                "{c:?} cut at {cut}: {n} messages, {must} flushed"
            );
            assert_eq!(messages(&log), messages(&full)[..n].to_vec(), "{c:?}");
            // Cut inside a chunk: an uncompressed one gives its whole records, a compressed
            // one nothing (it is read whole or not at all).
            if let Some(k) = cs
                .iter()
                .position(|k| k.offset < cut && cut < k.offset + 9 + k.len as usize)
            {
                if c == Compression::None {
                    inside_a_chunk_gained |= n > must;
                } else {
                    assert_eq!(n, must, "{c:?} cut at {cut} in chunk {k}");
                }
                assert!(
                    log.damage.as_ref().unwrap().contains(&format!("chunk {k}")),
                    "{:?}",
                    log.damage
                );
            }
        }
        if c == Compression::None {
            assert!(
                inside_a_chunk_gained,
                "a cut uncompressed chunk gives its records"
            );
        }
    }
}

/// `bytes` with chunk `k`'s data edited by `f` (which may change its length: the record's and
/// the data's length fields follow).
fn edit_chunk(bytes: &[u8], k: usize, f: impl Fn(&mut Vec<u8>)) -> Vec<u8> {
    let c = &chunks(bytes)[k];
    let mut data = bytes[c.data_at..c.data_at + c.data_len].to_vec();
    f(&mut data);
    let delta = data.len() as i64 - c.data_len as i64;
    let mut out = bytes[..c.data_at].to_vec();
    out[c.offset + 1..c.offset + 9].copy_from_slice(&((c.len as i64 + delta) as u64).to_le_bytes());
    out[c.data_at - 8..c.data_at].copy_from_slice(&(data.len() as u64).to_le_bytes());
    out.extend_from_slice(&data);
    out.extend_from_slice(&bytes[c.data_at + c.data_len..]);
    out
}

#[test]
fn a_damaged_chunk_is_an_error_naming_it_in_a_whole_file_and_in_a_cut_one() {
    for c in Compression::ALL {
        let (bytes, _) = sample(c, 3000, 500);
        let cs = chunks(&bytes);
        assert_eq!(cs.len(), 6);
        let name = mcap_name(c);
        // One byte changed in the middle of chunk 2's data.
        let flipped = edit_chunk(&bytes, 2, |d| {
            let m = d.len() / 2;
            d[m] ^= 0x5A;
        });
        // The file cut in chunk 4: chunk 2 is not at the cut, so it is still damage.
        let cut = &flipped[..cs[4].offset + 100];
        for (what, file) in [("whole", &flipped[..]), ("cut", cut)] {
            let (index, offset, compression, problem, text) = bad_chunk(read_log(file));
            assert_eq!(index, 2, "{c:?} {what}");
            assert_eq!(offset, cs[2].offset as u64);
            assert_eq!(compression, name);
            // Uncompressed data fails the chunk's CRC; zstd and lz4 frames carry checks of
            // their own and may already fail to decode.
            assert!(
                problem.contains("CRC does not match")
                    || (c != Compression::None && problem.contains("does not decompress")),
                "{c:?} {what}: {problem}"
            );
            for needle in [
                "chunk 2".to_string(),
                format!("at byte {}", cs[2].offset),
                "damaged".to_string(),
            ] {
                assert!(text.contains(&needle), "{text:?} lacks {needle:?}");
            }
        }
        if c == Compression::None {
            continue;
        }
        // The compressed data cut short inside the chunk, the lengths made to agree.
        let short = edit_chunk(&bytes, 3, |d| d.truncate(d.len() - 40));
        let (index, _, compression, problem, _) = bad_chunk(read_log(&short));
        assert_eq!((index, compression.as_str()), (3, name));
        assert!(
            problem.contains("cut short") || problem.contains("does not decompress"),
            "{c:?}: {problem}"
        );
        // An unknown compression: named, with what is known.
        let mut unknown = bytes.clone();
        let at = cs[1].data_at - 8 - name.len();
        unknown[at..at + name.len()].copy_from_slice(&b"brotli"[..name.len()]);
        let (index, _, compression, problem, text) = bad_chunk(read_log(&unknown));
        assert_eq!(index, 1);
        assert_eq!(compression, "brotli"[..name.len()]);
        assert!(problem.contains("none, zstd and lz4"), "{problem}");
        assert!(
            text.contains(&format!("compression {compression:?}")),
            "{text}"
        );
    }
}

#[test]
fn in_a_whole_file_a_record_past_the_end_or_a_bad_data_section_is_damage() {
    let (bytes, _) = sample(Compression::Zstd, 3000, 500);
    let cs = chunks(&bytes);
    // Chunk 5's length made to run past the end: in a file with its end magic this is damage;
    // without the magic it is where the file was cut (the reader cannot tell the two apart
    // there, so the file keeps chunks 0 to 4 and says it was cut).
    let mut long = bytes.clone();
    long[cs[5].offset + 1..cs[5].offset + 9].copy_from_slice(&(bytes.len() as u64).to_le_bytes());
    let (index, _, compression, problem, _) = bad_chunk(read_log(&long));
    assert_eq!((index, compression.as_str()), (5, "zstd"));
    assert!(problem.contains("the file ends"), "{problem}");
    let cut = read_log(&long[..long.len() - 8]).unwrap();
    assert!(cut.truncated);
    let whole = read_log(&bytes).unwrap();
    let in_first_five: usize = 5 * (500 + 50 + 500);
    assert_eq!(messages(&cut), messages(&whole)[..in_first_five].to_vec());
    // The metadata record (outside the chunks) changed: the data section's CRC says so.
    let at = bytes.windows(5).position(|w| w == b"57600").unwrap();
    let mut meta = bytes.clone();
    meta[at + 4] = b'1';
    match read_log(&meta) {
        Err(ReadError::BadRecord { kind, problem, .. }) => {
            assert_eq!(kind, "data end record");
            assert!(problem.contains("CRC"), "{problem}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn messages_outside_chunks_are_read_too() {
    // Another writer's unchunked file (the `mcap` crate without chunks).
    let mut w = mcap::WriteOptions::new()
        .use_chunks(false)
        .create(Cursor::new(Vec::new()))
        .unwrap();
    let s = w.add_schema("vbs.Depth", "jsonschema", b"{}").unwrap();
    let ch = w
        .add_channel(s, "/vbs/depth", "json", &BTreeMap::new())
        .unwrap();
    for k in 0..5u64 {
        let msg = format!(r#"{{"time_boot_ms":{k},"pressure_pa":1.0,"depth_m":{k}}}"#);
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id: ch,
                sequence: k as u32,
                log_time: k,
                publish_time: k,
            },
            msg.as_bytes(),
        )
        .unwrap();
    }
    w.finish().unwrap();
    let bytes = w.into_inner().into_inner();
    assert!(chunks(&bytes).is_empty());
    let log = read_log(&bytes).unwrap();
    assert!(!log.truncated);
    let depths: Vec<f64> = log
        .topic("/vbs/depth")
        .map(|r| r.json.as_ref().unwrap()["depth_m"].as_f64().unwrap())
        .collect();
    assert_eq!(depths, [0.0, 1.0, 2.0, 3.0, 4.0]);
}
