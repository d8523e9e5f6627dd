//! Clip paths for the SVG: each panel's curves inside `<g clip-path="…">` bound to the panel's
//! plotting area, so the viewer trims every stroke there, as the PNG is trimmed pixel by pixel.
//!
//! plotters' SVG backend writes elements one by one and has no way to open a group. So the
//! canvas marks where a clip begins and ends with a marker text element (font family
//! [`MARKER_FAMILY`], drawn through the backend like any text), and [`apply`] replaces each
//! marker in the finished SVG by the `<clipPath>` and `<g>` tags it stands for.

use plotters_backend::{
    BackendColor, BackendTextStyle, DrawingBackend, DrawingErrorKind, FontFamily,
};

use super::raster::PixelRect;

/// The font family of the marker texts; no real text uses it.
const MARKER_FAMILY: &str = "vbs-clip-marker";

/// The text style of a marker: invisible to layout, drawn only so that the SVG holds it.
struct Marker;

impl BackendTextStyle for Marker {
    type FontError = std::convert::Infallible;

    fn color(&self) -> BackendColor {
        // Not transparent: the SVG backend skips transparent text.
        BackendColor {
            alpha: 1.0,
            rgb: (0, 0, 0),
        }
    }

    fn family(&self) -> FontFamily<'_> {
        FontFamily::Name(MARKER_FAMILY)
    }

    fn layout_box(&self, _text: &str) -> Result<((i32, i32), (i32, i32)), Self::FontError> {
        Ok(((0, 0), (0, 0)))
    }

    fn draw<E, DrawFunc: FnMut(i32, i32, BackendColor) -> Result<(), E>>(
        &self,
        _text: &str,
        _pos: (i32, i32),
        _draw: DrawFunc,
    ) -> Result<Result<(), E>, Self::FontError> {
        Ok(Ok(()))
    }
}

/// Mark, in the SVG being drawn by `svg`, the start of a group clipped to `area`.
pub(super) fn begin<DB: DrawingBackend>(
    svg: &mut DB,
    area: PixelRect,
) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
    let text = format!("begin {} {} {} {}", area.x0, area.y0, area.x1, area.y1);
    svg.draw_text(&text, &Marker, (0, 0))
}

/// Mark the end of the group opened by [`begin`].
pub(super) fn end<DB: DrawingBackend>(svg: &mut DB) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
    svg.draw_text("end", &Marker, (0, 0))
}

/// The SVG with every marker replaced by its tags: `begin X0 Y0 X1 Y1` by a `<clipPath>` of
/// the area's pixels (a pixel drawn at coordinate `x` covers `x ± 0.5`, so the rectangle runs
/// from `X0 − 0.5` to `X1 + 0.5`) and the opening `<g>` that uses it, `end` by `</g>`.
pub(super) fn apply(svg: &str) -> String {
    let needle = format!("font-family=\"{MARKER_FAMILY}\"");
    let mut out = String::with_capacity(svg.len() + 1024);
    let mut rest = svg;
    let mut count = 0usize;
    while let Some(at) = rest.find(&needle) {
        let (Some(open), Some(close)) = (rest[..at].rfind("<text"), rest[at..].find("</text>"))
        else {
            break;
        };
        let close = at + close;
        let body = rest[at..close]
            .split_once('>')
            .map_or("", |(_, b)| b.trim());
        out.push_str(&rest[..open]);
        let words: Vec<&str> = body.split_whitespace().collect();
        let numbers: Vec<f64> = words
            .iter()
            .skip(1)
            .filter_map(|w| w.parse().ok())
            .collect();
        match (words.first(), numbers.as_slice()) {
            (Some(&"begin"), &[x0, y0, x1, y1]) => {
                let id = format!("vbs-clip-{count}");
                count += 1;
                out.push_str(&format!(
                    "<clipPath id=\"{id}\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/></clipPath>\n<g clip-path=\"url(#{id})\">",
                    x0 - 0.5,
                    y0 - 0.5,
                    x1 - x0 + 1.0,
                    y1 - y0 + 1.0
                ));
            }
            _ => out.push_str("</g>"),
        }
        rest = &rest[close + "</text>".len()..];
    }
    out.push_str(rest);
    out
}
