//! `vbs-bridge hold`: depth and pitch held with the VBS alone over the MAVLink link
//! (docs/interfaces.md §5.1b). The recorder of `record` with the vbs-control controller in place
//! of a plan ([`vbs_bridge::record::HoldAdapter`]); [`HoldSetup::from_args`] checks every
//! option and reads every file before the port is opened; the summary is `record`'s with a
//! `hold` object, the hold's figures computed from the log as written.

use super::record::{Report, print_json, record};
use super::{Failure, check, load_params, usage};
use crate::cli::{HoldArgs, LinkArgs};
use serde::Serialize;
use std::path::{Path, PathBuf};
use vbs_bridge::record::{HoldConfig, HoldOutcome, StopKind};
use vbs_control::closed_loop::{HoldPlan, TimedSetpoint};
use vbs_control::hold::{
    CONTROL_RATE_HZ, HoldReport, HoldSample, HoldScenario, MAX_SETPOINT_PITCH_DEG, report_of,
};
use vbs_control::{Design, LawKind, Setpoint};
use vbs_model::params::Params;
use vbs_model::scenario::Scenario;
use vbs_telemetry::{Actuators, Attitude, Depth, Log, Topic};

/// The pool's depth where the params give none [m] (the thesis' 11 ft pool).
pub const POOL_DEPTH_M: f64 = 3.35;
/// The default floor limit is the pool's depth less this [m] (the hull's size and a margin).
pub const FLOOR_MARGIN_M: f64 = 0.35;

/// A hold, checked: the recording's setup with the hold in it, the link's options (the
/// setpoints file's params in place of a missing --params), the law and the plan.
pub struct HoldSetup {
    /// The recording (its recorder has the hold).
    pub record: super::record::RecordSetup,
    /// The link's options as used.
    pub link: LinkArgs,
    /// The law.
    pub law: LawKind,
    /// The setpoints and the duration.
    pub plan: HoldPlan,
    /// The floor limit [m].
    pub max_depth_m: f64,
}

/// The setpoints of `--setpoints FILE` (its times, checked against the params' and the
/// pool's limits and the duration) or of `--depth`/`--pitch`.
fn setpoints(
    a: &HoldArgs,
    params: &Params,
    text: Option<&str>,
) -> Result<Vec<TimedSetpoint>, Failure> {
    if let (Some(path), Some(text)) = (&a.setpoints, text) {
        let name = format!("--setpoints {}", path.display());
        let hs = HoldScenario::parse(text, &name, params).map_err(usage)?;
        let hs = hs.with_duration(a.duration).map_err(usage)?;
        return Ok(hs.plan.setpoints);
    }
    let (depth, pitch) = (a.depth.unwrap_or(0.0), a.pitch.unwrap_or(0.0));
    check("--depth", depth, "0 <= M, a depth of the CB", depth >= 0.0)?;
    check(
        "--pitch",
        pitch,
        &format!("-{MAX_SETPOINT_PITCH_DEG} <= DEG <= {MAX_SETPOINT_PITCH_DEG}"),
        pitch.abs() <= MAX_SETPOINT_PITCH_DEG,
    )?;
    Ok(vec![TimedSetpoint {
        t_s: 0.0,
        setpoint: Setpoint {
            depth_m: depth,
            pitch_rad: pitch.to_radians(),
        },
    }])
}

/// The setpoints as a scenario file's `setpoints` (for the log's metadata).
fn setpoints_toml(plan: &HoldPlan) -> String {
    let rows: Vec<String> = plan
        .setpoints
        .iter()
        .map(|s| {
            format!(
                "  {{ t_s = {}, depth_m = {}, pitch_deg = {} }},",
                s.t_s,
                s.setpoint.depth_m,
                s.setpoint.pitch_rad.to_degrees()
            )
        })
        .collect();
    format!(
        "duration = {}\nsetpoints = [\n{}\n]\n",
        plan.duration,
        rows.join("\n")
    )
}

