//! Axes: the range of each axis, its ticks and their labels.

/// One axis, in axis space (log10 of the value on a log axis).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Axis {
    /// Start of the axis (left / bottom).
    pub(super) start: f64,
    /// End of the axis (right / top); `end < start` for a flipped axis.
    pub(super) end: f64,
    /// Major ticks (labelled, major grid lines).
    pub(super) ticks: Vec<f64>,
    /// Tick labels, parallel to `ticks`.
    pub(super) labels: Vec<String>,
    /// Minor grid lines.
    pub(super) minor: Vec<f64>,
}

impl Axis {
    pub(super) fn min(&self) -> f64 {
        self.start.min(self.end)
    }

    pub(super) fn max(&self) -> f64 {
        self.start.max(self.end)
    }

    /// Where `v` (axis space) falls between the start (0) and the end (1).
    pub(super) fn fraction(&self, v: f64) -> f64 {
        (v - self.start) / (self.end - self.start)
    }
}

/// A value in axis space: `log10(v)` on a log axis; NaN when not drawable.
pub(super) fn to_axis(v: f64, log: bool) -> f64 {
    if !v.is_finite() || (log && v <= 0.0) {
        f64::NAN
    } else if log {
        v.log10()
    } else {
        v
    }
}

/// Automatic range (axis space) of finite values: padded by `pad` of their span per side,
/// widened when degenerate, `(0, 1)` when there is no data.
pub(super) fn auto_range(values: impl Iterator<Item = f64>, log: bool, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (0.0, 1.0); // no data: [0, 1] or [1, 10] on a log axis
    }
    let scale = lo.abs().max(hi.abs());
    if hi - lo <= scale * 1e-12 {
        let v: f64 = 0.5 * (lo + hi);
        let half = if log {
            0.5 // one decade around the value
        } else if v == 0.0 {
            1.0
        } else {
            0.1 * v.abs()
        };
        lo = v - half;
        hi = v + half;
    }
    let pad = pad * (hi - lo);
    (lo - pad, hi + pad)
}

// ---------------------------------------------------------------------------
// Ticks and their labels

pub(super) fn make_axis(start: f64, end: f64, log: bool) -> Axis {
    let (lo, hi) = (start.min(end), start.max(end));
    let (ticks, labels, minor) = if log {
        log_ticks(lo, hi)
    } else {
        let (ticks, step) = linear_ticks(lo, hi, 6.0);
        let labels = linear_labels(&ticks, step, lo, hi);
        (ticks, labels, Vec::new())
    };
    Axis {
        start,
        end,
        ticks,
        labels,
        minor,
    }
}

/// "Nice" ticks (steps 1, 2, 2.5 or 5 × 10^k) covering `[lo, hi]`, about
/// `target` of them; returns the ticks and the step.
fn linear_ticks(lo: f64, hi: f64, target: f64) -> (Vec<f64>, f64) {
    let span = hi - lo;
    if span.is_nan() || span <= 0.0 || span.is_infinite() {
        return (vec![lo], 1.0);
    }
    let raw = span / target;
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let nice = if norm < 1.5 {
        1.0
    } else if norm < 2.25 {
        2.0
    } else if norm < 3.5 {
        2.5
    } else if norm < 7.5 {
        5.0
    } else {
        10.0
    };
    let step = nice * mag;
    if !(step > 0.0 && step.is_finite()) {
        return (vec![lo], 1.0);
    }
    let first = (lo / step - 1e-9).ceil();
    let last = (hi / step + 1e-9).floor();
    // Round away the binary noise of `i * step` (3 * 0.1 = 0.30000000000000004).
    let scale = 10f64.powi(i32::try_from(decimals(step)).unwrap_or(15));
    let mut ticks = Vec::new();
    let mut i = first;
    while i <= last && ticks.len() < 100 {
        let v = i * step;
        let rounded = (v * scale).round() / scale;
        // `+ 0.0` turns -0 into 0.
        ticks.push(if rounded.is_finite() { rounded } else { v } + 0.0);
        i += 1.0;
    }
    (ticks, step)
}

