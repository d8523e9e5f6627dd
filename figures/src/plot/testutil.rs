//! Helpers of the plot tests.

use std::path::PathBuf;

use super::model::{Dash, Figure, Legend, Panel, Series};

/// A fresh empty directory under the system temp dir.
pub(super) fn temp_dir(tag: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("vbs-plot-test-{}-{tag}-{n}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The trimmed contents of the SVG's `<text>` elements.
pub(super) fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

pub(super) fn two_panel_figure() -> Figure {
    let x: Vec<f64> = (0..50).map(|i| f64::from(i) * 0.1).collect();
    let a: Vec<f64> = x.iter().map(|v| v.sin()).collect();
    let b: Vec<f64> = x.iter().map(|v| 0.5 * v.cos()).collect();
    let mut c = a.clone();
    c[20] = f64::NAN;
    let d: Vec<f64> = x.iter().map(|v| 10f64.powf(*v - 2.0)).collect();
    Figure::new("fig_test", "Test figure, two panels")
        .columns(2)
        .panel(
            Panel::new("Trig", "Time t [s]", "Amplitude A [m]")
                .series(Series::new("sine", x.clone(), a).color(0))
                .series(
                    Series::new("cosine, halved", x.clone(), b)
                        .color(1)
                        .dash(Dash::Dashed),
                )
                .series(
                    Series::new("with \"gap\"", x.clone(), c)
                        .color(2)
                        .dash(Dash::Dotted),
                )
                .series(Series::new("", vec![1.0, 2.0], vec![0.0, 0.5]).markers())
                .legend(Legend::LowerLeft),
        )
        .panel(
            Panel::new("Growth", "Depth Z [m]", "Volume V [m³]")
                .log_y()
                .series(Series::new("exp", x, d).color(4).markers())
                .legend(Legend::UpperLeft),
        )
}

/// Minimal CSV line splitter (quoted fields with doubled quotes).
pub(super) fn split_csv(line: &str) -> Vec<String> {
    let mut fields = vec![String::new()];
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                chars.next();
                fields.last_mut().unwrap().push('"');
            }
            ('"', _) => quoted = !quoted,
            (',', false) => fields.push(String::new()),
            (c, _) => fields.last_mut().unwrap().push(c),
        }
    }
    fields
}
