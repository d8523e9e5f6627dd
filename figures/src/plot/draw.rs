//! Drawing: a prepared figure onto any plotters backend (the PNG's bitmap, the SVG).

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::FONT;
use super::canvas::Clip;
use super::clip::ClipRect;
use super::model::{Dash, Figure, Legend, PALETTE};
use super::prepare::PreparedPanel;
use super::raster::PixelRect;

/// Height in pixels of the band holding the figure title.
const TITLE_BAND: u32 = 50;

/// Colour of the major grid lines.
const GRID_MAJOR: RGBColor = RGBColor(214, 214, 214);
/// Colour of the minor grid lines (log axes).
const GRID_MINOR: RGBColor = RGBColor(238, 238, 238);

fn palette(index: usize) -> RGBColor {
    let (r, g, b) = PALETTE[index % PALETTE.len()];
    RGBColor(r, g, b)
}

/// `(dash length, gap length)` in pixels for a dashed or dotted line.
fn dash_pattern(dash: Dash, width: u32) -> (i32, i32) {
    let w = i32::try_from(width.clamp(1, 20)).unwrap_or(2);
    match dash {
        Dash::Solid => (i32::MAX / 4, 1),
        Dash::Dashed => (5 * w + 2, 3 * w + 2),
        Dash::Dotted => (w.max(2), 2 * w + 1),
    }
}

fn err_text<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

pub(super) fn draw_figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
    panels: &[PreparedPanel<'_>],
    clip: &Clip,
) -> Result<Vec<PixelRect>, String> {
    root.fill(&WHITE).map_err(err_text)?;
    let body = if fig.title.is_empty() {
        root.clone()
    } else {
        // Not `DrawingArea::titled`: it leaves 5 px above the text, and the
        // ab_glyph rasteriser draws glyphs about 0.23 em above the requested
        // top, so the PNG title would be cut off.
        let (band, body) = root.split_vertically(TITLE_BAND);
        let (w, _) = band.dim_in_pixel();
        let size = fitting_size(&fig.title, 28.0, FontStyle::Bold, w);
        let style = FontDesc::new(FontFamily::SansSerif, size, FontStyle::Bold)
            .color(&BLACK)
            .pos(Pos::new(HPos::Center, VPos::Top));
        let centre = i32::try_from(w / 2).unwrap_or(0);
        band.draw(&Text::new(fig.title.as_str(), (centre, 12), style))
            .map_err(err_text)?;
        body
    };
    let cells = body.split_evenly(fig.grid());
    let areas = panels
        .iter()
        .zip(&cells)
        .map(|(panel, cell)| draw_panel(cell, panel, clip).map_err(err_text))
        .collect::<Result<Vec<_>, _>>()?;
    root.present().map_err(err_text)?;
    Ok(areas)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &PreparedPanel<'_>,
    clip: &Clip,
) -> Result<PixelRect, DrawingAreaErrorKind<DB::ErrorType>> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(12)
        .margin_right(28)
        .x_label_area_size(58)
        .y_label_area_size(90);
    if !p.panel.title.is_empty() {
        let (w, _) = area.dim_in_pixel();
        let size = fitting_size(
            &p.panel.title,
            23.0,
            FontStyle::Normal,
            w.saturating_sub(40),
        );
        builder.caption(&p.panel.title, (FONT, size));
    }
    let mut chart = builder.build_cartesian_2d(p.x.clone(), p.y.clone())?;
    let x_fmt = |v: &f64| p.x.label_for(*v);
    let y_fmt = |v: &f64| p.y.label_for(*v);
    chart
        .configure_mesh()
        .x_desc(p.panel.x_label.as_str())
        .y_desc(p.panel.y_label.as_str())
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .bold_line_style(GRID_MAJOR)
        .light_line_style(GRID_MINOR)
        .axis_style(BLACK)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 19))
        .draw()?;

    // The curves are cut to the plotting area (the pixels inside the axes); see `canvas`.
    let (xs, ys) = chart.plotting_area().get_pixel_range();
    let area = PixelRect {
        x0: xs.start,
        y0: ys.start,
        x1: xs.end - 1,
        y1: ys.end - 1,
    };
    let inside = clip.scope(area);
    let mut labelled = false;
    for s in &p.series {
        let style = s.series.style;
        let color = palette(style.color);
        let line = color.stroke_width(style.width.max(1));
        let radius = style.width.max(1) + 2;
        let paths = s.paths.iter().filter(|_| style.line);
        let anno = match style.dash {
            Dash::Solid => chart.draw_series(paths.map(|r| PathElement::new(r.clone(), line)))?,
            dash => {
                let (on, off) = dash_pattern(dash, style.width);
                chart
                    .draw_series(paths.map(|r| DashedPathElement::new(r.clone(), on, off, line)))?
            }
        };
        if !s.series.label.is_empty() {
            labelled = true;
            let (on, off) = dash_pattern(style.dash, style.width);
            let (on, off) = (on.min(34), off);
            let swatch = if style.line { line } else { TRANSPARENT.into() };
            let marker = if style.markers {
                color.filled()
            } else {
                TRANSPARENT.filled()
            };
            anno.label(s.series.label.as_str()).legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + DashedPathElement::new(vec![(0, 0), (34, 0)], on, off, swatch)
                    + Circle::new((17, 0), radius, marker)
            });
        }
        if style.markers {
            chart.draw_series(
                s.points
                    .iter()
                    .map(|&pt| Circle::new(pt, radius, color.filled())),
            )?;
        }
    }

    drop(inside);

    let position = match p.panel.legend {
        Legend::Best => best_corner(p, area, |pt| chart.backend_coord(&pt)),
        Legend::UpperRight => SeriesLabelPosition::UpperRight,
        Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
        Legend::LowerRight => SeriesLabelPosition::LowerRight,
        Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
        Legend::None => return Ok(area),
    };
    if labelled {
        chart
            .configure_series_labels()
            .position(position)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(150, 150, 150))
            .label_font((FONT, LEGEND_FONT))
            .legend_area_size(LEGEND_SWATCH)
            .margin(LEGEND_MARGIN)
            .draw()?;
    }
    Ok(area)
}

