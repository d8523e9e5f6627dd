//! Text: the embedded DejaVu Sans (regular and bold), the one font of every figure, and the
//! width of a text set in it (the layout's measure: titles that shrink to fit, legend boxes).
//!
//! The SVG names the font `DejaVu Sans` (then `sans-serif`); the PNG's rasteriser is given
//! these very files, so the widths measured here are the widths drawn.

use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use std::sync::OnceLock;

/// The font family written in the SVG.
pub(super) const FAMILY: &str = "DejaVu Sans, sans-serif";

/// The bytes of DejaVu Sans, regular or bold.
pub(super) fn font_data(bold: bool) -> &'static [u8] {
    if bold {
        dejavu::sans::bold()
    } else {
        dejavu::sans::regular()
    }
}

fn font(bold: bool) -> Option<&'static FontRef<'static>> {
    static FONTS: OnceLock<Option<(FontRef<'static>, FontRef<'static>)>> = OnceLock::new();
    FONTS
        .get_or_init(|| {
            FontRef::try_from_slice(font_data(false))
                .ok()
                .zip(FontRef::try_from_slice(font_data(true)).ok())
        })
        .as_ref()
        .map(|(regular, b)| if bold { b } else { regular })
}

/// The advance width in pixels of `text` set at `size` px (the em size, as SVG's
/// `font-size`), kerned; 0.6 em per character if the font cannot be read (it is embedded:
/// it can).
pub(super) fn width(text: &str, size: f64, bold: bool) -> f64 {
    let Some(font) = font(bold) else {
        return 0.6 * size * text.chars().count() as f64;
    };
    let em = font.units_per_em().unwrap_or(2048.0);
    let scaled = font.as_scaled(PxScale::from(size as f32 * font.height_unscaled() / em));
    let mut w = 0.0f32;
    let mut last = None;
    for c in text.chars() {
        let g = scaled.glyph_id(c);
        if let Some(prev) = last {
            w += scaled.kern(prev, g);
        }
        w += scaled.h_advance(g);
        last = Some(g);
    }
    f64::from(w)
}

/// The font size, at most `size`, at which `text` fits in `avail` pixels with 10 px to spare
/// on each side (never below 8 px): long titles shrink instead of running off the figure.
pub(super) fn fitting_size(text: &str, size: f64, bold: bool, avail: f64) -> f64 {
    let room = avail - 20.0;
    let w = width(text, size, bold);
    if w > room && w > 0.0 {
        ((size * room / w * 10.0).floor() / 10.0).max(8.0)
    } else {
        size
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn widths_grow_with_the_text_and_the_size() {
        let a = width("Depth", 16.0, false);
        assert!(a > 30.0 && a < 60.0, "{a}");
        assert!((width("Depth", 32.0, false) - 2.0 * a).abs() < 0.5);
        assert!(width("Depth", 16.0, true) > a);
        assert_eq!(width("", 16.0, false), 0.0);
        // Symbols the figures use are in the font (not the 0-width notdef).
        for s in ["κ", "ρ", "σ", "β", "τ", "m³", "−", "θ", "Δ"] {
            assert!(width(s, 16.0, false) > 4.0, "{s}");
        }
    }

    #[test]
    fn long_titles_shrink_to_fit() {
        let long = "A title far too long for one panel of nine hundred pixels, as some are";
        let size = fitting_size(long, 18.5, false, 600.0);
        assert!((8.0..18.5).contains(&size), "{size}");
        let w = width(long, size, false);
        assert!(w <= 580.0, "{w} px at {size}");
        assert_eq!(fitting_size("Short", 18.5, false, 600.0), 18.5);
    }
}
