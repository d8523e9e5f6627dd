//! The drawing surface: a plotters backend wrapped so that every curve stays inside its panel.
//!
//! Plotters draws whatever coordinates it is given, wherever they fall: its drawing areas do
//! not clip. Clipping the data to the axes first (`prepare`) is not enough, because what is
//! drawn from a point reaches beyond it: the stroke's width, a dash, a marker's radius, and,
//! in the PNG, the slivers that plotters' thick-line polygons throw out at sharp turns (see
//! `raster`). So the figure is drawn on a [`Canvas`] around the real backend; while a
//! panel's curves are drawn, the shared [`Clip`] holds that panel's plotting area, and every
//! primitive is cut to it:
//!
//! * PNG ([`Surface::Raster`]): strokes are painted pixel by pixel inside the area (round
//!   joins, no slivers); text is drawn with the glyph placement fixed;
//! * SVG ([`Surface::Vector`]): polylines, polygons and markers are cut to the area, and the
//!   panel's curves sit in a group with a clip path of the area (`svgclip`), so the viewer
//!   trims the strokes' width at its edge as the PNG does.

use std::cell::Cell;
use std::rc::Rc;

use ab_glyph::FontRef;
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
    FontStyle, text_anchor::HPos, text_anchor::VPos,
};

use super::FONT;
use super::clip::{ClipRect, clip_polygon, clip_run};
use super::raster::{self, PixelRect};
use super::svgclip;

/// How the backend under the canvas draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Surface {
    /// Pixels (the PNG): strokes and text rasterised here.
    Raster,
    /// Vectors (the SVG): strokes drawn by the viewer, their geometry cut here.
    Vector,
}

/// The clip rectangle in force, shared between the drawing code (which sets it around a
/// panel's curves) and the [`Canvas`] (which cuts to it). `None`: draw unclipped.
#[derive(Clone, Debug, Default)]
pub(super) struct Clip(Rc<Cell<Option<PixelRect>>>);

impl Clip {
    /// Clip to `rect` until the returned guard is dropped.
    pub(super) fn scope(&self, rect: PixelRect) -> ClipScope<'_> {
        self.0.set(Some(rect));
        ClipScope(self)
    }

    fn get(&self) -> Option<PixelRect> {
        self.0.get()
    }
}

/// While alive, the [`Clip`] it came from is set; dropping it clears the clip.
pub(super) struct ClipScope<'a>(&'a Clip);

impl Drop for ClipScope<'_> {
    fn drop(&mut self) {
        self.0.0.set(None);
    }
}

/// A backend that cuts everything it draws to the [`Clip`] in force (see the module docs).
pub(super) struct Canvas<DB> {
    inner: DB,
    clip: Clip,
    surface: Surface,
    /// DejaVu Sans regular and bold for the raster's text (`None`: plotters' own drawing).
    fonts: Option<(FontRef<'static>, FontRef<'static>)>,
    /// The vector surface's clip group now open in the output (`svgclip`).
    open: Option<PixelRect>,
}

impl<DB: DrawingBackend> Canvas<DB> {
    /// Wrap `inner`, which draws on `surface`, cutting to `clip`.
    pub(super) fn new(inner: DB, clip: Clip, surface: Surface) -> Self {
        let fonts = match surface {
            Surface::Vector => None,
            Surface::Raster => FontRef::try_from_slice(dejavu::sans::regular())
                .ok()
                .zip(FontRef::try_from_slice(dejavu::sans::bold()).ok()),
        };
        Self {
            inner,
            clip,
            surface,
            fonts,
            open: None,
        }
    }

