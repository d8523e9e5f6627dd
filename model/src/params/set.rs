//! The typed parameter set: what a loaded, validated [`Params`] holds.

use super::components::Component;
use std::collections::BTreeMap;

/// How the pump(s) feed the tanks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Topology {
    /// One motor and pump per tank (the notional vehicle).
    #[default]
    PumpPerTank,
    /// One motor and pump whose flow a selector valve directs to one tank (the pool prototype).
    SharedPump,
}

impl Topology {
    /// The name used in parameter files.
    pub fn name(self) -> &'static str {
        match self {
            Topology::PumpPerTank => "pump_per_tank",
            Topology::SharedPump => "shared_pump",
        }
    }

    /// Every topology.
    pub const ALL: [Topology; 2] = [Topology::PumpPerTank, Topology::SharedPump];

    pub(super) fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == s)
    }

    /// The names, `pump_per_tank, shared_pump`.
    pub(super) fn names() -> String {
        Self::ALL.map(Topology::name).join(", ")
    }
}

/// Water and air.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Environment {
    /// Water density ρ [kg/m³].
    pub rho: f64,
    /// Gravitational acceleration g [m/s²].
    pub g: f64,
    /// Atmospheric pressure at the surface [Pa].
    pub p_atm: f64,
    /// Depth of the floor [m] (a pool's; None: open water), docs/model.md §7.9.
    pub floor_depth: Option<f64>,
}

/// One ballast tank actuator (identical fore and aft).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorParams {
    /// Pump topology of the vehicle.
    pub topology: Topology,
    /// Tank volume Vt [m³].
    pub tank_volume: f64,
    /// Tank cross-section At [m²] (the vent nozzle's inlet).
    pub tank_area: f64,
    /// Safety factor σ of eq. 3 [1], if given.
    pub safety_factor: Option<f64>,
    /// Design depth limit Zmax of eq. 3 [m], if given.
    pub depth_limit: Option<f64>,
    /// Precharge Pg0 [Pa] as given; when absent it is derived by eq. 3.
    pub precharge_given: Option<f64>,
    /// Tank pressure rating Pg,f [Pa].
    pub pressure_limit: f64,
    /// Initial fill fraction h0 [1].
    pub initial_fill: f64,
    /// Default voltage of the analyses [V].
    pub nominal_voltage: f64,
    /// Tubing cross-section Ap [m²].
    pub tubing_area: f64,
    /// Vent nozzle efficiency η [1].
    pub nozzle_efficiency: f64,
    /// Vent area ratio of the fully open valve [1].
    pub vent_ratio_max: f64,
    /// Pump displacement δ [m³/rev].
    pub pump_displacement: f64,
    /// Volumetric efficiency μ [1].
    pub volumetric_efficiency: f64,
    /// Motor torque constant Ke [N m/A].
    pub motor_torque_constant: f64,
    /// Motor speed (back-EMF) constant Kb [V s/rad].
    pub motor_speed_constant: f64,
    /// Motor resistance R [Ω].
    pub motor_resistance: f64,
    /// Motor inductance L [H].
    pub motor_inductance: f64,
    /// Motor and pump inertia J [kg m²].
    pub inertia: f64,
    /// Viscous damping Bv [N m s/rad].
    pub viscous_damping: f64,
    /// Pump supply voltage (full throttle) [V], if given.
    pub supply_voltage: Option<f64>,
}

/// The hull (a prolate ellipsoid for added mass and drag).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HullParams {
    /// Length l [m].
    pub length: f64,
    /// Width d [m].
    pub width: f64,
    /// Hull centre from the aft end [m].
    pub centre_x: f64,
    /// Axial drag coefficient CA0 [1].
    pub axial_drag_coefficient: f64,
    /// Crossflow drag coefficient Cdn = CDq [1].
    pub crossflow_drag_coefficient: f64,
}

/// A validated parameter set, SI units throughout.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// Water and air.
    pub environment: Environment,
    /// The actuator (both tanks).
    pub actuator: ActuatorParams,
    /// The hull, if the file has one.
    pub hull: Option<HullParams>,
    /// The vehicle's point masses and buoyancies (empty for an actuator-only file).
    pub components: Vec<Component>,
    /// The `[scenario.NAME]` tables, kept as TOML for the scenario reader.
    pub scenarios: BTreeMap<String, toml::Table>,
    /// Provenance of each value, by key.
    pub provenance: BTreeMap<String, String>,
    /// Where the set came from (a file name, "built-in notional vehicle", …).
    pub source: String,
}
