//! The VBS figures: [`plot`], a small engine that draws a [`plot::Figure`] (panels of curves)
//! as PNG, SVG and the CSV of its data; [`thesis`], the thesis' figures as the model computes
//! them; [`analysis`], the plot of each design analysis around the point asked for.
//!
//! Builders compute with `vbs-model` and return a [`plot::Figure`]; nothing here parses a
//! command line or chooses an exit code (`vbs` does, from [`FigureError::is_bad_input`]).

pub mod analysis;
pub mod design;
mod error;
pub mod plot;
pub mod thesis;
pub mod trajectory;

pub use error::FigureError;