    /// On the vector surface, open or close the output's clip group to follow the clip.
    fn sync(&mut self) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let want = self.clip.get();
        if self.surface == Surface::Vector && want != self.open {
            if self.open.is_some() {
                svgclip::end(&mut self.inner)?;
            }
            if let Some(area) = want {
                svgclip::begin(&mut self.inner, area)?;
            }
            self.open = want;
        }
        Ok(())
    }

    /// The clip in force as a rectangle of real coordinates (`None`: no clip).
    fn clip_rect(&self) -> Option<ClipRect> {
        self.clip.get().map(|r| {
            ClipRect::from_bounds(
                f64::from(r.x0),
                f64::from(r.x1),
                f64::from(r.y0),
                f64::from(r.y1),
            )
        })
    }

    /// Where raster strokes may paint: the clip, else the whole image.
    fn raster_bounds(&self) -> PixelRect {
        let (w, h) = self.inner.get_size();
        let image = PixelRect {
            x0: 0,
            y0: 0,
            x1: i32::try_from(w).unwrap_or(i32::MAX) - 1,
            y1: i32::try_from(h).unwrap_or(i32::MAX) - 1,
        };
        match self.clip.get() {
            None => image,
            Some(c) => PixelRect {
                x0: c.x0.max(image.x0),
                y0: c.y0.max(image.y0),
                x1: c.x1.min(image.x1),
                y1: c.y1.min(image.y1),
            },
        }
    }

    /// Draw the stroke of a polyline given in real coordinates, already cut.
    fn stroke<S: BackendStyle>(
        &mut self,
        points: &[(f64, f64)],
        style: &S,
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let width = style.stroke_width();
        match self.surface {
            Surface::Raster => {
                let color = style.color();
                let bounds = self.raster_bounds();
                let inner = &mut self.inner;
                raster::stroke(points, width, bounds, |y, x0, x1| {
                    (x0..=x1).try_for_each(|x| inner.draw_pixel((x, y), color))
                })
            }
            Surface::Vector => self
                .inner
                .draw_path(points.iter().map(|&p| round(p)), style),
        }
    }
}

fn round((x, y): (f64, f64)) -> BackendCoord {
    // Cut coordinates are within the image (or come from i32 ones): the casts are exact.
    (x.round() as i32, y.round() as i32)
}

fn real((x, y): BackendCoord) -> (f64, f64) {
    (f64::from(x), f64::from(y))
}

impl<DB: DrawingBackend> DrawingBackend for Canvas<DB> {
    type ErrorType = DB::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.sync()?;
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.sync()?;
        match self.clip.get() {
            Some(c) if !c.contains(point) => Ok(()),
            _ => self.inner.draw_pixel(point, color),
        }
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.draw_path([from, to], style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.sync()?;
        let Some(c) = self.clip.get() else {
            return self.inner.draw_rect(upper_left, bottom_right, style, fill);
        };
        let (a, b) = (upper_left, bottom_right);
        let corners = [a, (b.0, a.1), b, (a.0, b.1)];
        if fill {
            self.fill_polygon(corners, style)
        } else if corners.iter().all(|&p| c.contains(p)) {
            self.inner.draw_rect(upper_left, bottom_right, style, fill)
        } else {
            self.draw_path(corners.into_iter().chain([a]), style)
        }
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.sync()?;
        if style.color().alpha == 0.0 {
            return Ok(());
        }
        let points: Vec<(f64, f64)> = path.into_iter().map(real).collect();
        match self.clip_rect() {
            None => self.stroke(&points, style),
            Some(rect) => {
                if points.len() == 1 {
                    return if rect.contains(points[0]) {
                        self.stroke(&points, style)
                    } else {
                        Ok(())
                    };
                }
                for piece in clip_run(&points, &rect) {
                    self.stroke(&piece, style)?;
                }
                Ok(())
            }
        }
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.sync()?;
        let r = i32::try_from(radius).unwrap_or(i32::MAX / 4);
        let Some(c) = self.clip.get() else {
            return self.inner.draw_circle(center, radius, style, fill);
        };
        let (x, y) = center;
        if c.contains((x - r, y - r)) && c.contains((x + r, y + r)) {
            return self.inner.draw_circle(center, radius, style, fill);
        }
        // Partly outside: a 32-gon, cut like any polygon or path.
        let ring: Vec<BackendCoord> = (0..32)
            .map(|k| {
                let a = f64::from(k) * std::f64::consts::TAU / 32.0;
                let rr = f64::from(radius);
                round((f64::from(x) + rr * a.cos(), f64::from(y) + rr * a.sin()))
            })
            .collect();
        if fill {
            self.fill_polygon(ring, style)
        } else {
            let first = ring[0];
            self.draw_path(ring.into_iter().chain([first]), style)
        }
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.sync()?;
        match self.clip_rect() {
            None => self.inner.fill_polygon(vert, style),
            Some(rect) => {
                let poly: Vec<(f64, f64)> = vert.into_iter().map(real).collect();
                let cut = clip_polygon(&poly, &rect);
                if cut.len() < 3 {
                    return Ok(());
                }
                self.inner.fill_polygon(cut.into_iter().map(round), style)
            }
        }
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.sync()?;
        let Some((regular, bold)) = self
            .fonts
            .as_ref()
            .filter(|_| style.family().as_str() == FONT)
        else {
            return self.inner.draw_text(text, style, pos);
        };
        let font = if matches!(style.style(), FontStyle::Bold) {
            bold.clone()
        } else {
            regular.clone()
        };
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        // Anchoring as plotters' default `draw_text` does, from its own layout box.
        let ((min_x, min_y), (max_x, max_y)) = style
            .layout_box(text)
            .map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        let (width, height) = (max_x - min_x, max_y - min_y);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        let transform = style.transform();
        let (w, h) = self.inner.get_size();
        let inner = &mut self.inner;
        raster::glyphs(&font, style.size(), text, |x, y, coverage| {
            let (x, y) = transform.transform(x + dx - min_x, y + dy - min_y);
            let (x, y) = (pos.0 + x, pos.1 + y);
            if x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h {
                let c = BackendColor {
                    alpha: color.alpha * f64::from(coverage),
                    rgb: color.rgb,
                };
                inner.draw_pixel((x, y), c)
            } else {
                Ok(())
            }
        })
    }

