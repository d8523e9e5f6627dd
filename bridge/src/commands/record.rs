//! `vbs-bridge record`: a MAVLink link recorded to MCAP, optionally running a plan
//! (docs/interfaces.md §5.1). [`RecordSetup::from_args`] checks every option and reads every
//! file before the port is opened; [`run`] records; [`Report`] is the summary on stdout.

use super::{Failure, check, check_speed, load_params, signing_key, stop_flag, usage, work};
use crate::cli::{LinkArgs, RecordArgs};
use serde::Serialize;
use std::io::{BufWriter, IsTerminal, Write};
use vbs_bridge::background::BackgroundFile;
use vbs_bridge::decode::LinkModel;
use vbs_bridge::plan::Plan;
use vbs_bridge::port::{SerialConnector, discard_input, open_serial};
use vbs_bridge::record::{
    Clock, HostClock, Recorder, RecorderConfig, SessionOptions, Status, Summary, Telemetry,
    run_session,
};
use vbs_telemetry::FileMetadata;

/// A recording, checked: what to ask of the link, the log's metadata, where it goes.
pub struct RecordSetup {
    /// The recorder's configuration (the output map, the plan, the rates, signing…).
    pub recorder: RecorderConfig,
    /// The log's metadata: how it was made.
    pub meta: FileMetadata,
    /// The session's options (the duration in host seconds).
    pub session: SessionOptions,
    /// The parameter set of `--params` (with its `--set`s), when one was given: `--live` runs
    /// its model beside the vehicle.
    pub model_params: Option<vbs_model::params::Params>,
}

/// `--rate MESSAGE=HZ` over the defaults.
fn rates(args: &[String]) -> Result<Vec<(Telemetry, f64)>, Failure> {
    let mut rates = vbs_bridge::record::DEFAULT_RATES.to_vec();
    for r in args {
        let bad = |why: &str| {
            usage(format!(
                "--rate {r}: {why} (allowed: MESSAGE=HZ, MESSAGE one of {}, HZ ≥ 0)",
                Telemetry::ALL.map(Telemetry::name).join(", ")
            ))
        };
        let (name, hz) = r.split_once('=').ok_or_else(|| bad("not MESSAGE=HZ"))?;
        let msg = Telemetry::parse(name).ok_or_else(|| bad("not a message asked for"))?;
        let hz: f64 = hz.trim().parse().map_err(|_| bad("HZ is not a number"))?;
        if !(0.0..=400.0).contains(&hz) {
            return Err(bad("HZ out of range (0-400)"));
        }
        match rates.iter_mut().find(|(m, _)| *m == msg) {
            Some(e) => e.1 = hz,
            None => rates.push((msg, hz)),
        }
    }
    Ok(rates)
}

impl RecordSetup {
    /// Every option checked and every file read (the parameters, the plan, the key), nothing
    /// opened.
    pub fn from_args(r: &RecordArgs) -> Result<Self, Failure> {
        Self::from_link(&r.link, r.duration, r.script.as_deref())
    }