/// Decimal places needed to write `step` exactly (at most 15).
fn decimals(step: f64) -> usize {
    (0..15)
        .find(|&d| {
            let scaled = step * 10f64.powi(d);
            (scaled - scaled.round()).abs() <= 1e-6 * scaled.abs()
        })
        .map_or(15, |d| d as usize)
}

/// Labels of linear ticks: fixed decimals suited to the step, or compact
/// scientific notation (`2.5e5`, `1e-4`) for very large or small magnitudes.
fn linear_labels(ticks: &[f64], step: f64, lo: f64, hi: f64) -> Vec<String> {
    let mag = lo.abs().max(hi.abs());
    let sci = !(1e-3..1e5).contains(&mag);
    let tol = step.abs() * 1e-6;
    ticks
        .iter()
        .map(|&v| {
            if v.abs() < tol {
                "0".to_string()
            } else if sci {
                compact_sci(v, tol)
            } else {
                format!("{:.*}", decimals(step), v)
            }
        })
        .collect()
}

/// The shortest `{:e}` form of `v` that is within `tol` of it.
fn compact_sci(v: f64, tol: f64) -> String {
    (0..16)
        .map(|p| format!("{v:.p$e}"))
        .find(|s| s.parse::<f64>().is_ok_and(|back| (back - v).abs() <= tol))
        .unwrap_or_else(|| format!("{v:e}"))
}

/// `m × 10^k` written compactly: plain between 0.001 and 10000, else `me k`.
fn decade_label(m: u32, k: i32) -> String {
    if (0..=4).contains(&k) {
        format!("{}", u64::from(m) * 10u64.pow(k.unsigned_abs()))
    } else if (-3..0).contains(&k) {
        format!(
            "{:.*}",
            k.unsigned_abs() as usize,
            f64::from(m) * 10f64.powi(k)
        )
    } else {
        format!("{m}e{k}")
    }
}

