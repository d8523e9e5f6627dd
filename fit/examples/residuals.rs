//! Residuals of a parameter set on a log: the prediction of `--params` (with `--set`s) driven by
//! the log's inputs from its start (floating, as the fit finds it, with the params' fills),
//! against the measurements, per signal and per window of the run. A diagnostic: at the true
//! parameters of a virtual prototype's run the residuals are its sensor noise, with no
//! structure; where they are not, the log and the model tell two stories.
//!
//! `cargo run --release -p vbs-fit --example residuals -- LOG.mcap [--window S] [KEY=VALUE ...]`
#![allow(clippy::unwrap_used, clippy::expect_used)]

use vbs_fit::predict::predict;
use vbs_fit::{extract, fit::logged_start, fit::starts_at_surface};
use vbs_model::maneuver::Vehicle;
use vbs_model::params::Params;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = &args[0];
    let mut window = 5.0;
    let mut p = Params::demo_platform().unwrap();
    let mut k = 1;
    while k < args.len() {
        if args[k] == "--window" {
            window = args[k + 1].parse().unwrap();
            k += 2;
            continue;
        }
        p.apply_override(&args[k]).unwrap();
        k += 1;
    }
    let bytes = std::fs::read(path).unwrap();
    let log = vbs_telemetry::read_log(&bytes).unwrap();
    let data = extract(&log, &p).unwrap();
    let start = logged_start(&data, &p);
    let start = if starts_at_surface(&p, &start) {
        Vehicle::from_params(&p)
            .unwrap()
            .floating_start(start.fill)
            .unwrap()
    } else {
        start
    };
    let pred = predict(&p, &data, start).unwrap();
    let sig = [
        vbs_fit::log::noise_sigma(&data.depth),
        vbs_fit::log::noise_sigma(&data.pitch),
        vbs_fit::log::noise_sigma(&data.current),
    ];
    println!(
        "noise (second differences): depth {:.2} mm, pitch {:.3} mrad, current {:.2} mA",
        sig[0] * 1e3,
        sig[1] * 1e3,
        sig[2] * 1e3
    );
    let chi2 = |s: &vbs_fit::log::Series, pr: &[f64], sg: f64| -> f64 {
        s.v.iter()
            .zip(pr)
            .map(|(v, q)| ((v - q) / sg).powi(2))
            .sum()
    };
    let c = [
        chi2(&data.depth, &pred.depth, sig[0]),
        chi2(&data.pitch, &pred.pitch, sig[1]),
        chi2(&data.current, &pred.current, sig[2]),
    ];
    println!(
        "chi-square: depth {:.1} ({} samples), pitch {:.1} ({}), current {:.1} ({}); total {:.1}",
        c[0],
        data.depth.len(),
        c[1],
        data.pitch.len(),
        c[2],
        data.current.len(),
        c[0] + c[1] + c[2]
    );
    println!("window      depth: mean  rms [sigma]   pitch: mean  rms   current: mean  rms");
    let mut t = 0.0;
    while t < data.t_end {
        let stat = |s: &vbs_fit::log::Series, pr: &[f64], sg: f64| {
            let r: Vec<f64> =
                s.t.iter()
                    .zip(&s.v)
                    .zip(pr)
                    .filter(|((ti, _), _)| **ti >= t && **ti < t + window)
                    .map(|((_, v), q)| (v - q) / sg)
                    .collect();
            let n = r.len().max(1) as f64;
            let mean = r.iter().sum::<f64>() / n;
            let rms = (r.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
            (mean, rms)
        };
        let d = stat(&data.depth, &pred.depth, sig[0]);
        let q = stat(&data.pitch, &pred.pitch, sig[1]);
        let c = stat(&data.current, &pred.current, sig[2]);
        println!(
            "{:5.1}-{:5.1}  {:+6.2} {:5.2}        {:+6.2} {:5.2}        {:+6.2} {:5.2}",
            t,
            t + window,
            d.0,
            d.1,
            q.0,
            q.1,
            c.0,
            c.1
        );
        t += window;
    }
}
