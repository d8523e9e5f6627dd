//! The drawing: a prepared figure as one SVG document, the only place a figure is drawn (the
//! PNG is this SVG rasterised, `png`).
//!
//! Coordinates are pixels of the PNG with integer values at pixel centres (a pixel drawn at
//! `x` covers `x ± 0.5`), the whole drawing shifted by half a pixel (`translate(0.5 0.5)`), so
//! that 1 px lines at integer coordinates (axes, ticks, grid) fill whole pixels, in the PNG as
//! in an SVG viewer.
//!
//! Each panel's curves sit in a group clipped to its plotting area (the pixels inside the
//! axes): their geometry is already cut to the axes (`prepare`, and markers on the border as
//! cut polygons), and the clip path trims the strokes' width at the edge, so no curve leaves
//! its panel. Every element is on a line of its own.

use super::axes::Axis;
use super::clip::{ClipRect, PixelRect, clip_polygon};
use super::doc::{
    BLACK, Frame, HAlign, Svg, Text, VAlign, cross, hex, marker_radius, missing_cell, stroke_of,
};
use super::legend;
use super::model::{COLOR_MAP, Figure};
use super::prepare::{PreparedHeat, PreparedPanel};
use super::text;

/// Height in pixels of the band holding the figure title.
pub(super) const TITLE_BAND: u32 = 50;
/// Font sizes [px]: the figure title (bold), panel titles, axis labels, tick labels.
const TITLE_SIZE: f64 = 22.6;
const CAPTION_SIZE: f64 = 18.5;
const DESC_SIZE: f64 = 15.3;
const TICK_SIZE: f64 = 12.9;
/// A panel's cell: its margins, the band of its title, the room for the tick labels and the
/// axis label below the axes and left of them.
const MARGIN: i32 = 12;
const MARGIN_RIGHT: i32 = 28;
const CAPTION_BAND: i32 = 28;
const X_LABEL_AREA: i32 = 58;
const Y_LABEL_AREA: i32 = 90;
/// Length of the tick marks, outside the axes [px].
const TICK: i32 = 5;
/// Room taken from a heat map's plotting area, on its right, for the colour bar; the bar's
/// distance from the area and its width [px].
const BAR_ROOM: i32 = 110;
const BAR_GAP: i32 = 15;
const BAR_WIDTH: i32 = 20;
/// Colour of the major grid lines.
const GRID_MAJOR: &str = "#D6D6D6";
/// Colour of the minor grid lines (log axes).
const GRID_MINOR: &str = "#EEEEEE";

/// The figure as SVG text, and each panel's plotting area.
pub(super) fn document(fig: &Figure, panels: &[PreparedPanel<'_>]) -> (String, Vec<PixelRect>) {
    let (width, height) = fig.size();
    let mut svg = Svg::new(width, height);
    let top = if fig.title.is_empty() {
        0
    } else {
        let w = f64::from(width);
        let size = text::fitting_size(&fig.title, TITLE_SIZE, true, w);
        svg.text(&Text {
            text: &fig.title,
            at: (w / 2.0, 12.0),
            size,
            bold: true,
            h: HAlign::Middle,
            v: VAlign::Top,
            vertical: false,
        });
        TITLE_BAND
    };
    let (rows, cols) = fig.grid();
    let to_i32 = |n: u32| i32::try_from(n).unwrap_or(i32::MAX);
    let to_u32 = |n: usize| u32::try_from(n).unwrap_or(u32::MAX).max(1);
    let cell_w = to_i32(width / to_u32(cols));
    let cell_h = to_i32(height.saturating_sub(top) / to_u32(rows));
    let areas = panels
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let (r, c) = (i / cols, i % cols);
            let x = cell_w * i32::try_from(c).unwrap_or(0);
            let y = to_i32(top) + cell_h * i32::try_from(r).unwrap_or(0);
            draw_panel(&mut svg, p, (x, y, cell_w, cell_h))
        })
        .collect();
    (svg.finish(), areas)
}

