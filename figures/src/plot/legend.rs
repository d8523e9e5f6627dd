//! Legends: one row per labelled series (its swatch: the line as drawn, dashes and marker
//! included, then its label), in a box in a corner of the plotting area; with
//! [`Legend::Best`], the corner where the box hides the fewest segments and markers.

use super::clip::{ClipRect, PixelRect};
use super::doc::{
    Frame, HAlign, Svg, Text, VAlign, cross, hex, marker_radius, missing_cell, stroke_of,
};
use super::model::Legend;
use super::prepare::PreparedPanel;
use super::text;

/// The labels' font size, the distance between rows, the swatch column (a 34 px line and
/// the gap after it), the box's inner margin and its distance from the axes [px].
const SIZE: f64 = 12.9;
const ROW: f64 = 20.0;
const SWATCH: f64 = 46.0;
const SWATCH_LINE: f64 = 34.0;
const MARGIN: f64 = 8.0;
const INSET: f64 = 5.0;

/// The legend box `(x, y, width, height)` in a corner of `area`.
fn place(corner: Legend, area: PixelRect, w: f64, h: f64) -> (f64, f64) {
    let (x0, y0) = (f64::from(area.x0), f64::from(area.y0));
    let (x1, y1) = (f64::from(area.x1) + 1.0, f64::from(area.y1) + 1.0);
    let (left, right) = (x0 + INSET, x1 - INSET - w);
    let (top, bottom) = (y0 + INSET, y1 - INSET - h);
    match corner {
        Legend::UpperLeft => (left, top),
        Legend::LowerRight => (right, bottom),
        Legend::LowerLeft => (left, bottom),
        _ => (right, top),
    }
}

/// The size of the legend box of these labels.
fn size(labels: &[&str]) -> (f64, f64) {
    let widest = labels
        .iter()
        .map(|l| text::width(l, SIZE, false))
        .fold(0.0, f64::max);
    let rows = labels.len() as f64;
    (
        widest.ceil() + SWATCH + 2.0 * MARGIN,
        (rows - 1.0) * ROW + SIZE + 2.0 * MARGIN,
    )
}

fn labels<'a>(p: &'a PreparedPanel<'_>) -> Vec<&'a str> {
    p.series
        .iter()
        .map(|s| s.series.label.as_str())
        .filter(|l| !l.is_empty())
        .chain(missing(p))
        .collect()
}

/// The legend entry of a heat map's failed cells, if some are drawn.
fn missing<'a>(p: &'a PreparedPanel<'_>) -> Option<&'a str> {
    let h = p.panel.heat.as_ref()?;
    let some = p
        .heat
        .as_ref()
        .is_some_and(|c| c.cells.iter().any(|c| c.failed));
    (some && !h.failed_label.is_empty()).then_some(h.failed_label.as_str())
}

/// For [`Legend::Best`]: the corner whose legend box crosses the fewest segments and markers
/// of the panel's curves (ties go upper right, upper left, lower right, lower left);
/// `to_pixel` maps axis space to pixels.
pub(super) fn best_corner(
    p: &PreparedPanel<'_>,
    area: PixelRect,
    to_pixel: impl Fn((f64, f64)) -> (f64, f64),
) -> Legend {
    let labels = labels(p);
    if labels.is_empty() {
        return Legend::UpperRight;
    }
    let (w, h) = size(&labels);
    let mut best = (usize::MAX, Legend::UpperRight);
    for corner in [
        Legend::UpperRight,
        Legend::UpperLeft,
        Legend::LowerRight,
        Legend::LowerLeft,
    ] {
        let (bx, by) = place(corner, area, w, h);
        let rect = ClipRect::from_bounds(bx, bx + w, by, by + h);
        let mut hidden = 0;
        for s in &p.series {
            for path in &s.paths {
                let px: Vec<(f64, f64)> = path.iter().map(|&q| to_pixel(q)).collect();
                hidden += px.windows(2).filter(|v| rect.crosses(v[0], v[1])).count();
            }
            if s.series.style.markers {
                hidden += s
                    .points
                    .iter()
                    .filter(|&&q| rect.contains(to_pixel(q)))
                    .count();
            }
        }
        if hidden < best.0 {
            best = (hidden, corner);
        }
    }
    best.1
}

