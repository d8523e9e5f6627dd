//! Pixels: the two things plotters 0.3.7 rasterises wrongly, done here instead.
//!
//! * **Thick lines.** Its bitmap backend turns a polyline wider than 1 px into one polygon
//!   whose corners are the intersections of the offset edges (`polygonize` in
//!   plotters-backend). At a sharp turn (a spike, measurement noise) the inner intersection
//!   lies far beyond the vertex, so thin slivers shoot out of the panel across its
//!   neighbours, and the self-overlapping polygon fills with holes: a current spike comes out
//!   as broken fragments (upstream: plotters-rs/plotters issue 549). Here a stroke is the
//!   union of round-capped segments ("capsules"), painted row by row and only inside the
//!   bounds it is given, so it cannot leave them.
//! * **Glyph placement.** Its `ab_glyph` text drawing puts each glyph's bitmap at the pen
//!   position and drops the glyph's left side bearing, so glyphs with a wide bearing (`=`,
//!   digits) slide left onto their neighbours and spaces look uneven (`Pg,f= 25.0`). Here each
//!   glyph is outlined at its pen position, bearing included; the vertical placement is
//!   plotters' own, so layouts do not move.

use ab_glyph::{Font, FontRef, ScaleFont, point};

/// A rectangle of pixels, bounds included.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct PixelRect {
    pub(super) x0: i32,
    pub(super) y0: i32,
    pub(super) x1: i32,
    pub(super) y1: i32,
}

impl PixelRect {
    /// Whether pixel `(x, y)` is inside.
    pub(super) fn contains(&self, (x, y): (i32, i32)) -> bool {
        (self.x0..=self.x1).contains(&x) && (self.y0..=self.y1).contains(&y)
    }

    /// Whether no pixel is inside.
    pub(super) fn is_empty(&self) -> bool {
        self.x0 > self.x1 || self.y0 > self.y1
    }
}

/// Paint a stroke `width` px wide along `points` (pixel coordinates): every pixel inside
/// `bounds` whose centre lies within `width / 2` of a segment, as horizontal runs
/// `span(y, x_from, x_to)` (both ends included). Odd widths are centred on pixel centres,
/// even widths on pixel corners, so a horizontal line is exactly `width` rows thick; joins
/// and ends are round. A single point is a round dot.
///
/// Pixels where segments overlap are painted more than once: strokes are meant to be opaque.
pub(super) fn stroke<E>(
    points: &[(f64, f64)],
    width: u32,
    bounds: PixelRect,
    mut span: impl FnMut(i32, i32, i32) -> Result<(), E>,
) -> Result<(), E> {
    if bounds.is_empty() || points.is_empty() {
        return Ok(());
    }
    let width = width.max(1);
    let r = f64::from(width) / 2.0;
    // The centre of pixel (i, j) in the points' coordinates is (i + s, j + s).
    let s = if width % 2 == 1 { 0.0 } else { 0.5 };
    let dot = (points.len() == 1).then(|| (points[0], points[0]));
    for (p, q) in points.windows(2).map(|w| (w[0], w[1])).chain(dot) {
        capsule(p, q, r, s, bounds, &mut span)?;
    }
    Ok(())
}

/// The pixels of one capsule (the points within `r` of segment `p`–`q`), row by row.
fn capsule<E>(
    p: (f64, f64),
    q: (f64, f64),
    r: f64,
    s: f64,
    bounds: PixelRect,
    span: &mut impl FnMut(i32, i32, i32) -> Result<(), E>,
) -> Result<(), E> {
    // The casts saturate; the bounds then cut them to pixels that exist.
    let j0 = ((p.1.min(q.1) - r - s).ceil() as i64).max(i64::from(bounds.y0));
    let j1 = ((p.1.max(q.1) + r - s).floor() as i64).min(i64::from(bounds.y1));
    for j in j0..=j1 {
        let Some((lo, hi)) = row_interval(p, q, r, j as f64 + s) else {
            continue;
        };
        let i0 = ((lo - s).ceil() as i64).max(i64::from(bounds.x0));
        let i1 = ((hi - s).floor() as i64).min(i64::from(bounds.x1));
        if i0 <= i1 {
            // Within the i32 bounds by the clamps above.
            span(j as i32, i0 as i32, i1 as i32)?;
        }
    }
    Ok(())
}

