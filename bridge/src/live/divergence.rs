//! Divergence: the vehicle departing from its model, told apart by the signal that departs.
//!
//! Each signal's residuals (measured − predicted) are averaged over the last [`WINDOW_S`] of
//! vehicle time; the mean of n samples of white noise of level σ has a spread of σ/√n, so a
//! mean beyond [`K`] σ (at least 10 samples: ≥ 9.5 standard errors of that mean) is no noise.
//! Nor is it worth a warning below [`FLOOR`], the least departure that matters on the deck
//! (5 mm of depth, 5 mrad of pitch, 20 mA of current: two steps of BATTERY_STATUS' 10 mA) —
//! a sensor far quieter than that (the virtual prototype's depth: 0.1 mm) would otherwise
//! flag the model's least imperfection. The threshold is max(K σ, FLOOR).
//! When the mean stays beyond it for [`T_S`], a warning names the signal, the mean residual (in its
//! unit and in σ), how long, and the likely causes the model can tell apart:
//! - depth departs while pitch holds (or pitch departs only after it): a buoyancy offset (a
//!   leak, a tank's bladder or the ballast not what the parameters say);
//! - pitch departs: a trim offset (a moved mass, a tank's fill not the model's);
//! - the current departs: a pump or vent fault (a stuck or leaking vent, a blocked or dry
//!   pump, a motor that stalls).
//!
//! Pure: residuals in, warnings out. A signal warns once; it is re-armed when its mean is back
//! within K σ for T.

use vbs_telemetry::Signal;

/// The threshold of the mean residual, in noise levels (σ of one sample).
pub const K: f64 = 3.0;
/// The least departure worth a warning, whatever the noise [m, rad, A].
pub const FLOOR: [f64; 3] = [0.005, 0.005, 0.020];
/// The window of the mean [s of vehicle time].
pub const WINDOW_S: f64 = 1.0;
/// How long the mean must stay beyond K σ [s of vehicle time].
pub const T_S: f64 = 2.0;
/// Fewer samples in the window than this: no verdict (a signal at a low rate).
pub const MIN_SAMPLES: usize = 5;

/// A divergence found.
#[derive(Debug, Clone, PartialEq)]
pub struct Warning {
    /// The signal.
    pub signal: Signal,
    /// The mean residual over the window [its unit].
    pub mean: f64,
    /// The noise level [its unit].
    pub sigma: f64,
    /// Since when it has been beyond [s of vehicle time since the log's start].
    pub since: f64,
    /// For how long [s].
    pub duration: f64,
    /// Whether the other attitude signal holds (for depth: pitch; for pitch: depth): within its
    /// threshold, beyond it by less than a third of this one's excess, or only since after
    /// this one departed.
    pub others_hold: bool,
}

impl Warning {
    /// The likely cause, in words.
    pub fn cause(&self) -> &'static str {
        match (self.signal, self.others_hold) {
            (Signal::Depth, true) => {
                "likely a buoyancy offset: depth drifts while pitch holds (a leak, a bladder or the ballast not what the parameters say)"
            }
            (Signal::Depth, false) => {
                "depth and pitch both depart: a buoyancy and a trim offset together (a tank's fill not the model's, a leak at one end)"
            }
            (Signal::Pitch, _) => {
                "likely a trim offset: pitch departs (a moved mass, a tank's fill not the model's)"
            }
            (Signal::Current, _) => {
                "likely a pump or vent fault: the current departs (a stuck or leaking vent, a blocked or dry pump, a stalling motor)"
            }
        }
    }

    /// The whole warning.
    pub fn describe(&self) -> String {
        let (scale, unit) = match self.signal {
            Signal::Depth => (1e3, "mm"),
            Signal::Pitch => (1e3, "mrad"),
            Signal::Current => (1e3, "mA"),
        };
        format!(
            "divergence: {} departs from the model by {:+.1} {unit} ({:+.1} times its noise of {:.2} {unit}, mean over {WINDOW_S} s) for {:.1} s since t = {:.1} s; {}",
            self.signal.name(),
            self.mean * scale,
            self.mean / self.sigma,
            self.sigma * scale,
            self.duration,
            self.since,
            self.cause()
        )
    }
}