/// Draw the legend of panel `p` (none without labelled series or with [`Legend::None`]).
pub(super) fn draw(svg: &mut Svg, p: &PreparedPanel<'_>, frame: &Frame<'_>) {
    let labels = labels(p);
    if labels.is_empty() {
        return;
    }
    let corner = match p.panel.legend {
        Legend::None => return,
        Legend::Best => best_corner(p, frame.area, |q| frame.pixel(q)),
        other => other,
    };
    let (w, h) = size(&labels);
    let (bx, by) = place(corner, frame.area, w, h);
    svg.rect((bx, by, w, h), Some(("#FFFFFF", 0.85)), None);
    svg.rect((bx, by, w, h), None, Some("#969696"));
    let mut row = 0.0;
    for s in p.series.iter().map(|s| s.series) {
        if s.label.is_empty() {
            continue;
        }
        let top = by + MARGIN + row * ROW;
        let mid = top + SIZE / 2.0;
        let color = hex(s.style.color);
        if s.style.rug {
            cross(svg, (bx + MARGIN + SWATCH_LINE / 2.0, mid), &color);
        }
        if s.style.line {
            let mut stroke = stroke_of(s, &color);
            stroke.dash = stroke.dash.map(|(on, off)| (on.min(SWATCH_LINE), off));
            svg.polyline(
                &[(bx + MARGIN, mid), (bx + MARGIN + SWATCH_LINE, mid)],
                stroke,
            );
        }
        if s.style.markers {
            svg.circle(
                (bx + MARGIN + SWATCH_LINE / 2.0, mid),
                marker_radius(s),
                &color,
            );
        }
        label(svg, &s.label, (bx + MARGIN + SWATCH, top));
        row += 1.0;
    }
    if let Some(text) = missing(p) {
        let top = by + MARGIN + row * ROW;
        missing_cell(svg, (bx + MARGIN + 7.0, top, 20.0, SIZE));
        label(svg, text, (bx + MARGIN + SWATCH, top));
    }
}

/// A row's label, its top left at `at`.
fn label(svg: &mut Svg, text: &str, at: (f64, f64)) {
    svg.text(&Text {
        text,
        at,
        size: SIZE,
        bold: false,
        h: HAlign::Start,
        v: VAlign::Top,
        vertical: false,
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::model::{Figure, Panel, Series};
    use crate::plot::output::write_svg;
    use crate::plot::prepare::prepare;
    use crate::plot::testutil::temp_dir;

    /// The corner [`best_corner`] picks for one panel drawn on a 900 × 600 pixel area.
    fn corner(panel: Panel) -> Legend {
        let fig = Figure::new("legend", "").panel(panel);
        let panels = prepare(&fig).unwrap();
        let p = &panels[0];
        let area = PixelRect {
            x0: 0,
            y0: 0,
            x1: 899,
            y1: 599,
        };
        let (x, y) = (p.x.clone(), p.y.clone());
        best_corner(p, area, |(u, v)| {
            let fx = (u - x.start) / (x.end - x.start);
            let fy = (v - y.start) / (y.end - y.start);
            (fx * 899.0, (1.0 - fy) * 599.0)
        })
    }

    fn name(p: &Legend) -> &'static str {
        match p {
            Legend::UpperRight => "upper right",
            Legend::UpperLeft => "upper left",
            Legend::LowerRight => "lower right",
            Legend::LowerLeft => "lower left",
            _ => "elsewhere",
        }
    }

    #[test]
    fn the_best_legend_corner_is_where_the_curves_are_not() {
        let x: Vec<f64> = (0..=100).map(f64::from).collect();
        let rising: Vec<f64> = x.clone();
        let falling: Vec<f64> = x.iter().map(|v| 100.0 - v).collect();
        let labelled =
            |y: Vec<f64>| Panel::new("", "x", "y").series(Series::new("a curve", x.clone(), y));
        // A rising line crosses the lower left and upper right corners: upper left is free.
        assert_eq!(name(&corner(labelled(rising.clone()))), "upper left");
        // A falling one leaves the upper right free.
        assert_eq!(name(&corner(labelled(falling.clone()))), "upper right");
        // An X crosses all four corners alike: the tie goes upper right.
        let x_shape = labelled(rising).series(Series::new("other", x.clone(), falling));
        assert_eq!(name(&corner(x_shape)), "upper right");
        // Noise along the top half: a lower corner.
        let top: Vec<f64> = x
            .iter()
            .map(|v| 80.0 + 20.0 * (v * 1.7).sin().abs())
            .collect();
        let low = Panel::new("", "x", "y")
            .y_range(0.0, 100.0)
            .series(Series::new("noise", x.clone(), top));
        assert!(name(&corner(low)).starts_with("lower"));
    }

    #[test]
    fn points_only_draw_no_line_not_even_in_the_legend() {
        let fig = Figure::new("points", "").panel(
            Panel::new("", "x", "y")
                .series(Series::new("curve", vec![0.0, 1.0], vec![0.0, 1.0]).color(0))
                .series(
                    Series::new("asked", vec![0.5, 0.7], vec![0.5, 0.2])
                        .color(5)
                        .markers_only(),
                ),
        );
        let path = temp_dir("points").join("points.svg");
        write_svg(&fig, &prepare(&fig).unwrap(), &path).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        let vermillion = "#D55E00";
        let lines = svg
            .lines()
            .filter(|l| l.contains("<polyline") && l.contains(vermillion))
            .count();
        let marks = svg
            .lines()
            .filter(|l| l.contains("<circle") && l.contains(vermillion))
            .count();
        assert_eq!(lines, 0, "{svg}");
        assert_eq!(marks, 3, "two points and the legend's marker");
    }
}
