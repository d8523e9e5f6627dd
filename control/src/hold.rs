//! Hold scenarios and the hold's figures.
//!
//! A scenario file with `setpoints = [{ t_s, depth_m, pitch_deg }, ...]` is run in closed loop
//! (docs/interfaces.md §3.3): its start and duration are read as any scenario's; it gives no
//! open-loop inputs (the controller drives the actuators); `disturbances = [{ t_s,
//! buoyancy_n }, ...]` are steps of net buoyancy. The figures of a run ([`segments`]) are per
//! setpoint segment: settling time (entering and staying within the band), RMS errors after
//! settling, the largest excursion after settling, the deepest point, pump energy and
//! pump-on time.

use crate::closed_loop::{Disturbance, HoldPlan, LoopResult, TimedSetpoint};
use crate::types::Setpoint;
use serde::Serialize;
use vbs_model::params::Params;
use vbs_model::scenario::{Scenario, ScenarioError};

/// The band a segment must enter and stay in to count as settled: ±5 cm.
pub const DEPTH_BAND_M: f64 = 0.05;
/// ... and ±2°.
pub const PITCH_BAND_DEG: f64 = 2.0;
/// The deepest a setpoint may ask for where the params give no design depth limit [m] (the
/// pool's 3.35 m less a margin for the hull).
pub const MAX_SETPOINT_DEPTH_M: f64 = 3.0;
/// The largest pitch a setpoint may ask for [deg].
pub const MAX_SETPOINT_PITCH_DEG: f64 = 45.0;

/// The keys a hold scenario adds.
pub const HOLD_KEYS: [&str; 2] = ["setpoints", "disturbances"];

/// A scenario file run in closed loop.
#[derive(Debug, Clone, PartialEq)]
pub struct HoldScenario {
    /// The scenario (start, duration, params file; no inputs).
    pub scenario: Scenario,
    /// The closed-loop plan.
    pub plan: HoldPlan,
}

/// Whether a scenario file's text asks for a closed loop (has `setpoints`).
pub fn is_hold(text: &str) -> bool {
    text.parse::<toml::Table>()
        .is_ok_and(|t| t.contains_key("setpoints"))
}

fn err(name: &str, key: &str, message: impl Into<String>) -> ScenarioError {
    ScenarioError {
        scenario: name.to_string(),
        key: key.to_string(),
        message: message.into(),
    }
}

fn number(name: &str, key: &str, v: Option<&toml::Value>) -> Result<f64, ScenarioError> {
    let x = match v {
        Some(toml::Value::Float(x)) => *x,
        Some(toml::Value::Integer(i)) => *i as f64,
        Some(other) => {
            return Err(err(
                name,
                key,
                format!("must be a number, found {}", other.type_str()),
            ));
        }
        None => return Err(err(name, key, "missing")),
    };
    if x.is_finite() {
        Ok(x)
    } else {
        Err(err(name, key, format!("{x} is not a finite number")))
    }
}

/// The tables of array `key`, each with only `allowed` keys.
fn tables<'a>(
    name: &str,
    key: &str,
    v: &'a toml::Value,
    allowed: &[&str],
) -> Result<Vec<&'a toml::Table>, ScenarioError> {
    let arr = v.as_array().ok_or_else(|| {
        err(
            name,
            key,
            format!(
                "must be an array of tables [{{ {} }}, ...]",
                allowed.join(", ")
            ),
        )
    })?;
    let mut out = Vec::new();
    for (i, item) in arr.iter().enumerate() {
        let k = format!("{key}[{}]", i + 1);
        let t = item.as_table().ok_or_else(|| {
            err(
                name,
                &k,
                format!("must be a table {{ {} }}", allowed.join(", ")),
            )
        })?;
        for key in t.keys() {
            if !allowed.contains(&key.as_str()) {
                return Err(err(
                    name,
                    &format!("{k}.{key}"),
                    format!("unknown key (allowed: {})", allowed.join(", ")),
                ));
            }
        }
        out.push(t);
    }
    Ok(out)
}