/// The x interval where the horizontal line at `yc` crosses the capsule of `p`–`q` with
/// radius `r`: the union of the two end discs and the band along the segment (a convex
/// shape, so the union is one interval).
fn row_interval(p: (f64, f64), q: (f64, f64), r: f64, yc: f64) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut take = |a: f64, b: f64| {
        if a <= b {
            lo = lo.min(a);
            hi = hi.max(b);
        }
    };
    for c in [p, q] {
        let h2 = r * r - (yc - c.1) * (yc - c.1);
        if h2 >= 0.0 {
            let h = h2.sqrt();
            take(c.0 - h, c.0 + h);
        }
    }
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let len2 = dx * dx + dy * dy;
    if len2 > 0.0 {
        let len = len2.sqrt();
        let v = yc - p.1;
        // With u = x - p.x: along the segment 0 <= u dx + v dy <= len², across it
        // -r len <= dx v - dy u <= r len.
        let along = linear(dx, v * dy, 0.0, len2);
        let across = linear(-dy, dx * v, -r * len, r * len);
        if let (Some(a), Some(b)) = (along, across) {
            take(p.0 + a.0.max(b.0), p.0 + a.1.min(b.1));
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// The `u` with `lo <= a u + b <= hi`: an interval, every `u` (when `a = 0` and `b` is
/// inside), or none.
fn linear(a: f64, b: f64, lo: f64, hi: f64) -> Option<(f64, f64)> {
    if a == 0.0 {
        return (lo <= b && b <= hi).then_some((f64::NEG_INFINITY, f64::INFINITY));
    }
    let (u0, u1) = ((lo - b) / a, (hi - b) / a);
    Some((u0.min(u1), u0.max(u1)))
}

/// Rasterise `text` in `font` at `size` px: `pixel(x, y, coverage)` for each covered pixel,
/// relative to the text's origin. Horizontal placement: pen advance and kerning, each glyph
/// at its pen position with its bearing; vertical: as plotters does (each glyph's top at
/// `size / 2` plus its offset from the baseline), so the layout boxes plotters computes for
/// anchoring stay right.
pub(super) fn glyphs<E>(
    font: &FontRef<'_>,
    size: f64,
    text: &str,
    mut pixel: impl FnMut(i32, i32, f32) -> Result<(), E>,
) -> Result<(), E> {
    let scaled = font.as_scaled(size as f32);
    let mut pen = 0f32;
    let mut prev = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = prev {
            pen += scaled.kern(p, id);
        }
        prev = Some(id);
        let glyph = id.with_scale_and_position(scaled.scale(), point(pen, 0.0));
        if let Some(outline) = font.outline_glyph(glyph) {
            let b = outline.px_bounds();
            let (x0, y0) = (b.min.x as i32, (size as f32 / 2.0 + b.min.y) as i32);
            let mut result = Ok(());
            outline.draw(|x, y, coverage| {
                if result.is_ok() {
                    // x, y < the glyph's pixel size: far inside i32.
                    result = pixel(x0 + x as i32, y0 + y as i32, coverage);
                }
            });
            result?;
        }
        pen += scaled.h_advance(id);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeSet;

    fn pixels(points: &[(f64, f64)], width: u32, bounds: PixelRect) -> BTreeSet<(i32, i32)> {
        let mut out = BTreeSet::new();
        stroke::<()>(points, width, bounds, |y, x0, x1| {
            out.extend((x0..=x1).map(|x| (x, y)));
            Ok(())
        })
        .unwrap();
        out
    }

    const BIG: PixelRect = PixelRect {
        x0: -100,
        y0: -100,
        x1: 100,
        y1: 100,
    };

    #[test]
    fn a_horizontal_line_is_exactly_its_width_thick() {
        for width in 1..=5u32 {
            let px = pixels(&[(0.0, 0.0), (20.0, 0.0)], width, BIG);
            let column: Vec<i32> = px.iter().filter(|p| p.0 == 10).map(|p| p.1).collect();
            assert_eq!(column.len(), width as usize, "width {width}: {column:?}");
            // Round caps reach at most half the width beyond the ends.
            let half = i32::try_from(width / 2).unwrap();
            assert!(
                px.iter().all(|p| p.0 >= -half && p.0 <= 20 + half),
                "{px:?}"
            );
        }
    }

    #[test]
    fn a_spike_stays_within_half_a_width_of_its_points() {
        // Up 300 px and straight back: plotters' polygon put slivers far beyond the tip.
        let spike = [(0.0, 0.0), (1.0, -300.0), (2.0, 0.0)];
        let bounds = PixelRect {
            x0: -1000,
            y0: -1000,
            x1: 1000,
            y1: 1000,
        };
        let px = pixels(&spike, 2, bounds);
        assert!(
            px.iter().all(|p| p.1 >= -301 && p.1 <= 1),
            "{:?}",
            px.first()
        );
        assert!(px.iter().all(|p| p.0 >= -1 && p.0 <= 3));
        // No hole along the way: every row of the spike is painted.
        for y in -300..=0 {
            assert!(px.iter().any(|p| p.1 == y), "row {y} missing");
        }
    }

    #[test]
    fn nothing_is_painted_outside_the_bounds() {
        let bounds = PixelRect {
            x0: 10,
            y0: 10,
            x1: 50,
            y1: 40,
        };
        let zigzag: Vec<(f64, f64)> = (0..60)
            .map(|i| (f64::from(i), if i % 2 == 0 { -500.0 } else { 500.0 }))
            .collect();
        for width in [1, 2, 3, 6] {
            let px = pixels(&zigzag, width, bounds);
            assert!(!px.is_empty());
            assert!(px.iter().all(|&p| bounds.contains(p)), "width {width}");
        }
        assert!(
            pixels(&[(20.0, 20.0)], 4, bounds).len() >= 12,
            "a dot is a disc"
        );
    }

    #[test]
    fn glyphs_keep_their_bearings() {
        // In "x = x" the space before and after "=" is the same; with the bearing dropped
        // (plotters 0.3.7), "=" slides left by its bearing (about 0.1 em) onto the first x.
        let font = FontRef::try_from_slice(dejavu::sans::regular()).unwrap();
        let mut columns = BTreeSet::new();
        glyphs::<()>(&font, 60.0, "x = x", |x, _, coverage| {
            if coverage > 0.5 {
                columns.insert(x);
            }
            Ok(())
        })
        .unwrap();
        // The ink of the three glyphs: runs of consecutive columns.
        let mut runs: Vec<(i32, i32)> = Vec::new();
        for x in columns {
            match runs.last_mut() {
                Some(run) if run.1 + 1 == x => run.1 = x,
                _ => runs.push((x, x)),
            }
        }
        assert_eq!(runs.len(), 3, "{runs:?}");
        let before = runs[1].0 - runs[0].1;
        let after = runs[2].0 - runs[1].1;
        assert!(
            (before - after).abs() <= 1,
            "gaps {before} and {after}: {runs:?}"
        );
        // And the first glyph starts at its own bearing, not at 0.
        assert!(runs[0].0 > 0, "{runs:?}");
    }
}