/// Draw one panel in its cell `(x, y, width, height)`; return its plotting area.
fn draw_panel(svg: &mut Svg, p: &PreparedPanel<'_>, cell: (i32, i32, i32, i32)) -> PixelRect {
    let (cx, cy, cw, ch) = cell;
    let titled = !p.panel.title.is_empty();
    let bar = if p.heat.is_some() { BAR_ROOM } else { 0 };
    let area = PixelRect {
        x0: cx + MARGIN + Y_LABEL_AREA,
        y0: cy + MARGIN + if titled { CAPTION_BAND } else { 0 },
        x1: cx + cw - MARGIN_RIGHT - 1 - bar,
        y1: cy + ch - MARGIN - X_LABEL_AREA - 1,
    };
    if titled {
        let avail = f64::from(cw - 40);
        svg.text(&Text {
            text: &p.panel.title,
            at: (
                f64::from(cx + MARGIN + cx + cw - MARGIN_RIGHT) / 2.0,
                f64::from(cy + MARGIN + 5),
            ),
            size: text::fitting_size(&p.panel.title, CAPTION_SIZE, false, avail),
            bold: false,
            h: HAlign::Middle,
            v: VAlign::Top,
            vertical: false,
        });
    }
    let frame = Frame {
        area,
        x: &p.x,
        y: &p.y,
    };
    // The cells of a heat map first: the grid is drawn over them, thin, and the curves on top.
    if let Some(h) = &p.heat {
        svg.begin_clip(area);
        draw_cells(svg, &frame, h);
        svg.end_clip();
        color_bar(
            svg,
            area,
            h,
            p.panel.heat.as_ref().map_or("", |h| h.label.as_str()),
            cell,
        );
    }
    draw_axes(svg, &frame, p, cell, p.heat.is_none());
    // The curves, cut to the area.
    svg.begin_clip(area);
    let visible = ClipRect::from_bounds(
        f64::from(area.x0),
        f64::from(area.x1),
        f64::from(area.y0),
        f64::from(area.y1),
    );
    for s in &p.series {
        if s.series.style.rug {
            let color = hex(s.series.style.color);
            for &q in &s.points {
                let (x, _) = frame.pixel(q);
                cross(svg, (x, f64::from(area.y1) - 6.0), &color);
            }
            continue;
        }
        let style = s.series.style;
        let color = hex(style.color);
        if style.line {
            let stroke = stroke_of(s.series, &color);
            for path in &s.paths {
                let px: Vec<(f64, f64)> = path.iter().map(|&q| frame.pixel(q)).collect();
                svg.polyline(&px, stroke);
            }
        }
        if style.markers {
            let r = marker_radius(s.series);
            for &q in &s.points {
                marker(svg, frame.pixel(q), r, &color, &visible);
            }
        }
    }
    svg.end_clip();
    legend::draw(svg, p, &frame);
    area
}

/// The colour of value `z` on the colour bar `scale`.
fn shade(z: f64, scale: &Axis) -> String {
    let f = scale.fraction(z).clamp(0.0, 1.0) * (COLOR_MAP.len() - 1) as f64;
    let k = (f.floor() as usize).min(COLOR_MAP.len() - 2);
    let t = f - k as f64;
    let mix = |a: u8, b: u8| (f64::from(a) + t * (f64::from(b) - f64::from(a))).round() as u8;
    let (a, b) = (COLOR_MAP[k], COLOR_MAP[k + 1]);
    format!(
        "#{:02X}{:02X}{:02X}",
        mix(a.0, b.0),
        mix(a.1, b.1),
        mix(a.2, b.2)
    )
}

/// The cells of a heat map, each a rectangle of its colour (or hatched without a value).
fn draw_cells(svg: &mut Svg, f: &Frame<'_>, h: &PreparedHeat) {
    for c in &h.cells {
        let (ax, ay) = f.pixel((c.x0, c.y0));
        let (bx, by) = f.pixel((c.x1, c.y1));
        // Half a pixel more on each side: neighbouring cells leave no seam.
        let r = (
            ax.min(bx) - 0.5,
            ay.min(by) - 0.5,
            (bx - ax).abs() + 1.0,
            (by - ay).abs() + 1.0,
        );
        if c.failed {
            missing_cell(svg, r);
        } else if c.z.is_finite() {
            svg.rect(r, Some((&shade(c.z, &h.scale), 1.0)), None);
        }
    }
}

/// The colour bar right of `area`: the colours from low (bottom) to high, the ticks of the
/// values and their labels, the bar's label beside them.
fn color_bar(
    svg: &mut Svg,
    area: PixelRect,
    h: &PreparedHeat,
    label: &str,
    cell: (i32, i32, i32, i32),
) {
    let x0 = area.x1 + BAR_GAP;
    let x1 = x0 + BAR_WIDTH;
    let (top, bottom) = (f64::from(area.y0), f64::from(area.y1));
    let steps = 64;
    for k in 0..steps {
        let f0 = f64::from(k) / f64::from(steps);
        let f1 = f64::from(k + 1) / f64::from(steps);
        let z = h.scale.start + (f0 + f1) / 2.0 * (h.scale.end - h.scale.start);
        let y1 = bottom - f0 * (bottom - top);
        let y0 = bottom - f1 * (bottom - top);
        svg.rect(
            (f64::from(x0) - 0.5, y0, f64::from(BAR_WIDTH), y1 - y0 + 0.5),
            Some((&shade(z, &h.scale), 1.0)),
            None,
        );
    }
    svg.rect(
        (
            f64::from(x0) - 0.5,
            top - 0.5,
            f64::from(BAR_WIDTH),
            bottom - top + 1.0,
        ),
        None,
        Some(BLACK),
    );
    for (&t, l) in h.scale.ticks.iter().zip(&h.scale.labels) {
        let y = (bottom - h.scale.fraction(t) * (bottom - top)).round() as i32;
        if !(area.y0..=area.y1).contains(&y) {
            continue;
        }
        svg.rule((x1, y), (x1 + TICK, y), BLACK);
        svg.text(&Text {
            text: l,
            at: (f64::from(x1 + TICK + 3), f64::from(y)),
            size: TICK_SIZE,
            bold: false,
            h: HAlign::Start,
            v: VAlign::Center,
            vertical: false,
        });
    }
    svg.text(&Text {
        text: label,
        at: (f64::from(cell.0 + cell.2 - 8), (top + bottom) / 2.0),
        size: DESC_SIZE,
        bold: false,
        h: HAlign::Middle,
        v: VAlign::Bottom,
        vertical: true,
    });
}