    /// The link's options checked and every file read (the parameters, the plan `script`,
    /// the key), nothing opened; `duration` in vehicle seconds.
    pub fn from_link(
        a: &LinkArgs,
        duration: Option<f64>,
        script: Option<&std::path::Path>,
    ) -> Result<Self, Failure> {
        let ext = a.out.extension().and_then(|e| e.to_str());
        if !ext.is_some_and(|e| e.eq_ignore_ascii_case("mcap")) {
            return Err(usage(format!(
                "--out {}: the recorder writes MCAP (allowed: a file name ending in .mcap)",
                a.out.display()
            )));
        }
        if let Some(d) = duration {
            check("--duration", d, "a number of seconds > 0", d > 0.0)?;
        }
        if let Some(p) = &a.plot {
            vbs_figures::plot::check_extension(p)
                .map_err(|e| usage(format!("--plot {}: {e}", p.display())))?;
        }
        if let Some(p) = a.surface_pressure {
            check(
                "--surface-pressure",
                p,
                "an absolute pressure > 0 Pa",
                p > 0.0,
            )?;
        }
        check(
            "--heartbeat-hz",
            a.heartbeat_hz,
            "0.1-50 Hz",
            (0.1..=50.0).contains(&a.heartbeat_hz),
        )?;
        check_speed(
            a.speed,
            "a factor in (0, 1000] (1: the pool prototype; a virtual prototype's --speed)",
        )?;
        if a.baud == 0 {
            return Err(usage(
                "--baud 0: out of range (allowed: a baud rate > 0, e.g. 57600, 115200)",
            ));
        }
        let loaded = load_params(a.params.as_deref(), &a.sets)?;
        let params = &loaded.params;
        let model = LinkModel::from_params(params, a.surface_pressure);
        let (plan, plan_text) = match script {
            Some(p) => {
                let (plan, text) = Plan::read(p, &model).map_err(usage)?;
                (Some(plan), Some(text))
            }
            None => (None, None),
        };
        let key = signing_key(a.signing_key.as_deref())?;
        let rates = rates(&a.rates)?;
        // The log says how it was made, as far as the recorder knows it: the parameters it ran
        // with (the file and the --sets, as a parameter file) and the plan (its text). Of a
        // vehicle it records it knows nothing more (not its fills, nor a virtual one's truth).
        let params_used = vbs_bridge::params_text::as_used(&loaded.text, &a.sets).map_err(work)?;
        let meta = FileMetadata {
            version: vbs_bridge::VERSION.to_string(),
            port: a.port.clone(),
            baud: a.baud.to_string(),
            output_map: model.map.to_json(),
            params: loaded.described.clone(),
            params_toml: Some(params_used),
            topology: Some(params.actuator.topology.name().to_string()),
            signing: Some(key.is_some()),
            surface_pressure_pa: Some(model.p_surface_pa),
            plan: script.map(|p| p.display().to_string()),
            plan_toml: plan_text,
            speed: Some(a.speed),
            ..FileMetadata::default()
        };
        let mut cfg = RecorderConfig::new(model);
        cfg.rates = rates;
        cfg.pump_battery_id = a.pump_battery_id;
        cfg.discard_backlog = !a.keep_backlog;
        cfg.signing = key;
        cfg.plan = plan;
        cfg.heartbeat_interval_s = 1.0 / (a.heartbeat_hz * a.speed);
        cfg.vehicle_speed = a.speed;
        cfg.compression = a.compression.into();
        let model_params = a.params.as_ref().map(|_| loaded.params.clone());
        Ok(Self {
            model_params,
            recorder: cfg,
            meta,
            session: SessionOptions {
                duration_s: duration.map(|d| d / a.speed),
                ..SessionOptions::default()
            },
        })
    }
}

/// The plan's commands in the summary.
#[derive(Debug, Serialize)]
pub struct Commands {
    /// Acked.
    pub acked: usize,
    /// Never acked or refused.
    pub failed: usize,
    /// In all.
    pub total: usize,
}

/// A rate asked for, what the vehicle answered and what came.
#[derive(Debug, Serialize)]
pub struct RateReport {
    /// The message's name.
    pub message: &'static str,
    /// The rate asked for [Hz of vehicle time].
    pub requested_hz: f64,
    /// How it was asked for (SET_MESSAGE_INTERVAL, REQUEST_DATA_STREAM…).
    pub method: &'static str,
    /// The vehicle's answer, in words.
    pub answer: String,
    /// The rate that came [Hz of vehicle time], to 0.01.
    pub achieved_hz: Option<f64>,
}