impl HoldScenario {
    /// A hold scenario from a scenario file's text.
    pub fn parse(text: &str, name: &str, params: &Params) -> Result<Self, ScenarioError> {
        let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            err(
                name,
                "(file)",
                format!("not valid TOML: {}", e.to_string().trim()),
            )
        })?;
        let sp_value = table
            .remove("setpoints")
            .ok_or_else(|| err(name, "setpoints", "missing: a closed-loop scenario needs setpoints = [{ t_s, depth_m, pitch_deg }, ...]"))?;
        let dist_value = table.remove("disturbances");
        for key in ["fore", "aft", "pump", "step"] {
            if table.contains_key(key) {
                return Err(err(
                    name,
                    key,
                    "not allowed with setpoints: in closed loop the controller drives the actuators (give either open-loop inputs or setpoints)",
                ));
            }
        }
        let scenario = Scenario::from_table(name, &table, params, true)?;
        let duration = scenario.plan.duration;
        let max_depth = params.actuator.depth_limit.unwrap_or(MAX_SETPOINT_DEPTH_M);
        let setpoints = read_setpoints(name, &sp_value, duration, max_depth)?;
        let disturbances = match dist_value {
            Some(v) => read_disturbances(name, &v, duration)?,
            None => Vec::new(),
        };
        let plan = HoldPlan {
            start: scenario.plan.start,
            setpoints,
            disturbances,
            duration,
        };
        Ok(Self { scenario, plan })
    }
}

/// `setpoints = [{ t_s, depth_m, pitch_deg }, ...]`: the first at 0, in time order, before
/// the end, each depth within `0..=max_depth` and pitch within ±[`MAX_SETPOINT_PITCH_DEG`].
fn read_setpoints(
    name: &str,
    value: &toml::Value,
    duration: f64,
    max_depth: f64,
) -> Result<Vec<TimedSetpoint>, ScenarioError> {
    let mut setpoints = Vec::new();
    let mut last = f64::NEG_INFINITY;
    let entries = tables(name, "setpoints", value, &["t_s", "depth_m", "pitch_deg"])?;
    for (i, t) in entries.into_iter().enumerate() {
        let k = format!("setpoints[{}]", i + 1);
        let ts = number(name, &format!("{k}.t_s"), t.get("t_s"))?;
        let refuse = |field: &str, why: String| Err(err(name, &format!("{k}.{field}"), why));
        if ts < 0.0 || ts >= duration {
            return refuse(
                "t_s",
                format!("{ts} s (allowed: 0 <= t_s < duration = {duration})"),
            );
        }
        if i == 0 && ts != 0.0 {
            return refuse(
                "t_s",
                format!("{ts} s: the first setpoint must be at t_s = 0"),
            );
        }
        if ts <= last {
            return refuse(
                "t_s",
                format!("{ts} s is not after the previous setpoint ({last} s)"),
            );
        }
        last = ts;
        let depth = number(name, &format!("{k}.depth_m"), t.get("depth_m"))?;
        if !(0.0..=max_depth).contains(&depth) {
            return refuse(
                "depth_m",
                format!(
                    "{depth} m (allowed: 0 <= depth_m <= {max_depth}: the design depth limit, else the pool's {MAX_SETPOINT_DEPTH_M} m)"
                ),
            );
        }
        let pitch = match t.get("pitch_deg") {
            None => 0.0,
            v => number(name, &format!("{k}.pitch_deg"), v)?,
        };
        if pitch.abs() > MAX_SETPOINT_PITCH_DEG {
            return refuse(
                "pitch_deg",
                format!(
                    "{pitch} deg (allowed: -{MAX_SETPOINT_PITCH_DEG} <= pitch_deg <= {MAX_SETPOINT_PITCH_DEG})"
                ),
            );
        }
        setpoints.push(TimedSetpoint {
            t_s: ts,
            setpoint: Setpoint {
                depth_m: depth,
                pitch_rad: pitch.to_radians(),
            },
        });
    }
    if setpoints.is_empty() {
        return Err(err(
            name,
            "setpoints",
            "empty: give at least one setpoint at t_s = 0",
        ));
    }
    Ok(setpoints)
}

