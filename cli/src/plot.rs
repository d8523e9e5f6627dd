//! Figure rendering: line plots written as PNG, SVG and CSV.
//!
//! A [`Figure`] is a grid of [`Panel`]s, each holding [`Series`] (one curve
//! each). [`render`] writes `NAME.png`, `NAME.svg` and `NAME.csv` into a
//! directory; [`render_to`] writes a single PNG or SVG file; [`csv`] returns
//! the CSV text (the data behind the figure).
//!
//! Text is drawn with the DejaVu Sans font embedded in the binary (registered
//! with plotters' `ab_glyph` support under the family name `"sans-serif"`),
//! so rendering never depends on system fonts.
//!
//! Drawing rules:
//! * every panel cell is [`CELL_WIDTH`] × [`CELL_HEIGHT`] pixels, the figure
//!   title is drawn on top of the grid;
//! * non-finite points (and non-positive ones on a log axis) are gaps: the
//!   line is split there;
//! * lines are clipped to the axes, so explicit ranges never let curves spill
//!   over the labels; a reversed explicit range (`lo > hi`) flips the axis;
//! * automatic ranges come from the finite data of all series of the panel
//!   (restricted to the other axis' explicit range, if any), padded by 3 %.

// This is a small library inside the `vbs` binary: not every builder helper
// is used by the figures at any given time.
#![allow(dead_code)]

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use std::ops::Range;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// Width in pixels of one panel cell.
pub const CELL_WIDTH: u32 = 900;
/// Height in pixels of one panel cell.
pub const CELL_HEIGHT: u32 = 650;

/// The font family name under which the embedded DejaVu Sans is registered.
const FONT: &str = "sans-serif";

/// The line colours, indexed by [`LineStyle::color`] (modulo 8): the
/// Okabe–Ito colour-blind-safe set, with grey instead of yellow (which is
/// unreadable on white).
pub const PALETTE: [(u8, u8, u8); 8] = [
    (0, 0, 0),       // black
    (230, 159, 0),   // orange
    (86, 180, 233),  // sky blue
    (0, 158, 115),   // bluish green
    (0, 114, 178),   // blue
    (213, 94, 0),    // vermillion
    (204, 121, 167), // reddish purple
    (128, 128, 128), // grey
];

/// Height in pixels of the band holding the figure title.
const TITLE_BAND: u32 = 50;

/// Colour of the major grid lines.
const GRID_MAJOR: RGBColor = RGBColor(214, 214, 214);
/// Colour of the minor grid lines (log axes).
const GRID_MINOR: RGBColor = RGBColor(238, 238, 238);

/// Errors of figure rendering.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// A file or directory could not be created or written.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file or directory concerned.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The plotting library failed while drawing.
    #[error("drawing {} failed: {message}", path.display())]
    Draw {
        /// The file being drawn.
        path: PathBuf,
        /// The drawing library's error, as text.
        message: String,
    },
    /// The embedded font could not be loaded.
    #[error("the embedded DejaVu Sans font could not be registered")]
    Font,
    /// The figure has no panels.
    #[error("figure {figure:?} has no panels")]
    NoPanels {
        /// The figure name.
        figure: String,
    },
    /// A series has x and y vectors of different lengths.
    #[error(
        "figure {figure:?}, panel {panel} ({panel_title:?}): series {index} ({series:?}) has {x_len} x values but {y_len} y values"
    )]
    LengthMismatch {
        /// The figure name.
        figure: String,
        /// Panel number, from 1.
        panel: usize,
        /// The panel title.
        panel_title: String,
        /// Series number within the panel, from 1.
        index: usize,
        /// The series label.
        series: String,
        /// Length of `x`.
        x_len: usize,
        /// Length of `y`.
        y_len: usize,
    },
    /// Some other property of the figure is invalid (name, columns, ranges).
    #[error("invalid figure {figure:?}: {reason}")]
    Invalid {
        /// The figure name.
        figure: String,
        /// What is wrong.
        reason: String,
    },
    /// `render_to` was given a path whose extension is not `.png` or `.svg`.
    #[error("cannot write plot {}: unsupported extension {extension:?} (use \".png\" or \".svg\")", path.display())]
    Extension {
        /// The requested output path.
        path: PathBuf,
        /// Its extension with the dot (e.g. `".jpg"`), or `""` if it has none.
        extension: String,
    },
}

/// How a curve is dashed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Dash {
    /// A continuous line.
    #[default]
    Solid,
    /// Long dashes.
    Dashed,
    /// Short dots.
    Dotted,
}

/// How a curve is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineStyle {
    /// Index into [`PALETTE`]; wraps around.
    pub color: usize,
    /// Dash pattern.
    pub dash: Dash,
    /// Line width in pixels (default 2; 0 is drawn as 1).
    pub width: u32,
    /// Draw a small filled circle at each point.
    pub markers: bool,
}

impl Default for LineStyle {
    fn default() -> Self {
        Self {
            color: 0,
            dash: Dash::Solid,
            width: 2,
            markers: false,
        }
    }
}

impl LineStyle {
    /// A solid 2 px line of palette colour `color`.
    pub fn new(color: usize) -> Self {
        Self {
            color,
            ..Self::default()
        }
    }
}

/// One curve.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend label (series with an empty label get no legend entry).
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates (same length as `x`).
    pub y: Vec<f64>,
    /// Drawing style.
    pub style: LineStyle,
}

impl Series {
    /// A curve with the default style (solid, 2 px, palette colour 0).
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Self {
            label: label.into(),
            x,
            y,
            style: LineStyle::default(),
        }
    }

    /// A curve from `(x, y)` pairs.
    pub fn from_points(
        label: impl Into<String>,
        points: impl IntoIterator<Item = (f64, f64)>,
    ) -> Self {
        let (x, y): (Vec<f64>, Vec<f64>) = points.into_iter().unzip();
        Self::new(label, x, y)
    }

    /// Set the palette colour index.
    pub fn color(mut self, color: usize) -> Self {
        self.style.color = color;
        self
    }

    /// Set the dash pattern.
    pub fn dash(mut self, dash: Dash) -> Self {
        self.style.dash = dash;
        self
    }

    /// Set the line width in pixels.
    pub fn width(mut self, width: u32) -> Self {
        self.style.width = width;
        self
    }

    /// Draw a marker (small filled circle) at each point.
    pub fn markers(mut self) -> Self {
        self.style.markers = true;
        self
    }

    /// Replace the whole style.
    pub fn style(mut self, style: LineStyle) -> Self {
        self.style = style;
        self
    }
}