/// A marker: a disc, or where it crosses the border of the area, the part of it inside.
fn marker(svg: &mut Svg, c: (f64, f64), r: f64, color: &str, visible: &ClipRect) {
    let whole = visible.contains((c.0 - r, c.1 - r)) && visible.contains((c.0 + r, c.1 + r));
    if whole {
        svg.circle(c, r, color);
        return;
    }
    let ring: Vec<(f64, f64)> = (0..32)
        .map(|k| {
            let a = f64::from(k) * std::f64::consts::TAU / 32.0;
            (c.0 + r * a.cos(), c.1 + r * a.sin())
        })
        .collect();
    let cut = clip_polygon(&ring, visible);
    if cut.len() >= 3 {
        svg.polygon(&cut, color);
    }
}

/// The grid (unless over a heat map), the axis lines, the ticks and their labels, the axis
/// labels.
fn draw_axes(
    svg: &mut Svg,
    f: &Frame<'_>,
    p: &PreparedPanel<'_>,
    cell: (i32, i32, i32, i32),
    grid: bool,
) {
    let a = f.area;
    let (_, cy, _, ch) = cell;
    let px = |v: f64| f.pixel((v, f.y.start)).0.round() as i32;
    let py = |v: f64| f.pixel((f.x.start, v)).1.round() as i32;
    let lines = |ticks: &[f64], minor: &[f64]| {
        if grid {
            [(minor.to_vec(), GRID_MINOR), (ticks.to_vec(), GRID_MAJOR)]
        } else {
            [(Vec::new(), GRID_MINOR), (Vec::new(), GRID_MAJOR)]
        }
    };
    for (ticks, color) in lines(&f.x.ticks, &f.x.minor) {
        for &t in ticks.iter().filter(|t| t.is_finite()) {
            let x = px(t);
            if (a.x0..=a.x1).contains(&x) {
                svg.rule((x, a.y1), (x, a.y0), color);
            }
        }
    }
    for (ticks, color) in lines(&f.y.ticks, &f.y.minor) {
        for &t in ticks.iter().filter(|t| t.is_finite()) {
            let y = py(t);
            if (a.y0..=a.y1).contains(&y) {
                svg.rule((a.x0, y), (a.x1, y), color);
            }
        }
    }
    // The axis lines run just outside the area, left and below.
    svg.rule((a.x0 - 1, a.y0), (a.x0 - 1, a.y1 + 1), BLACK);
    svg.rule((a.x0 - 1, a.y1 + 1), (a.x1, a.y1 + 1), BLACK);
    let label = |svg: &mut Svg, text: &str, at: (i32, i32), h, v| {
        svg.text(&Text {
            text,
            at: (f64::from(at.0), f64::from(at.1)),
            size: TICK_SIZE,
            bold: false,
            h,
            v,
            vertical: false,
        });
    };
    for (&t, l) in f.y.ticks.iter().zip(&f.y.labels) {
        let y = py(t);
        if (a.y0..=a.y1).contains(&y) {
            svg.rule((a.x0 - 1 - TICK, y), (a.x0 - 1, y), BLACK);
            label(svg, l, (a.x0 - 10, y), HAlign::End, VAlign::Center);
        }
    }
    for (&t, l) in f.x.ticks.iter().zip(&f.x.labels) {
        let x = px(t);
        if (a.x0..=a.x1).contains(&x) {
            svg.rule((x, a.y1 + 1), (x, a.y1 + 1 + TICK), BLACK);
            label(svg, l, (x, a.y1 + 11), HAlign::Middle, VAlign::Top);
        }
    }
    svg.text(&Text {
        text: &p.panel.x_label,
        at: (f64::from(a.x0 + a.x1) / 2.0, f64::from(cy + ch - MARGIN)),
        size: DESC_SIZE,
        bold: false,
        h: HAlign::Middle,
        v: VAlign::Bottom,
        vertical: false,
    });
    svg.text(&Text {
        text: &p.panel.y_label,
        at: (f64::from(cell.0 + MARGIN), f64::from(a.y0 + a.y1) / 2.0),
        size: DESC_SIZE,
        bold: false,
        h: HAlign::Middle,
        v: VAlign::Top,
        vertical: true,
    });
}
