//! `vbs fit` of logs from other MCAP writers: the simulated identification run re-written
//! uncompressed, zstd and lz4 by the Python `mcap` writer (tests/interop/rewrite_mcap.py) and by
//! our writer fits to the same values, bit for bit (the same message bytes and times in the
//! same order are the same data); a damaged chunk of a compressed file is exit 2 naming the
//! chunk, its byte and its compression; a file cut short is fitted on what it holds.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use serde_json::Value;
use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use vbs_telemetry::{Compression, FileMetadata, LogWriter, RAW_RX, RAW_TX, Topic, read_log};

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(rel)
}

fn vbs(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vbs"))
        .args(args)
        .output()
        .expect("vbs runs")
}

/// The test venv's Python: `VBS_PYTHON`, else `<repo>/.venv/bin/python`; panics with what to
/// run if neither exists (these tests must not be skipped silently).
fn python() -> PathBuf {
    let p = std::env::var_os("VBS_PYTHON").map_or_else(|| repo(".venv/bin/python"), PathBuf::from);
    assert!(
        p.exists(),
        "no Python at {}: set VBS_PYTHON or run ./scripts/python-env.sh",
        p.display()
    );
    p
}

/// One directory for this test binary, and in it the simulated identification run (made
/// once): `vbs simulate` of the shipped scenario on the demo platform, as the README shows.
fn simulated() -> &'static (PathBuf, PathBuf) {
    static RUN: OnceLock<(PathBuf, PathBuf)> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("vbs-interop-test-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let log = dir.join("run.mcap");
        let o = vbs(&[
            "simulate",
            "--scenario",
            repo("data/identification_scenario.toml").to_str().unwrap(),
            "--params",
            repo("data/demo_platform.toml").to_str().unwrap(),
            "--out",
            log.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (dir, log)
    })
}