/// Where the legend box goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Legend {
    /// Top right corner of the axes.
    #[default]
    UpperRight,
    /// Top left corner of the axes.
    UpperLeft,
    /// Bottom right corner of the axes.
    LowerRight,
    /// Bottom left corner of the axes.
    LowerLeft,
    /// No legend.
    None,
}

/// One set of axes.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// Panel title (may be empty).
    pub title: String,
    /// X axis label, with units, e.g. `"Depth limit Zmax [m]"`.
    pub x_label: String,
    /// Y axis label, with units.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Logarithmic x axis (non-positive x values are ignored).
    pub x_log: bool,
    /// Logarithmic y axis (non-positive y values are ignored).
    pub y_log: bool,
    /// Explicit x range `(left, right)`; `left > right` flips the axis.
    pub x_range: Option<(f64, f64)>,
    /// Explicit y range `(bottom, top)`; `bottom > top` flips the axis.
    pub y_range: Option<(f64, f64)>,
    /// Legend position.
    pub legend: Legend,
}

impl Panel {
    /// An empty panel with linear automatic axes and the legend upper right.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            x_log: false,
            y_log: false,
            x_range: None,
            y_range: None,
            legend: Legend::UpperRight,
        }
    }

    /// Add a curve.
    pub fn series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    /// Add several curves.
    pub fn with_series(mut self, series: impl IntoIterator<Item = Series>) -> Self {
        self.series.extend(series);
        self
    }

    /// Make the x axis logarithmic.
    pub fn log_x(mut self) -> Self {
        self.x_log = true;
        self
    }

    /// Make the y axis logarithmic.
    pub fn log_y(mut self) -> Self {
        self.y_log = true;
        self
    }

    /// Fix the x range (`lo > hi` flips the axis).
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Fix the y range (`lo > hi` flips the axis).
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// Set the legend position.
    pub fn legend(mut self, legend: Legend) -> Self {
        self.legend = legend;
        self
    }
}

/// A figure: one or more panels laid out in a grid, row by row.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// File stem, e.g. `"fig03_fill_limit"`.
    pub name: String,
    /// Title drawn above the panels (may be empty).
    pub title: String,
    /// The panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row (>= 1; more columns than panels are not drawn empty).
    pub columns: usize,
}

impl Figure {
    /// An empty one-column figure.
    pub fn new(name: impl Into<String>, title: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            title: title.into(),
            panels: Vec::new(),
            columns: 1,
        }
    }

    /// Add a panel.
    pub fn panel(mut self, panel: Panel) -> Self {
        self.panels.push(panel);
        self
    }

    /// Set the number of panels per row.
    pub fn columns(mut self, columns: usize) -> Self {
        self.columns = columns;
        self
    }

    /// The grid actually used: `(rows, columns)`.
    pub fn grid(&self) -> (usize, usize) {
        let n = self.panels.len().max(1);
        let cols = self.columns.clamp(1, n);
        (n.div_ceil(cols), cols)
    }

    /// Pixel size `(width, height)` of the PNG (and of the SVG canvas).
    pub fn size(&self) -> (u32, u32) {
        let (rows, cols) = self.grid();
        let to_u32 = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
        (
            CELL_WIDTH.saturating_mul(to_u32(cols)),
            CELL_HEIGHT.saturating_mul(to_u32(rows)),
        )
    }
}

/// Write `DIR/NAME.png`, `DIR/NAME.svg` and `DIR/NAME.csv` (creating `dir`
/// if needed); return the three paths in that order.
pub fn render(fig: &Figure, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let panels = prepare(fig)?;
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let png = dir.join(format!("{}.png", fig.name));
    let svg = dir.join(format!("{}.svg", fig.name));
    let csv_path = dir.join(format!("{}.csv", fig.name));
    write_png(fig, &panels, &png)?;
    write_svg(fig, &panels, &svg)?;
    write_file(&csv_path, csv(fig).as_bytes())?;
    Ok(vec![png, svg, csv_path])
}

/// Write only the PNG or the SVG, chosen by the extension of `path`
/// (`.png` or `.svg`, case-insensitive); any other extension is refused.
pub fn render_to(fig: &Figure, path: &Path) -> Result<(), PlotError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("png") => {
            let panels = prepare(fig)?;
            write_png(fig, &panels, path)
        }
        Some("svg") => {
            let panels = prepare(fig)?;
            write_svg(fig, &panels, path)
        }
        _ => Err(PlotError::Extension {
            path: path.to_path_buf(),
            extension: path
                .extension()
                .map(|e| format!(".{}", e.to_string_lossy()))
                .unwrap_or_default(),
        }),
    }
}

/// The CSV text of a figure (what [`render`] writes): `# ` comment lines with
/// the figure title and, per panel, `# panel N: TITLE; x = X_LABEL; y = Y_LABEL`,
/// then the header `panel,series,x,y` and one row per point (panel from 1,
/// labels quoted when needed, numbers in round-trip `Display` form,
/// non-finite values as empty fields).
pub fn csv(fig: &Figure) -> String {
    let mut out = String::new();
    let title = if fig.title.is_empty() {
        &fig.name
    } else {
        &fig.title
    };
    // Writing to a String cannot fail; the results are ignored.
    let _ = writeln!(out, "# {}", one_line(title));
    for (i, p) in fig.panels.iter().enumerate() {
        let _ = writeln!(
            out,
            "# panel {}: {}; x = {}; y = {}",
            i + 1,
            one_line(&p.title),
            one_line(&p.x_label),
            one_line(&p.y_label)
        );
    }
    out.push_str("panel,series,x,y\n");
    for (i, p) in fig.panels.iter().enumerate() {
        for s in &p.series {
            let label = csv_field(&s.label);
            for k in 0..s.x.len().max(s.y.len()) {
                let _ = writeln!(
                    out,
                    "{},{},{},{}",
                    i + 1,
                    label,
                    csv_number(s.x.get(k).copied()),
                    csv_number(s.y.get(k).copied())
                );
            }
        }
    }
    out
}