impl HoldSetup {
    /// Every option checked and every file read, nothing opened.
    pub fn from_args(a: &HoldArgs) -> Result<Self, Failure> {
        check(
            "--duration",
            a.duration,
            "a number of vehicle seconds > 0",
            a.duration > 0.0,
        )?;
        let law: LawKind = a
            .controller
            .parse()
            .map_err(|e| usage(format!("--controller {e}")))?;
        let text =
            match &a.setpoints {
                Some(p) => Some(std::fs::read_to_string(p).map_err(|e| {
                    usage(format!("--setpoints {}: cannot read it: {e}", p.display()))
                })?),
                None => None,
            };
        // The setpoints file's own params = "FILE" (relative to it) where --params is not
        // given, as `vbs simulate` reads a scenario.
        let mut link = a.link.clone();
        if let (Some(path), Some(text)) = (&a.setpoints, &text)
            && let Some(file) = Scenario::params_key(text)
        {
            if link.params.is_some() {
                eprintln!(
                    "vbs-bridge: warning: --params overrides the setpoints file's params = \"{file}\""
                );
            } else {
                let base = path.parent().unwrap_or(Path::new("."));
                link.params = Some(base.join(&file));
            }
        }
        let loaded = load_params(link.params.as_deref(), &link.sets)?;
        let params = loaded.params;
        let floor = params.environment.floor_depth.unwrap_or(POOL_DEPTH_M);
        let max_depth = a.max_depth.unwrap_or(floor - FLOOR_MARGIN_M);
        check(
            "--max-depth",
            max_depth,
            &format!("0 < M <= the pool's floor, {floor} m"),
            max_depth > 0.0 && max_depth <= floor,
        )?;
        let sps = setpoints(a, &params, text.as_deref())?;
        if let Some((i, s)) = sps
            .iter()
            .enumerate()
            .find(|(_, s)| s.setpoint.depth_m > max_depth)
        {
            return Err(usage(format!(
                "setpoint {} (t_s = {} s): depth {} m is below the floor limit {max_depth} m (--max-depth, default the pool's floor {floor} m less {FLOOR_MARGIN_M} m): the hold would stop there (allowed: depths up to {max_depth} m)",
                i + 1,
                s.t_s,
                s.setpoint.depth_m
            )));
        }
        let plan = HoldPlan {
            // Not used by the hold: the vehicle is where it is.
            start: vbs_model::maneuver::Start {
                depth: 0.0,
                pitch: None,
                fill: [params.actuator.initial_fill; 2],
            },
            setpoints: sps,
            disturbances: Vec::new(),
            duration: a.duration,
        };
        let design = Design::for_params(&params, law, CONTROL_RATE_HZ)
            .map_err(|e| usage(format!("--params: the controller cannot be designed: {e}")))?;
        let mut record = super::record::RecordSetup::from_link(&link, Some(a.duration), None)?;
        let meta = &mut record.meta;
        meta.extra
            .insert("hold_controller".into(), law.name().to_string());
        meta.extra
            .insert("hold_max_depth_m".into(), max_depth.to_string());
        meta.extra.insert(
            "hold_setpoints".into(),
            a.setpoints.as_ref().map_or_else(
                || "--depth/--pitch".to_string(),
                |p| p.display().to_string(),
            ),
        );
        meta.extra
            .insert("hold_setpoints_toml".into(), setpoints_toml(&plan));
        record.recorder.hold = Some(HoldConfig::new(params, design, plan.clone(), max_depth));
        Ok(Self {
            record,
            link,
            law,
            plan,
            max_depth_m: max_depth,
        })
    }
}

/// The `hold` object of the summary.
#[derive(Debug, Serialize)]
pub struct HoldSummary {
    /// Why the hold stopped: `duration`, `signal`, `floor`, `link_lost` (null: it never
    /// started, no frame came).
    pub stopped: Option<StopKind>,
    /// The event's text.
    pub reason: Option<String>,
    /// When, in vehicle seconds since the first frame.
    pub stopped_at_s: Option<f64>,
    /// The floor limit [m].
    pub max_depth_limit_m: f64,
    /// Control steps taken.
    pub control_steps: u64,
    /// Output commands made.
    pub output_commands: u64,
    /// Depth samples the figures are computed on (the log's, to the stop).
    pub samples: usize,
    /// The figures: per segment settling, RMS errors after settling, largest excursions,
    /// pump energy and pump-on time (vbs-control's, as `vbs simulate --json`'s `hold`).
    #[serde(flatten)]
    pub figures: HoldReport,
}

/// The summary on stdout: `record`'s and the hold's.
#[derive(Debug, Serialize)]
struct HoldRunReport {
    #[serde(flatten)]
    record: Report,
    hold: HoldSummary,
}

/// A topic's messages decoded as `T`, each with its time since the hold's start `v0` [s].
fn series<T: serde::de::DeserializeOwned>(log: &Log, topic: Topic, v0: f64) -> Vec<(f64, T)> {
    log.topic(topic.name())
        .filter_map(|r| {
            let m = serde_json::from_value::<T>(r.json.clone()?).ok()?;
            Some((r.publish_time as f64 * 1e-9 - v0, m))
        })
        .collect()
}

