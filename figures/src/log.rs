//! The plot of a log as it was measured (`vbs-bridge record --plot`): depth (the free surface
//! drawn, depth growing downwards), pitch, the pump current and the commanded inputs against
//! the log's clock, the log's events marked; in the style of the run's plot
//! ([`crate::trajectory`]), from the topics of docs/interfaces.md §7.2 read through
//! `vbs_telemetry`.
//!
//! Time is each record's publish time (the recorder's log clock: the vehicle's time, a
//! BATTERY_STATUS at the vehicle time it came with, a command at the vehicle time it was sent),
//! from the log's first depth or attitude sample.

use crate::FigureError;
use crate::plot::{self, Dash, Figure, Legend, Panel, Series};
use crate::trajectory::{EVENT_COLOURS, at_time};
use std::path::Path;
use vbs_telemetry::{Actuators, Attitude, Depth, Event, Level, Log, Pump, Topic};

/// One measured quantity over time.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Track {
    /// Its legend label.
    pub label: String,
    /// Time [s] on the log's clock, from the first depth or attitude sample.
    pub t: Vec<f64>,
    /// Its values (in the unit of its panel).
    pub v: Vec<f64>,
}

impl Track {
    fn new(label: &str) -> Self {
        Self {
            label: label.into(),
            ..Self::default()
        }
    }

    fn push(&mut self, t: f64, v: f64) {
        self.t.push(t);
        self.v.push(v);
    }
}

/// What a log's plot shows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Measured {
    /// The figure's title.
    pub title: String,
    /// Depth [m] (`/vbs/depth`).
    pub depth: Track,
    /// Pitch [deg] (`/vbs/attitude`).
    pub pitch_deg: Track,
    /// The pump currents [A] (`/vbs/pump`): `fore` and `aft` with a pump per tank, else the
    /// one `pump`.
    pub current: Vec<Track>,
    /// The commanded inputs as fractions 0-1: the output fractions of `/vbs/actuators` (pump
    /// throttles, selector, vent openings), or, in a log without them, each plan output's
    /// commanded pulse width (`/vbs/command`, sent) as a fraction, held until the next.
    pub inputs: Vec<Track>,
    /// Where the inputs come from (`/vbs/actuators` or `/vbs/command`), None: neither.
    pub input_source: Option<&'static str>,
    /// The events (`/vbs/event`): time [s] and level.
    pub events: Vec<(f64, Level)>,
    /// The depth setpoint [m] (`/vbs/setpoint`, a hold's), held from one to the next.
    pub depth_setpoint: Track,
    /// The pitch setpoint [deg].
    pub pitch_setpoint_deg: Track,
    /// The pumps' electrical energy so far [J] ([`pump_energy`]).
    pub energy: Track,
}

/// The pumps' electrical energy so far at each `/vbs/pump` sample: publish time [ns] and
/// energy [J], each sample's power (the current times the motor voltage the last
/// `/vbs/actuators` gave: the fore and aft currents on their pumps' voltages with a pump per
/// tank, else the total on the voltage of the tank fed) held to the next sample.
pub fn pump_energy(log: &Log) -> Vec<(u64, f64)> {
    let pumps = messages::<Pump>(log, Topic::Pump);
    let actuators = messages::<Actuators>(log, Topic::Actuators);
    let mut k = 0;
    let mut volts: Option<&Actuators> = None;
    let mut energy = 0.0;
    let mut out = Vec::with_capacity(pumps.len());
    let mut last: Option<(u64, f64)> = None;
    for (pt, p) in &pumps {
        if let Some((t_prev, power)) = last {
            energy += power * (*pt as f64 - t_prev as f64).max(0.0) * 1e-9;
        }
        out.push((*pt, energy));
        while k < actuators.len() && actuators[k].0 <= *pt {
            volts = Some(&actuators[k].1);
            k += 1;
        }
        let power = volts.map_or(0.0, |a| match (p.current_fore_a, p.current_aft_a) {
            (Some(f), Some(r)) => f * a.voltage_fore_v + r * a.voltage_aft_v,
            _ => p.current_a * (a.voltage_fore_v + a.voltage_aft_v),
        });
        last = Some((*pt, power));
    }
    out
}

