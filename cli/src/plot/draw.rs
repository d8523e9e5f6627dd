//! Drawing: a prepared figure onto any plotters backend (the PNG's bitmap, the SVG).

use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::FONT;
use super::canvas::Clip;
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
        let style = FontDesc::new(FontFamily::SansSerif, 28.0, FontStyle::Bold)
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
        builder.caption(&p.panel.title, (FONT, 23));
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
        let anno = match style.dash {
            Dash::Solid => {
                chart.draw_series(s.paths.iter().map(|r| PathElement::new(r.clone(), line)))?
            }
            dash => {
                let (on, off) = dash_pattern(dash, style.width);
                chart.draw_series(
                    s.paths
                        .iter()
                        .map(|r| DashedPathElement::new(r.clone(), on, off, line)),
                )?
            }
        };
        if !s.series.label.is_empty() {
            labelled = true;
            let (on, off) = dash_pattern(style.dash, style.width);
            let (on, off) = (on.min(34), off);
            let marker = if style.markers {
                color.filled()
            } else {
                TRANSPARENT.filled()
            };
            anno.label(s.series.label.as_str()).legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + DashedPathElement::new(vec![(0, 0), (34, 0)], on, off, line)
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
            .label_font((FONT, 16))
            .legend_area_size(46)
            .margin(8)
            .draw()?;
    }
    Ok(area)
}
