//! `vbs-bridge`: the MAVLink link to the pool prototype, recorded to MCAP, and the virtual
//! prototype. This is the only place that turns outcomes into exit codes: 0 success, 1 a
//! failure of the work, 2 bad usage or input.

mod cli;

use clap::Parser;
use serialport::SerialPort;
use std::io::{BufWriter, IsTerminal, Write};
use std::path::Path;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use vbs_bridge::background::BackgroundFile;
use vbs_bridge::decode::LinkModel;
use vbs_bridge::plan::Plan;
use vbs_bridge::port::{SerialConnector, discard_input, open_serial, pty_pair, slave_path};
use vbs_bridge::record::{
    HostClock, Recorder, RecorderConfig, SessionOptions, Status, Telemetry, run_session,
};
use vbs_bridge::signing::SigningKey;
use vbs_bridge::sim_vehicle::{InitialFill, Noise, SimConfig, VirtualVehicle};
use vbs_model::params::{BuiltIn, Params};
use vbs_model::scenario::InitialDepth;
use vbs_telemetry::FileMetadata;

/// An outcome that is not success.
enum Failure {
    /// Bad usage or input (exit 2).
    Usage(String),
    /// The work failed (exit 1).
    Work(String),
}

fn usage(e: impl ToString) -> Failure {
    Failure::Usage(e.to_string())
}

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    let outcome = match args.command {
        cli::Command::Record(a) => record(&a),
        cli::Command::SimVehicle(a) => sim_vehicle(&a),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Usage(m)) => {
            eprintln!("vbs-bridge: {m}");
            ExitCode::from(2)
        }
        Err(Failure::Work(m)) => {
            eprintln!("vbs-bridge: {m}");
            ExitCode::from(1)
        }
    }
}

/// The parameter set, its description for the log's metadata, and its text.
fn load_params(path: Option<&Path>, sets: &[String]) -> Result<(Params, String, String), Failure> {
    let (params, text) = Params::load(path, BuiltIn::DemoPlatform, sets, |p| {
        std::fs::read_to_string(p)
    })
    .map_err(usage)?;
    let described = if sets.is_empty() {
        params.source.clone()
    } else {
        format!("{} with --set {}", params.source, sets.join(" --set "))
    };
    Ok((params, described, text))
}

fn positive(name: &str, v: f64, allowed: &str, ok: bool) -> Result<(), Failure> {
    if v.is_finite() && ok {
        Ok(())
    } else {
        Err(usage(format!(
            "{name} {v}: out of range (allowed: {allowed})"
        )))
    }
}

fn stop_flag() -> Result<Arc<AtomicBool>, Failure> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [
        signal_hook::consts::SIGINT,
        signal_hook::consts::SIGTERM,
        signal_hook::consts::SIGHUP,
    ] {
        signal_hook::flag::register(sig, Arc::clone(&stop))
            .map_err(|e| Failure::Work(format!("cannot install the signal handler: {e}")))?;
    }
    Ok(stop)
}