/// A setpoint's track from its messages: held from one to the next and to `end`.
fn held(label: &str, points: &[(f64, f64)], end: f64) -> Track {
    let mut track = Track::new(label);
    for &(t, v) in points {
        if let Some(&last) = track.v.last() {
            track.push(t, last);
        }
        track.push(t, v);
    }
    if let (Some(&t), Some(&v)) = (track.t.last(), track.v.last())
        && end > t
    {
        track.push(end, v);
    }
    track
}

/// The seconds of a publish time from `t0` [ns].
fn seconds(pt: u64, t0: u64) -> f64 {
    (pt as f64 - t0 as f64) * 1e-9
}

/// The messages of a topic that decode as `T`, with their publish times (a message that does
/// not decode is left out: the plot shows what the log holds, `vbs fit` refuses such a log).
fn messages<T: serde::de::DeserializeOwned>(log: &Log, topic: Topic) -> Vec<(u64, T)> {
    log.topic(topic.name())
        .filter_map(|r| {
            let m = serde_json::from_value::<T>(r.json.clone()?).ok()?;
            Some((r.publish_time, m))
        })
        .collect()
}

impl Measured {
    /// The measured series of `log`, called `name` in the title. A log without a single
    /// depth or attitude sample has nothing to draw against and is refused.
    pub fn from_log(log: &Log, name: &str) -> Result<Self, FigureError> {
        let depths = messages::<Depth>(log, Topic::Depth);
        let attitudes = messages::<Attitude>(log, Topic::Attitude);
        let t0 = depths
            .iter()
            .map(|(pt, _)| *pt)
            .chain(attitudes.iter().map(|(pt, _)| *pt))
            .min()
            .ok_or_else(|| {
                FigureError::BadInput(format!(
                    "{name}: no {} or {} sample in the log: nothing to plot against",
                    Topic::Depth.name(),
                    Topic::Attitude.name()
                ))
            })?;
        let mut m = Measured {
            title: title(log, name),
            depth: Track::new("depth"),
            pitch_deg: Track::new("pitch"),
            ..Self::default()
        };
        for (pt, d) in &depths {
            m.depth.push(seconds(*pt, t0), d.depth_m);
        }
        for (pt, a) in &attitudes {
            m.pitch_deg.push(seconds(*pt, t0), a.pitch_rad.to_degrees());
        }
        m.current = currents(log, t0);
        let end = m
            .depth
            .t
            .last()
            .copied()
            .unwrap_or(0.0)
            .max(m.pitch_deg.t.last().copied().unwrap_or(0.0));
        let actuators = messages::<Actuators>(log, Topic::Actuators);
        if !actuators.is_empty() {
            m.inputs = actuator_inputs(&actuators, t0);
            m.input_source = Some("/vbs/actuators");
        } else {
            m.inputs = command_inputs(log, t0, end);
            if !m.inputs.is_empty() {
                m.input_source = Some("/vbs/command");
            }
        }
        let setpoints = messages::<vbs_telemetry::Setpoint>(log, Topic::Setpoint);
        let depth_sp: Vec<(f64, f64)> = setpoints
            .iter()
            .map(|(pt, s)| (seconds(*pt, t0), s.depth_m))
            .collect();
        let pitch_sp: Vec<(f64, f64)> = setpoints
            .iter()
            .map(|(pt, s)| (seconds(*pt, t0), s.pitch_deg))
            .collect();
        m.depth_setpoint = held("setpoint", &depth_sp, end);
        m.pitch_setpoint_deg = held("setpoint", &pitch_sp, end);
        m.energy = Track::new("pump energy");
        for (pt, e) in pump_energy(log) {
            m.energy.push(seconds(pt, t0), e);
        }
        let events = messages::<Event>(log, Topic::Event);
        m.events = events
            .iter()
            .map(|(pt, e)| (seconds(*pt, t0), e.level))
            .collect();
        Ok(m)
    }
}

