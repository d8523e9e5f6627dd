//! How a logged run starts: at rest at its first depth and pitch, or floating at the surface;
//! the tanks' fills then (which a pool log does not carry), and the fills that hold a vehicle
//! where a log starts.

use crate::log::{LogData, Series};
use vbs_model::maneuver::{Start, Vehicle};
use vbs_model::params::Params;

/// The tanks' fills at the start of the logged run (a log does not carry them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InitialFill {
    /// Both at the params' `actuator.initial_fill` (freed with it, if it is free).
    Params,
    /// Both at the neutral fill of each parameter set tried (W = B: a log that starts at rest,
    /// as `vbs-bridge sim-vehicle` does by default).
    Neutral,
    /// Fore and aft as given.
    Fixed([f64; 2]),
    /// The fills that hold the vehicle where the log starts: at rest under water, neutral
    /// (W = B) and balanced at the start's pitch, for each parameter set tried (a vehicle at
    /// rest below the surface is neutral); floating, the params' `actuator.initial_fill`.
    Held,
}

/// How the logged run starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartSpec {
    /// At rest at the logged depth and pitch (the start coordinates, when free, move them).
    pub logged: Start,
    /// The tanks' fills.
    pub initial_fill: InitialFill,
    /// Floating at rest instead: the floating equilibrium of each parameter set's fills.
    pub floating: bool,
}

/// A pose at rest: depth of the CB [m] and pitch [rad].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Depth of the CB [m].
    pub depth: f64,
    /// Pitch [rad].
    pub pitch: f64,
}

/// What the fit's coordinates say of a run's start (None: as the spec has it).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StartCoordinates {
    /// The depth at rest [m].
    pub depth: Option<f64>,
    /// The pitch at rest [rad].
    pub pitch: Option<f64>,
    /// The fills, fore and aft.
    pub fill: [Option<f64>; 2],
}

impl StartSpec {
    /// The start of parameter set `p` with the start coordinates `c` (the fills follow
    /// `actuator.initial_fill` or the option; a floating start is the floating equilibrium of
    /// those fills, an error where the set is heavy at them), or why there is none.
    pub fn start_of(&self, p: &Params, c: &StartCoordinates) -> Result<Start, String> {
        let h = p.actuator.initial_fill;
        let mut start = self.logged;
        if let Some(z) = c.depth {
            start.depth = z;
        }
        if let Some(th) = c.pitch {
            start.pitch = Some(th);
        }
        let vehicle = || Vehicle::from_params(p).map_err(|e| e.to_string());
        let mut fill = match self.initial_fill {
            InitialFill::Params => [h, h],
            InitialFill::Fixed(f) => f,
            InitialFill::Neutral => match vehicle() {
                Ok(v) => {
                    let n = v.body.neutral_water_volume() / (2.0 * v.act.tank_volume);
                    [n, n]
                }
                Err(_) => [h, h],
            },
            InitialFill::Held if self.floating => [h, h],
            InitialFill::Held => held_fills(&vehicle()?, start.pitch.unwrap_or(0.0))
                .ok_or("no fills make this parameter set neutral")?,
        };
        for (f, given) in fill.iter_mut().zip(c.fill) {
            if let Some(v) = given {
                *f = v;
            }
        }
        if self.floating {
            return vehicle()?.floating_start(fill).map_err(|e| e.to_string());
        }
        Ok(Start { fill, ..start })
    }
}

fn mean_before(s: &Series, until: f64) -> Option<f64> {
    let v: Vec<f64> =
        s.t.iter()
            .zip(&s.v)
            .take_while(|(t, _)| **t < until)
            .map(|(_, v)| *v)
            .collect();
    if v.is_empty() {
        s.v.first().copied()
    } else {
        Some(v.iter().sum::<f64>() / v.len() as f64)
    }
}

/// The logged start: at rest at the first depth and pitch — averaged over the samples before
/// the first input change (at most the first second), which the noise would otherwise shift.
pub fn logged_start(data: &LogData, params: &Params) -> Start {
    let first_change = data.inputs.get(1).map_or(f64::INFINITY, |c| c.0).min(1.0);
    let h = params.actuator.initial_fill;
    Start {
        depth: mean_before(&data.depth, first_change).unwrap_or(0.0),
        pitch: mean_before(&data.pitch, first_change),
        fill: [h, h],
    }
}

