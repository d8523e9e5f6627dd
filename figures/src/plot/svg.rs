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

use std::fmt::Write as _;

use super::axes::Axis;
use super::clip::{ClipRect, PixelRect, clip_polygon};
use super::legend;
use super::model::{COLOR_MAP, Dash, Figure, PALETTE, Series};
use super::prepare::PreparedHeat;
use super::prepare::PreparedPanel;
use super::text::{self, FAMILY};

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
/// A heat map's cell without a value: its fill and its hatching.
pub(super) const MISSING_FILL: &str = "#E0E0E0";
pub(super) const MISSING_HATCH: &str = "#8C8C8C";

/// Colour of the major grid lines.
const GRID_MAJOR: &str = "#D6D6D6";
/// Colour of the minor grid lines (log axes).
const GRID_MINOR: &str = "#EEEEEE";
const BLACK: &str = "#000000";

/// The palette colour `index` as `#RRGGBB`.
pub(super) fn hex(index: usize) -> String {
    let (r, g, b) = PALETTE[index % PALETTE.len()];
    format!("#{r:02X}{g:02X}{b:02X}")
}

/// A number as written in the SVG: at most two decimals, no trailing zeros.
pub(super) fn num(v: f64) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// Text escaped for XML.
fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\n' | '\r' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// How a text is placed horizontally about its point.
#[derive(Clone, Copy)]
pub(super) enum HAlign {
    Start,
    Middle,
    End,
}

/// How a text is placed vertically about its point.
#[derive(Clone, Copy)]
pub(super) enum VAlign {
    Top,
    Center,
    Bottom,
}

/// One text to write.
pub(super) struct Text<'a> {
    pub(super) text: &'a str,
    pub(super) at: (f64, f64),
    pub(super) size: f64,
    pub(super) bold: bool,
    pub(super) h: HAlign,
    pub(super) v: VAlign,
    /// Turned a quarter anticlockwise about `at` (a y axis label).
    pub(super) vertical: bool,
}

/// A stroke's look.
#[derive(Clone, Copy)]
pub(super) struct Stroke<'a> {
    pub(super) color: &'a str,
    pub(super) width: f64,
    /// `(dash, gap)` [px]; `None`: solid.
    pub(super) dash: Option<(f64, f64)>,
}

/// The SVG being written.
pub(super) struct Svg {
    out: String,
    clips: usize,
}

