//! The model's prediction of a log: a parameter set driven by the log's inputs from a start,
//! sampled where the log was; and the weighted residuals against the measurements.

use crate::channels::{Channels, Signal};
use crate::error::SimFailure;
use crate::log::LogData;
use nalgebra::DVector;
use vbs_model::maneuver::{CURRENT0, STATES, Start, Stepper, THETA, Vehicle, Z};
use vbs_model::ode::{Options, Vector};
use vbs_model::params::Params;
use vbs_model::sim::Ended;

/// Relative tolerance of the simulations inside the fit.
pub const FIT_RTOL: f64 = 1e-8;

/// The model's predictions at the log's sample times: depth [m] at the depth samples, pitch
/// [rad] at the attitude samples, pump current [A] at the pump samples.
pub type Prediction = Channels<Vec<f64>>;

/// One sample of the log, in time order: its time, its signal and its index in that signal.
#[derive(Debug, Clone, Copy)]
struct Sample {
    t: f64,
    signal: Signal,
    index: usize,
}

/// Every sample of `data`, in time order (signal by signal at one instant).
fn samples(data: &LogData) -> Vec<Sample> {
    let mut out: Vec<Sample> = Vec::with_capacity(data.samples());
    for (signal, series) in data.signals().signals() {
        out.extend(series.t.iter().enumerate().map(|(index, t)| Sample {
            t: *t,
            signal,
            index,
        }));
    }
    out.sort_by(|a, b| {
        a.t.total_cmp(&b.t)
            .then((a.signal as u8).cmp(&(b.signal as u8)))
    });
    out
}

/// Write the state `y` into the prediction of sample `s`.
fn record(p: &mut Prediction, s: Sample, y: &Vector<STATES>) {
    match s.signal {
        // The depth sensor at the CB reads the atmosphere above the surface.
        Signal::Depth => p.depth[s.index] = y[Z].max(0.0),
        Signal::Pitch => p.pitch[s.index] = y[THETA],
        Signal::Current => p.current[s.index] = y[CURRENT0] + y[CURRENT0 + 3],
    }
}

/// Simulate `params` through the log's inputs, sampled where the log was: the integrator
/// stops exactly at each input change (never steps past one and goes back) and reads every
/// sample off the dense output of the step that covers it, so the samples cost no steps and
/// do not shorten any. A failure says where the simulation stopped and why (its run is 0: the
/// caller knows which it is).
pub fn predict(params: &Params, data: &LogData, start: Start) -> Result<Prediction, SimFailure> {
    let fail = |t: Option<f64>, reason: String| SimFailure { run: 0, t, reason };
    let vehicle = Vehicle::from_params(params).map_err(|e| fail(None, e.to_string()))?;
    let first = data.inputs.first().map(|c| c.1).unwrap_or_default();
    let mut s = Stepper::new(vehicle, start, first, Options::with_rtol(FIT_RTOL))
        .map_err(|e| fail(Some(0.0), e.to_string()))?;
    let samples = samples(data);
    let mut p = data.signals().map(|s| vec![0.0; s.len()]);
    let Some(t_last) = samples.last().map(|s| s.t) else {
        return Ok(p);
    };
    let mut next = 0;
    // Segments between input changes; a change comes before a sample at its instant.
    let changes = data.inputs.iter().skip(1).map(|c| (c.0, Some(c.1)));
    for (t_change, inputs) in changes.chain(std::iter::once((f64::INFINITY, None))) {
        // Samples at or before where the integrator stands (the start, a change's instant).
        while next < samples.len() && samples[next].t <= s.horizon() && samples[next].t < t_change {
            record(&mut p, samples[next], &s.state_at(samples[next].t));
            next += 1;
        }
        if next == samples.len() {
            break;
        }
        let until = t_change.min(t_last);
        if until > s.horizon() {
            let ended = s
                .advance(until, |integ, _| {
                    while next < samples.len()
                        && samples[next].t <= integ.t()
                        && samples[next].t < t_change
                    {
                        record(&mut p, samples[next], &integ.interpolate(samples[next].t));
                        next += 1;
                    }
                })
                .map_err(|e| fail(Some(s.horizon()), e.to_string()))?;
            if ended == Ended::Stopped {
                break;
            }
        }
        if let Some(inputs) = inputs {
            s.set_inputs(s.horizon().max(t_change), inputs)
                .map_err(|e| fail(Some(s.horizon()), e.to_string()))?;
        }
    }
    // Anything left (a run stopped early) reads the last state.
    for &sample in &samples[next..] {
        record(&mut p, sample, &s.state_at(sample.t));
    }
    Ok(p)
}

/// `(prediction − measurement)/σ` for the three signals, stacked (depth, pitch, current).
pub fn weighted(pred: &Prediction, data: &LogData, sigma: Channels<f64>) -> DVector<f64> {
    let mut r = DVector::zeros(pred.iter().map(Vec::len).sum());
    let mut k = 0;
    for ((p, s), sg) in pred
        .iter()
        .zip(data.signals().iter())
        .zip(sigma.iter().copied())
    {
        for (a, b) in p.iter().zip(&s.v) {
            r[k] = (a - b) / sg;
            k += 1;
        }
    }
    r
}

/// The RMS difference of `a` and `b` (0 for none).
pub fn rms(a: &[f64], b: &[f64]) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}
