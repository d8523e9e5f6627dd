//! Figure rendering: line plots written as PNG, SVG and CSV.
//!
//! A [`Figure`] is a grid of [`Panel`]s, each holding [`Series`] (one curve
//! each). [`render`] writes `NAME.png`, `NAME.svg` and `NAME.csv` into a
//! directory; [`render_to`] writes a single PNG or SVG file. The CSV holds the
//! data behind the figure (its layout is documented at `output::csv`).
//!
//! Text is drawn with the DejaVu Sans font embedded in the binary (registered
//! with plotters' `ab_glyph` support under the family name `"sans-serif"`),
//! so rendering never depends on system fonts.
//!
//! Drawing rules:
//! * every panel cell is [`model::CELL_WIDTH`] × [`model::CELL_HEIGHT`] pixels, the figure
//!   title is drawn on top of the grid;
//! * non-finite points (and non-positive ones on a log axis) are gaps: the
//!   line is split there;
//! * lines are clipped to the axes, so explicit ranges never let curves spill
//!   over the labels; a reversed explicit range (`lo > hi`) flips the axis;
//! * automatic ranges come from the finite data of all series of the panel
//!   (restricted to the other axis' explicit range, if any), padded by 3 %.
//!
//! The module's rooms: [`model`] (the figure as data and its builder), `output` (files, CSV,
//! font), `axes` (ranges, ticks, labels), `prepare` (validation, data to drawable runs),
//! `clip` (the visible parts of lines) and `draw` (onto a plotters backend).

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
