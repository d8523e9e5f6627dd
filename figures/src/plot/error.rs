//! The errors of figure rendering.

use std::path::PathBuf;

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
    /// The rasteriser could not draw the PNG from the SVG.
    #[error("drawing {} failed: {message}", path.display())]
    Draw {
        /// The file being drawn.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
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
