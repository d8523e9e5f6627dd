//! Test fixtures shared by the params tests: the shipped notional file, edited.

use super::{NOTIONAL_VEHICLE_TOML, ParamError, Params};

pub(super) fn notional() -> Params {
    Params::notional().expect("the shipped notional vehicle must load")
}

/// The text of the notional file with one line replaced.
pub(super) fn edited(from: &str, to: &str) -> String {
    assert!(
        NOTIONAL_VEHICLE_TOML.contains(from),
        "fixture line not found: {from}"
    );
    NOTIONAL_VEHICLE_TOML.replacen(from, to, 1)
}

pub(super) fn load(text: &str) -> Result<Params, ParamError> {
    Params::parse(text, "test.toml")
}