/// `disturbances = [{ t_s, buoyancy_n }, ...]`: in time order, within the run.
fn read_disturbances(
    name: &str,
    value: &toml::Value,
    duration: f64,
) -> Result<Vec<Disturbance>, ScenarioError> {
    let mut disturbances = Vec::new();
    let mut last = f64::NEG_INFINITY;
    let entries = tables(name, "disturbances", value, &["t_s", "buoyancy_n"])?;
    for (i, t) in entries.into_iter().enumerate() {
        let k = format!("disturbances[{}]", i + 1);
        let ts = number(name, &format!("{k}.t_s"), t.get("t_s"))?;
        if ts < 0.0 || ts > duration || ts < last {
            return Err(err(
                name,
                &format!("{k}.t_s"),
                format!("{ts} s (allowed: 0 <= t_s <= duration = {duration}, in time order)"),
            ));
        }
        last = ts;
        let b = number(name, &format!("{k}.buoyancy_n"), t.get("buoyancy_n"))?;
        disturbances.push(Disturbance {
            t_s: ts,
            buoyancy_n: b,
        });
    }
    Ok(disturbances)
}

/// The figures of one setpoint segment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Segment {
    /// Its start [s].
    pub t_start_s: f64,
    /// Its end [s].
    pub t_end_s: f64,
    /// Its depth setpoint [m].
    pub depth_setpoint_m: f64,
    /// Its pitch setpoint [deg].
    pub pitch_setpoint_deg: f64,
    /// From the segment's start to entering the band and staying in it to the segment's end
    /// [s]; None: not settled by then.
    pub settling_time_s: Option<f64>,
    /// RMS depth error after settling [m].
    pub rms_depth_error_m: Option<f64>,
    /// RMS pitch error after settling [deg].
    pub rms_pitch_error_deg: Option<f64>,
    /// The largest depth error after settling [m].
    pub max_depth_excursion_m: Option<f64>,
    /// The largest pitch error after settling [deg].
    pub max_pitch_excursion_deg: Option<f64>,
    /// The deepest the CB went in the segment [m].
    pub max_depth_m: f64,
    /// Electrical energy of the pumps over the segment [J].
    pub pump_energy_j: f64,
    /// ... after settling [J].
    pub settled_pump_energy_j: Option<f64>,
    /// ... per minute of settled hold [J/min].
    pub settled_energy_per_minute_j: Option<f64>,
    /// Time with a pump powered [s].
    pub pump_on_time_s: f64,
}

/// One sample of a hold, as its figures need it: the closed loop's control steps, or a
/// recorded hold's depth samples (`vbs-bridge hold`: the logged depth, pitch, pump energy).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldSample {
    /// Time since the hold's start [s].
    pub t: f64,
    /// Depth of the CB [m].
    pub depth_m: f64,
    /// Pitch [rad].
    pub pitch_rad: f64,
    /// Electrical energy of the pumps so far [J].
    pub energy_j: f64,
    /// The time with a pump powered this sample stands for [s] (its interval, if pumping).
    pub pump_on_s: f64,
}

/// The figures of a closed-loop run: one [`Segment`] per setpoint.
pub fn segments(plan: &HoldPlan, r: &LoopResult) -> Vec<Segment> {
    let samples: Vec<HoldSample> = r
        .ticks
        .iter()
        .map(|k| HoldSample {
            t: k.t,
            depth_m: k.depth_m,
            pitch_rad: k.pitch_rad,
            energy_j: k.energy_j,
            pump_on_s: if k.command.pumping() { r.period_s } else { 0.0 },
        })
        .collect();
    segments_of(plan, &samples)
}