/// The font size, at most `size`, at which `text` fits in `width` pixels with 10 px to spare
/// on each side (never below 10 px): long titles shrink instead of running off the figure.
fn fitting_size(text: &str, size: f64, style: FontStyle, width: u32) -> f64 {
    let font = FontDesc::new(FontFamily::Name(FONT), size, style);
    let avail = f64::from(width.saturating_sub(20));
    match font.box_size(text) {
        Ok((w, _)) if f64::from(w) > avail => (size * avail / f64::from(w)).floor().max(10.0),
        _ => size,
    }
}

/// The legend's font size, the width of its swatch column and its inner margin, in pixels.
const LEGEND_FONT: u32 = 16;
const LEGEND_SWATCH: u32 = 46;
const LEGEND_MARGIN: u32 = 8;

/// For [`Legend::Best`]: the corner whose legend box crosses the fewest segments and markers
/// of the panel's curves. The box is sized as plotters lays it out (text boxes of the labels,
/// lines 1.25 font sizes apart, the swatch column and margins, 5 px from the area's edges);
/// `to_pixel` maps axis space to the backend's pixels.
fn best_corner(
    p: &PreparedPanel<'_>,
    area: PixelRect,
    to_pixel: impl Fn((f64, f64)) -> (i32, i32),
) -> SeriesLabelPosition {
    let font = FontDesc::new(
        FontFamily::Name(FONT),
        f64::from(LEGEND_FONT),
        FontStyle::Normal,
    );
    let labels: Vec<&str> = p
        .series
        .iter()
        .map(|s| s.series.label.as_str())
        .filter(|l| !l.is_empty())
        .collect();
    let Some(widest) = labels
        .iter()
        .map(|l| font.box_size(l).map(|(w, _)| w))
        .collect::<Result<Vec<u32>, _>>()
        .ok()
        .and_then(|w| w.into_iter().max())
    else {
        return SeriesLabelPosition::UpperRight;
    };
    let rows = f64::from(u32::try_from(labels.len()).unwrap_or(u32::MAX));
    let line = f64::from(LEGEND_FONT) * 1.25;
    let margin = f64::from(LEGEND_MARGIN);
    let w = f64::from(widest + LEGEND_SWATCH) + 2.0 * margin;
    let h = (rows - 1.0) * line + f64::from(LEGEND_FONT) / 1.24 + 2.0 * margin;
    let (x0, y0) = (f64::from(area.x0), f64::from(area.y0));
    let (x1, y1) = (f64::from(area.x1) + 1.0, f64::from(area.y1) + 1.0);
    let (left, right) = (x0 + 5.0, x1 - 5.0 - w);
    let (top, bottom) = (y0 + 5.0, y1 - 5.0 - h);
    let corners = [
        (SeriesLabelPosition::UpperRight, right, top),
        (SeriesLabelPosition::UpperLeft, left, top),
        (SeriesLabelPosition::LowerRight, right, bottom),
        (SeriesLabelPosition::LowerLeft, left, bottom),
    ];
    let pixel = |pt: (f64, f64)| {
        let (x, y) = to_pixel(pt);
        (f64::from(x), f64::from(y))
    };
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for (position, bx, by) in corners {
        let rect = ClipRect::from_bounds(bx, bx + w, by, by + h);
        let mut hidden = 0;
        for s in &p.series {
            for path in &s.paths {
                let px: Vec<(f64, f64)> = path.iter().map(|&q| pixel(q)).collect();
                hidden += px.windows(2).filter(|v| rect.crosses(v[0], v[1])).count();
            }
            if s.series.style.markers {
                hidden += s
                    .points
                    .iter()
                    .filter(|&&q| rect.contains(pixel(q)))
                    .count();
            }
        }
        if hidden < best.0 {
            best = (hidden, position);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::model::{Panel, Series};
    use crate::plot::output::{ensure_font, write_svg};
    use crate::plot::prepare::prepare;
    use crate::plot::testutil::temp_dir;

    /// The corner [`best_corner`] picks for one panel drawn on a 900 × 600 pixel area.
    fn corner(panel: Panel) -> SeriesLabelPosition {
        ensure_font().unwrap();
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
            (
                (fx * 899.0).round() as i32,
                ((1.0 - fy) * 599.0).round() as i32,
            )
        })
    }

    fn name(p: &SeriesLabelPosition) -> &'static str {
        match p {
            SeriesLabelPosition::UpperRight => "upper right",
            SeriesLabelPosition::UpperLeft => "upper left",
            SeriesLabelPosition::LowerRight => "lower right",
            SeriesLabelPosition::LowerLeft => "lower left",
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
    fn long_titles_shrink_to_fit() {
        ensure_font().unwrap();
        let long = "A title far too long for one panel of nine hundred pixels, as some are";
        let size = fitting_size(long, 23.0, FontStyle::Normal, 600);
        assert!((10.0..23.0).contains(&size), "{size}");
        let (w, _) = FontDesc::new(FontFamily::Name(FONT), size, FontStyle::Normal)
            .box_size(long)
            .unwrap();
        assert!(w <= 580, "{w} px at {size}");
        assert_eq!(fitting_size("Short", 23.0, FontStyle::Normal, 600), 23.0);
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