/// The hold's samples from its log: at each depth sample from the hold's start to `end`
/// [s since the start], the latest pitch, the pump energy so far, the pump-on time it stands
/// for (to the next sample, if the actuators' echo then had a pump powered).
pub fn samples_of_log(log: &Log, v0: f64, end: f64) -> Vec<HoldSample> {
    let depths = series::<Depth>(log, Topic::Depth, v0);
    let attitudes = series::<Attitude>(log, Topic::Attitude, v0);
    let actuators = series::<Actuators>(log, Topic::Actuators, v0);
    let energy: Vec<(f64, f64)> = vbs_figures::log::pump_energy(log)
        .into_iter()
        .map(|(pt, e)| (pt as f64 * 1e-9 - v0, e))
        .collect();
    // The latest of `xs` at or before `t` (time order), by a cursor moving forward.
    fn latest<T>(xs: &[(f64, T)], k: &mut usize, t: f64) -> Option<usize> {
        while *k < xs.len() && xs[*k].0 <= t + 1e-9 {
            *k += 1;
        }
        k.checked_sub(1)
    }
    let (mut ka, mut kx, mut ke) = (0, 0, 0);
    let kept: Vec<&(f64, Depth)> = depths
        .iter()
        .filter(|(t, _)| *t >= -1e-9 && *t <= end + 1e-9)
        .collect();
    let mut out = Vec::with_capacity(kept.len());
    for (j, (t, d)) in kept.iter().enumerate() {
        let Some(ia) = latest(&attitudes, &mut ka, *t) else {
            continue;
        };
        let powered = latest(&actuators, &mut kx, *t).is_some_and(|i| {
            let a = &actuators[i].1;
            a.voltage_fore_v > 0.0 || a.voltage_aft_v > 0.0
        });
        let energy_j = latest(&energy, &mut ke, *t).map_or(0.0, |i| energy[i].1);
        let next = kept.get(j + 1).map_or(*t, |(tn, _)| *tn);
        out.push(HoldSample {
            t: t.max(0.0),
            depth_m: d.depth_m,
            pitch_rad: attitudes[ia].1.pitch_rad,
            energy_j,
            pump_on_s: if powered { next - t } else { 0.0 },
        });
    }
    // Energy counted from the hold's start.
    if let Some(e0) = out.first().map(|s| s.energy_j) {
        for s in &mut out {
            s.energy_j -= e0;
        }
    }
    out
}

/// What the summary needs of the setup.
struct Figures {
    law: LawKind,
    plan: HoldPlan,
    max_depth_m: f64,
}

/// The hold's summary from its log (read back from `path`).
fn summarise(
    path: &Path,
    setup: &Figures,
    outcome: Option<&HoldOutcome>,
) -> Result<HoldSummary, Failure> {
    let bytes = std::fs::read(path).map_err(|e| {
        Failure::Work(format!(
            "--out {}: cannot read it back: {e}",
            path.display()
        ))
    })?;
    let log = vbs_telemetry::read_log(&bytes)
        .map_err(|e| Failure::Work(format!("--out {}: not readable: {e}", path.display())))?;
    let v0 = outcome.and_then(|o| o.start_vehicle_s).unwrap_or(0.0);
    let end = outcome
        .and_then(|o| o.stopped_at_s)
        .unwrap_or(setup.plan.duration)
        .min(setup.plan.duration);
    let samples = samples_of_log(&log, v0, end);
    let mut plan = setup.plan.clone();
    plan.duration = end.max(f64::MIN_POSITIVE);
    plan.setpoints.retain(|s| s.t_s < plan.duration);
    let figures = report_of(&plan, &samples, setup.law, CONTROL_RATE_HZ);
    Ok(HoldSummary {
        stopped: outcome.and_then(|o| o.stopped),
        reason: outcome.and_then(|o| o.reason.clone()),
        stopped_at_s: outcome.and_then(|o| o.stopped_at_s),
        max_depth_limit_m: setup.max_depth_m,
        control_steps: outcome.map_or(0, |o| o.control_steps),
        output_commands: outcome.map_or(0, |o| o.output_commands),
        samples: samples.len(),
        figures,
    })
}

/// Run `vbs-bridge hold`.
pub fn run(a: &HoldArgs) -> Result<(), Failure> {
    let HoldSetup {
        record: rs,
        link,
        law,
        plan,
        max_depth_m,
    } = HoldSetup::from_args(a)?;
    let setup = Figures {
        law,
        plan,
        max_depth_m,
    };
    let link = &link;
    let out: PathBuf = link.out.clone();
    let done = record(link, rs)?;
    let summary = &done.summary;
    let outcome = summary.hold.as_ref();
    let hold = summarise(&out, &setup, outcome)?;
    let mut report = Report::new(
        out.display().to_string(),
        done.t,
        summary,
        link.pump_battery_id,
    );
    report.live = done.live;
    let stopped = hold.stopped;
    let reason = hold.reason.clone();
    print_json(&HoldRunReport {
        record: report,
        hold,
    })?;
    if let Some(p) = &link.plot {
        vbs_figures::log::plot_file(&out, p)
            .map_err(|e| Failure::Work(format!("{e} (the log {} is written)", out.display())))?;
    }
    if let Some(kind) = stopped.filter(|k| k.is_failure()) {
        return Err(Failure::Work(format!(
            "{} (the log {} is written)",
            reason.unwrap_or_else(|| format!("hold stopped: {kind:?}")),
            out.display()
        )));
    }
    if summary.failures.is_empty() {
        Ok(())
    } else {
        Err(Failure::Work(format!(
            "{} hold command(s) failed: {}",
            summary.failures.len(),
            summary.failures.join("; ")
        )))
    }
}