/// The summary JSON on stdout (docs/interfaces.md §5.1).
#[derive(Debug, Serialize)]
pub struct Report {
    /// The log.
    pub out: String,
    /// The host's time since the start [s].
    pub duration_host_s: f64,
    /// The vehicle time the log spans [s].
    pub duration_vehicle_s: Option<f64>,
    /// The rates.
    pub rates: Vec<RateReport>,
    /// The vehicle time the achieved rates are measured over [s].
    pub rates_measured_over_vehicle_s: Option<f64>,
    /// The BATTERY_STATUS id of the pump's current.
    pub pump_battery_id: u8,
    /// The pump current's rate achieved [Hz], to 0.01.
    pub pump_current_hz: Option<f64>,
    /// Frames recorded raw only, as a stale backlog.
    pub stale_frames: u64,
    /// Frames lost on the link: the gaps in each sender's MAVLink sequence numbers.
    pub frames_lost: u64,
    /// Reboots of the vehicle seen (its time going back).
    pub vehicle_reboots: u32,
    /// Vehicle messages kept out of the decoded topics for being older than their topic's last.
    pub out_of_order_messages: u64,
    /// BATTERY_STATUS before any timestamped message, kept raw only.
    pub untimed_messages: u64,
    /// Frames.
    pub frames: u64,
    /// Of which MAVLink 1.
    pub frames_mavlink1: u64,
    /// CRC errors.
    pub crc_errors: u64,
    /// Bytes outside frames.
    pub junk_bytes: u64,
    /// Frames whose signature was bad.
    pub bad_signatures: u64,
    /// Frames verified with the key.
    pub verified_frames: u64,
    /// Times the port was reopened.
    pub port_reopens: u64,
    /// The plan's commands.
    pub commands: Commands,
    /// The plan's failures, each described.
    pub failures: Vec<String>,
    /// The live feed (`--live`).
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub live: Option<vbs_bridge::live::LiveReport>,
}

fn hundredths(x: f64) -> f64 {
    (x * 100.0).round() / 100.0
}

impl Report {
    /// The report of a finished recording to `out` after `t` host seconds.
    pub fn new(out: String, t: f64, summary: &Summary, pump_battery_id: u8) -> Self {
        let s = &summary.status;
        let achieved = summary.achieved.as_ref();
        let rates = summary
            .rates
            .iter()
            .map(|r| RateReport {
                message: r.msg.name(),
                requested_hz: r.hz,
                method: r.method(),
                answer: r.describe(),
                achieved_hz: achieved.and_then(|a| {
                    a.rates
                        .iter()
                        .find(|(m, _)| *m == r.msg)
                        .map(|(_, hz)| hundredths(*hz))
                }),
            })
            .collect();
        Self {
            out,
            duration_host_s: t,
            duration_vehicle_s: summary.vehicle_span_s.map(|(a, b)| b - a),
            rates,
            rates_measured_over_vehicle_s: achieved.map(|a| a.span_s),
            pump_battery_id,
            pump_current_hz: achieved.map(|a| hundredths(a.pump_hz)),
            stale_frames: summary.stale_frames,
            frames_lost: summary.frames_lost,
            vehicle_reboots: summary.timing.reboots,
            out_of_order_messages: summary.timing.out_of_order,
            untimed_messages: summary.timing.untimed,
            frames: s.parse.frames,
            frames_mavlink1: s.parse.frames_v1,
            crc_errors: s.parse.crc_errors,
            junk_bytes: s.parse.junk_bytes,
            bad_signatures: s.bad_signatures,
            verified_frames: s.verified,
            port_reopens: s.reopens,
            commands: Commands {
                acked: s.commands.0,
                failed: s.commands.1,
                total: s.commands.2,
            },
            failures: summary.failures.clone(),
            live: None,
        }
    }
}

/// The status on stderr: notices always, the status line each second on a terminal, every
/// tenth into a file, nothing more with `--quiet`.
struct StatusLine {
    tty: bool,
    quiet: bool,
    n: u64,
}

impl StatusLine {
    fn show(&mut self, s: &Status) {
        for notice in &s.notices {
            if self.tty && !self.quiet {
                eprint!("\r\x1b[K");
            }
            eprintln!("vbs-bridge: {notice}");
        }
        if self.quiet {
            return;
        }
        self.n += 1;
        if self.tty {
            eprint!("\r{}\x1b[K", s.line());
        } else if self.n.is_multiple_of(10) {
            eprintln!("{}", s.line());
        }
    }
}

/// A recording made: its summary, when it ended [host s], the live feed's report.
pub struct Recorded {
    /// The summary.
    pub summary: Summary,
    /// The host time it ended [s].
    pub t: f64,
    /// The live feed's report (`--live`).
    pub live: Option<vbs_bridge::live::LiveReport>,
}

