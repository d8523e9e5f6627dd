//! `vbs simulate`: a scenario of the vehicle, as JSON, CSV and/or an MCAP log in the schema
//! of the pool recordings (docs/interfaces.md §3.2, §7).

use crate::cli::SimulateArgs;
use crate::commands::{load_params, plot_error};
use crate::error::CliError;
use crate::out::outln;
use crate::progress::Progress;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;
use vbs_figures::plot;
use vbs_figures::trajectory::Trajectory;
use vbs_link::Link;
use vbs_model::actuator::EventKind;
use vbs_model::maneuver::{self, Inputs, Q, RunResult, Sample, THETA, U, Vehicle, W, X, Z};
use vbs_model::ode::{Options, RTOL_RANGE};
use vbs_model::params::{Params, Topology};
use vbs_model::scenario::Scenario;
use vbs_sweep::scenario::report;
use vbs_telemetry::output_map::pwm;
use vbs_telemetry::{
    Attitude, Command, Depth, Event, FileMetadata, InitialState, Level, LogWriter, Pump, Topic,
};

/// The JSON of docs/interfaces.md §3.2 (the run's report, `vbs sweep`'s scenario outputs),
/// with a closed-loop run's figures per setpoint.
#[derive(Debug, serde::Serialize)]
struct SimReport {
    #[serde(flatten)]
    run: vbs_sweep::scenario::Report,
    /// A closed-loop run's figures per setpoint (scenarios with setpoints).
    #[serde(skip_serializing_if = "Option::is_none")]
    hold: Option<vbs_control::hold::HoldReport>,
}

/// Where the output goes, by extension.
enum Sink {
    Csv(PathBuf),
    Mcap(PathBuf),
}

/// Run it.
pub fn run(args: &SimulateArgs) -> Result<(), CliError> {
    let sink = match &args.out {
        None => None,
        Some(p) => match p
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("csv") => Some(Sink::Csv(p.clone())),
            Some("mcap") => Some(Sink::Mcap(p.clone())),
            _ => {
                return Err(CliError::BadInput(format!(
                    "--out {}: unknown output type (allowed: a .csv or .mcap file)",
                    p.display()
                )));
            }
        },
    };
    if !(args.output_interval.is_finite() && args.output_interval > 0.0) {
        return Err(CliError::BadInput(format!(
            "--output-interval {}: must be a positive number of seconds",
            args.output_interval
        )));
    }
    if !RTOL_RANGE.contains(&args.rtol) {
        return Err(CliError::BadInput(format!(
            "--rtol {}: outside what the integrator accepts (allowed: {:e} <= rtol <= {:e})",
            args.rtol,
            RTOL_RANGE.start(),
            RTOL_RANGE.end()
        )));
    }
    // A plot file the command cannot write is refused before any work.
    if let Some(path) = &args.plot {
        plot::check_extension(path).map_err(|e| plot_error(path, e))?;
    }
    let (params, scenario, hold) = load_scenario(args)?;
    if let Some(hs) = hold {
        return run_hold(args, sink, &params, hs);
    }
    let scenario = match args.duration {
        Some(d) => scenario
            .with_duration(d)
            .map_err(|e| CliError::BadInput(e.to_string()))?,
        None => scenario,
    };
    let scenario = match args.initial_depth {
        Some(d) => scenario
            .with_initial_depth(&params, d)
            .map_err(|e| CliError::BadInput(e.to_string()))?,
        None => scenario,
    };
    let vehicle = Vehicle::from_params(&params).map_err(|e| CliError::BadInput(e.to_string()))?;
    let wants_samples = sink.is_some() || args.plot.is_some();
    let started = Instant::now();
    let mut bar: Option<indicatif::ProgressBar> = None;
    let duration = scenario.plan.duration;
    let quiet = args.quiet;
    let result = maneuver::run(
        vehicle,
        &scenario.plan,
        Options::with_rtol(args.rtol),
        wants_samples.then_some(args.output_interval),
        |t| {
            if quiet {
                return;
            }
            if bar.is_none() && started.elapsed().as_secs_f64() > 1.0 {
                let b = indicatif::ProgressBar::new(1000);
                b.set_style(
                    indicatif::ProgressStyle::with_template(
                        "{spinner} simulating [{bar:40}] {percent}% {msg} (eta {eta})",
                    )
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
                );
                bar = Some(b);
            }
            if let Some(b) = &bar {
                b.set_position((1000.0 * t / duration) as u64);
                b.set_message(format!("t = {t:.1} s"));
            }
        },
    )
    .map_err(|e| CliError::Failed(format!("scenario {}: {e}", scenario.name)))?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    finish(args, &sink, &params, &scenario, &result, None)
}