// ---------------------------------------------------------------------------
// CSV helpers

fn one_line(s: &str) -> String {
    s.replace(['\r', '\n'], " ")
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn csv_number(v: Option<f64>) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{v}"),
        _ => String::new(),
    }
}

// ---------------------------------------------------------------------------
// Output files

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    std::fs::write(path, bytes).map_err(|source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    })
}

fn write_png(fig: &Figure, panels: &[PreparedPanel<'_>], path: &Path) -> Result<(), PlotError> {
    ensure_font()?;
    // The bitmap backend only opens the file when presenting, and reports
    // failures in its own error type; create it first for a clear io error.
    std::fs::File::create(path).map_err(|source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let root = BitMapBackend::new(path, fig.size()).into_drawing_area();
    draw_figure(root, fig, panels).map_err(|message| PlotError::Draw {
        path: path.to_path_buf(),
        message,
    })
}

fn write_svg(fig: &Figure, panels: &[PreparedPanel<'_>], path: &Path) -> Result<(), PlotError> {
    ensure_font()?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, fig.size()).into_drawing_area();
        draw_figure(root, fig, panels).map_err(|message| PlotError::Draw {
            path: path.to_path_buf(),
            message,
        })?;
    }
    write_file(path, text.as_bytes())
}

/// Register the embedded DejaVu Sans (regular and bold) once.
fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        let regular =
            plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
        let bold = plotters::style::register_font(FONT, FontStyle::Bold, dejavu::sans::bold());
        regular.is_ok() && bold.is_ok()
    });
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

// ---------------------------------------------------------------------------
// Validation and preparation (everything that does not need a backend)

/// One axis, in axis space (log10 of the value on a log axis).
#[derive(Clone, Debug, PartialEq)]
struct Axis {
    /// Start of the axis (left / bottom).
    start: f64,
    /// End of the axis (right / top); `end < start` for a flipped axis.
    end: f64,
    /// Major ticks (labelled, major grid lines).
    ticks: Vec<f64>,
    /// Tick labels, parallel to `ticks`.
    labels: Vec<String>,
    /// Minor grid lines.
    minor: Vec<f64>,
}

impl Axis {
    fn min(&self) -> f64 {
        self.start.min(self.end)
    }

    fn max(&self) -> f64 {
        self.start.max(self.end)
    }

    /// The label of the tick nearest to `v` (plotters asks for exact ticks).
    fn label_for(&self, v: f64) -> String {
        let mut best: Option<(f64, &String)> = None;
        for (t, l) in self.ticks.iter().zip(&self.labels) {
            let d = (t - v).abs();
            if best.is_none_or(|(bd, _)| d < bd) {
                best = Some((d, l));
            }
        }
        best.map(|(_, l)| l.clone()).unwrap_or_default()
    }
}

/// The axis is its own plotters coordinate: a linear map of axis space with
/// our ticks as bold key points and the minor grid as light key points.
/// (plotters' `WithKeyPoints<RangedCoordf64>` cannot be used: it lacks the
/// `ValueFormatter` that `configure_mesh` requires.)
impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let frac = (value - self.start) / (self.end - self.start);
        let pixels = f64::from(limit.1 - limit.0) * frac;
        // Drawn data is clipped to the axes; the clamp only guards the cast.
        limit.0 + pixels.round().clamp(-1e6, 1e6) as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.start..self.end
    }
}

/// A series ready to draw: clipped polylines and visible points, in axis space.
struct PreparedSeries<'a> {
    series: &'a Series,
    paths: Vec<Vec<(f64, f64)>>,
    points: Vec<(f64, f64)>,
}

struct PreparedPanel<'a> {
    panel: &'a Panel,
    x: Axis,
    y: Axis,
    series: Vec<PreparedSeries<'a>>,
}

fn invalid(fig: &Figure, reason: String) -> PlotError {
    PlotError::Invalid {
        figure: fig.name.clone(),
        reason,
    }
}

fn validate(fig: &Figure) -> Result<(), PlotError> {
    if fig.name.is_empty() || fig.name.contains(['/', '\\']) {
        return Err(invalid(
            fig,
            "the name must be a non-empty file stem without path separators".into(),
        ));
    }
    if fig.panels.is_empty() {
        return Err(PlotError::NoPanels {
            figure: fig.name.clone(),
        });
    }
    if fig.columns == 0 {
        return Err(invalid(fig, "columns must be at least 1".into()));
    }
    for (i, p) in fig.panels.iter().enumerate() {
        for (j, s) in p.series.iter().enumerate() {
            if s.x.len() != s.y.len() {
                return Err(PlotError::LengthMismatch {
                    figure: fig.name.clone(),
                    panel: i + 1,
                    panel_title: p.title.clone(),
                    index: j + 1,
                    series: s.label.clone(),
                    x_len: s.x.len(),
                    y_len: s.y.len(),
                });
            }
        }
        for (axis, range, log) in [("x", p.x_range, p.x_log), ("y", p.y_range, p.y_log)] {
            if let Some((a, b)) = range {
                let what = format!("panel {} ({:?}): {axis} range ({a}, {b})", i + 1, p.title);
                if !a.is_finite() || !b.is_finite() {
                    return Err(invalid(fig, format!("{what} is not finite")));
                }
                if log && (a <= 0.0 || b <= 0.0) {
                    return Err(invalid(
                        fig,
                        format!("{what} is not positive on a log axis"),
                    ));
                }
                if to_axis(a, log) == to_axis(b, log) {
                    return Err(invalid(fig, format!("{what} is empty")));
                }
            }
        }
    }
    Ok(())
}

fn prepare(fig: &Figure) -> Result<Vec<PreparedPanel<'_>>, PlotError> {
    validate(fig)?;
    Ok(fig.panels.iter().map(prepare_panel).collect())
}