/// Record the link of `a` with `setup` until the session ends (Ctrl-C, the duration, a
/// hold's own end), the log closed and synced; notices and the last status on stderr.
pub fn record(a: &LinkArgs, setup: RecordSetup) -> Result<Recorded, Failure> {
    let port = open_serial(&a.port, a.baud).map_err(usage)?;
    if !a.keep_backlog {
        discard_input(&port);
    }
    let file = std::fs::File::create(&a.out)
        .map_err(|e| usage(format!("--out {}: cannot create it: {e}", a.out.display())))?;
    let epoch_ns = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0);
    let out_name = a.out.display().to_string();
    let failed = |e: &dyn std::fmt::Display| Failure::Work(format!("--out {out_name}: {e}"));
    let mut rec = Recorder::new(
        BufWriter::with_capacity(64 * 1024, BackgroundFile::new(file)),
        &setup.meta,
        setup.recorder,
        epoch_ns,
    )
    .map_err(|e| failed(&e))?;
    // --live: the log's messages served to Foxglove as they are written.
    let live = a
        .live
        .map(vbs_bridge::live::Live::start)
        .transpose()
        .map_err(usage)?;
    let mut live = live;
    if let Some(l) = live.as_mut() {
        let model = setup
            .model_params
            .clone()
            .map(vbs_bridge::live::LiveModel::new)
            .transpose()
            .map_err(|e| usage(format!("--params: the model cannot run: {e}")))?;
        rec.set_tap(l.tap(model));
        eprintln!(
            "vbs-bridge: live: serving ws://{} (Foxglove: Open connection, Foxglove WebSocket)",
            l.addr()
        );
    }
    let stop = stop_flag()?;
    let mut clock = HostClock::start();
    let mut connector = SerialConnector {
        path: a.port.clone(),
        baud: a.baud,
    };
    let mut status = StatusLine {
        tty: std::io::stderr().is_terminal(),
        quiet: a.quiet,
        n: 0,
    };
    let r = run_session(
        &mut rec,
        &mut connector,
        port,
        &mut clock,
        &setup.session,
        &stop,
        |s| status.show(s),
    );
    if status.tty && !a.quiet {
        eprintln!();
    }
    r.map_err(|e| failed(&e))?;
    let t = clock.now();
    let (w, summary) = rec.finish(t).map_err(|e| failed(&e))?;
    let file = w
        .into_inner()
        .map_err(|e| failed(&e.error()))?
        .finish()
        .map_err(|e| failed(&e))?;
    file.sync_all().map_err(|e| failed(&e))?;
    let s = &summary.status;
    for notice in &s.notices {
        eprintln!("vbs-bridge: {notice}");
    }
    if !a.quiet {
        eprintln!("{}", s.line());
    }
    Ok(Recorded {
        summary,
        t,
        live: live.map(vbs_bridge::live::Live::finish),
    })
}

/// Print `report` as JSON on stdout (a closed stdout, `| head -c0`, is no failure of the
/// recording: the file is written).
pub fn print_json(report: &impl Serialize) -> Result<(), Failure> {
    let json = serde_json::to_string_pretty(report).map_err(work)?;
    let mut out = std::io::stdout();
    let _ = writeln!(out, "{json}").and_then(|()| out.flush());
    Ok(())
}

/// Run `vbs-bridge record`.
pub fn run(r: &RecordArgs) -> Result<(), Failure> {
    let a = &r.link;
    let setup = RecordSetup::from_args(r)?;
    let done = record(a, setup)?;
    let summary = &done.summary;
    let mut report = Report::new(
        a.out.display().to_string(),
        done.t,
        summary,
        a.pump_battery_id,
    );
    report.live = done.live;
    print_json(&report)?;
    if let Some(p) = &a.plot {
        vbs_figures::log::plot_file(&a.out, p).map_err(|e| {
            Failure::Work(format!(
                "{e} (the log {out_name} is written)",
                out_name = a.out.display()
            ))
        })?;
    }
    if summary.failures.is_empty() {
        Ok(())
    } else {
        Err(Failure::Work(format!(
            "{} plan command(s) failed: {}",
            summary.failures.len(),
            summary.failures.join("; ")
        )))
    }
}