/// Write the sinks and print the report of a run (open loop, or closed loop with `hold`: its
/// figures and the setpoint beside each sample).
fn finish(
    args: &SimulateArgs,
    sink: &Option<Sink>,
    params: &Params,
    scenario: &Scenario,
    result: &RunResult,
    hold: Option<(vbs_control::hold::HoldReport, &[vbs_control::Setpoint])>,
) -> Result<(), CliError> {
    let setpoints = hold.as_ref().map(|h| h.1);
    let written = match sink {
        None => None,
        Some(Sink::Csv(p)) => {
            write_csv(p, result, params.actuator.topology, args.quiet, setpoints)?;
            Some(p.display().to_string())
        }
        Some(Sink::Mcap(p)) => {
            write_mcap(p, result, params, scenario, args.epoch_ns, args.quiet)?;
            Some(p.display().to_string())
        }
    };
    if let Some(path) = &args.plot {
        let fig = vbs_figures::trajectory::figure(&stem(path), &trajectory(scenario, result));
        plot::render_to(&fig, path).map_err(|e| plot_error(path, e))?;
    }
    let report = SimReport {
        run: report(scenario, result, args.rtol, written),
        hold: hold.map(|h| h.0),
    };
    if args.json {
        let text = serde_json::to_string_pretty(&report)
            .map_err(|e| CliError::Failed(format!("cannot encode: {e}")))?;
        outln!("{text}")?;
    } else {
        let f = &report.run.final_;
        outln!(
            "{}: t = {} s, depth {:.4} m, pitch {:.3} deg, fills {:.4} / {:.4}, heave {:.4} m/s, energy {:.2} J",
            report.run.scenario,
            f.t_s,
            f.depth_m,
            f.pitch_deg,
            f.fill_fore,
            f.fill_aft,
            f.heave_velocity_m_s,
            report.run.energy_j
        )?;
        for e in &report.run.events {
            outln!(
                "  {:>10.4} s  {:<20} {}",
                e.t_s,
                e.kind,
                e.tank.unwrap_or("")
            )?;
        }
        outln!(
            "  solver {} rtol {:e}: {} steps, {} rhs evaluations, {:.2} ms",
            report.run.solver.name,
            report.run.solver.rtol,
            report.run.solver.steps,
            report.run.solver.rhs_evaluations,
            report.run.solver.wall_time_s * 1e3
        )?;
        for g in report.hold.iter().flat_map(|h| &h.segments) {
            outln!(
                "  hold {:>6.1} s: {:.2} m {:.1} deg: settled {}, rms {} m / {} deg, pump {:.2} J",
                g.t_start_s,
                g.depth_setpoint_m,
                g.pitch_setpoint_deg,
                g.settling_time_s
                    .map_or("never".into(), |t| format!("in {t:.1} s")),
                g.rms_depth_error_m
                    .map_or("-".into(), |e| format!("{e:.4}")),
                g.rms_pitch_error_deg
                    .map_or("-".into(), |e| format!("{e:.3}")),
                g.pump_energy_j
            )?;
        }
    }
    Ok(())
}