/// "Recorded log FILE: params P, plan Q, ×speed", as far as the metadata says.
fn title(log: &Log, name: &str) -> String {
    let mut parts = Vec::new();
    if let Some(meta) = log.file_metadata() {
        if !meta.params.is_empty() {
            parts.push(format!("params {}", meta.params));
        }
        if let Some(plan) = &meta.plan {
            parts.push(format!("plan {plan}"));
        }
        if let Some(s) = meta.speed.filter(|s| *s != 1.0) {
            parts.push(format!("vehicle clock ×{s}"));
        }
    }
    let what = if log.truncated {
        format!("Log {name} (cut short)")
    } else {
        format!("Log {name}")
    };
    if parts.is_empty() {
        what
    } else {
        format!("{what}: {}", parts.join(", "))
    }
}

/// The pump currents: fore and aft where the log gives them, else the total.
fn currents(log: &Log, t0: u64) -> Vec<Track> {
    let pumps = messages::<Pump>(log, Topic::Pump);
    let per_tank = pumps
        .iter()
        .any(|(_, p)| p.current_fore_a.is_some() || p.current_aft_a.is_some());
    if per_tank {
        let mut fore = Track::new("fore");
        let mut aft = Track::new("aft");
        for (pt, p) in &pumps {
            let t = seconds(*pt, t0);
            fore.push(t, p.current_fore_a.unwrap_or(f64::NAN));
            aft.push(t, p.current_aft_a.unwrap_or(f64::NAN));
        }
        vec![fore, aft]
    } else if pumps.is_empty() {
        Vec::new()
    } else {
        let mut pump = Track::new("pump");
        for (pt, p) in &pumps {
            pump.push(seconds(*pt, t0), p.current_a);
        }
        vec![pump]
    }
}

/// The output fractions of `/vbs/actuators` the log has (a field no message gives is left
/// out).
fn actuator_inputs(actuators: &[(u64, Actuators)], t0: u64) -> Vec<Track> {
    type Get = fn(&Actuators) -> Option<f64>;
    let fields: [(&str, Get); 6] = [
        ("pump throttle", |a| a.pump_throttle),
        ("selector (1 fore, 0 aft)", |a| a.selector),
        ("fore pump", |a| a.pump_fore),
        ("aft pump", |a| a.pump_aft),
        ("fore vent", |a| a.vent_fore),
        ("aft vent", |a| a.vent_aft),
    ];
    fields
        .iter()
        .filter(|(_, get)| actuators.iter().any(|(_, a)| get(a).is_some()))
        .map(|(label, get)| {
            let mut track = Track::new(label);
            for (pt, a) in actuators {
                track.push(seconds(*pt, t0), get(a).unwrap_or(f64::NAN));
            }
            track
        })
        .collect()
}

/// Each output's commanded fraction (the commands sent, not their acks), held from one
/// command to the next and to `end`.
fn command_inputs(log: &Log, t0: u64, end: f64) -> Vec<Track> {
    let commands = messages::<vbs_telemetry::Command>(log, Topic::Command);
    let mut tracks: Vec<Track> = Vec::new();
    for (pt, c) in commands.iter().filter(|(_, c)| !c.acked) {
        let t = seconds(*pt, t0);
        let f = vbs_telemetry::output_map::fraction(c.pwm_us);
        let k = match tracks.iter().position(|tr| tr.label == c.name) {
            Some(k) => k,
            None => {
                tracks.push(Track::new(&c.name));
                tracks.len() - 1
            }
        };
        let track = &mut tracks[k];
        if let Some(&last) = track.v.last() {
            track.push(t, last);
        }
        track.push(t, f);
    }
    for track in &mut tracks {
        if let (Some(&t), Some(&v)) = (track.t.last(), track.v.last())
            && end > t
        {
            track.push(end, v);
        }
    }
    tracks
}

/// The name of an event level in the legend.
fn level_label(level: Level) -> &'static str {
    match level {
        Level::Info => "event",
        Level::Warning => "warning",
        Level::Error => "error",
    }
}

