//! The sweep's rows as CSV (streamed: each batch is written and flushed as it completes), and
//! the summary of a random design's outputs.

use crate::case::{Cell, Row};
use crate::value::number;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::Write;

/// Writes the header, then rows.
pub struct Rows<W: Write> {
    w: csv::Writer<W>,
}

impl<W: Write> Rows<W> {
    /// A writer whose header is `case`, the swept keys, the outputs, `status`.
    pub fn new(inner: W, keys: &[&str], outputs: &[String]) -> csv::Result<Self> {
        let mut w = csv::WriterBuilder::new().from_writer(inner);
        let mut header = vec!["case"];
        header.extend(keys);
        header.extend(outputs.iter().map(String::as_str));
        header.push("status");
        w.write_record(&header)?;
        Ok(Rows { w })
    }

    /// One row.
    pub fn write(&mut self, r: &Row) -> csv::Result<()> {
        let mut rec: Vec<String> = Vec::with_capacity(2 + r.values.len() + r.outputs.len());
        rec.push(r.case.to_string());
        rec.extend(r.values.iter().map(|v| v.text()));
        rec.extend(r.outputs.iter().map(|c| match c {
            Cell::Num(x) => number(*x),
            Cell::Text(s) => s.clone(),
            Cell::Empty => String::new(),
        }));
        rec.push(r.status.clone());
        self.w.write_record(&rec)
    }

    /// Flush what has been written (a killed sweep keeps every whole batch).
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.w.flush()
    }
}

/// One output's spread over the cases that gave it.
#[derive(Debug, Serialize, PartialEq)]
pub struct Spread {
    /// Mean.
    pub mean: Option<f64>,
    /// Sample standard deviation (n − 1).
    pub sd: Option<f64>,
    /// 5 % quantile.
    pub q05: Option<f64>,
    /// Median.
    pub q50: Option<f64>,
    /// 95 % quantile.
    pub q95: Option<f64>,
    /// How many cases gave a finite value.
    pub n: usize,
}

/// Quantile `p` of sorted `x`, interpolated linearly between order statistics (numpy's
/// default: position `p (n − 1)`).
pub fn quantile(sorted: &[f64], p: f64) -> Option<f64> {
    let n = sorted.len();
    if n == 0 {
        return None;
    }
    let h = p * (n - 1) as f64;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(n - 1);
    Some(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

/// The spread of `values` (finite ones only).
pub fn spread(values: &[f64]) -> Spread {
    let mut x: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    x.sort_by(f64::total_cmp);
    let n = x.len();
    let mean = (n > 0).then(|| x.iter().sum::<f64>() / n as f64);
    let sd = mean
        .filter(|_| n > 1)
        .map(|m| (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt());
    Spread {
        mean,
        sd,
        q05: quantile(&x, 0.05),
        q50: quantile(&x, 0.50),
        q95: quantile(&x, 0.95),
        n,
    }
}

/// Collects the numeric outputs of the `ok` rows, column by column (8 bytes per output and
/// case: the quantiles need them all).
pub struct Collector {
    columns: Vec<String>,
    values: Vec<Vec<f64>>,
}

impl Collector {
    /// For these output columns.
    pub fn new(columns: &[String]) -> Self {
        Collector {
            columns: columns.to_vec(),
            values: vec![Vec::new(); columns.len()],
        }
    }

    /// Take a row's numbers.
    pub fn add(&mut self, r: &Row) {
        if r.status != "ok" {
            return;
        }
        for (col, c) in self.values.iter_mut().zip(&r.outputs) {
            if let Cell::Num(x) = c {
                col.push(*x);
            }
        }
    }

    /// Each numeric output's spread, by column name.
    pub fn summary(&self) -> BTreeMap<String, Spread> {
        self.columns
            .iter()
            .zip(&self.values)
            .filter(|(_, v)| !v.is_empty())
            .map(|(c, v)| (c.clone(), spread(v)))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn quantiles_are_numpys_linear_ones() {
        // numpy.quantile([1, 2, 3, 4, 10], [0.05, 0.5, 0.95]) = [1.2, 3.0, 8.8].
        let s = spread(&[4.0, 1.0, 10.0, 3.0, 2.0, f64::NAN]);
        assert_eq!(s.n, 5);
        assert!((s.q05.unwrap() - 1.2).abs() < 1e-12);
        assert_eq!(s.q50, Some(3.0));
        assert!((s.q95.unwrap() - 8.8).abs() < 1e-12);
        assert_eq!(s.mean, Some(4.0));
        // Sample sd: sqrt((9 + 4 + 1 + 0 + 36) / 4) = sqrt(12.5).
        assert!((s.sd.unwrap() - 12.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(spread(&[]).mean, None);
        assert_eq!(spread(&[2.0]).sd, None);
    }
}
