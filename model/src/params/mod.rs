//! Parameter files: TOML where every value is `[value, "unit", "provenance"]`.
//!
//! The tables [`KEYS`] and [`FIELDS`] are the one source of truth for what a parameter is:
//! its key, its unit (exactly as the shipped files write it; no conversion is ever done), the
//! range physics allows, a description, its FMU variable (name, FMI unit, display unit), its
//! MAVLink name and the logged signal it shows in. A key is parsed once into a [`ParamKey`];
//! the loader, `--set` overrides, the writer, the FMUs' parameter variables, the fit's free
//! parameters and the virtual prototype's MAVLink parameters all go through the tables.
//!
//! Loading refuses, with a message naming the key, the value and what is allowed: unknown
//! sections and keys, a malformed entry, a unit other than the expected one, NaN and infinities,
//! non-positive volumes and areas, vent ratios outside `[0, 1)`, efficiencies outside `(0, 1]`,
//! a precharge below atmospheric, a tank pressure limit below the precharge, and more. It never
//! panics on bad input.
//!
//! The rooms: [`set`](Params) holds the typed values; `schema` the tables and the typed keys,
//! `rule` the ranges; `entry` the form of one `[value, "unit", "provenance"]`; `load` reads a
//! file's entries, checks that every required key is there, builds the set from the table
//! (every number through its key's entry) and validates it; `access` parses keys, gets and
//! sets by key and applies `--set`; `components` and `scenarios` read their tables.

mod access;
mod components;
mod entry;
mod error;
mod load;
mod rule;
mod scenarios;
mod schema;
mod set;
mod write;

pub use access::{AsKey, DEFAULT_SAFETY_FACTOR, precharge_rule};
pub use components::{Component, Tank};
pub use error::ParamError;
pub use load::{BuiltIn, DEMO_PLATFORM_TOML, NOTIONAL_VEHICLE_TOML};
pub use rule::{Rule, Violation};
pub use scenarios::SCENARIO_KEYS;
pub use schema::{
    COMPONENT_FIELDS, Channel, FIELDS, Field, FieldSpec, Fmi, KEYS, Key, KeySpec, MAVLINK_NAME_LEN,
    ParamKey, Section, key_spec,
};
pub use set::{ActuatorParams, Environment, HullParams, Params, Topology};

#[cfg(test)]
mod fixtures;