    fn estimate_text_size<TStyle: BackendTextStyle>(
        &self,
        text: &str,
        style: &TStyle,
    ) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.inner.estimate_text_size(text, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.sync()?;
        self.inner.blit_bitmap(pos, size, src)
    }
}

#[cfg(test)]
mod tests {
    use crate::plot::model::{Dash, Figure, Legend, PALETTE, Panel, Series};
    use crate::plot::output::{write_png, write_svg};
    use crate::plot::prepare::prepare;
    use crate::plot::testutil::temp_dir;

    /// The palette colours of the three series that try to leave the left panel.
    const COLOURS: [usize; 3] = [5, 2, 3]; // vermillion, sky blue, bluish green

    /// Two panels side by side. The left one has fixed axes (x 0..10, y -1..1) and three
    /// series that leave it every way they can: a wide solid line of noise (sharp turns at
    /// every point, beyond the axes) with outliers (1e6, -1e300), NaN and infinite gaps, and
    /// x beyond both ends; a dashed line of steep spikes to 50; markers on and beyond the
    /// border. The right one, its neighbour, is drawn in black and grey only.
    fn outliers() -> Figure {
        let n = 401;
        let x: Vec<f64> = (0..n).map(|i| -1.0 + 12.0 * f64::from(i) / 400.0).collect();
        let noise: Vec<f64> = x
            .iter()
            .enumerate()
            .map(|(i, &t)| match i % 40 {
                7 => 1e6,
                13 => -1e300,
                21 => f64::NAN,
                29 => f64::INFINITY,
                _ => 0.9 * (3.0 * t).sin() + if i % 2 == 0 { 0.6 } else { -0.6 },
            })
            .collect();
        let spikes: Vec<f64> = (0..n)
            .map(|i| {
                if i % 10 == 5 {
                    50.0
                } else {
                    0.95 - 0.001 * f64::from(i)
                }
            })
            .collect();
        let border = Series::new(
            "markers on the border",
            vec![0.0, 10.0, 5.0, 10.2, 5.0, -0.3, 2.0],
            vec![-1.0, 1.0, 1.03, 0.0, 0.5, 0.2, -1.2],
        );
        let zigzag: Vec<f64> = (0..n).map(|i| f64::from(i % 2) * 1e3).collect();
        Figure::new("clipping", "Clipping")
            .columns(2)
            .panel(
                Panel::new("Outliers", "x [-]", "y [-]")
                    .x_range(0.0, 10.0)
                    .y_range(-1.0, 1.0)
                    .legend(Legend::LowerLeft)
                    .series(
                        Series::new("noise", x.clone(), noise)
                            .color(COLOURS[0])
                            .width(4),
                    )
                    .series(
                        Series::new("spikes", x.clone(), spikes)
                            .color(COLOURS[1])
                            .dash(Dash::Dashed),
                    )
                    .series(border.color(COLOURS[2]).markers()),
            )
            .panel(
                Panel::new("Neighbour", "x [-]", "y [-]")
                    .series(Series::new("zigzag", x.clone(), zigzag).color(0))
                    .series(Series::new("grey", x, vec![500.0; n as usize]).color(7)),
            )
    }