/// The figure `name` of a log: (a) depth, (b) pitch, (c) pump current, (d) commanded inputs;
/// the events as markers on the depth curve (one colour per level) and as a rug of their
/// times under the other panels.
pub fn figure(name: &str, m: &Measured) -> Figure {
    let (t0, t1) = [&m.depth.t, &m.pitch_deg.t]
        .iter()
        .flat_map(|t| t.first().into_iter().chain(t.last()))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &t| {
            (lo.min(t), hi.max(t))
        });
    let (t0, t1) = if t0 <= t1 { (t0, t1) } else { (0.0, 0.0) };
    let mut depth = Panel::new("(a) Depth (measured)", "Time t [s]", "Depth Z [m]")
        .y_down()
        .series(
            Series::new("free surface", vec![t0, t1], vec![0.0, 0.0])
                .color(2)
                .dash(Dash::Dashed),
        )
        .series(Series::new("depth", m.depth.t.clone(), m.depth.v.clone()).color(4));
    if !m.depth_setpoint.t.is_empty() {
        depth = depth.series(
            Series::new(
                "setpoint",
                m.depth_setpoint.t.clone(),
                m.depth_setpoint.v.clone(),
            )
            .color(1)
            .dash(Dash::Dashed),
        );
    }
    let mut levels: Vec<Level> = Vec::new();
    for (_, l) in &m.events {
        if !levels.contains(l) {
            levels.push(*l);
        }
    }
    for (k, level) in levels.iter().enumerate() {
        let times: Vec<f64> = m
            .events
            .iter()
            .filter(|(_, l)| l == level)
            .map(|(t, _)| *t)
            .collect();
        // An event before the first depth sample or after the last (the recording's end)
        // sits at the nearest one.
        let (first, last) = (
            m.depth.t.first().copied().unwrap_or(0.0),
            m.depth.t.last().copied().unwrap_or(0.0),
        );
        let z = times
            .iter()
            .map(|&t| at_time(&m.depth.t, &m.depth.v, t.clamp(first, last)))
            .collect();
        depth = depth.series(
            Series::new(level_label(*level), times, z)
                .color(EVENT_COLOURS[k % EVENT_COLOURS.len()])
                .width(3)
                .markers_only(),
        );
    }
    let times: Vec<f64> = m.events.iter().map(|(t, _)| *t).collect();
    let rug = |panel: Panel| {
        if times.is_empty() {
            panel
        } else {
            let n = times.len();
            panel.series(
                Series::new("events", times.clone(), vec![f64::NAN; n])
                    .color(7)
                    .rug(),
            )
        }
    };
    let mut pitch = Panel::new("(b) Pitch (measured)", "Time t [s]", "Pitch θ [deg]")
        .series(Series::new("pitch", m.pitch_deg.t.clone(), m.pitch_deg.v.clone()).color(4));
    if !m.pitch_setpoint_deg.t.is_empty() {
        pitch = pitch.series(
            Series::new(
                "setpoint",
                m.pitch_setpoint_deg.t.clone(),
                m.pitch_setpoint_deg.v.clone(),
            )
            .color(1)
            .dash(Dash::Dashed),
        );
    }
    let pitch = rug(pitch).legend(Legend::Best);
    // The energy where the log says the voltages: a current that flowed with none said
    // (the energy still 0) leaves it unknown, not 0 J.
    let flowed = m.current.iter().any(|tr| tr.v.iter().any(|i| *i > 0.0));
    let current_title = match m.energy.v.last() {
        Some(e) if !m.current.is_empty() && (*e > 0.0 || !flowed) => {
            format!("(c) Pump current (measured; pump energy {e:.1} J)")
        }
        _ => "(c) Pump current (measured)".to_string(),
    };
    let mut current = Panel::new(current_title, "Time t [s]", "Current [A]");
    for (k, tr) in m.current.iter().enumerate() {
        let s = Series::new(&tr.label, tr.t.clone(), tr.v.clone());
        current = current.series(if k == 0 {
            s.color(4).width(3)
        } else {
            s.color(5).dash(Dash::Dashed)
        });
    }
    let source = m.input_source.unwrap_or("none in the log");
    let mut inputs = Panel::new(
        format!("(d) Commanded inputs ({source})"),
        "Time t [s]",
        "Output fraction [0-1]",
    )
    .y_range(-0.05, 1.05)
    .legend(Legend::Best);
    // Fore solid, aft dashed, the shared pump's in colours of their own.
    const STYLES: [(usize, Dash); 6] = [
        (4, Dash::Solid),
        (5, Dash::Dashed),
        (1, Dash::Solid),
        (3, Dash::Dashed),
        (6, Dash::Solid),
        (0, Dash::Dashed),
    ];
    for (k, tr) in m.inputs.iter().enumerate() {
        let (colour, dash) = STYLES[k % STYLES.len()];
        inputs = inputs.series(
            Series::new(&tr.label, tr.t.clone(), tr.v.clone())
                .color(colour)
                .dash(dash),
        );
    }
    Figure::new(name, m.title.clone())
        .columns(2)
        .panel(depth)
        .panel(pitch)
        .panel(rug(current))
        .panel(rug(inputs))
}