fn prepare_panel(panel: &Panel) -> PreparedPanel<'_> {
    let runs: Vec<Vec<Vec<(f64, f64)>>> = panel
        .series
        .iter()
        .map(|s| finite_runs(&s.x, &s.y, panel.x_log, panel.y_log))
        .collect();
    let user =
        |r: Option<(f64, f64)>, log: bool| r.map(|(a, b)| (to_axis(a, log), to_axis(b, log)));
    let ux = user(panel.x_range, panel.x_log);
    let uy = user(panel.y_range, panel.y_log);
    let within =
        |v: f64, r: Option<(f64, f64)>| r.is_none_or(|(a, b)| v >= a.min(b) && v <= a.max(b));
    let all = || runs.iter().flatten().flatten().copied();
    let (x0, x1) = ux
        .unwrap_or_else(|| auto_range(all().filter(|p| within(p.1, uy)).map(|p| p.0), panel.x_log));
    let (y0, y1) = uy
        .unwrap_or_else(|| auto_range(all().filter(|p| within(p.0, ux)).map(|p| p.1), panel.y_log));
    let x = make_axis(x0, x1, panel.x_log);
    let y = make_axis(y0, y1, panel.y_log);
    let rect = ClipRect::new(&x, &y);
    let series = panel
        .series
        .iter()
        .zip(runs)
        .map(|(s, runs)| PreparedSeries {
            series: s,
            points: runs
                .iter()
                .flatten()
                .copied()
                .filter(|&p| rect.contains(p))
                .collect(),
            paths: runs.iter().flat_map(|r| clip_run(r, &rect)).collect(),
        })
        .collect();
    PreparedPanel {
        panel,
        x,
        y,
        series,
    }
}

/// A value in axis space: `log10(v)` on a log axis; NaN when not drawable.
fn to_axis(v: f64, log: bool) -> f64 {
    if !v.is_finite() || (log && v <= 0.0) {
        f64::NAN
    } else if log {
        v.log10()
    } else {
        v
    }
}

/// Split a curve at its undrawable points (non-finite, or non-positive on a
/// log axis) into runs of consecutive drawable points, in axis space.
/// Pairs beyond the shorter of `x` and `y` are ignored.
fn finite_runs(x: &[f64], y: &[f64], x_log: bool, y_log: bool) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut current = Vec::new();
    for (&xv, &yv) in x.iter().zip(y) {
        let p = (to_axis(xv, x_log), to_axis(yv, y_log));
        if p.0.is_finite() && p.1.is_finite() {
            current.push(p);
        } else if !current.is_empty() {
            runs.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        runs.push(current);
    }
    runs
}

/// Automatic range (axis space) of finite values: padded by 3 % per side,
/// widened when degenerate, `(0, 1)` when there is no data.
fn auto_range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (0.0, 1.0); // no data: [0, 1] or [1, 10] on a log axis
    }
    let scale = lo.abs().max(hi.abs());
    if hi - lo <= scale * 1e-12 {
        let v: f64 = 0.5 * (lo + hi);
        let half = if log {
            0.5 // one decade around the value
        } else if v == 0.0 {
            1.0
        } else {
            0.1 * v.abs()
        };
        lo = v - half;
        hi = v + half;
    }
    let pad = 0.03 * (hi - lo);
    (lo - pad, hi + pad)
}

// ---------------------------------------------------------------------------
// Ticks and their labels

fn make_axis(start: f64, end: f64, log: bool) -> Axis {
    let (lo, hi) = (start.min(end), start.max(end));
    let (ticks, labels, minor) = if log {
        log_ticks(lo, hi)
    } else {
        let (ticks, step) = linear_ticks(lo, hi, 6.0);
        let labels = linear_labels(&ticks, step, lo, hi);
        (ticks, labels, Vec::new())
    };
    Axis {
        start,
        end,
        ticks,
        labels,
        minor,
    }
}

/// "Nice" ticks (steps 1, 2, 2.5 or 5 × 10^k) covering `[lo, hi]`, about
/// `target` of them; returns the ticks and the step.
fn linear_ticks(lo: f64, hi: f64, target: f64) -> (Vec<f64>, f64) {
    let span = hi - lo;
    if span.is_nan() || span <= 0.0 || span.is_infinite() {
        return (vec![lo], 1.0);
    }
    let raw = span / target;
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let nice = if norm < 1.5 {
        1.0
    } else if norm < 2.25 {
        2.0
    } else if norm < 3.5 {
        2.5
    } else if norm < 7.5 {
        5.0
    } else {
        10.0
    };
    let step = nice * mag;
    if !(step > 0.0 && step.is_finite()) {
        return (vec![lo], 1.0);
    }
    let first = (lo / step - 1e-9).ceil();
    let last = (hi / step + 1e-9).floor();
    // Round away the binary noise of `i * step` (3 * 0.1 = 0.30000000000000004).
    let scale = 10f64.powi(i32::try_from(decimals(step)).unwrap_or(15));
    let mut ticks = Vec::new();
    let mut i = first;
    while i <= last && ticks.len() < 100 {
        let v = i * step;
        let rounded = (v * scale).round() / scale;
        // `+ 0.0` turns -0 into 0.
        ticks.push(if rounded.is_finite() { rounded } else { v } + 0.0);
        i += 1.0;
    }
    (ticks, step)
}

/// Decimal places needed to write `step` exactly (at most 15).
fn decimals(step: f64) -> usize {
    (0..15)
        .find(|&d| {
            let scaled = step * 10f64.powi(d);
            (scaled - scaled.round()).abs() <= 1e-6 * scaled.abs()
        })
        .map_or(15, |d| d as usize)
}

/// Labels of linear ticks: fixed decimals suited to the step, or compact
/// scientific notation (`2.5e5`, `1e-4`) for very large or small magnitudes.
fn linear_labels(ticks: &[f64], step: f64, lo: f64, hi: f64) -> Vec<String> {
    let mag = lo.abs().max(hi.abs());
    let sci = !(1e-3..1e5).contains(&mag);
    let tol = step.abs() * 1e-6;
    ticks
        .iter()
        .map(|&v| {
            if v.abs() < tol {
                "0".to_string()
            } else if sci {
                compact_sci(v, tol)
            } else {
                format!("{:.*}", decimals(step), v)
            }
        })
        .collect()
}