/// Ticks of a log axis spanning `[lo, hi]` in log10 space: decades when at
/// least three fit (thinned to at most about 8), else 1-2-5 steps, else linear
/// ticks; minor grid lines at the 2..9 multiples.
fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<String>, Vec<f64>) {
    let inside = |t: f64| t >= lo - 1e-9 && t <= hi + 1e-9;
    if !(lo.is_finite() && hi.is_finite()) || hi - lo > 600.0 {
        return (vec![lo], vec![String::new()], Vec::new());
    }
    // The bounds are finite and at most a few hundred: the casts are exact.
    let k0 = (lo - 1e-9).ceil() as i32;
    let k1 = (hi + 1e-9).floor() as i32;
    let multiples = |ms: &[u32]| -> Vec<(u32, i32, f64)> {
        ((k0 - 1)..=k1)
            .flat_map(|k| {
                ms.iter()
                    .map(move |&m| (m, k, f64::from(m).log10() + f64::from(k)))
            })
            .filter(|&(_, _, t)| inside(t))
            .collect()
    };
    let decades = k1 - k0 + 1;
    if decades >= 3 {
        let stride = (decades + 7) / 8;
        let (mut ticks, mut labels, mut minor) = (Vec::new(), Vec::new(), Vec::new());
        for k in k0..=k1 {
            if k.rem_euclid(stride) == 0 {
                ticks.push(f64::from(k));
                labels.push(decade_label(1, k));
            } else {
                minor.push(f64::from(k));
            }
        }
        if stride == 1 {
            minor = multiples(&[2, 3, 4, 5, 6, 7, 8, 9])
                .into_iter()
                .map(|m| m.2)
                .collect();
        }
        return (ticks, labels, minor);
    }
    let minor: Vec<f64> = multiples(&[1, 2, 3, 4, 5, 6, 7, 8, 9])
        .into_iter()
        .map(|m| m.2)
        .collect();
    let one_two_five = multiples(&[1, 2, 5]);
    if one_two_five.len() >= 3 {
        let labels = one_two_five
            .iter()
            .map(|&(m, k, _)| decade_label(m, k))
            .collect();
        let ticks = one_two_five.iter().map(|m| m.2).collect();
        return (ticks, labels, minor);
    }
    // Less than a factor of ~5: linear ticks in value space.
    let (vlo, vhi) = (10f64.powf(lo), 10f64.powf(hi));
    let (values, step) = linear_ticks(vlo, vhi, 5.0);
    let values: Vec<f64> = values.into_iter().filter(|&v| v > 0.0).collect();
    let labels = linear_labels(&values, step, vlo, vhi);
    (values.iter().map(|v| v.log10()).collect(), labels, minor)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn auto_ranges() {
        assert_eq!(auto_range(std::iter::empty(), false, 0.03), (0.0, 1.0));
        let (lo, hi) = auto_range([0.0, 10.0].into_iter(), false, 0.03);
        assert!((lo + 0.3).abs() < 1e-12 && (hi - 10.3).abs() < 1e-12);
        let (lo, hi) = auto_range([5.0, 5.0, f64::NAN].into_iter(), false, 0.03);
        assert!(lo < 5.0 && hi > 5.0 && hi - lo > 0.9);
        let (lo, hi) = auto_range([0.0].into_iter(), false, 0.03);
        assert!(lo < -0.9 && hi > 0.9);
        let (lo, hi) = auto_range([2.0].into_iter(), true, 0.03);
        assert!(lo < 1.6 && hi > 2.4);
    }

    #[test]
    fn tick_labels_are_compact() {
        let (t, step) = linear_ticks(0.0, 1.0, 4.0);
        assert_eq!(
            linear_labels(&t, step, 0.0, 1.0),
            ["0", "0.25", "0.50", "0.75", "1.00"]
        );
        let (t, step) = linear_ticks(0.0, 0.3, 3.0);
        assert_eq!(
            linear_labels(&t, step, 0.0, 0.3),
            ["0", "0.1", "0.2", "0.3"]
        );
        let (t, step) = linear_ticks(0.0, 5e5, 2.0);
        assert_eq!(linear_labels(&t, step, 0.0, 5e5), ["0", "2.5e5", "5e5"]);
        let (t, step) = linear_ticks(-2e-4, 2e-4, 4.0);
        assert_eq!(
            linear_labels(&t, step, -2e-4, 2e-4),
            ["-2e-4", "-1e-4", "0", "1e-4", "2e-4"]
        );
        let (t, step) = linear_ticks(-3.0, 3.0, 6.0);
        assert_eq!(
            linear_labels(&t, step, -3.0, 3.0),
            ["-3", "-2", "-1", "0", "1", "2", "3"]
        );
        let (t, _) = linear_ticks(0.1, 0.7, 6.0);
        assert!(t.iter().all(|v| format!("{v}").len() < 8), "{t:?}");
        assert_eq!(decade_label(1, -4), "1e-4");
        assert_eq!(decade_label(2, -2), "0.02");
        assert_eq!(decade_label(1, 3), "1000");
        assert_eq!(decade_label(5, 5), "5e5");
        let (ticks, labels, minor) = log_ticks(-4.2, 2.1);
        assert_eq!(labels, ["1e-4", "0.001", "0.01", "0.1", "1", "10", "100"]);
        assert_eq!(ticks.len(), labels.len());
        assert!(minor.len() > 40);
        // Narrow log range: 1-2-5 ticks, then linear.
        let (_, labels, _) = log_ticks(0.0, 2f64.log10() + 1.0);
        assert_eq!(labels, ["1", "2", "5", "10", "20"]);
        let (_, labels, _) = log_ticks(2f64.log10(), 3f64.log10());
        assert!(labels.len() >= 3, "{labels:?}");
        // Many decades are thinned.
        let (_, labels, _) = log_ticks(-30.0, 30.0);
        assert!(
            labels.len() <= 9 && labels.contains(&"1".to_string()),
            "{labels:?}"
        );
    }
}