/// A closed-loop scenario (one with setpoints): the vehicle with the controller in the loop
/// (`vbs_control::hold`), then the same outputs as an open-loop run, the controller's input
/// changes as the log's plan.
fn run_hold(
    args: &SimulateArgs,
    sink: Option<Sink>,
    params: &Params,
    hs: vbs_control::hold::HoldScenario,
) -> Result<(), CliError> {
    let bad = |e: vbs_model::scenario::ScenarioError| CliError::BadInput(e.to_string());
    let hs = match args.duration {
        Some(d) => hs.with_duration(d).map_err(bad)?,
        None => hs,
    };
    let hs = match args.initial_depth {
        Some(d) => hs.with_initial_depth(params, d).map_err(bad)?,
        None => hs,
    };
    let ok = |x: f64| x.is_finite() && x >= 0.0;
    if !(ok(args.noise) && ok(args.latency)) {
        return Err(CliError::BadInput(format!(
            "--noise {} / --latency {}: each must be a number >= 0",
            args.noise, args.latency
        )));
    }
    let env = &params.environment;
    let opts = vbs_control::closed_loop::LoopOptions {
        rtol: args.rtol,
        output_interval: sink.is_some().then_some(args.output_interval),
        sensors: vbs_control::closed_loop::Sensors {
            noise: vbs_control::closed_loop::Noise::virtual_prototype(args.noise, env.rho, env.g),
            seed: args.seed,
            latency_s: args.latency,
            ..Default::default()
        },
    };
    let (r, hold) = vbs_control::hold::run(params, &hs, args.controller, &opts, |_| {})
        .map_err(|e| CliError::Failed(format!("scenario {}: {e}", hs.scenario.name)))?;
    let mut scenario = hs.scenario;
    scenario.plan.changes = r.changes.clone();
    finish(
        args,
        &sink,
        params,
        &scenario,
        &r.run,
        Some((hold, &r.sample_setpoints)),
    )
}

/// A plot file's stem, the figure's name.
fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".into())
}

/// The run as its plot shows it: the samples' depth, pitch, fills and currents, the events.
fn trajectory(s: &Scenario, r: &RunResult) -> Trajectory {
    let col = |f: &dyn Fn(&Sample) -> f64| r.samples.iter().map(f).collect::<Vec<f64>>();
    Trajectory {
        title: format!("Simulated run: scenario {}", s.name),
        t: col(&|x| x.t),
        depth: col(&|x| x.y[Z]),
        pitch_deg: col(&|x| x.y[THETA].to_degrees()),
        fill: Some([col(&|x| x.out.fill[0]), col(&|x| x.out.fill[1])]),
        current: vec![
            ("fore tank".into(), col(&|x| x.out.current[0])),
            ("aft tank".into(), col(&|x| x.out.current[1])),
        ],
        events: r
            .events
            .iter()
            .map(|e| {
                let what = match e.tank {
                    Some(t) => format!("{} ({})", e.kind.name(), t.name()),
                    None => e.kind.name().to_string(),
                };
                (e.t, what)
            })
            .collect(),
    }
}

/// The scenario by name (a `[scenario.NAME]` of the params) or from a file, and its params.
fn load_scenario(
    args: &SimulateArgs,
) -> Result<(Params, Scenario, Option<vbs_control::hold::HoldScenario>), CliError> {
    let path = Path::new(&args.scenario);
    let is_file = path.extension().is_some_and(|e| e == "toml") || path.exists();
    if !is_file {
        let params = load_params(&args.p)?;
        let s = Scenario::named(&params, &args.scenario).map_err(|e| {
            CliError::BadInput(format!(
                "--scenario {}: {e} (or give a scenario file FILE.toml)",
                args.scenario
            ))
        })?;
        return Ok((params, s, None));
    }
    let text = std::fs::read_to_string(path).map_err(|e| {
        CliError::BadInput(format!(
            "--scenario {}: cannot read it: {e}",
            path.display()
        ))
    })?;
    let mut sel = args.p.clone();
    if let Some(file) = Scenario::params_key(&text) {
        if sel.params.is_some() {
            eprintln!("vbs: warning: --params overrides the scenario's params = \"{file}\"");
        } else {
            let base = path.parent().unwrap_or(Path::new("."));
            sel.params = Some(base.join(file));
        }
    }
    let params = load_params(&sel)?;
    let name = path.display().to_string();
    if vbs_control::hold::is_hold(&text) {
        let hs = vbs_control::hold::HoldScenario::parse(&text, &name, &params)
            .map_err(|e| CliError::BadInput(e.to_string()))?;
        return Ok((params, hs.scenario.clone(), Some(hs)));
    }
    let s =
        Scenario::parse(&text, &name, &params).map_err(|e| CliError::BadInput(e.to_string()))?;
    Ok((params, s, None))
}

