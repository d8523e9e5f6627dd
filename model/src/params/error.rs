//! What can be wrong with a parameter file or an override.

/// What is wrong with a parameter file or override.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// The text is not TOML.
    #[error("{source_name}: not valid TOML: {message}")]
    Toml {
        /// File name (or "built-in").
        source_name: String,
        /// The parser's message (with line and column).
        message: String,
    },
    /// A section that no parameter file has.
    #[error("[{section}]: unknown section (allowed: {allowed})")]
    UnknownSection {
        /// The section found.
        section: String,
        /// The sections allowed.
        allowed: String,
    },
    /// A key that the section does not have.
    #[error("{key}: unknown key (allowed here: {allowed})")]
    UnknownKey {
        /// The key found, with its section.
        key: String,
        /// The keys allowed there.
        allowed: String,
    },
    /// An entry not of the form `[value, "unit", "provenance"]` (or a bad plain value).
    #[error("{key}: {message}")]
    Form {
        /// The key.
        key: String,
        /// What is wrong with it.
        message: String,
    },
    /// A unit other than the one the shipped files use.
    #[error("{key}: unit \"{found}\" where \"{expected}\" is expected (units are never converted)")]
    Unit {
        /// The key.
        key: String,
        /// The unit found.
        found: String,
        /// The unit expected.
        expected: String,
    },
    /// A required key is absent.
    #[error("{key}: missing ({why})")]
    Missing {
        /// The key.
        key: String,
        /// Why it is needed.
        why: String,
    },
    /// A value outside what physics allows.
    #[error("{key} = {value} {unit}: {why} (allowed: {allowed})")]
    OutOfRange {
        /// The key.
        key: String,
        /// The value found.
        value: f64,
        /// Its unit.
        unit: String,
        /// Why it is refused.
        why: String,
        /// What is allowed.
        allowed: String,
    },
    /// A parameter file that could not be read (the reader's error, as text).
    #[error("--params {path}: cannot read it: {message}")]
    Read {
        /// The file, as given.
        path: String,
        /// Why it could not be read.
        message: String,
    },
    /// A `--set` argument that is not `section.key=value`.
    #[error("--set {arg}: {message}")]
    BadOverride {
        /// The argument as given.
        arg: String,
        /// What is wrong with it.
        message: String,
    },
    /// An error in the content of a parameter file (or of its `--set`s), with the file named.
    #[error("{source_name}: {error}")]
    In {
        /// The file (`--params FILE`, or the built-in set's name), with its `--set`s if any.
        source_name: String,
        /// What is wrong in it.
        error: Box<ParamError>,
    },
}

impl ParamError {
    /// The error itself, without the file it was found in.
    pub fn root(&self) -> &ParamError {
        match self {
            ParamError::In { error, .. } => error.root(),
            e => e,
        }
    }
}