/// Read the log at `log_path` and draw its plot to `out` (`.png` or `.svg`, its stem the
/// figure's name).
pub fn plot_file(log_path: &Path, out: &Path) -> Result<(), FigureError> {
    plot::check_extension(out)
        .map_err(|e| FigureError::BadInput(format!("--plot {}: {e}", out.display())))?;
    let bytes = std::fs::read(log_path)
        .map_err(|e| FigureError::Failed(format!("{}: cannot read it: {e}", log_path.display())))?;
    let log = vbs_telemetry::read_log(&bytes)
        .map_err(|e| FigureError::Failed(format!("{}: {e}", log_path.display())))?;
    let file = log_path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_else(|| log_path.display().to_string());
    let m = Measured::from_log(&log, &file)?;
    let name = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "log".into());
    plot::render_to(&figure(&name, &m), out)
        .map_err(|e| FigureError::Failed(format!("--plot {}: {e}", out.display())))
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

    use super::*;
    use std::io::Cursor;
    use vbs_telemetry::{FileMetadata, LogWriter};

    const S: u64 = 1_000_000_000;

    /// A log as the recorder writes one: vehicle times from 1000 s since boot, depth and
    /// attitude at 10 Hz over 10 s, a pump per tank at 5 Hz, the actuators at 2 Hz (the fore
    /// pump on for the first 4 s, the aft vent open after 6 s), a stall warning at 4 s.
    fn recorded(with_actuators: bool) -> Log {
        let meta = FileMetadata {
            params: "data/demo_platform.toml".into(),
            plan: Some("plan.toml".into()),
            ..FileMetadata::default()
        };
        let mut w = LogWriter::new(Cursor::new(Vec::new()), &meta).unwrap();
        let base = 1000 * S;
        for k in 0..=100u64 {
            let pt = base + k * S / 10;
            let t = k as f64 / 10.0;
            let depth = Depth {
                time_boot_ms: pt / 1_000_000,
                pressure_pa: 101325.0 + 9810.0 * 0.1 * t,
                depth_m: 0.1 * t,
                signed: None,
            };
            w.write(Topic::Depth, pt, pt, &depth).unwrap();
            let att = Attitude {
                time_boot_ms: pt / 1_000_000,
                roll_rad: 0.0,
                pitch_rad: (-2.0 * t).to_radians(),
                yaw_rad: 0.0,
                pitch_rate_rad_s: 0.0,
                signed: None,
            };
            w.write(Topic::Attitude, pt, pt, &att).unwrap();
            if k % 2 == 0 {
                let on = t < 4.0;
                let pump = Pump {
                    current_a: if on { 2.5 } else { 0.0 },
                    voltage_v: 11.1,
                    current_fore_a: Some(if on { 2.5 } else { 0.0 }),
                    current_aft_a: Some(0.0),
                    signed: None,
                };
                w.write(Topic::Pump, pt, pt, &pump).unwrap();
            }
            if with_actuators && k % 5 == 0 {
                let a = Actuators {
                    pump_fore: Some(if t < 4.0 { 1.0 } else { 0.0 }),
                    pump_aft: Some(0.0),
                    vent_fore: Some(0.0),
                    vent_aft: Some(if t >= 6.0 { 1.0 } else { 0.0 }),
                    ..Actuators::default()
                };
                w.write(Topic::Actuators, pt, pt, &a).unwrap();
            }
            if k == 40 {
                let e = Event {
                    level: Level::Warning,
                    text: "stall (fore)".into(),
                };
                w.write(Topic::Event, pt, pt, &e).unwrap();
            }
        }
        if !with_actuators {
            for (t, name, pwm) in [(0.0, "pump_fore", 1900.0), (4.0, "pump_fore", 1100.0)] {
                let pt = base + (t * 1e9) as u64;
                let c = vbs_telemetry::Command {
                    output: 9,
                    pwm_us: pwm,
                    name: name.into(),
                    acked: false,
                };
                w.write(Topic::Command, pt, pt, &c).unwrap();
                let ack = vbs_telemetry::Command { acked: true, ..c };
                w.write(Topic::Command, pt + S / 100, pt + S / 100, &ack)
                    .unwrap();
            }
        }
        let bytes = w.finish().unwrap().into_inner();
        vbs_telemetry::read_log(&bytes).unwrap()
    }

    #[test]
    fn a_recorded_log_is_read_on_its_clock_from_the_first_sample() {
        let m = Measured::from_log(&recorded(true), "run.mcap").unwrap();
        assert_eq!(m.depth.t.len(), 101);
        assert_eq!(m.depth.t[0], 0.0);
        assert!((m.depth.t[100] - 10.0).abs() < 1e-9);
        assert!((m.depth.v[50] - 0.5).abs() < 1e-12);
        // -2 deg/s of pitch, in degrees.
        assert!((m.pitch_deg.v[100] + 20.0).abs() < 1e-9);
        let labels: Vec<&str> = m.current.iter().map(|c| c.label.as_str()).collect();
        assert_eq!(labels, ["fore", "aft"]);
        assert_eq!(m.current[0].v[0], 2.5);
        assert_eq!(m.input_source, Some("/vbs/actuators"));
        let labels: Vec<&str> = m.inputs.iter().map(|c| c.label.as_str()).collect();
        assert_eq!(labels, ["fore pump", "aft pump", "fore vent", "aft vent"]);
        let aft_vent = &m.inputs[3];
        let at = |t: f64| {
            aft_vent.v[aft_vent
                .t
                .iter()
                .position(|x| (x - t).abs() < 1e-9)
                .unwrap()]
        };
        assert_eq!((at(5.5), at(6.0)), (0.0, 1.0));
        assert_eq!(m.events.len(), 1);
        assert!((m.events[0].0 - 4.0).abs() < 1e-9 && m.events[0].1 == Level::Warning);
        assert_eq!(
            m.title,
            "Log run.mcap: params data/demo_platform.toml, plan plan.toml"
        );
    }

    #[test]
    fn without_actuators_the_commands_sent_are_held_until_the_next() {
        let m = Measured::from_log(&recorded(false), "run.mcap").unwrap();
        assert_eq!(m.input_source, Some("/vbs/command"));
        assert_eq!(m.inputs.len(), 1);
        let tr = &m.inputs[0];
        assert_eq!(tr.label, "pump_fore");
        // 1900 us is 1.0 of the 1100-1900 us range, 1100 us 0; the acks are not commands.
        assert_eq!(tr.v, vec![1.0, 1.0, 0.0, 0.0]);
        let t: Vec<f64> = tr.t.iter().map(|t| (t * 1e6).round() / 1e6).collect();
        assert_eq!(t, vec![0.0, 4.0, 4.0, 10.0]);
    }

    #[test]
    fn the_figure_has_its_four_panels_axes_and_legends() {
        let m = Measured::from_log(&recorded(true), "run.mcap").unwrap();
        let fig = figure("run", &m);
        let titles: Vec<&str> = fig.panels.iter().map(|p| p.title.as_str()).collect();
        assert_eq!(
            titles,
            [
                "(a) Depth (measured)",
                "(b) Pitch (measured)",
                "(c) Pump current (measured)",
                "(d) Commanded inputs (/vbs/actuators)"
            ]
        );
        let depth = &fig.panels[0];
        assert!(depth.y_down);
        let labels = |p: &Panel| p.series.iter().map(|s| s.label.clone()).collect::<Vec<_>>();
        assert_eq!(labels(depth), ["free surface", "depth", "warning"]);
        // The warning sits on the depth curve at its time (0.4 m at 4 s).
        let warning = &depth.series[2];
        assert!((warning.y[0] - 0.4).abs() < 1e-9);
        // An event after the last depth sample (the recording's end) sits at the last depth.
        let mut late = m.clone();
        late.events.push((12.0, Level::Info));
        let fig_late = figure("run", &late);
        let event = fig_late.panels[0]
            .series
            .iter()
            .find(|s| s.label == "event")
            .unwrap();
        assert_eq!(event.y, vec![*m.depth.v.last().unwrap()]);
        assert_eq!(labels(&fig.panels[2]), ["fore", "aft", "events"]);
        assert_eq!(
            labels(&fig.panels[3]),
            ["fore pump", "aft pump", "fore vent", "aft vent", "events"]
        );
        let axes = plot::axes(&fig).unwrap();
        // Depth down: the axis runs from deep at the bottom to the surface at the top.
        assert!(axes[0].y.0 >= 1.0 && axes[0].y.1 <= 0.0, "{:?}", axes[0]);
        assert!(axes[0].x.0 <= 0.0 && axes[0].x.1 >= 10.0, "{:?}", axes[0]);
        assert!(axes[1].y.0 <= -20.0 && axes[1].y.1 >= 0.0, "{:?}", axes[1]);
        assert!(axes[2].y.0 <= 0.0 && axes[2].y.1 >= 2.5, "{:?}", axes[2]);
        assert_eq!(axes[3].y, (-0.05, 1.05));
    }

    #[test]
    fn plot_file_draws_png_and_svg_and_refuses_what_it_cannot() {
        let dir = std::env::temp_dir().join(format!("vbs-log-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let log = dir.join("run.mcap");
        let meta = FileMetadata::default();
        let mut w = LogWriter::new(Cursor::new(Vec::new()), &meta).unwrap();
        for k in 0..20u64 {
            let pt = k * S / 10;
            let d = Depth {
                time_boot_ms: k * 100,
                pressure_pa: 101325.0,
                depth_m: 0.01 * k as f64,
                signed: None,
            };
            w.write(Topic::Depth, pt, pt, &d).unwrap();
        }
        std::fs::write(&log, w.finish().unwrap().into_inner()).unwrap();
        for ext in ["png", "svg"] {
            let out = dir.join(format!("run.{ext}"));
            plot_file(&log, &out).unwrap();
            let bytes = std::fs::read(&out).unwrap();
            if ext == "png" {
                assert_eq!(&bytes[1..4], b"PNG");
            } else {
                let svg = String::from_utf8(bytes).unwrap();
                for text in [
                    "(a) Depth (measured)",
                    "free surface",
                    "(d) Commanded inputs",
                ] {
                    assert!(svg.contains(text), "{text}");
                }
            }
        }
        let e = plot_file(&log, &dir.join("run.jpg")).unwrap_err();
        assert!(e.is_bad_input() && e.to_string().contains("run.jpg"), "{e}");
        // A log with no depth or attitude: nothing to draw against, said so.
        let mut w = LogWriter::new(Cursor::new(Vec::new()), &meta).unwrap();
        let p = Pump {
            current_a: 1.0,
            voltage_v: 11.1,
            current_fore_a: None,
            current_aft_a: None,
            signed: None,
        };
        w.write(Topic::Pump, 0, 0, &p).unwrap();
        std::fs::write(&log, w.finish().unwrap().into_inner()).unwrap();
        let e = plot_file(&log, &dir.join("run.png")).unwrap_err();
        assert!(
            e.to_string().contains("no /vbs/depth or /vbs/attitude"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