#[derive(Debug, Clone, Default)]
struct Track {
    window: std::collections::VecDeque<(f64, f64)>,
    sum: f64,
    beyond_since: Option<f64>,
    within_since: Option<f64>,
    warned: bool,
    /// The mean over its threshold, last seen.
    excess: f64,
}

/// The three signals' tracks.
#[derive(Debug, Clone, Default)]
pub struct Divergence {
    tracks: [Track; 3],
}

impl Divergence {
    /// A residual `r` of `signal` at `t` with noise level `sigma`; a warning when the signal
    /// has just been beyond for [`T_S`].
    pub fn on_residual(&mut self, t: f64, signal: Signal, r: f64, sigma: f64) -> Option<Warning> {
        let k = signal as usize;
        let tr = &mut self.tracks[k];
        tr.window.push_back((t, r));
        tr.sum += r;
        while tr.window.front().is_some_and(|(t0, _)| *t0 <= t - WINDOW_S) {
            if let Some((_, r0)) = tr.window.pop_front() {
                tr.sum -= r0;
            }
        }
        if tr.window.len() < MIN_SAMPLES || sigma.is_nan() || sigma <= 0.0 {
            return None;
        }
        let mean = tr.sum / tr.window.len() as f64;
        tr.excess = mean.abs() / (K * sigma).max(FLOOR[k]);
        let excess = tr.excess;
        if excess > 1.0 {
            tr.within_since = None;
            let since = *tr.beyond_since.get_or_insert(t);
            if !tr.warned && t - since >= T_S {
                tr.warned = true;
                let other = match signal {
                    Signal::Depth => Some(Signal::Pitch),
                    Signal::Pitch => Some(Signal::Depth),
                    Signal::Current => None,
                };
                // The other holds: within its threshold, departing less than a third as far,
                // or only since after this one departed (a hull sinking below its model pumps
                // and pitches otherwise too: the cause is what departed first).
                let others_hold = other.is_none_or(|o| {
                    let ot = &self.tracks[o as usize];
                    ot.excess <= 1.0
                        || ot.excess < excess / 3.0
                        || ot.beyond_since.is_none_or(|s| s > since)
                });
                return Some(Warning {
                    signal,
                    mean,
                    sigma,
                    since,
                    duration: t - since,
                    others_hold,
                });
            }
        } else {
            tr.beyond_since = None;
            let since = *tr.within_since.get_or_insert(t);
            if t - since >= T_S {
                tr.warned = false;
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Noise-like residuals (±σ alternating: a mean within) never warn; an offset of 4 σ from
    /// t = 10 s warns at 12 s (T after it began), once, naming depth and a buoyancy offset.
    #[test]
    fn an_offset_held_for_t_warns_once_and_noise_never() {
        let mut d = Divergence::default();
        let sigma = 0.004;
        let mut warnings = Vec::new();
        for i in 0..400 {
            let t = i as f64 * 0.1;
            let noise = if i % 2 == 0 { sigma } else { -sigma };
            let r = noise + if t >= 10.0 { 4.0 * sigma } else { 0.0 };
            if let Some(w) = d.on_residual(t, Signal::Depth, r, sigma) {
                warnings.push(w);
            }
            let _ = d.on_residual(t, Signal::Pitch, noise * 0.1, sigma * 0.1);
        }
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        let w = &warnings[0];
        // The mean crosses 3 σ once the window is three quarters into the offset (t ≈ 10.7 s
        // of a 1 s window whose earlier samples are 0): T = 2 s later.
        assert!((12.5..=13.0).contains(&(w.since + w.duration)), "{w:?}");
        assert!(w.others_hold);
        assert!(w.describe().contains("buoyancy"), "{}", w.describe());
    }
}
