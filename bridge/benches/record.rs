//! Decoding plus MCAP writing from an in-memory byte stream: the recorder's core on a
//! realistic telemetry mix (per second of the virtual vehicle: 20 ATTITUDE, 10
//! SCALED_PRESSURE2, 10 BATTERY_STATUS, 5 SERVO_OUTPUT_RAW, 1 HEARTBEAT), each frame decoded
//! to its topic and written twice (raw and JSON). Target: ≥ 500 000 messages/s on one core.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::io::Cursor;
use vbs_bridge::decode::LinkModel;
use vbs_bridge::record::{Recorder, RecorderConfig};
use vbs_bridge::sim_vehicle::{SimConfig, VirtualVehicle};
use vbs_model::params::Params;
use vbs_telemetry::FileMetadata;

/// `seconds` of the virtual vehicle's telemetry, and its frame count.
fn stream(seconds: f64) -> (Vec<u8>, u64) {
    let mut v = VirtualVehicle::new(&SimConfig::new(Params::demo_platform().unwrap())).unwrap();
    v.advance(seconds).unwrap();
    let n = v.stats.sent;
    (v.take_output(), n)
}

fn bench(c: &mut Criterion) {
    let (bytes, frames) = stream(2000.0);
    let model = LinkModel::from_params(&Params::demo_platform().unwrap(), None);
    let meta = FileMetadata::default();
    let mut g = c.benchmark_group("record");
    g.throughput(Throughput::Elements(frames));
    g.sample_size(20);
    g.bench_function(format!("decode_and_write_{frames}_frames"), |b| {
        b.iter(|| {
            let out = Cursor::new(Vec::with_capacity(bytes.len() * 3));
            let mut rec = Recorder::new(out, &meta, RecorderConfig::new(model.clone()), 0).unwrap();
            for (k, chunk) in bytes.chunks(4096).enumerate() {
                rec.receive(k as f64 * 1e-3, chunk).unwrap();
            }
            let (w, _) = rec.finish(1.0).unwrap();
            black_box(w.into_inner().len())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
