//! `vbs-bridge replay LOG.mcap --live [ADDR]`: a recorded log served to Foxglove as it was
//! recorded, at its own pace (`--speed X` times faster), the model beside it with `--params`
//! (recomputed: the log's own model topics are then not served), for looking at yesterday's
//! runs as if live. The messages keep their log times. The summary JSON on stdout.

use super::{Failure, check_speed, load_params, stop_flag, usage, work};
use crate::cli::ReplayArgs;
use serde::Serialize;
use std::io::Write;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};
use vbs_bridge::live::{Live, LiveModel};
use vbs_telemetry::Topic;

/// The summary JSON.
#[derive(Debug, Serialize)]
pub struct ReplayReport {
    /// The log.
    pub log: String,
    /// Messages of the log served (its /vbs/* topics).
    pub messages: u64,
    /// The log's span, first message to last [s of log time].
    pub log_span_s: f64,
    /// The host's time the replay took [s].
    pub duration_host_s: f64,
    /// Whether it was stopped before the end (Ctrl-C).
    pub stopped: bool,
    /// The model ran beside it (`--params`).
    pub model: bool,
    /// Where it served (`ws://ADDR`).
    pub live_addr: String,
    /// Messages handed to the viewers (the log's and the model's).
    pub live_published_messages: u64,
    /// Messages not served because the queue to the server was full (a replay faster than
    /// the viewers take it).
    pub live_dropped_messages: u64,
}

/// Run `vbs-bridge replay`.
pub fn run(a: &ReplayArgs) -> Result<(), Failure> {
    check_speed(a.speed, "a factor in (0, 1000] (1: as recorded)")?;
    let bytes = std::fs::read(&a.log)
        .map_err(|e| usage(format!("{}: cannot read it: {e}", a.log.display())))?;
    let log = vbs_telemetry::read_log(&bytes)
        .map_err(|e| usage(format!("{}: not a readable MCAP log: {e}", a.log.display())))?;
    let model = match &a.params {
        Some(p) => {
            let loaded = load_params(Some(p), &a.sets)?;
            Some(
                LiveModel::new(loaded.params)
                    .map_err(|e| usage(format!("--params: the model cannot run: {e}")))?,
            )
        }
        None => None,
    };
    let with_model = model.is_some();
    let records: Vec<_> = log
        .records
        .iter()
        .filter_map(|r| {
            let t = Topic::from_name(&r.topic)?;
            // Recomputed with --params: the log's own model topics are left out.
            if with_model && (Topic::MODEL.contains(&t)) {
                return None;
            }
            let json = serde_json::to_vec(r.json.as_ref()?).ok()?;
            Some((t, r.log_time, r.publish_time, json))
        })
        .collect();
    let mut sorted = records;
    sorted.sort_by_key(|r| r.1);
    let mut live = Live::start(a.live).map_err(usage)?;
    eprintln!(
        "vbs-bridge: live: serving ws://{} (Foxglove: Open connection, Foxglove WebSocket); {} messages of {}",
        live.addr(),
        sorted.len(),
        a.log.display()
    );
    let mut tap = live.tap(model);
    let stop = stop_flag()?;
    let start = Instant::now();
    let lt0 = sorted.first().map_or(0, |r| r.1);
    let mut stopped = false;
    let mut extra = Vec::new();
    let mut served = 0;
    for (t, lt, pt, json) in &sorted {
        let due = Duration::from_secs_f64((lt - lt0) as f64 * 1e-9 / a.speed);
        while let Some(wait) = due.checked_sub(start.elapsed()) {
            if stop.load(Ordering::Relaxed) {
                break;
            }
            std::thread::sleep(wait.min(Duration::from_millis(100)));
        }
        if stop.load(Ordering::Relaxed) {
            stopped = true;
            break;
        }
        tap.written(*t, *lt, *pt, json, &mut extra);
        extra.clear();
        served += 1;
    }
    tap.finish(&mut extra);
    drop(tap);
    // (The latencies of the live report run from the log's own times: not reported here.)
    let fed = live.finish();
    let report = ReplayReport {
        log: a.log.display().to_string(),
        messages: served,
        log_span_s: sorted.last().map_or(0.0, |r| (r.1 - lt0) as f64 * 1e-9),
        duration_host_s: start.elapsed().as_secs_f64(),
        stopped,
        model: with_model,
        live_addr: fed.live_addr,
        live_published_messages: fed.live_published_messages,
        live_dropped_messages: fed.live_dropped_messages,
    };
    let json = serde_json::to_string(&report).map_err(work)?;
    let mut out = std::io::stdout();
    let _ = writeln!(out, "{json}").and_then(|()| out.flush());
    Ok(())
}
