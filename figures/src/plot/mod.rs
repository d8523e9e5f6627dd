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
//! Each figure is drawn once, as SVG (`svg`); the PNG is that SVG rasterised by resvg
//! (`png`), so the two are the same picture. Text is set in DejaVu Sans, embedded in the
//! binary and handed to the rasteriser as its only font, so rendering never depends on system
//! fonts (the SVG names `DejaVu Sans`, then `sans-serif`); titles too long for their width are
//! set smaller.
//!
//! Drawing rules:
//! * every panel cell is [`model::CELL_WIDTH`] × [`model::CELL_HEIGHT`] pixels, the figure
//!   title is drawn on top of the grid;
//! * non-finite points (and non-positive ones on a log axis) are gaps: the
//!   line is split there;
//! * every curve stays inside its panel's axes, in the PNG and the SVG, whatever its data:
//!   the data are clipped to the axes (markers on the border cut to them), and each panel's
//!   curves are drawn in a group clipped to its plotting area, which trims the strokes' width
//!   there; a reversed explicit range (`lo > hi`) flips the axis;
//! * automatic ranges come from the finite data of all series of the panel
//!   (restricted to the other axis' explicit range, if any), padded by 3 %.
//!
//! The module's rooms, each depending only on those before it: [`model`] (the figure as data
//! and its builder), `error`, `axes` (ranges, ticks, labels), `clip` (the visible parts of
//! lines and polygons), `text` (the font and text widths), `prepare` (validation, data to
//! drawable runs), `doc` (the SVG document and its primitives), `legend` and `svg` (the drawing), `png` (the rasteriser) and `output`
//! (files, CSV, the extension check).

mod axes;
mod clip;
#[cfg(test)]
mod clipping;
mod doc;
mod error;
mod legend;
pub mod model;
mod output;
mod png;
mod prepare;
mod svg;
#[cfg(test)]
mod testutil;
mod text;

pub use error::PlotError;
pub use model::{Dash, Figure, HeatMap, Legend, Panel, Series};
pub use output::{Format, PanelAxes, axes, check_extension, render, render_to};