fn record(a: &cli::RecordArgs) -> Result<(), Failure> {
    let ext = a.out.extension().and_then(|e| e.to_str());
    if !ext.is_some_and(|e| e.eq_ignore_ascii_case("mcap")) {
        return Err(usage(format!(
            "--out {}: the recorder writes MCAP (allowed: a file name ending in .mcap)",
            a.out.display()
        )));
    }
    if let Some(d) = a.duration {
        positive("--duration", d, "a number of seconds > 0", d > 0.0)?;
    }
    if let Some(p) = a.surface_pressure {
        positive(
            "--surface-pressure",
            p,
            "an absolute pressure > 0 Pa",
            p > 0.0,
        )?;
    }
    positive(
        "--heartbeat-hz",
        a.heartbeat_hz,
        "0.1-50 Hz",
        (0.1..=50.0).contains(&a.heartbeat_hz),
    )?;
    positive(
        "--speed",
        a.speed,
        "a factor in (0, 1000] (1: the pool prototype; a virtual prototype's --speed)",
        a.speed > 0.0 && a.speed <= 1000.0,
    )?;
    if a.baud == 0 {
        return Err(usage(
            "--baud 0: out of range (allowed: a baud rate > 0, e.g. 57600, 115200)",
        ));
    }
    let (params, params_desc, params_text) = load_params(a.params.as_deref(), &a.sets)?;
    let model = LinkModel::from_params(&params, a.surface_pressure);
    let (plan, plan_text) = match &a.script {
        Some(p) => {
            let (plan, text) = Plan::read(p, &model).map_err(usage)?;
            (Some(plan), Some(text))
        }
        None => (None, None),
    };
    let key = match &a.signing_key {
        Some(p) => Some(SigningKey::from_file(p).map_err(usage)?),
        None => None,
    };
    let mut rates = vbs_bridge::record::DEFAULT_RATES.to_vec();
    for r in &a.rates {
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
    let port = open_serial(&a.port, a.baud).map_err(usage)?;
    if !a.keep_backlog {
        discard_input(&port);
    }
    let file = std::fs::File::create(&a.out)
        .map_err(|e| usage(format!("--out {}: cannot create it: {e}", a.out.display())))?;
    let mut extra = std::collections::BTreeMap::new();
    extra.insert(
        "topology".to_string(),
        params.actuator.topology.name().to_string(),
    );
    // The log says how it was made, as far as the recorder knows it: the parameters it ran
    // with (the file and the --sets, as a parameter file) and the plan (its text). Of a
    // vehicle it records it knows nothing more (not its fills, nor a virtual one's truth).
    let params_used = vbs_bridge::params_text::as_used(&params_text, &a.sets)
        .map_err(|e| Failure::Work(e.to_string()))?;
    extra.insert("params_toml".to_string(), params_used);
    extra.insert(
        "signing".to_string(),
        if key.is_some() { "on" } else { "off" }.to_string(),
    );
    extra.insert(
        "surface_pressure_pa".to_string(),
        model.p_surface_pa.to_string(),
    );
    if let Some(p) = &a.script {
        extra.insert("plan".to_string(), p.display().to_string());
    }
    if let Some(text) = plan_text {
        extra.insert("plan_toml".to_string(), text);
    }
    extra.insert("speed".to_string(), a.speed.to_string());
    let meta = FileMetadata {
        version: vbs_bridge::VERSION.to_string(),
        port: a.port.clone(),
        baud: a.baud.to_string(),
        output_map: model.map.to_json(),
        params: params_desc,
        extra,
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
    let epoch_ns = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as u64)
        .unwrap_or(0);
    let out_name = a.out.display().to_string();
    let work = |e: vbs_bridge::record::RecordError| Failure::Work(format!("--out {out_name}: {e}"));
    let mut rec = Recorder::new(
        BufWriter::with_capacity(64 * 1024, BackgroundFile::new(file)),
        &meta,
        cfg,
        epoch_ns,
    )
    .map_err(work)?;
    let stop = stop_flag()?;
    let mut clock = HostClock::start();
    let opts = SessionOptions {
        duration_s: a.duration.map(|d| d / a.speed),
        ..SessionOptions::default()
    };
    let mut connector = SerialConnector {
        path: a.port.clone(),
        baud: a.baud,
    };
    let tty = std::io::stderr().is_terminal();
    let quiet = a.quiet;
    let mut n = 0u64;
    let show = |s: &Status| {
        for notice in &s.notices {
            if tty && !quiet {
                eprint!("\r\x1b[K");
            }
            eprintln!("vbs-bridge: {notice}");
        }
        if quiet {
            return;
        }
        n += 1;
        if tty {
            eprint!("\r{}\x1b[K", s.line());
        } else if n.is_multiple_of(10) {
            eprintln!("{}", s.line());
        }
    };
    let r = run_session(
        &mut rec,
        &mut connector,
        port,
        &mut clock,
        &opts,
        &stop,
        show,
    );
    if tty && !quiet {
        eprintln!();
    }
    r.map_err(work)?;
    let t = clock_now(&mut clock);
    let (w, summary) = rec.finish(t).map_err(work)?;
    let file = w
        .into_inner()
        .map_err(|e| Failure::Work(format!("--out {out_name}: {}", e.error())))?
        .finish()
        .map_err(|e| Failure::Work(format!("--out {out_name}: {e}")))?;
    file.sync_all()
        .map_err(|e| Failure::Work(format!("--out {out_name}: {e}")))?;
    let s = &summary.status;
    for notice in &s.notices {
        eprintln!("vbs-bridge: {notice}");
    }
    let rates: Vec<serde_json::Value> = summary
        .rates
        .iter()
        .map(|r| {
            let achieved = summary.achieved.as_ref().and_then(|a| {
                a.rates
                    .iter()
                    .find(|(m, _)| *m == r.msg)
                    .map(|(_, hz)| (hz * 100.0).round() / 100.0)
            });
            serde_json::json!({
                "message": r.msg.name(),
                "requested_hz": r.hz,
                "method": r.method(),
                "answer": r.describe(),
                "achieved_hz": achieved,
            })
        })
        .collect();
    let json = serde_json::json!({
        "out": out_name,
        "duration_host_s": t,
        "duration_vehicle_s": summary.vehicle_span_s.map(|(a, b)| b - a),
        "rates": rates,
        "rates_measured_over_vehicle_s": summary.achieved.as_ref().map(|a| a.span_s),
        "pump_battery_id": a.pump_battery_id,
        "pump_current_hz": summary.achieved.as_ref().map(|a| (a.pump_hz * 100.0).round() / 100.0),
        "stale_frames": summary.stale_frames,
        "frames_lost": summary.frames_lost,
        "vehicle_reboots": summary.timing.reboots,
        "out_of_order_messages": summary.timing.out_of_order,
        "untimed_messages": summary.timing.untimed,
        "frames": s.parse.frames,
        "frames_mavlink1": s.parse.frames_v1,
        "crc_errors": s.parse.crc_errors,
        "junk_bytes": s.parse.junk_bytes,
        "bad_signatures": s.bad_signatures,
        "verified_frames": s.verified,
        "port_reopens": s.reopens,
        "commands": {"acked": s.commands.0, "failed": s.commands.1, "total": s.commands.2},
        "failures": summary.failures,
    });
    // A closed stdout (`| head -c0`) is no failure of the recording: the file is written.
    let mut out = std::io::stdout();
    let _ = writeln!(out, "{json}").and_then(|()| out.flush());
    if !quiet {
        eprintln!("{}", s.line());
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

fn clock_now(c: &mut HostClock) -> f64 {
    use vbs_bridge::record::Clock;
    c.now()
}

fn sim_vehicle(a: &cli::SimArgs) -> Result<(), Failure> {
    positive(
        "--speed",
        a.speed,
        "0 < X ≤ 1000",
        a.speed > 0.0 && a.speed <= 1000.0,
    )?;
    positive("--noise", a.noise, "a scale ≥ 0", a.noise >= 0.0)?;
    let depth: InitialDepth = a
        .initial_depth
        .parse()
        .map_err(|e| usage(format!("--initial-depth {e}")))?;
    let floating = depth == InitialDepth::Float;
    let initial_fill = match &a.initial_fill {
        Some(s) => InitialFill::parse(s).map_err(usage)?,
        None if floating => InitialFill::FromParams,
        None => InitialFill::Neutral,
    };
    let (params, _, _) = load_params(a.params.as_deref(), &a.sets)?;
    let initial_depth = match depth {
        InitialDepth::Float => 0.0,
        InitialDepth::At(z) => {
            vbs_model::scenario::check_initial_depth(&params, z)
                .map_err(|e| usage(format!("--initial-depth {e}")))?;
            z
        }
    };
    let key = match &a.signing_key {
        Some(p) => Some(SigningKey::from_file(p).map_err(usage)?),
        None => None,
    };
    let mut cfg = SimConfig::new(params);
    if let Some(d) = a.pool_depth {
        positive("--pool-depth", d, "a depth of its floor in m, > 0", d > 0.0)?;
        cfg.pool_depth = d;
    }
    cfg.seed = a.seed;
    cfg.noise = Noise::scaled(a.noise);
    cfg.initial_depth = initial_depth;
    cfg.floating = floating;
    cfg.initial_fill = initial_fill;
    cfg.signing = key;
    for p in &a.ardupilot_params {
        let (name, value) = p.split_once('=').ok_or_else(|| {
            usage(format!(
                "--param {p}: not NAME=VALUE (e.g. SERVO10_FUNCTION=7, BATT2_MONITOR=0)"
            ))
        })?;
        let value: f32 = value
            .trim()
            .parse()
            .map_err(|_| usage(format!("--param {p}: {value} is not a number")))?;
        cfg.ardupilot_params.push((name.trim().to_string(), value));
    }
    let mut v = VirtualVehicle::new(&cfg).map_err(usage)?;
    let y0 = v.state();
    let start = format!(
        "{} at CB depth {:.4} m, pitch {:.2}°, fills {:.3} fore {:.3} aft, in a pool {} m deep",
        if floating { "floating" } else { "at rest" },
        y0[vbs_model::maneuver::Z],
        y0[vbs_model::maneuver::THETA].to_degrees(),
        v.fills()[0],
        v.fills()[1],
        v.pool_depth()
    );
    let stop = stop_flag()?;
    let set_timeout = |p: &mut serialport::TTYPort, d| {
        let _ = p.set_timeout(d);
    };
    let quiet = a.quiet;
    let result = if a.pty {
        let (master, slave) = pty_pair().map_err(Failure::Work)?;
        let path = slave_path(&slave)
            .ok_or_else(|| Failure::Work("the pseudo-terminal has no path".into()))?;
        let mut out = std::io::stdout();
        let _ = writeln!(out, "{path}");
        let _ = out.flush();
        if !quiet {
            eprintln!(
                "vbs-bridge sim-vehicle: virtual prototype on {path} (speed {}×, seed {}), {start}; Ctrl-C stops",
                a.speed, a.seed
            );
        }
        // Nobody reads: what does not fit is dropped, what waits in the pty stays (a reader
        // opening late finds a backlog there, as with an autopilot).
        let on_full = |_: &mut serialport::TTYPort| {};
        vbs_bridge::sim_vehicle::run(&mut v, master, a.speed, &stop, set_timeout, on_full, || {
            None
        })
    } else {
        let path = a.port.clone().unwrap_or_default();
        let port = open_serial(&path, a.baud).map_err(usage)?;
        if !quiet {
            eprintln!(
                "vbs-bridge sim-vehicle: virtual prototype on {path} (speed {}×, seed {}), {start}; Ctrl-C stops",
                a.speed, a.seed
            );
        }
        let baud = a.baud;
        vbs_bridge::sim_vehicle::run(
            &mut v,
            port,
            a.speed,
            &stop,
            set_timeout,
            |_| {},
            || open_serial(&path, baud).ok(),
        )
    };
    result.map_err(|e| Failure::Work(e.to_string()))?;
    if !quiet {
        let s = v.stats;
        eprintln!(
            "vbs-bridge sim-vehicle: stopped at t = {:.1} s: {} frames sent, {} commands accepted, {} refused, {} ignored (unsigned), {} GCS heartbeats, {} failsafes, {} parameters set, {} refused, {} MAVFTP requests refused, {} touchdowns on the pool floor",
            v.time(),
            s.sent,
            s.accepted,
            s.refused,
            s.ignored_unsigned,
            s.gcs_heartbeats,
            s.failsafes,
            s.params_set,
            s.params_refused,
            s.ftp_naks,
            s.floor_contacts
        );
    }
    Ok(())
}