/// `vbs fit LOG --json` on the demo platform; its exit code and JSON (without the wall time).
fn fit(log: &Path) -> (Option<i32>, Value, String) {
    let o = vbs(&[
        "fit",
        log.to_str().unwrap(),
        "--params",
        repo("data/demo_platform.toml").to_str().unwrap(),
        "--no-plot",
        "--json",
        "--quiet",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr).to_string();
    let mut v: Value = serde_json::from_slice(&o.stdout).unwrap_or(Value::Null);
    if let Some(m) = v.as_object_mut() {
        m.remove("wall_time_s");
    }
    (o.status.code(), v, stderr)
}

/// Re-write `src` with the Python `mcap` writer (1 MiB chunks, its default).
fn python_rewrite(src: &Path, out: &Path, compression: &str) {
    let o = Command::new(python())
        .arg(repo("tests/interop/rewrite_mcap.py"))
        .args([src, out])
        .args(["--compression", compression])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Re-write `src` with our writer: every message's bytes and times, the metadata.
fn our_rewrite(src: &Path, out: &Path, compression: Compression) {
    let log = read_log(&std::fs::read(src).unwrap()).unwrap();
    let meta = FileMetadata::from_record(&log.metadata["vbs"]);
    let mut w = LogWriter::with_compression(Cursor::new(Vec::new()), &meta, compression).unwrap();
    for (k, r) in log.records.iter().enumerate() {
        match r.topic.as_str() {
            RAW_RX | RAW_TX => w.write_raw(r.topic == RAW_RX, r.log_time, &r.data).unwrap(),
            t => {
                let topic = Topic::from_name(t).unwrap_or_else(|| panic!("topic {t}"));
                w.write_json_bytes(topic, r.log_time, r.publish_time, &r.data)
                    .unwrap();
            }
        }
        // A chunk a second of a 20 Hz log, as the recorder's flushes make.
        if k % 500 == 499 {
            w.flush().unwrap();
        }
    }
    std::fs::write(out, w.finish().unwrap().into_inner()).unwrap();
}

/// The chunk records of an MCAP file (from the format: opcode 0x06, u64 length; in the body
/// three u64, a u32 CRC, the compression string, the u64 size of the data that follows).
#[derive(Debug, Clone)]
struct ChunkAt {
    offset: usize,
    len: usize,
    compression: String,
    data_at: usize,
    data_len: usize,
}

fn chunks(b: &[u8]) -> Vec<ChunkAt> {
    let u64_at = |at: usize| u64::from_le_bytes(b[at..at + 8].try_into().unwrap()) as usize;
    let mut out = Vec::new();
    let mut pos = 8;
    while pos + 9 <= b.len() && b[pos] != 0x0F {
        let len = u64_at(pos + 1);
        if b[pos] == 0x06 {
            let at = pos + 9 + 28;
            let n = u32::from_le_bytes(b[at..at + 4].try_into().unwrap()) as usize;
            let compression = String::from_utf8(b[at + 4..at + 4 + n].to_vec()).unwrap();
            let data_at = at + 4 + n + 8;
            out.push(ChunkAt {
                offset: pos,
                len,
                compression,
                data_at,
                data_len: u64_at(data_at - 8),
            });
        }
        pos += 9 + len;
    }
    out
}

#[test]
fn the_same_log_from_any_writer_and_compression_fits_to_the_same_values_bit_for_bit() {
    let (dir, log) = simulated();
    let (code, want, err) = fit(log);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(want["converged"], true);
    let mut files: BTreeMap<String, (PathBuf, &str)> = BTreeMap::new();
    for c in ["none", "zstd", "lz4"] {
        let p = dir.join(format!("python_{c}.mcap"));
        python_rewrite(log, &p, c);
        files.insert(format!("python {c}"), (p, c));
    }
    for c in Compression::ALL {
        let p = dir.join(format!("ours_{}.mcap", c.name()));
        our_rewrite(log, &p, c);
        files.insert(format!("ours {}", c.name()), (p, c.name()));
    }
    for (who, (path, c)) in &files {
        // Each file is what it says: every chunk compressed so, several chunks.
        let cs = chunks(&std::fs::read(path).unwrap());
        let name = if *c == "none" { "" } else { c };
        assert!(cs.len() >= 3, "{who}: {} chunks", cs.len());
        assert!(cs.iter().all(|k| k.compression == name), "{who}: {cs:?}");
        let (code, v, err) = fit(path);
        assert_eq!(code, Some(0), "{who}: {err}");
        assert_eq!(v, want, "{who}: not the fit of the original log");
    }
}

fn refused(path: &Path, needles: &[&str]) {
    let (code, v, err) = fit(path);
    assert_eq!(code, Some(2), "{}: {err}", path.display());
    assert_eq!(v, Value::Null, "nothing on stdout when refusing");
    assert!(!err.contains("cut before its first message"), "{err}");
    for n in needles {
        assert!(
            err.contains(n),
            "{}: stderr lacks {n:?}: {err}",
            path.display()
        );
    }
}

#[test]
fn a_damaged_chunk_is_exit_2_naming_it_and_a_cut_file_is_fitted_on_what_it_holds() {
    let (dir, log) = simulated();
    let zstd = dir.join("damage_src_zstd.mcap");
    python_rewrite(log, &zstd, "zstd");
    let lz4 = dir.join("damage_src_lz4.mcap");
    python_rewrite(log, &lz4, "lz4");
    let bytes = std::fs::read(&zstd).unwrap();
    let cs = chunks(&bytes);
    assert!(cs.len() >= 3);

    // A byte changed in the middle of chunk 1's zstd data.
    let mut b = bytes.clone();
    b[cs[1].data_at + cs[1].data_len / 2] ^= 0x5A;
    let p = dir.join("flipped.mcap");
    std::fs::write(&p, &b).unwrap();
    let at = format!("at byte {}", cs[1].offset);
    refused(&p, &["flipped.mcap", "chunk 1", &at, "zstd", "damaged"]);

    // Chunk 2's lz4 data cut short (its lengths made to agree, so the file still lines up).
    let lb = std::fs::read(&lz4).unwrap();
    let lc = &chunks(&lb)[2];
    let cut = 1000;
    let mut b = lb[..lc.data_at + lc.data_len - cut].to_vec();
    b.extend_from_slice(&lb[lc.data_at + lc.data_len..]);
    b[lc.offset + 1..lc.offset + 9].copy_from_slice(&((lc.len - cut) as u64).to_le_bytes());
    b[lc.data_at - 8..lc.data_at].copy_from_slice(&((lc.data_len - cut) as u64).to_le_bytes());
    let p = dir.join("cut_chunk.mcap");
    std::fs::write(&p, &b).unwrap();
    refused(&p, &["chunk 2", "lz4"]);

    // A compression no reader knows.
    let mut b = bytes.clone();
    let name_at = cs[0].data_at - 8 - 4;
    b[name_at..name_at + 4].copy_from_slice(b"zstx");
    let p = dir.join("unknown.mcap");
    std::fs::write(&p, &b).unwrap();
    refused(
        &p,
        &["chunk 0", "compression \"zstx\"", "none, zstd and lz4"],
    );

    // The same zstd file cut in its last chunk (a copy stopped short): the chunks before the
    // cut are fitted, with the warning that the log was cut.
    let last = cs.last().unwrap();
    let p = dir.join("cut_file.mcap");
    std::fs::write(&p, &bytes[..last.offset + last.len / 2]).unwrap();
    let (_, v, err) = fit(&p);
    let warned = v["warnings"]
        .as_array()
        .unwrap_or_else(|| panic!("{err}"))
        .iter()
        .any(|w| w.as_str().unwrap().contains("cut short"));
    assert!(warned, "{v}");
    let n = v["samples"]["depth"].as_u64().unwrap();
    let whole = read_log(&std::fs::read(log).unwrap()).unwrap();
    let all = whole.topic("/vbs/depth").count() as u64;
    // Every chunk but the last is there: most of the run, not all of it.
    assert!(n < all && n * 2 > all, "{n} of {all} depth samples");
}