/// The figures of a hold's samples (in time order) through `plan`'s setpoints: one
/// [`Segment`] per setpoint.
pub fn segments_of(plan: &HoldPlan, samples: &[HoldSample]) -> Vec<Segment> {
    let mut out = Vec::new();
    let n = plan.setpoints.len();
    for (i, s) in plan.setpoints.iter().enumerate() {
        let t0 = s.t_s;
        let t1 = if i + 1 < n {
            plan.setpoints[i + 1].t_s
        } else {
            plan.duration
        };
        let last_segment = i + 1 == n;
        let ticks: Vec<_> = samples
            .iter()
            .filter(|k| k.t >= t0 - 1e-9 && (k.t < t1 - 1e-9 || (last_segment && k.t <= t1)))
            .collect();
        // The energy at the segment's end: at the next segment's first sample.
        let end_energy = samples
            .iter()
            .find(|k| k.t >= t1 - 1e-9)
            .or(samples.last())
            .map_or(0.0, |k| k.energy_j);
        let sp = s.setpoint;
        let inside = |k: &&HoldSample| {
            (k.depth_m - sp.depth_m).abs() <= DEPTH_BAND_M
                && (k.pitch_rad - sp.pitch_rad).to_degrees().abs() <= PITCH_BAND_DEG
        };
        // The last sample outside the band; settled from the one after it.
        let settled_from = match ticks.iter().rposition(|k| !inside(k)) {
            None => Some(0),
            Some(j) if j + 1 < ticks.len() => Some(j + 1),
            Some(_) => None,
        };
        let energy_at = |j: usize| ticks[j].energy_j;
        let pump_on: f64 = ticks.iter().filter(|k| k.t < t1).map(|k| k.pump_on_s).sum();
        let max_depth = ticks
            .iter()
            .map(|k| k.depth_m)
            .fold(f64::NEG_INFINITY, f64::max);
        let mut seg = Segment {
            t_start_s: t0,
            t_end_s: t1,
            depth_setpoint_m: sp.depth_m,
            pitch_setpoint_deg: sp.pitch_rad.to_degrees(),
            settling_time_s: None,
            rms_depth_error_m: None,
            rms_pitch_error_deg: None,
            max_depth_excursion_m: None,
            max_pitch_excursion_deg: None,
            max_depth_m: max_depth,
            pump_energy_j: if ticks.is_empty() {
                0.0
            } else {
                end_energy - energy_at(0)
            },
            settled_pump_energy_j: None,
            settled_energy_per_minute_j: None,
            pump_on_time_s: pump_on,
        };
        if let Some(j) = settled_from {
            let after = &ticks[j..];
            let count = after.len() as f64;
            let (mut sd, mut sp2, mut md, mut mp) = (0.0, 0.0, 0.0_f64, 0.0_f64);
            for k in after {
                let ed = k.depth_m - sp.depth_m;
                let ep = (k.pitch_rad - sp.pitch_rad).to_degrees();
                sd += ed * ed;
                sp2 += ep * ep;
                md = md.max(ed.abs());
                mp = mp.max(ep.abs());
            }
            seg.settling_time_s = Some(ticks[j].t - t0);
            seg.rms_depth_error_m = Some((sd / count).sqrt());
            seg.rms_pitch_error_deg = Some((sp2 / count).sqrt());
            seg.max_depth_excursion_m = Some(md);
            seg.max_pitch_excursion_deg = Some(mp);
            let e = end_energy - energy_at(j);
            seg.settled_pump_energy_j = Some(e);
            let minutes = (t1 - ticks[j].t) / 60.0;
            if minutes > 0.0 {
                seg.settled_energy_per_minute_j = Some(e / minutes);
            }
        }
        out.push(seg);
    }
    out
}

impl HoldScenario {
    /// The same scenario with another duration (a setpoint or disturbance past it is an error
    /// naming it).
    pub fn with_duration(mut self, duration: f64) -> Result<Self, ScenarioError> {
        self.scenario = self.scenario.with_duration(duration)?;
        let late = self
            .plan
            .setpoints
            .iter()
            .map(|s| s.t_s)
            .chain(self.plan.disturbances.iter().map(|d| d.t_s))
            .find(|&t| t >= duration && t > 0.0);
        if let Some(t) = late {
            return Err(err(
                &self.scenario.name,
                "--duration",
                format!("{duration} s ends before a setpoint or disturbance at {t} s"),
            ));
        }
        self.plan.duration = duration;
        Ok(self)
    }

