//! The figure model: a [`Figure`] of [`Panel`]s of [`Series`], built with chained calls.

/// Width in pixels of one panel cell.
pub const CELL_WIDTH: u32 = 900;
/// Height in pixels of one panel cell.
pub const CELL_HEIGHT: u32 = 650;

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
    /// Draw the line through the points (default true; false with markers: points only).
    pub line: bool,
    /// A rug: no line, each x marked by a cross on the bottom edge of the axes, whatever its y
    /// (where another curve has no value: a failed case).
    pub rug: bool,
}

impl Default for LineStyle {
    fn default() -> Self {
        Self {
            color: 0,
            dash: Dash::Solid,
            width: 2,
            markers: false,
            line: true,
            rug: false,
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

    /// Draw markers at the points and no line through them (the legend shows a marker only).
    pub fn markers_only(mut self) -> Self {
        self.style.markers = true;
        self.style.line = false;
        self
    }

    /// Draw a rug: a cross on the bottom edge of the axes at each x (y is not read, nor used
    /// for the automatic range; the legend shows a cross).
    pub fn rug(mut self) -> Self {
        self.style.rug = true;
        self.style.line = false;
        self.style.markers = false;
        self
    }
}

/// The colours of a heat map, from low to high (viridis: perceptually uniform, readable in
/// grey and by the colour-blind), at evenly spaced stops.
pub const COLOR_MAP: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// A value per cell of a grid, each cell coloured by [`COLOR_MAP`] along a labelled colour
/// bar beside the panel. A cell without a value is left blank; a cell marked failed is drawn
/// hatched grey, with its own legend entry.
#[derive(Clone, Debug, PartialEq)]
pub struct HeatMap {
    /// The cells' centres along x, in data units (in order, increasing or decreasing).
    pub x: Vec<f64>,
    /// The cells' centres along y.
    pub y: Vec<f64>,
    /// The values, row by row: `z[j * x.len() + i]` at `(x[i], y[j])`; NaN: no value.
    pub z: Vec<f64>,
    /// The colour bar's label, with units.
    pub label: String,
    /// Which cells failed (row by row as `z`; empty: none).
    pub failed: Vec<bool>,
    /// The legend entry of the failed cells (e.g. `"failed case"`).
    pub failed_label: String,
}

/// Where the legend box goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Legend {
    /// The corner of the axes where the legend box hides the least of the curves (the
    /// fewest segments and markers under it; ties go upper right, upper left, lower right,
    /// lower left).
    #[default]
    Best,
    /// Top right corner of the axes.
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
    /// An automatic y range runs downwards (a depth axis: the surface on top).
    pub y_down: bool,
    /// A heat map under the curves.
    pub heat: Option<HeatMap>,
}

impl Panel {
    /// An empty panel with linear automatic axes and the legend where it hides the least
    /// ([`Legend::Best`]).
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
            legend: Legend::Best,
            y_down: false,
            heat: None,
        }
    }

    /// Add a curve.
    pub fn series(mut self, series: Series) -> Self {
        self.series.push(series);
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

    /// Let an automatic y range run downwards, as a depth does (an explicit range keeps its
    /// own order).
    pub fn y_down(mut self) -> Self {
        self.y_down = true;
        self
    }

    /// Draw a heat map (its cells set the automatic ranges, with the curves).
    pub fn heat_map(mut self, heat: HeatMap) -> Self {
        self.heat = Some(heat);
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
