//! Parameter files: TOML where every value is `[value, "unit", "provenance"]`.
//!
//! The table [`KEYS`] is the one source of truth for what a parameter is: its key, its unit
//! (exactly as the shipped files write it; no conversion is ever done), the range physics
//! allows, and a description. The loader, `--set` overrides, the FMUs' parameter variables and
//! the fit's free parameters all go through it.
//!
//! Loading refuses, with a message naming the key, the value and what is allowed: unknown
//! sections and keys, a malformed entry, a unit other than the expected one, NaN and infinities,
//! non-positive volumes and areas, vent ratios outside `[0, 1)`, efficiencies outside `(0, 1]`,
//! a precharge below atmospheric, a tank pressure limit below the precharge, and more. It never
//! panics on bad input.
//!
//! The rooms: [`set`](Params) holds the typed values; `schema` the table and `rule` the
//! ranges; `entry` the form of one `[value, "unit", "provenance"]`; `load` reads a file's
//! entries, checks that every required key is there, builds the set once with every field
//! known (no placeholder value ever stands in a field) and validates it; `access` gets and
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

pub use access::{DEFAULT_SAFETY_FACTOR, precharge_rule};
pub use components::{COMPONENT_FIELDS, Component, Tank};
pub use error::ParamError;
pub use load::{BuiltIn, DEMO_PLATFORM_TOML, NOTIONAL_VEHICLE_TOML};
pub use rule::{Rule, Violation};
pub use scenarios::SCENARIO_KEYS;
pub use schema::{KEYS, KeySpec, Section, key_spec};
pub use set::{ActuatorParams, Environment, HullParams, Params, Topology};

#[cfg(test)]
mod fixtures;