/// Whether the vehicle of `params` at the logged start is at the surface (a buoyant
/// component not fully under water): then at rest it can only be floating.
pub fn starts_at_surface(params: &Params, start: &Start) -> bool {
    Vehicle::from_params(params).is_ok_and(|v| {
        !v.body
            .immersion(start.depth, start.pitch.unwrap_or(0.0))
            .submerged
    })
}

/// The fills of the vehicle `v` at rest under water at pitch `pitch` [rad]: the neutral water
/// (W = B) split between the tanks so that its static pitch is `pitch` (the split found by
/// bisection; the nearer end where no split reaches that pitch). None where no fills can make
/// it neutral.
pub fn held_fills(v: &Vehicle, pitch: f64) -> Option<[f64; 2]> {
    let [vf, va] = v.tank_volumes();
    let total = v.body.neutral_water_volume();
    if !(total >= 0.0 && total <= vf + va) {
        return None;
    }
    // The fore tank's water from `lo` to `hi`, the aft tank's the rest.
    let (mut lo, mut hi) = ((total - va).max(0.0), total.min(vf));
    let miss = |w: f64| v.body.static_pitch([w, total - w]) - pitch;
    let (m_lo, m_hi) = (miss(lo), miss(hi));
    if m_lo.signum() == m_hi.signum() {
        let w = if m_lo.abs() <= m_hi.abs() { lo } else { hi };
        return Some([w / vf, (total - w) / va]);
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if miss(mid).signum() == m_lo.signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let w = 0.5 * (lo + hi);
    Some([w / vf, (total - w) / va])
}

/// The floating pose of `v` at fills `f`.
fn floating_pose(v: &Vehicle, f: [f64; 2]) -> Option<[f64; 2]> {
    let s = v.floating_start(f).ok()?;
    Some([s.depth, s.pitch.unwrap_or(0.0)])
}

/// The fills at which the vehicle `v` floats at depth `depth` [m] and pitch `pitch` [rad]: the
/// floating equilibrium inverted by Newton's method from `guess` (finite differences; each
/// fill kept inside (0, 1)). None where it does not converge.
pub fn fills_for_pose(v: &Vehicle, depth: f64, pitch: f64, guess: [f64; 2]) -> Option<[f64; 2]> {
    let mut f = guess.map(|h| h.clamp(0.01, 0.99));
    for _ in 0..30 {
        let p0 = floating_pose(v, f)?;
        let r = [p0[0] - depth, p0[1] - pitch];
        if r[0].abs() < 1e-7 && r[1].abs() < 1e-7 {
            return Some(f);
        }
        let h = 1e-5;
        let pf = floating_pose(v, [f[0] + h, f[1]])?;
        let pa = floating_pose(v, [f[0], f[1] + h])?;
        let j = [
            [(pf[0] - p0[0]) / h, (pa[0] - p0[0]) / h],
            [(pf[1] - p0[1]) / h, (pa[1] - p0[1]) / h],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if !det.is_finite() || det.abs() < 1e-300 {
            return None;
        }
        let d0 = (j[1][1] * r[0] - j[0][1] * r[1]) / det;
        let d1 = (-j[1][0] * r[0] + j[0][0] * r[1]) / det;
        f = [
            (f[0] - d0).clamp(0.001, 0.999),
            (f[1] - d1).clamp(0.001, 0.999),
        ];
    }
    None
}

/// The fills to start a search of a run's fills at the start from: with parameter set `p`
/// (a first fit's), those whose floating pose is the logged one (a floating start), or that
/// hold it neutral at the logged pitch (at rest under water); the params' where neither can
/// be found.
pub fn start_fills_guess(p: &Params, data: &LogData, floating: bool) -> [f64; 2] {
    let h = p.actuator.initial_fill;
    let Ok(v) = Vehicle::from_params(p) else {
        return [h, h];
    };
    let logged = logged_start(data, p);
    let pitch = logged.pitch.unwrap_or(0.0);
    let found = if floating {
        fills_for_pose(&v, logged.depth, pitch, [h, h])
    } else {
        held_fills(&v, pitch)
    };
    found.unwrap_or([h, h])
}