/// The shortest `{:e}` form of `v` that is within `tol` of it.
fn compact_sci(v: f64, tol: f64) -> String {
    (0..16)
        .map(|p| format!("{v:.p$e}"))
        .find(|s| s.parse::<f64>().is_ok_and(|back| (back - v).abs() <= tol))
        .unwrap_or_else(|| format!("{v:e}"))
}

/// `m × 10^k` written compactly: plain between 0.001 and 10000, else `me k`.
fn decade_label(m: u32, k: i32) -> String {
    if (0..=4).contains(&k) {
        format!("{}", u64::from(m) * 10u64.pow(k.unsigned_abs()))
    } else if (-3..0).contains(&k) {
        format!(
            "{:.*}",
            k.unsigned_abs() as usize,
            f64::from(m) * 10f64.powi(k)
        )
    } else {
        format!("{m}e{k}")
    }
}

/// Ticks of a log axis spanning `[lo, hi]` in log10 space: decades when at
/// least three fit (thinned to at most about 8), else 1-2-5 steps, else linear
/// ticks; minor grid lines at the 2..9 multiples.
fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<String>, Vec<f64>) {
    let inside = |t: f64| t >= lo - 1e-9 && t <= hi + 1e-9;
    if !(lo.is_finite() && hi.is_finite()) || hi - lo > 600.0 {
        return (vec![lo], vec![String::new()], Vec::new());
    }
    // The bounds are finite and at most a few hundred: the casts are exact.
    let k0 = (lo - 1e-9).ceil() as i32;
    let k1 = (hi + 1e-9).floor() as i32;
    let multiples = |ms: &[u32]| -> Vec<(u32, i32, f64)> {
        ((k0 - 1)..=k1)
            .flat_map(|k| {
                ms.iter()
                    .map(move |&m| (m, k, f64::from(m).log10() + f64::from(k)))
            })
            .filter(|&(_, _, t)| inside(t))
            .collect()
    };
    let decades = k1 - k0 + 1;
    if decades >= 3 {
        let stride = (decades + 7) / 8;
        let (mut ticks, mut labels, mut minor) = (Vec::new(), Vec::new(), Vec::new());
        for k in k0..=k1 {
            if k.rem_euclid(stride) == 0 {
                ticks.push(f64::from(k));
                labels.push(decade_label(1, k));
            } else {
                minor.push(f64::from(k));
            }
        }
        if stride == 1 {
            minor = multiples(&[2, 3, 4, 5, 6, 7, 8, 9])
                .into_iter()
                .map(|m| m.2)
                .collect();
        }
        return (ticks, labels, minor);
    }
    let minor: Vec<f64> = multiples(&[1, 2, 3, 4, 5, 6, 7, 8, 9])
        .into_iter()
        .map(|m| m.2)
        .collect();
    let one_two_five = multiples(&[1, 2, 5]);
    if one_two_five.len() >= 3 {
        let labels = one_two_five
            .iter()
            .map(|&(m, k, _)| decade_label(m, k))
            .collect();
        let ticks = one_two_five.iter().map(|m| m.2).collect();
        return (ticks, labels, minor);
    }
    // Less than a factor of ~5: linear ticks in value space.
    let (vlo, vhi) = (10f64.powf(lo), 10f64.powf(hi));
    let (values, step) = linear_ticks(vlo, vhi, 5.0);
    let values: Vec<f64> = values.into_iter().filter(|&v| v > 0.0).collect();
    let labels = linear_labels(&values, step, vlo, vhi);
    (values.iter().map(|v| v.log10()).collect(), labels, minor)
}

// ---------------------------------------------------------------------------
// Clipping

/// A clipped segment: start, end, and whether the start / the end was cut.
type ClippedSegment = ((f64, f64), (f64, f64), bool, bool);

/// The visible rectangle in axis space (slightly enlarged so that points on
/// the boundary are kept).
struct ClipRect {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl ClipRect {
    fn new(x: &Axis, y: &Axis) -> Self {
        let ex = (x.max() - x.min()) * 1e-9;
        let ey = (y.max() - y.min()) * 1e-9;
        Self {
            x0: x.min() - ex,
            x1: x.max() + ex,
            y0: y.min() - ey,
            y1: y.max() + ey,
        }
    }