    /// The RGB pixels of a PNG: width, height, rows of `3 * width` bytes.
    fn decode(path: &std::path::Path) -> (usize, usize, Vec<u8>) {
        let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb);
        assert_eq!(info.bit_depth, png::BitDepth::Eight);
        buf.truncate(info.buffer_size());
        (info.width as usize, info.height as usize, buf)
    }

    #[test]
    fn no_pixel_of_a_curve_lies_outside_its_panel() {
        let fig = outliers();
        let path = temp_dir("clip-png").join("clipping.png");
        let areas = write_png(&fig, &prepare(&fig).unwrap(), &path).unwrap();
        let a = areas[0];
        let (w, h, rgb) = decode(&path);
        let px = |x: i32, y: i32| {
            let k = 3 * (usize::try_from(y).unwrap() * w + usize::try_from(x).unwrap());
            (rgb[k], rgb[k + 1], rgb[k + 2])
        };
        // The area is the inside of the axes: the axis lines run just outside it.
        assert_eq!(px(a.x0 - 1, (a.y0 + a.y1) / 2), (0, 0, 0), "{a:?}");
        assert_eq!(px((a.x0 + a.x1) / 2, a.y1 + 1), (0, 0, 0), "{a:?}");
        assert!(a.x1 - a.x0 > 600 && a.y1 - a.y0 > 400, "{a:?}");
        // Everything else in the figure is black, white or grey (text, axes, grid, the
        // neighbour's curves), so a coloured pixel outside the area is a curve that leaked,
        // at full strength or blended.
        let mut leaks = Vec::new();
        let mut inside = [0usize; 3];
        for y in 0..i32::try_from(h).unwrap() {
            for x in 0..i32::try_from(w).unwrap() {
                let c = px(x, y);
                if c.0 == c.1 && c.1 == c.2 {
                    continue;
                }
                if !a.contains((x, y)) {
                    leaks.push((x, y, c));
                }
                for (k, &colour) in COLOURS.iter().enumerate() {
                    if c == PALETTE[colour] {
                        inside[k] += 1;
                    }
                }
            }
        }
        assert!(
            leaks.is_empty(),
            "{} coloured pixels outside the panel's area {a:?}, e.g. {:?}",
            leaks.len(),
            &leaks[..leaks.len().min(5)]
        );
        // The series were drawn (not clipped away whole).
        assert!(inside.iter().all(|&n| n > 100), "{inside:?}");
    }

    /// `(name, attributes)` of each tag of an SVG text, closing tags as `/name`.
    fn svg_elements(svg: &str) -> Vec<(String, Vec<(String, String)>)> {
        svg.split('<')
            .skip(1)
            .map(|t| {
                let t = &t[..t.find('>').unwrap_or(t.len())];
                let name = t.split_whitespace().next().unwrap_or("").to_string();
                let mut attrs = Vec::new();
                let mut rest = &t[name.len()..];
                while let Some(eq) = rest.find("=\"") {
                    let key = rest[..eq].trim().to_string();
                    let after = &rest[eq + 2..];
                    let end = after.find('"').unwrap();
                    attrs.push((key, after[..end].to_string()));
                    rest = &after[end + 1..];
                }
                (name, attrs)
            })
            .collect()
    }

    #[test]
    fn every_svg_point_of_a_curve_lies_inside_its_panel_under_its_clip_path() {
        let fig = outliers();
        let path = temp_dir("clip-svg").join("clipping.svg");
        let areas = write_svg(&fig, &prepare(&fig).unwrap(), &path).unwrap();
        let a = areas[0];
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(
            !svg.contains("vbs-clip-marker"),
            "a clip marker is left in the SVG"
        );
        let hex = |k: usize| {
            let (r, g, b) = PALETTE[k];
            format!("#{r:02X}{g:02X}{b:02X}")
        };
        let inside = |x: f64, y: f64, margin: f64| {
            x >= f64::from(a.x0) + margin
                && x <= f64::from(a.x1) - margin
                && y >= f64::from(a.y0) + margin
                && y <= f64::from(a.y1) - margin
        };
        let num = |s: &str| s.parse::<f64>().unwrap();
        // The clip path's rectangle covers the area's pixels (each pixel x spans x ± 0.5).
        let expected_clip = [
            f64::from(a.x0) - 0.5,
            f64::from(a.y0) - 0.5,
            f64::from(a.x1 - a.x0 + 1),
            f64::from(a.y1 - a.y0 + 1),
        ];
        let mut clips: Vec<(String, [f64; 4])> = Vec::new();
        let mut in_clip_path: Option<String> = None;
        let mut group: Vec<Option<String>> = Vec::new();
        let mut seen = [0usize; 3];
        for (name, attrs) in svg_elements(&svg) {
            let get = |k: &str| attrs.iter().find(|(n, _)| n == k).map(|(_, v)| v.as_str());
            match name.as_str() {
                "clipPath" => in_clip_path = get("id").map(String::from),
                "/clipPath" => in_clip_path = None,
                "rect" if in_clip_path.is_some() => {
                    let r = ["x", "y", "width", "height"].map(|k| num(get(k).unwrap()));
                    clips.push((in_clip_path.clone().unwrap(), r));
                }
                "g" => group.push(get("clip-path").map(String::from)),
                "/g" => {
                    group.pop();
                }
                _ => {}
            }
            let Some(k) = COLOURS
                .iter()
                .position(|&c| attrs.iter().any(|(_, v)| *v == hex(c)))
            else {
                continue;
            };
            seen[k] += 1;
            // In the legend (drawn after the curves, outside any group) or clipped to the area.
            let clip = group.iter().flatten().next_back();
            if let Some(clip) = clip {
                let id = clip.trim_start_matches("url(#").trim_end_matches(')');
                let rect = clips.iter().find(|(i, _)| i == id).map(|(_, r)| *r);
                assert_eq!(rect, Some(expected_clip), "<{name}> under {clip}");
            }
            match name.as_str() {
                "polyline" | "polygon" => {
                    for p in get("points").unwrap().split_whitespace() {
                        let (x, y) = p.split_once(',').unwrap();
                        assert!(
                            inside(num(x), num(y), 0.0),
                            "{name} point {p} outside {a:?}"
                        );
                    }
                    if clip.is_none() {
                        // Only legend swatches are unclipped: short and inside the area.
                        let half = get("stroke-width").map_or(0.0, |w| num(w) / 2.0);
                        for p in get("points").unwrap().split_whitespace() {
                            let (x, y) = p.split_once(',').unwrap();
                            assert!(inside(num(x), num(y), half), "unclipped {name} at {p}");
                        }
                    }
                }
                "circle" => {
                    let [x, y, r] = ["cx", "cy", "r"].map(|k| num(get(k).unwrap()));
                    assert!(inside(x, y, r), "circle at ({x}, {y}) r {r} outside {a:?}");
                }
                other => panic!("a curve drawn as <{other}>: {attrs:?}"),
            }
        }
        assert!(seen.iter().all(|&n| n > 0), "{seen:?}");
        assert_eq!(clips.len(), 2, "one clip path per panel: {clips:?}");
    }
}
