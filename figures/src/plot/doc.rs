//! The SVG document being written and its primitives: polylines, circles, polygons,
//! rectangles and texts, each element on a line of its own; the map from a panel's axis space
//! to pixels; a series' stroke and marker; a rug's cross and a failed cell's hatching. What
//! goes where is `svg`'s and `legend`'s.

use std::fmt::Write as _;

use super::axes::Axis;
use super::clip::PixelRect;
use super::model::{Dash, PALETTE, Series};
use super::text::FAMILY;

/// A heat map's cell without a value: its fill and its hatching.
pub(super) const MISSING_FILL: &str = "#E0E0E0";
pub(super) const MISSING_HATCH: &str = "#8C8C8C";

/// Black: axes, ticks, text.
pub(super) const BLACK: &str = "#000000";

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
    pub(super) fn new(width: u32, height: u32) -> Self {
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

    pub(super) fn finish(mut self) -> String {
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
    pub(super) fn rule(&mut self, a: (i32, i32), b: (i32, i32), color: &str) {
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
    pub(super) fn polygon(&mut self, points: &[(f64, f64)], color: &str) {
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
    pub(super) fn begin_clip(&mut self, area: PixelRect) {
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

    pub(super) fn end_clip(&mut self) {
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