impl Svg {
    fn new(width: u32, height: u32) -> Self {
        let mut out = String::with_capacity(64 * 1024);
        let _ = writeln!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}">"#
        );
        let _ = writeln!(
            out,
            r##"<rect x="0" y="0" width="{width}" height="{height}" fill="#FFFFFF"/>"##
        );
        out.push_str("<g transform=\"translate(0.5 0.5)\">\n");
        Svg { out, clips: 0 }
    }

    fn finish(mut self) -> String {
        self.out.push_str("</g>\n</svg>\n");
        self.out
    }

    /// A polyline (2 points or more).
    pub(super) fn polyline(&mut self, points: &[(f64, f64)], s: Stroke<'_>) {
        if points.len() < 2 {
            return;
        }
        self.out.push_str("<polyline points=\"");
        for (i, &(x, y)) in points.iter().enumerate() {
            if i > 0 {
                self.out.push(' ');
            }
            let _ = write!(self.out, "{},{}", num(x), num(y));
        }
        let _ = write!(
            self.out,
            "\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\"",
            s.color,
            num(s.width)
        );
        match s.dash {
            None => self.out.push_str(" stroke-linecap=\"round\""),
            Some((on, off)) => {
                let _ = write!(self.out, " stroke-dasharray=\"{} {}\"", num(on), num(off));
            }
        }
        self.out.push_str("/>\n");
    }

    /// A 1 px line of whole pixels, from `a` to `b`.
    fn rule(&mut self, a: (i32, i32), b: (i32, i32), color: &str) {
        let _ = writeln!(
            self.out,
            r#"<polyline points="{},{} {},{}" fill="none" stroke="{color}" stroke-width="1" shape-rendering="crispEdges"/>"#,
            a.0, a.1, b.0, b.1
        );
    }

    /// A filled disc.
    pub(super) fn circle(&mut self, c: (f64, f64), r: f64, color: &str) {
        let _ = writeln!(
            self.out,
            r#"<circle cx="{}" cy="{}" r="{}" fill="{color}"/>"#,
            num(c.0),
            num(c.1),
            num(r)
        );
    }

    /// A filled polygon.
    fn polygon(&mut self, points: &[(f64, f64)], color: &str) {
        self.out.push_str("<polygon points=\"");
        for (i, &(x, y)) in points.iter().enumerate() {
            if i > 0 {
                self.out.push(' ');
            }
            let _ = write!(self.out, "{},{}", num(x), num(y));
        }
        let _ = writeln!(self.out, "\" fill=\"{color}\"/>");
    }

    /// A rectangle, filled (with an opacity) and/or outlined.
    pub(super) fn rect(
        &mut self,
        (x, y, w, h): (f64, f64, f64, f64),
        fill: Option<(&str, f64)>,
        stroke: Option<&str>,
    ) {
        let _ = write!(
            self.out,
            r#"<rect x="{}" y="{}" width="{}" height="{}""#,
            num(x),
            num(y),
            num(w),
            num(h)
        );
        match fill {
            Some((c, 1.0)) => {
                let _ = write!(self.out, r#" fill="{c}""#);
            }
            Some((c, o)) => {
                let _ = write!(self.out, r#" fill="{c}" fill-opacity="{}""#, num(o));
            }
            None => self.out.push_str(r#" fill="none""#),
        }
        if let Some(c) = stroke {
            let _ = write!(self.out, r#" stroke="{c}" stroke-width="1""#);
        }
        self.out.push_str("/>\n");
    }

    /// A text, black.
    pub(super) fn text(&mut self, t: &Text<'_>) {
        if t.text.is_empty() {
            return;
        }
        // The baseline from the point: DejaVu Sans' capitals and digits stand 0.73 em high
        // (top anchor: their tops at the point; centre: centred on it), its descenders reach
        // 0.24 em below.
        let dy = match t.v {
            VAlign::Top => 0.76 * t.size,
            VAlign::Center => 0.36 * t.size,
            VAlign::Bottom => -0.24 * t.size,
        };
        let (x, y) = t.at;
        let (bx, by) = if t.vertical { (x + dy, y) } else { (x, y + dy) };
        let anchor = match t.h {
            HAlign::Start => "start",
            HAlign::Middle => "middle",
            HAlign::End => "end",
        };
        let _ = write!(
            self.out,
            r#"<text x="{}" y="{}" font-family="{FAMILY}" font-size="{}" text-anchor="{anchor}" fill="{BLACK}""#,
            num(bx),
            num(by),
            num(t.size)
        );
        if t.bold {
            self.out.push_str(r#" font-weight="bold""#);
        }
        if t.vertical {
            let _ = write!(
                self.out,
                r#" transform="rotate(-90 {} {})""#,
                num(bx),
                num(by)
            );
        }
        let _ = writeln!(self.out, ">{}</text>", escape(t.text));
    }

    /// Open a group clipped to the pixels of `area`.
    fn begin_clip(&mut self, area: PixelRect) {
        let id = format!("vbs-clip-{}", self.clips);
        self.clips += 1;
        let _ = writeln!(
            self.out,
            r#"<clipPath id="{id}"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath>"#,
            num(f64::from(area.x0) - 0.5),
            num(f64::from(area.y0) - 0.5),
            area.x1 - area.x0 + 1,
            area.y1 - area.y0 + 1
        );
        let _ = writeln!(self.out, r#"<g clip-path="url(#{id})">"#);
    }

    fn end_clip(&mut self) {
        self.out.push_str("</g>\n");
    }
}

/// The map from a panel's axis space to pixels.
#[derive(Clone, Copy)]
pub(super) struct Frame<'a> {
    pub(super) area: PixelRect,
    pub(super) x: &'a Axis,
    pub(super) y: &'a Axis,
}

impl Frame<'_> {
    /// The pixel of point `p` (axis space).
    pub(super) fn pixel(&self, p: (f64, f64)) -> (f64, f64) {
        let a = self.area;
        (
            f64::from(a.x0) + f64::from(a.x1 - a.x0) * self.x.fraction(p.0),
            f64::from(a.y1) - f64::from(a.y1 - a.y0) * self.y.fraction(p.1),
        )
    }
}

/// `(dash, gap)` in pixels for a dashed or dotted line of `width` px; `None` for a solid one.
pub(super) fn dash_pattern(dash: Dash, width: u32) -> Option<(f64, f64)> {
    let w = f64::from(width.clamp(1, 20));
    match dash {
        Dash::Solid => None,
        Dash::Dashed => Some((5.0 * w + 2.0, 3.0 * w + 2.0)),
        Dash::Dotted => Some((w.max(2.0), 2.0 * w + 1.0)),
    }
}

/// The stroke of a series.
pub(super) fn stroke_of<'a>(s: &Series, color: &'a str) -> Stroke<'a> {
    let width = s.style.width.max(1);
    Stroke {
        color,
        width: f64::from(width),
        dash: dash_pattern(s.style.dash, width),
    }
}

/// The radius of a series' markers [px].
pub(super) fn marker_radius(s: &Series) -> f64 {
    f64::from(s.style.width.max(1) + 2)
}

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

/// A rug's mark: a cross 10 px wide centred at `c`.
pub(super) fn cross(svg: &mut Svg, c: (f64, f64), color: &str) {
    let stroke = Stroke {
        color,
        width: 2.0,
        dash: None,
    };
    svg.polyline(&[(c.0 - 4.0, c.1 - 4.0), (c.0 + 4.0, c.1 + 4.0)], stroke);
    svg.polyline(&[(c.0 - 4.0, c.1 + 4.0), (c.0 + 4.0, c.1 - 4.0)], stroke);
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

/// A cell without a value, hatched: its fill and both diagonals.
pub(super) fn missing_cell(svg: &mut Svg, (x, y, w, h): (f64, f64, f64, f64)) {
    svg.rect((x, y, w, h), Some((MISSING_FILL, 1.0)), None);
    let stroke = Stroke {
        color: MISSING_HATCH,
        width: 1.0,
        dash: None,
    };
    svg.polyline(&[(x, y), (x + w, y + h)], stroke);
    svg.polyline(&[(x, y + h), (x + w, y)], stroke);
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