    /// The same scenario started elsewhere (see [`Scenario::with_initial_depth`]).
    pub fn with_initial_depth(
        mut self,
        params: &Params,
        depth: vbs_model::scenario::InitialDepth,
    ) -> Result<Self, ScenarioError> {
        self.scenario = self.scenario.with_initial_depth(params, depth)?;
        self.plan.start = self.scenario.plan.start;
        Ok(self)
    }
}

/// The `hold` object of `vbs simulate --json` (docs/interfaces.md §3.2).
#[derive(Debug, Clone, Serialize)]
pub struct HoldReport {
    /// The law (`vbs`, `pid`).
    pub controller: &'static str,
    /// Control steps per second.
    pub control_rate_hz: f64,
    /// The settling band's depth half-width [m].
    pub depth_band_m: f64,
    /// The settling band's pitch half-width [deg].
    pub pitch_band_deg: f64,
    /// One per setpoint.
    pub segments: Vec<Segment>,
    /// The deepest the CB went [m].
    pub max_depth_m: f64,
    /// Electrical energy of the pumps over the run [J].
    pub pump_energy_j: f64,
    /// Time with a pump powered over the run [s].
    pub pump_on_time_s: f64,
}

/// The report of a closed-loop run of `plan` by law `law`.
pub fn report(plan: &HoldPlan, r: &LoopResult, law: crate::LawKind) -> HoldReport {
    let segments = segments(plan, r);
    HoldReport {
        controller: law.name(),
        control_rate_hz: 1.0 / r.period_s,
        depth_band_m: DEPTH_BAND_M,
        pitch_band_deg: PITCH_BAND_DEG,
        max_depth_m: r
            .ticks
            .iter()
            .map(|k| k.depth_m)
            .fold(f64::NEG_INFINITY, f64::max),
        pump_energy_j: r.run.last.out.energy,
        pump_on_time_s: segments.iter().map(|s| s.pump_on_time_s).sum(),
        segments,
    }
}

/// The report of a recorded hold (`vbs-bridge hold`): its samples through `plan` by law `law`
/// at `control_rate_hz`; the energy is the samples' last (counted from 0 at the start).
pub fn report_of(
    plan: &HoldPlan,
    samples: &[HoldSample],
    law: crate::LawKind,
    control_rate_hz: f64,
) -> HoldReport {
    let segments = segments_of(plan, samples);
    HoldReport {
        controller: law.name(),
        control_rate_hz,
        depth_band_m: DEPTH_BAND_M,
        pitch_band_deg: PITCH_BAND_DEG,
        max_depth_m: samples
            .iter()
            .map(|k| k.depth_m)
            .fold(f64::NEG_INFINITY, f64::max),
        pump_energy_j: samples.last().map_or(0.0, |k| k.energy_j),
        pump_on_time_s: segments.iter().map(|s| s.pump_on_time_s).sum(),
        segments,
    }
}

/// The control rate of `vbs simulate`'s closed loop [Hz] (the recorder's attitude rate).
pub const CONTROL_RATE_HZ: f64 = 20.0;

/// Run a hold scenario on the vehicle of `params` with the controller designed from the same
/// params (law `law`, at [`CONTROL_RATE_HZ`], starting from the scenario's fills).
pub fn run(
    params: &Params,
    hs: &HoldScenario,
    law: crate::LawKind,
    opts: &crate::closed_loop::LoopOptions,
    progress: impl FnMut(f64),
) -> Result<(LoopResult, HoldReport), crate::closed_loop::LoopError> {
    let design = crate::Design::for_params(params, law, CONTROL_RATE_HZ)?
        .with_initial_fill(hs.plan.start.fill, params.actuator.tank_volume);
    let r = crate::closed_loop::run(params, params, design, &hs.plan, opts, progress)?;
    let rep = report(&hs.plan, &r, law);
    Ok((r, rep))
}
