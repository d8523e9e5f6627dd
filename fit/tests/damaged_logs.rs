//! `vbs fit`'s reader fed truncated and bit-flipped logs (issue 20 item 3): the reader and the
//! extraction of the fit's data never panic and never hang; a file cut short is read up to the
//! cut; every refusal names what is wrong: the chunk or record and its byte offset (damage), the
//! topic and the time (a log the fit cannot use).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{log_of, plan, truth};
use proptest::prelude::*;
use vbs_fit::{LogError, extract};
use vbs_telemetry::{Compression, FileMetadata, LogWriter, ReadError, Topic, read_log};

/// A 20 s identification log of the model, written as the recorder writes it (0.5 s chunks,
/// `compression`), as bytes (made once per compression).
fn bytes(compression: Compression) -> Vec<u8> {
    static PLAIN: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    static ZSTD: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    let cell = if compression == Compression::None {
        &PLAIN
    } else {
        &ZSTD
    };
    cell.get_or_init(|| make(compression)).clone()
}

fn make(compression: Compression) -> Vec<u8> {
    let truth = truth();
    let mut plan = plan(&truth);
    plan.changes.retain(|c| c.t < 20.0);
    let log = log_of(&truth, &plan, 20.0, [2e-3, 2e-3, 1e-2], 7);
    let mut w = LogWriter::with_compression(
        std::io::Cursor::new(Vec::new()),
        &FileMetadata::default(),
        compression,
    )
    .unwrap();
    let mut last_flush = 0;
    for r in log
        .records
        .iter()
        .filter(|r| r.log_time < log.records[0].log_time + 20_000_000_000)
    {
        let topic = Topic::from_name(&r.topic).unwrap();
        let json = serde_json::to_vec(r.json.as_ref().unwrap()).unwrap();
        w.write_json_bytes(topic, r.log_time, r.publish_time, &json)
            .unwrap();
        if r.log_time - last_flush > 500_000_000 {
            w.flush().unwrap();
            last_flush = r.log_time;
        }
    }
    w.finish().unwrap().into_inner()
}

fn check(b: &[u8]) -> Result<(), TestCaseError> {
    let params = vbs_model::params::Params::demo_platform().unwrap();
    match read_log(b) {
        Ok(log) => match extract(&log, &params) {
            Ok(d) => {
                prop_assert!(d.depth.t.windows(2).all(|w| w[0] <= w[1]));
                prop_assert!(d.depth.v.iter().all(|x| x.is_finite()));
            }
            Err(e) => {
                let m = e.to_string();
                match &e {
                    LogError::MissingTopic { topic } => prop_assert!(m.contains(topic.as_str())),
                    LogError::NotFinite { topic, .. }
                    | LogError::TimeBackwards { topic, .. }
                    | LogError::Gap { topic, .. } => {
                        prop_assert!(m.contains(topic.as_str()) && m.contains(" s"), "{m}")
                    }
                    LogError::Empty(_) => prop_assert!(m.contains("no usable message"), "{m}"),
                }
            }
        },
        Err(e) => {
            let m = e.to_string();
            match e {
                ReadError::NotMcap(_) => prop_assert!(m.starts_with("not an MCAP file"), "{m}"),
                ReadError::BadChunk { offset, .. } | ReadError::BadRecord { offset, .. } => {
                    prop_assert!(m.contains(&format!("byte {offset}")), "{m}")
                }
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 120, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_log_cut_anywhere_is_read_up_to_the_cut_or_refused_naming_why(
        zstd in any::<bool>(),
        cut in 0.0f64..1.0,
    ) {
        let b = bytes(if zstd { Compression::Zstd } else { Compression::None });
        let n = (cut * b.len() as f64) as usize;
        check(&b[..n])?;
    }

    #[test]
    fn a_log_with_flipped_bits_is_read_or_refused_naming_where(
        zstd in any::<bool>(),
        flips in prop::collection::vec((0.0f64..1.0, 0u8..8), 1..8),
    ) {
        let mut b = bytes(if zstd { Compression::Zstd } else { Compression::None });
        for (at, bit) in flips {
            let i = ((at * b.len() as f64) as usize).min(b.len() - 1);
            b[i] ^= 1 << bit;
        }
        check(&b)?;
    }
}