const CSV_COLUMNS: [&str; 29] = [
    "t_s",
    "x_m",
    "depth_m",
    "pitch_deg",
    "u_m_s",
    "w_m_s",
    "q_rad_s",
    "fill_fore",
    "fill_aft",
    "current_fore_a",
    "current_aft_a",
    "voltage_fore_v",
    "voltage_aft_v",
    "vent_fore",
    "vent_aft",
    "heave_velocity_m_s",
    "water_volume_fore_m3",
    "water_volume_aft_m3",
    "tank_pressure_fore_pa",
    "tank_pressure_aft_pa",
    "pump_speed_fore_rad_s",
    "pump_speed_aft_rad_s",
    "depth_fore_m",
    "depth_aft_m",
    "xg_m",
    "zg_m",
    "energy_j",
    "selector",
    "pitch_rad",
];

fn csv_row(s: &Sample, topology: Topology) -> [f64; 29] {
    let (y, o) = (&s.y, &s.out);
    let selector = match topology {
        Topology::SharedPump => match s.inputs.selector {
            vbs_model::params::Tank::Fore => 1.0,
            vbs_model::params::Tank::Aft => 0.0,
        },
        Topology::PumpPerTank => f64::NAN,
    };
    [
        s.t,
        y[X],
        y[Z],
        y[THETA].to_degrees(),
        y[U],
        y[W],
        y[Q],
        o.fill[0],
        o.fill[1],
        o.current[0],
        o.current[1],
        o.voltage[0],
        o.voltage[1],
        s.inputs.vent_ratio[0],
        s.inputs.vent_ratio[1],
        o.heave_velocity,
        y[maneuver::VOLUME0],
        y[maneuver::VOLUME0 + 3],
        o.tank_pressure[0],
        o.tank_pressure[1],
        o.pump_speed[0],
        o.pump_speed[1],
        o.tank_depth[0],
        o.tank_depth[1],
        o.xg,
        o.zg,
        o.energy,
        selector,
        y[THETA],
    ]
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> CliError {
    CliError::BadInput(format!("--out {}: cannot write it: {e}", path.display()))
}

fn write_csv(
    path: &Path,
    r: &RunResult,
    topology: Topology,
    quiet: bool,
    setpoints: Option<&[vbs_control::Setpoint]>,
) -> Result<(), CliError> {
    let file = std::fs::File::create(path).map_err(|e| io_err(path, e))?;
    let mut w = BufWriter::new(file);
    let mut progress = Progress::new("writing the CSV", r.samples.len() as u64, quiet);
    let mut write = |w: &mut BufWriter<std::fs::File>| -> std::io::Result<()> {
        // A closed-loop run: the setpoints beside the states.
        let extra = if setpoints.is_some() {
            ",depth_setpoint_m,pitch_setpoint_deg"
        } else {
            ""
        };
        writeln!(w, "{}{extra}", CSV_COLUMNS.join(","))?;
        for (n, s) in r.samples.iter().enumerate() {
            progress.set(n as u64);
            let row = csv_row(s, topology);
            let sp = setpoints
                .and_then(|sp| sp.get(n))
                .map(|sp| [sp.depth_m, sp.pitch_rad.to_degrees()]);
            let mut first = true;
            for v in row.into_iter().chain(sp.into_iter().flatten()) {
                if !first {
                    w.write_all(b",")?;
                }
                first = false;
                if v.is_finite() {
                    write!(w, "{v}")?;
                }
            }
            w.write_all(b"\n")?;
        }
        w.flush()
    };
    let written = write(&mut w).map_err(|e| io_err(path, e));
    progress.finish();
    written
}

/// The log a simulated run would have left at the pool: depth and attitude from the CB, the
/// pump supply, the physical actuator inputs (and raw fractions), the input changes as
/// commands, the events.
fn write_mcap(
    path: &Path,
    r: &RunResult,
    params: &Params,
    s: &Scenario,
    epoch_ns: Option<u64>,
    quiet: bool,
) -> Result<(), CliError> {
    let shared = params.actuator.topology == Topology::SharedPump;
    let link = Link::from_params(params);
    let map = &link.map;
    let epoch = epoch_ns.unwrap_or_else(|| {
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64)
    });
    let file = std::fs::File::create(path).map_err(|e| io_err(path, e))?;
    let meta = FileMetadata {
        version: env!("CARGO_PKG_VERSION").to_string(),
        port: "simulation".into(),
        baud: "0".into(),
        output_map: map.to_json(),
        params: params.source.clone(),
        // The log says how it was made: the parameters as used, the plan and its start (a
        // fit reads them back).
        scenario: Some(s.name.clone()),
        topology: Some(params.actuator.topology.name().to_string()),
        params_toml: Some(params.to_toml()),
        scenario_toml: Some(s.to_toml(params)),
        initial_state: Some(InitialState {
            depth_m: r.samples.first().map_or(s.plan.start.depth, |x| x.y[Z]),
            pitch_rad: r
                .samples
                .first()
                .map_or(s.plan.start.pitch.unwrap_or(0.0), |x| x.y[THETA]),
            fill_fore: s.plan.start.fill[0],
            fill_aft: s.plan.start.fill[1],
            floating: s.floating,
        }),
        ..FileMetadata::default()
    };
    let mut w = LogWriter::new(BufWriter::new(file), &meta).map_err(|e| io_err(path, e))?;
    let env = &params.environment;
    let supply = link.supply_v;
    let ns = |t: f64| (t * 1e9).round() as u64;
    // The echo of inputs `u`: the physical inputs each tank sees, and the raw fractions.
    let actuators = |u: &Inputs| link.echo(u);
    let ms = |t: f64| (t * 1e3).round() as u64;
    let mut last_inputs: Option<Inputs> = None;
    let mut changes = s.plan.changes.iter().peekable();
    // The commands that set `u` (each output that changed, all of them at first), acked, and
    // the echo of the inputs, at `t`.
    let write_inputs = |w: &mut LogWriter<BufWriter<std::fs::File>>,
                        t: f64,
                        u: &Inputs,
                        last: &mut Option<Inputs>|
     -> Result<(), CliError> {
        let lt = epoch + ns(t);
        let before = last.as_ref().map(|b| link.fractions(b));
        let now = link.fractions(u);
        for (servo, out) in link.outputs() {
            let frac = link.get(&now, out);
            if before.as_ref().is_some_and(|b| link.get(b, out) == frac) {
                continue;
            }
            let c = Command {
                output: servo,
                pwm_us: pwm(frac),
                name: out.name().to_string(),
                acked: true,
            };
            w.write(Topic::Command, lt, ns(t), &c)
                .map_err(|e| io_err(path, e))?;
        }
        // publish_time: the vehicle's clock, as SERVO_OUTPUT_RAW's time_usec gives it.
        w.write(Topic::Actuators, lt, ns(t), &actuators(u))
            .map_err(|e| io_err(path, e))?;
        *last = Some(*u);
        Ok(())
    };
    let mut events = r.events.iter().peekable();
    let mut cuts = r
        .events
        .iter()
        .filter(|e| e.kind == EventKind::VoltageCut)
        .peekable();
    let mut last_flush = 0.0;
    let mut progress = Progress::new("writing the log", r.samples.len() as u64, quiet);
    for (n, smp) in r.samples.iter().enumerate() {
        progress.set(n as u64);
        let (t, y, o, u) = (smp.t, &smp.y, &smp.out, &smp.inputs);
        let (lt, pt) = (epoch + ns(t), ms(t) * 1_000_000);
        while let Some(e) = events.next_if(|e| e.t <= t) {
            let ev = Event {
                level: if e.kind.is_warning() {
                    Level::Warning
                } else {
                    Level::Info
                },
                text: format!(
                    "{} {}at t = {:.6} s",
                    e.kind.name(),
                    e.tank.map(|t| format!("({t}) ")).unwrap_or_default(),
                    e.t
                ),
            };
            w.write(Topic::Event, epoch + ns(e.t), ns(e.t), &ev)
                .map_err(|e| io_err(path, e))?;
        }
        // Input changes between samples go out at their own time; one at a sample's instant
        // after that sample (which shows the inputs before it), as a recorder sees them. So
        // does a stall cut (the vehicle's own change of a voltage): the echo at its instant
        // shows what the tanks see after it, as this sample does.
        loop {
            let change = changes.peek().filter(|c| c.t < t).map(|c| c.t);
            let cut = cuts.peek().filter(|e| e.t < t).map(|e| e.t);
            match (change, cut) {
                (Some(tc), tx) if tx.is_none_or(|tx| tc <= tx) => {
                    if let Some(c) = changes.next() {
                        write_inputs(&mut w, c.t, &c.inputs, &mut last_inputs)?;
                    }
                }
                (_, Some(tx)) => {
                    cuts.next();
                    let mut act = actuators(u);
                    act.voltage_fore_v = o.voltage[0];
                    act.voltage_aft_v = o.voltage[1];
                    w.write(Topic::Actuators, epoch + ns(tx), ns(tx), &act)
                        .map_err(|e| io_err(path, e))?;
                }
                _ => break,
            }
        }
        if last_inputs.is_none() {
            write_inputs(&mut w, t, u, &mut last_inputs)?;
        }
        let depth = Depth {
            time_boot_ms: ms(t),
            // The sensor at the CB reads the atmosphere above the surface.
            pressure_pa: env.p_atm + env.rho * env.g * y[Z].max(0.0),
            depth_m: y[Z].max(0.0),
            signed: None,
        };
        w.write(Topic::Depth, lt, pt, &depth)
            .map_err(|e| io_err(path, e))?;
        let att = Attitude {
            time_boot_ms: ms(t),
            roll_rad: 0.0,
            pitch_rad: y[THETA],
            yaw_rad: 0.0,
            pitch_rate_rad_s: y[Q],
            signed: None,
        };
        w.write(Topic::Attitude, lt, pt, &att)
            .map_err(|e| io_err(path, e))?;
        let pump = Pump {
            current_a: o.current[0] + o.current[1],
            voltage_v: supply,
            current_fore_a: (!shared).then_some(o.current[0]),
            current_aft_a: (!shared).then_some(o.current[1]),
            signed: None,
        };
        // publish_time on the simulated clock, as every topic's (one clock, as the recorder's).
        w.write(Topic::Pump, lt, ns(t), &pump)
            .map_err(|e| io_err(path, e))?;
        let mut act = actuators(u);
        // What each tank's model sees (a stall cut shows here).
        act.voltage_fore_v = o.voltage[0];
        act.voltage_aft_v = o.voltage[1];
        w.write(Topic::Actuators, lt, ns(t), &act)
            .map_err(|e| io_err(path, e))?;
        while let Some(c) = changes.next_if(|c| c.t == t) {
            write_inputs(&mut w, c.t, &c.inputs, &mut last_inputs)?;
        }
        if t - last_flush >= 1.0 {
            w.flush().map_err(|e| io_err(path, e))?;
            last_flush = t;
        }
    }
    for e in events {
        let ev = Event {
            level: Level::Info,
            text: format!("{} at t = {:.6} s", e.kind.name(), e.t),
        };
        w.write(Topic::Event, epoch + ns(e.t), ns(e.t), &ev)
            .map_err(|e| io_err(path, e))?;
    }
    progress.finish();
    let mut inner = w.finish().map_err(|e| io_err(path, e))?;
    inner.flush().map_err(|e| io_err(path, e))
}
