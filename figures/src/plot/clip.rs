//! Clipping: the visible parts of polylines (Liang–Barsky) and polygons (Sutherland–Hodgman)
//! inside a rectangle: a panel's curves cut to its axes (`prepare`), a marker on the border
//! cut to the plotting area (`svg`); and the rectangle of pixels the layout places.

use super::axes::Axis;

/// A rectangle of pixels, bounds included (a pixel drawn at coordinate `x` covers `x ± 0.5`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct PixelRect {
    pub(super) x0: i32,
    pub(super) y0: i32,
    pub(super) x1: i32,
    pub(super) y1: i32,
}

impl PixelRect {
    /// Whether pixel `(x, y)` is inside.
    #[cfg(test)]
    pub(super) fn contains(&self, (x, y): (i32, i32)) -> bool {
        (self.x0..=self.x1).contains(&x) && (self.y0..=self.y1).contains(&y)
    }
}

/// A clipped segment: start, end, and whether the start / the end was cut.
type ClippedSegment = ((f64, f64), (f64, f64), bool, bool);

/// A visible rectangle: in axis space (slightly enlarged so that points on the boundary are
/// kept, [`ClipRect::new`]) or in pixels ([`ClipRect::from_bounds`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct ClipRect {
    pub(super) x0: f64,
    pub(super) x1: f64,
    pub(super) y0: f64,
    pub(super) y1: f64,
}

impl ClipRect {
    pub(super) fn new(x: &Axis, y: &Axis) -> Self {
        let ex = (x.max() - x.min()) * 1e-9;
        let ey = (y.max() - y.min()) * 1e-9;
        Self {
            x0: x.min() - ex,
            x1: x.max() + ex,
            y0: y.min() - ey,
            y1: y.max() + ey,
        }
    }

    /// The rectangle `[x0, x1] × [y0, y1]` (bounds included).
    pub(super) fn from_bounds(x0: f64, x1: f64, y0: f64, y1: f64) -> Self {
        Self { x0, x1, y0, y1 }
    }

    pub(super) fn contains(&self, p: (f64, f64)) -> bool {
        p.0 >= self.x0 && p.0 <= self.x1 && p.1 >= self.y0 && p.1 <= self.y1
    }

    /// Whether any part of segment `p`–`q` is inside.
    pub(super) fn crosses(&self, p: (f64, f64), q: (f64, f64)) -> bool {
        self.segment(p, q).is_some()
    }

    /// Liang–Barsky: the visible part of segment `p`–`q`, with flags telling
    /// whether its start and its end were cut.
    fn segment(&self, p: (f64, f64), q: (f64, f64)) -> Option<ClippedSegment> {
        let (dx, dy) = (q.0 - p.0, q.1 - p.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (pk, qk) in [
            (-dx, p.0 - self.x0),
            (dx, self.x1 - p.0),
            (-dy, p.1 - self.y0),
            (dy, self.y1 - p.1),
        ] {
            if pk == 0.0 {
                if qk < 0.0 {
                    return None;
                }
            } else {
                let t = qk / pk;
                if pk < 0.0 {
                    if t > t1 {
                        return None;
                    }
                    t0 = t0.max(t);
                } else {
                    if t < t0 {
                        return None;
                    }
                    t1 = t1.min(t);
                }
            }
        }
        // A segment that only touches the rectangle, or whose window rounding closed (an
        // end at ±1e300: its t for both edges rounds to the same value), shows nothing.
        if t0 >= t1 && (dx != 0.0 || dy != 0.0) {
            return None;
        }
        // From the nearer end (at t = 1 from q itself: p + 1 · (q − p) cancels to nothing when
        // p is huge), then held inside against rounding.
        let at = |t: f64| {
            let v = if t <= 0.5 {
                (p.0 + t * dx, p.1 + t * dy)
            } else {
                (q.0 - (1.0 - t) * dx, q.1 - (1.0 - t) * dy)
            };
            (v.0.clamp(self.x0, self.x1), v.1.clamp(self.y0, self.y1))
        };
        let a = if t0 > 0.0 { at(t0) } else { p };
        let b = if t1 < 1.0 { at(t1) } else { q };
        Some((a, b, t0 > 0.0, t1 < 1.0))
    }
}

/// The visible polylines of one run.
pub(super) fn clip_run(run: &[(f64, f64)], rect: &ClipRect) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let mut flush = |current: &mut Vec<(f64, f64)>| {
        if current.len() >= 2 {
            out.push(std::mem::take(current));
        } else {
            current.clear();
        }
    };
    for w in run.windows(2) {
        match rect.segment(w[0], w[1]) {
            None => flush(&mut current),
            Some((a, b, start_cut, end_cut)) => {
                if start_cut || current.is_empty() {
                    flush(&mut current);
                    current.push(a);
                }
                current.push(b);
                if end_cut {
                    flush(&mut current);
                }
            }
        }
    }
    flush(&mut current);
    out
}