    fn contains(&self, p: (f64, f64)) -> bool {
        p.0 >= self.x0 && p.0 <= self.x1 && p.1 >= self.y0 && p.1 <= self.y1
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
        let at = |t: f64| (p.0 + t * dx, p.1 + t * dy);
        let a = if t0 > 0.0 { at(t0) } else { p };
        let b = if t1 < 1.0 { at(t1) } else { q };
        Some((a, b, t0 > 0.0, t1 < 1.0))
    }
}

/// The visible polylines of one run.
fn clip_run(run: &[(f64, f64)], rect: &ClipRect) -> Vec<Vec<(f64, f64)>> {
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

// ---------------------------------------------------------------------------
// Drawing (generic over the backend)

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

fn draw_figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
    panels: &[PreparedPanel<'_>],
) -> Result<(), String> {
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
    for (panel, cell) in panels.iter().zip(&cells) {
        draw_panel(cell, panel).map_err(err_text)?;
    }
    root.present().map_err(err_text)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &PreparedPanel<'_>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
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

    let position = match p.panel.legend {
        Legend::UpperRight => SeriesLabelPosition::UpperRight,
        Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
        Legend::LowerRight => SeriesLabelPosition::LowerRight,
        Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
        Legend::None => return Ok(()),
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
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh empty directory under the system temp dir.
    fn temp_dir(tag: &str) -> PathBuf {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir =
            std::env::temp_dir().join(format!("vbs-plot-test-{}-{tag}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// The trimmed contents of the SVG's `<text>` elements.
    fn svg_texts(svg: &str) -> Vec<String> {
        svg.split("<text")
            .skip(1)
            .filter_map(|t| {
                let body = &t[t.find('>')? + 1..];
                Some(body[..body.find("</text>")?].trim().to_string())
            })
            .collect()
    }

    fn two_panel_figure() -> Figure {
        let x: Vec<f64> = (0..50).map(|i| f64::from(i) * 0.1).collect();
        let a: Vec<f64> = x.iter().map(|v| v.sin()).collect();
        let b: Vec<f64> = x.iter().map(|v| 0.5 * v.cos()).collect();
        let mut c = a.clone();
        c[20] = f64::NAN;
        let d: Vec<f64> = x.iter().map(|v| 10f64.powf(*v - 2.0)).collect();
        Figure::new("fig_test", "Test figure, two panels")
            .columns(2)
            .panel(
                Panel::new("Trig", "Time t [s]", "Amplitude A [m]")
                    .series(Series::new("sine", x.clone(), a).color(0))
                    .series(
                        Series::new("cosine, halved", x.clone(), b)
                            .color(1)
                            .dash(Dash::Dashed),
                    )
                    .series(
                        Series::new("with \"gap\"", x.clone(), c)
                            .color(2)
                            .dash(Dash::Dotted),
                    )
                    .series(Series::new("", vec![1.0, 2.0], vec![0.0, 0.5]).markers())
                    .legend(Legend::LowerLeft),
            )
            .panel(
                Panel::new("Growth", "Depth Z [m]", "Volume V [m³]")
                    .log_y()
                    .series(Series::new("exp", x, d).color(4).markers())
                    .legend(Legend::UpperLeft),
            )
    }

    /// Minimal CSV line splitter (quoted fields with doubled quotes).
    fn split_csv(line: &str) -> Vec<String> {
        let mut fields = vec![String::new()];
        let mut quoted = false;
        let mut chars = line.chars().peekable();
        while let Some(c) = chars.next() {
            match (c, quoted) {
                ('"', true) if chars.peek() == Some(&'"') => {
                    chars.next();
                    fields.last_mut().unwrap().push('"');
                }
                ('"', _) => quoted = !quoted,
                (',', false) => fields.push(String::new()),
                (c, _) => fields.last_mut().unwrap().push(c),
            }
        }
        fields
    }

    #[test]
    fn render_writes_png_svg_csv() {
        let fig = two_panel_figure();
        let dir = temp_dir("render");
        let paths = render(&fig, &dir).unwrap();
        assert_eq!(
            paths,
            vec![
                dir.join("fig_test.png"),
                dir.join("fig_test.svg"),
                dir.join("fig_test.csv")
            ]
        );
        for p in &paths {
            assert!(p.is_file(), "{} missing", p.display());
        }

        let png = std::fs::read(&paths[0]).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(&png[12..16], b"IHDR");
        let w = u32::from_be_bytes(png[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(png[20..24].try_into().unwrap());
        assert_eq!((w, h), (1800, 650));

        let svg = std::fs::read_to_string(&paths[1]).unwrap();
        assert!(svg.starts_with("<svg"), "{}", &svg[..40.min(svg.len())]);
        assert!(svg.trim_end().ends_with("</svg>"));
        assert!(svg.contains(r#"width="1800""#) && svg.contains(r#"height="650""#));
        assert_eq!(svg.matches("<text").count(), svg.matches("</text>").count());
        let texts = svg_texts(&svg);
        for text in [
            "Time t [s]",
            "Amplitude A [m]",
            "Depth Z [m]",
            "Volume V [m³]",
            "sine",
            "cosine, halved",
            "with &quot;gap&quot;",
            "exp",
            "Test figure, two panels",
            "Trig",
            "Growth",
        ] {
            assert!(
                texts.iter().any(|t| t == text),
                "SVG lacks text {text:?}: {texts:?}"
            );
        }
        // Log axis: decade labels.
        for decade in ["0.01", "1", "100"] {
            assert!(texts.iter().any(|t| t == decade), "{texts:?}");
        }

        let csv_text = std::fs::read_to_string(&paths[2]).unwrap();
        assert_eq!(csv_text, csv(&fig));
    }

    #[test]
    fn csv_layout_and_round_trip() {
        let fig = two_panel_figure();
        let text = csv(&fig);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "# Test figure, two panels");
        assert_eq!(
            lines[1],
            "# panel 1: Trig; x = Time t [s]; y = Amplitude A [m]"
        );
        assert_eq!(
            lines[2],
            "# panel 2: Growth; x = Depth Z [m]; y = Volume V [m³]"
        );
        assert_eq!(lines[3], "panel,series,x,y");
        let rows: Vec<Vec<String>> = lines[4..].iter().map(|l| split_csv(l)).collect();
        let expected: Vec<(usize, &Series)> = fig
            .panels
            .iter()
            .enumerate()
            .flat_map(|(i, p)| p.series.iter().map(move |s| (i + 1, s)))
            .collect();
        let total: usize = expected.iter().map(|(_, s)| s.x.len()).sum();
        assert_eq!(rows.len(), total);
        let mut it = rows.iter();
        for (panel, s) in expected {
            for (&x, &y) in s.x.iter().zip(&s.y) {
                let row = it.next().unwrap();
                assert_eq!(row.len(), 4, "{row:?}");
                assert_eq!(row[0], panel.to_string());
                assert_eq!(row[1], s.label);
                let parse = |f: &str| {
                    if f.is_empty() {
                        f64::NAN
                    } else {
                        f.parse::<f64>().unwrap()
                    }
                };
                let (px, py) = (parse(&row[2]), parse(&row[3]));
                assert!(px.to_bits() == x.to_bits() || (px.is_nan() && x.is_nan()));
                assert!(py.to_bits() == y.to_bits() || (py.is_nan() && !y.is_finite()));
            }
        }
        // Quoting of labels with commas and quotes.
        assert!(text.contains("\n1,\"cosine, halved\",0,0.5\n"));
        assert!(
            text.contains("\n1,\"with \"\"gap\"\"\",2,,\n")
                || text.contains(",\"with \"\"gap\"\"\",")
        );
        // The NaN is an empty field.
        assert!(
            text.lines()
                .any(|l| l.starts_with("1,\"with \"\"gap\"\"\",2,") && l.ends_with(','))
        );
    }

    #[test]
    fn mismatched_lengths_name_the_series() {
        let fig = Figure::new("bad", "Bad").panel(
            Panel::new("First panel", "x [m]", "y [m]")
                .series(Series::new("ok", vec![1.0, 2.0], vec![1.0, 2.0]))
                .series(Series::new(
                    "broken curve",
                    vec![1.0, 2.0, 3.0],
                    vec![1.0, 2.0],
                )),
        );
        let dir = temp_dir("mismatch");
        let err = render(&fig, &dir).unwrap_err();
        assert!(
            matches!(
                err,
                PlotError::LengthMismatch {
                    panel: 1,
                    index: 2,
                    ..
                }
            ),
            "{err:?}"
        );
        let msg = err.to_string();
        assert!(
            msg.contains("broken curve") && msg.contains("First panel"),
            "{msg}"
        );
        assert!(msg.contains('3') && msg.contains('2'), "{msg}");
        // Nothing written.
        assert!(!dir.join("bad.png").exists());
    }

    #[test]
    fn no_panels_and_bad_columns_are_errors() {
        let dir = temp_dir("empty");
        let err = render(&Figure::new("empty", "Empty"), &dir).unwrap_err();
        assert!(matches!(err, PlotError::NoPanels { .. }), "{err:?}");
        let fig = Figure::new("zero", "")
            .panel(Panel::new("", "", ""))
            .columns(0);
        assert!(matches!(render(&fig, &dir), Err(PlotError::Invalid { .. })));
        let fig = Figure::new("range", "").panel(Panel::new("", "", "").log_x().x_range(0.0, 10.0));
        assert!(matches!(render(&fig, &dir), Err(PlotError::Invalid { .. })));
        let fig = Figure::new("range", "").panel(Panel::new("", "", "").y_range(2.0, 2.0));
        assert!(matches!(render(&fig, &dir), Err(PlotError::Invalid { .. })));
    }

    #[test]
    fn unwritable_directory_names_the_path() {
        let dir = temp_dir("unwritable");
        let blocker = dir.join("a_file");
        std::fs::write(&blocker, b"not a directory").unwrap();
        let target = blocker.join("sub");
        let fig = Figure::new("f", "F").panel(Panel::new("", "x", "y"));
        let err = render(&fig, &target).unwrap_err();
        assert!(matches!(err, PlotError::Io { .. }), "{err:?}");
        assert!(
            err.to_string().contains(&target.display().to_string()),
            "{err}"
        );
        let err = render_to(&fig, &target.join("x.png")).unwrap_err();
        assert!(matches!(err, PlotError::Io { .. }), "{err:?}");
    }

    #[test]
    fn nan_splits_a_line() {
        let runs = finite_runs(
            &[1.0, f64::NAN, 3.0, 4.0],
            &[1.0, 2.0, 3.0, 4.0],
            false,
            false,
        );
        assert_eq!(runs, vec![vec![(1.0, 1.0)], vec![(3.0, 3.0), (4.0, 4.0)]]);
        let runs = finite_runs(
            &[1.0, 2.0, 3.0],
            &[f64::INFINITY, 2.0, f64::NEG_INFINITY],
            false,
            false,
        );
        assert_eq!(runs, vec![vec![(2.0, 2.0)]]);
        assert!(finite_runs(&[], &[], false, false).is_empty());
        // Non-positive values are gaps on a log axis.
        let runs = finite_runs(&[1.0, 2.0, 3.0], &[10.0, 0.0, 100.0], false, true);
        assert_eq!(runs, vec![vec![(1.0, 1.0)], vec![(3.0, 2.0)]]);
    }

    #[test]
    fn log_axis_ignores_non_positive_values() {
        let fig = Figure::new("log", "Log").panel(
            Panel::new("p", "x [-]", "y [-]")
                .log_x()
                .log_y()
                .series(Series::new(
                    "s",
                    vec![-1.0, 0.0, 1.0, 10.0, 1000.0],
                    vec![5.0, 0.0, -3.0, 1e-3, 1e2],
                ))
                .series(Series::new("nothing", vec![0.0], vec![-1.0])),
        );
        let panels = prepare(&fig).unwrap();
        let p = &panels[0];
        // Only (10, 1e-3) and (1000, 1e2) are drawable on both log axes:
        // x spans decades 1..3 and y decades -3..2, padded by 3 %.
        assert!(p.x.min() > 0.9 && p.x.min() < 1.0, "{:?}", p.x);
        assert!(p.x.max() > 3.0 && p.x.max() < 3.1, "{:?}", p.x);
        assert!(p.y.min() > -3.2 && p.y.min() < -3.0, "{:?}", p.y);
        assert!(p.y.ticks.contains(&0.0) && p.y.labels.contains(&"1".to_string()));
        assert!(
            p.y.labels.contains(&"0.001".to_string()),
            "{:?}",
            p.y.labels
        );
        let dir = temp_dir("log");
        render_to(&fig, &dir.join("log.png")).unwrap();
        render_to(&fig, &dir.join("log.SVG")).unwrap();
        assert!(dir.join("log.png").is_file() && dir.join("log.SVG").is_file());
    }

    #[test]
    fn render_to_refuses_other_extensions() {
        let fig = two_panel_figure();
        let dir = temp_dir("ext");
        let err = render_to(&fig, &dir.join("out.jpg")).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("\".jpg\""), "{msg}");
        assert!(msg.contains(".png") && msg.contains(".svg"), "{msg}");
        assert!(!dir.join("out.jpg").exists());
        let err = render_to(&fig, &dir.join("noext")).unwrap_err();
        assert!(matches!(err, PlotError::Extension { .. }));
    }

    #[test]
    fn render_to_svg_has_cell_size_per_grid() {
        let p =
            || Panel::new("", "x", "y").series(Series::new("a", vec![0.0, 1.0], vec![0.0, 1.0]));
        let fig = Figure::new("grid", "")
            .columns(2)
            .panel(p())
            .panel(p())
            .panel(p());
        assert_eq!(fig.grid(), (2, 2));
        assert_eq!(fig.size(), (1800, 1300));
        let single = Figure::new("one", "").columns(3).panel(p());
        assert_eq!(single.size(), (900, 650));
        let dir = temp_dir("grid");
        let path = dir.join("grid.svg");
        render_to(&fig, &path).unwrap();
        let svg = std::fs::read_to_string(&path).unwrap();
        assert!(svg.contains(r#"width="1800""#) && svg.contains(r#"height="1300""#));
    }

    #[test]
    fn auto_ranges() {
        assert_eq!(auto_range(std::iter::empty(), false), (0.0, 1.0));
        let (lo, hi) = auto_range([0.0, 10.0].into_iter(), false);
        assert!((lo + 0.3).abs() < 1e-12 && (hi - 10.3).abs() < 1e-12);
        let (lo, hi) = auto_range([5.0, 5.0, f64::NAN].into_iter(), false);
        assert!(lo < 5.0 && hi > 5.0 && hi - lo > 0.9);
        let (lo, hi) = auto_range([0.0].into_iter(), false);
        assert!(lo < -0.9 && hi > 0.9);
        let (lo, hi) = auto_range([2.0].into_iter(), true);
        assert!(lo < 1.6 && hi > 2.4);
    }

    #[test]
    fn explicit_range_clips_and_can_flip() {
        let fig = Figure::new("clip", "").panel(
            Panel::new("", "x", "y")
                .x_range(0.0, 10.0)
                .y_range(100.0, 0.0)
                .series(Series::new(
                    "s",
                    vec![-5.0, 5.0, 15.0],
                    vec![50.0, 50.0, 200.0],
                )),
        );
        let panels = prepare(&fig).unwrap();
        let p = &panels[0];
        assert_eq!((p.y.start, p.y.end), (100.0, 0.0));
        let paths = &p.series[0].paths;
        assert_eq!(paths.len(), 1);
        let path = &paths[0];
        assert!(
            (path[0].0 - 0.0).abs() < 1e-6 && (path[0].1 - 50.0).abs() < 1e-6,
            "{path:?}"
        );
        for &(x, y) in path {
            assert!(
                (-1e-6..=10.0 + 1e-6).contains(&x) && (-1e-6..=100.0 + 1e-6).contains(&y),
                "{path:?}"
            );
        }
        assert_eq!(p.series[0].points, vec![(5.0, 50.0)]);
        let dir = temp_dir("clip");
        render(&fig, &dir).unwrap();
    }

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
    }

    #[test]
    fn tick_labels_are_compact() {
        let (t, step) = linear_ticks(0.0, 1.0, 4.0);
        assert_eq!(
            linear_labels(&t, step, 0.0, 1.0),
            ["0", "0.25", "0.50", "0.75", "1.00"]
        );
        let (t, step) = linear_ticks(0.0, 0.3, 3.0);
        assert_eq!(
            linear_labels(&t, step, 0.0, 0.3),
            ["0", "0.1", "0.2", "0.3"]
        );
        let (t, step) = linear_ticks(0.0, 5e5, 2.0);
        assert_eq!(linear_labels(&t, step, 0.0, 5e5), ["0", "2.5e5", "5e5"]);
        let (t, step) = linear_ticks(-2e-4, 2e-4, 4.0);
        assert_eq!(
            linear_labels(&t, step, -2e-4, 2e-4),
            ["-2e-4", "-1e-4", "0", "1e-4", "2e-4"]
        );
        let (t, step) = linear_ticks(-3.0, 3.0, 6.0);
        assert_eq!(
            linear_labels(&t, step, -3.0, 3.0),
            ["-3", "-2", "-1", "0", "1", "2", "3"]
        );
        let (t, _) = linear_ticks(0.1, 0.7, 6.0);
        assert!(t.iter().all(|v| format!("{v}").len() < 8), "{t:?}");
        assert_eq!(decade_label(1, -4), "1e-4");
        assert_eq!(decade_label(2, -2), "0.02");
        assert_eq!(decade_label(1, 3), "1000");
        assert_eq!(decade_label(5, 5), "5e5");
        let (ticks, labels, minor) = log_ticks(-4.2, 2.1);
        assert_eq!(labels, ["1e-4", "0.001", "0.01", "0.1", "1", "10", "100"]);
        assert_eq!(ticks.len(), labels.len());
        assert!(minor.len() > 40);
        // Narrow log range: 1-2-5 ticks, then linear.
        let (_, labels, _) = log_ticks(0.0, 2f64.log10() + 1.0);
        assert_eq!(labels, ["1", "2", "5", "10", "20"]);
        let (_, labels, _) = log_ticks(2f64.log10(), 3f64.log10());
        assert!(labels.len() >= 3, "{labels:?}");
        // Many decades are thinned.
        let (_, labels, _) = log_ticks(-30.0, 30.0);
        assert!(
            labels.len() <= 9 && labels.contains(&"1".to_string()),
            "{labels:?}"
        );
    }

    #[test]
    fn extreme_values_do_not_panic() {
        let p = |x: Vec<f64>, y: Vec<f64>| Panel::new("", "x", "y").series(Series::new("s", x, y));
        let fig = Figure::new("extreme", "")
            .columns(2)
            .panel(p(vec![-1e308, 1e308], vec![1e308, -1e308]))
            .panel(p(vec![5e-324, 1e-320], vec![5e-324, 5e-324]))
            .panel(p(vec![1e-300, 1e300], vec![1.0, 2.0]).log_x())
            .panel(p(vec![1.0, 2.0], vec![f64::MIN_POSITIVE, f64::MAX]).log_y());
        let dir = temp_dir("extreme");
        render(&fig, &dir).unwrap();
    }

    #[test]
    fn empty_and_degenerate_panels_render() {
        let fig = Figure::new("degenerate", "Degenerate")
            .columns(3)
            .panel(Panel::new("no series", "x", "y"))
            .panel(Panel::new("constant", "x", "y").series(Series::new(
                "c",
                vec![1.0, 2.0],
                vec![3.0, 3.0],
            )))
            .panel(
                Panel::new("all NaN", "x", "y")
                    .log_x()
                    .series(Series::new("n", vec![f64::NAN; 3], vec![f64::NAN; 3]))
                    .series(Series::new("empty", Vec::new(), Vec::new())),
            );
        let dir = temp_dir("degenerate");
        let paths = render(&fig, &dir).unwrap();
        assert_eq!(paths.len(), 3);
    }
}
