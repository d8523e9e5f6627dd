//! Figure rendering: line plots written as PNG, SVG and CSV.
//!
//! A [`Figure`] is a grid of [`Panel`]s, each holding [`Series`] (one curve
//! each), built with chained calls:
//!
//! ```ignore
//! let fig = Figure::new("fig15_pool", "Fig. 15: pool maneuvers")   // file stem, title
//!     .columns(2)                                                  // panels per row
//!     .panel(
//!         Panel::new("(a) Depth", "Time [s]", "Depth [m]")        // title, x and y labels
//!             .y_range(3.0, 0.0)                                   // optional; lo > hi flips
//!             .series(Series::new("measured", t.clone(), z).color(0))
//!             .series(Series::new("model", t, zm).color(5).dash(Dash::Dashed)),
//!     );
//! plot::render(&fig, dir)?;            // DIR/fig15_pool.png, .svg, .csv
//! plot::render_to(&fig, Path::new("x.svg"))?; // one file (check_extension it before work)
//! ```
//!
//! Series take a palette colour (`color`, [`model::PALETTE`]: Okabe–Ito), a
//! [`Dash`], a `width` in pixels (default 2), `markers()` (a dot at each point)
//! or `markers_only()` (dots, no line). Panels take `x_range`/`y_range`,
//! `log_x`/`log_y` and a [`Legend`] position (default [`Legend::Best`]: the
//! corner hiding the least of the curves; `Legend::None` for none). Series with
//! an empty label stay out of the legend. The CSV holds the data behind the
//! figure (its layout is documented at `output::csv`).
//!
//! Text is drawn with the DejaVu Sans font embedded in the binary (registered
//! with plotters' `ab_glyph` support under the family name `"sans-serif"`),
//! so rendering never depends on system fonts; titles too long for their
//! width are set smaller.
//!
//! Drawing rules:
//! * every panel cell is [`model::CELL_WIDTH`] × [`model::CELL_HEIGHT`] pixels, the figure
//!   title is drawn on top of the grid;
//! * non-finite points (and non-positive ones on a log axis) are gaps: the
//!   line is split there;
//! * every curve stays inside its panel's axes, in the PNG and the SVG, whatever
//!   its data: the data are clipped to the axes, and the drawing surface cuts
//!   every stroke, dash and marker to the plotting area (`canvas`); a reversed
//!   explicit range (`lo > hi`) flips the axis;
//! * automatic ranges come from the finite data of all series of the panel
//!   (restricted to the other axis' explicit range, if any), padded by 3 %.
//!
//! The module's rooms: [`model`] (the figure as data and its builder), `output` (files, CSV,
//! font, the extension check), `axes` (ranges, ticks, labels), `prepare` (validation, data
//! to drawable runs), `clip` (the visible parts of lines and polygons), `draw` (onto a
//! plotters backend, legends), `canvas` (the clipping surface under it), `raster` (thick
//! lines and glyphs in pixels) and `svgclip` (the SVG's clip paths).

mod axes;
mod canvas;
mod clip;
mod draw;
pub mod model;
mod output;
mod prepare;
mod raster;
mod svgclip;
#[cfg(test)]
mod testutil;

pub use model::{Dash, Figure, Legend, Panel, Series};
pub use output::{PlotError, check_extension, render, render_to};

/// The font family name under which the embedded DejaVu Sans is registered.
const FONT: &str = "sans-serif";