/// Sutherland–Hodgman: the part of the polygon `poly` (closed implicitly) inside `rect`;
/// empty when nothing of it is inside. Exact for convex polygons (markers, capsules).
pub(super) fn clip_polygon(poly: &[(f64, f64)], rect: &ClipRect) -> Vec<(f64, f64)> {
    /// The signed distance of a point inside one edge (>= 0: inside).
    type Inside = fn((f64, f64), &ClipRect) -> f64;
    let edges: [Inside; 4] = [
        |p, r| p.0 - r.x0,
        |p, r| r.x1 - p.0,
        |p, r| p.1 - r.y0,
        |p, r| r.y1 - p.1,
    ];
    let mut out = poly.to_vec();
    for inside in edges {
        if out.is_empty() {
            break;
        }
        let input = std::mem::take(&mut out);
        for (i, &q) in input.iter().enumerate() {
            let p = input[(i + input.len() - 1) % input.len()];
            let (dp, dq) = (inside(p, rect), inside(q, rect));
            if (dp >= 0.0) != (dq >= 0.0) {
                let t = dp / (dp - dq);
                out.push((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)));
            }
            if dq >= 0.0 {
                out.push(q);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clip_splits_excursions() {
        let rect = ClipRect {
            x0: 0.0,
            x1: 10.0,
            y0: 0.0,
            y1: 1.0,
        };
        let run = [(1.0, 0.5), (2.0, 0.5), (3.0, 5.0), (4.0, 0.5), (5.0, 0.5)];
        let out = clip_run(&run, &rect);
        assert_eq!(out.len(), 2, "{out:?}");
        assert_eq!(out[0][0], (1.0, 0.5));
        assert_eq!(*out[1].last().unwrap(), (5.0, 0.5));
        assert!(clip_run(&[(20.0, 0.5), (30.0, 0.5)], &rect).is_empty());
        // An end at -1e300: the visible part is where the segment crosses the rectangle, not
        // a line to a point rounding made up (its t for both edges rounds to 1: nothing).
        for run in [
            [(0.59, -1e300), (0.62, 1.46)],
            [(0.62, 1.46), (0.59, -1e300)],
            [(0.59, 1e300), (0.62, -3.0)],
        ] {
            for path in clip_run(&run, &rect) {
                assert!(path.iter().all(|&p| rect.contains(p)), "{run:?}: {path:?}");
            }
        }
        let cut = clip_run(&[(1.0, 0.5), (2.0, -1e300)], &rect);
        assert_eq!(cut.len(), 1);
        assert!(
            (cut[0][1].1 - 0.0).abs() < 1e-12 && (cut[0][1].0 - 1.0).abs() < 1e-12,
            "{cut:?}"
        );
    }

    #[test]
    fn polygons_are_cut_to_the_rectangle() {
        let rect = ClipRect::from_bounds(0.0, 10.0, 0.0, 10.0);
        // A square straddling the right edge keeps its inside half: 4 corners, area 50.
        let out = clip_polygon(&[(5.0, 0.0), (15.0, 0.0), (15.0, 10.0), (5.0, 10.0)], &rect);
        let area = 0.5
            * out
                .iter()
                .zip(out.iter().cycle().skip(1))
                .map(|(a, b)| a.0 * b.1 - b.0 * a.1)
                .sum::<f64>()
                .abs();
        assert!((area - 50.0).abs() < 1e-9, "{out:?}");
        assert!(out.iter().all(|&p| rect.contains(p)), "{out:?}");
        // Inside: unchanged; outside: nothing.
        let inside = [(1.0, 1.0), (2.0, 1.0), (2.0, 2.0)];
        assert_eq!(clip_polygon(&inside, &rect), inside.to_vec());
        assert!(clip_polygon(&[(20.0, 20.0), (30.0, 20.0), (30.0, 30.0)], &rect).is_empty());
    }
}
