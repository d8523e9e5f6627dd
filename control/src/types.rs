//! What goes into the controller and what comes out: the measurements a vehicle has, the
//! setpoint, the actuator command.

use serde::{Deserialize, Serialize};
use vbs_model::maneuver::Inputs;
use vbs_model::params::{Tank, Topology};

/// What the vehicle measured since the last step (None: no new sample of that sensor).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Measurement {
    /// Depth of the pressure sensor at the CB [m] (from pressure: `(p − p_surface)/(ρ g)`,
    /// 0 above the surface).
    pub depth_m: Option<f64>,
    /// Pitch [rad], nose up positive.
    pub pitch_rad: Option<f64>,
    /// Pitch rate [rad/s].
    pub pitch_rate_rad_s: Option<f64>,
    /// The pump motor current [A] (the shared pump's, or the sum of both pumps').
    pub pump_current_a: Option<f64>,
}

/// What to hold.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Setpoint {
    /// Depth of the CB [m].
    pub depth_m: f64,
    /// Pitch [rad].
    pub pitch_rad: f64,
}

/// The actuator command, in the physical inputs of the vehicle model (and of the VbsVehicle
/// FMU): each tank's pump voltage and vent ratio; with a shared pump, the pump's voltage is
/// on the tank the selector feeds and 0 on the other.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Command {
    /// Motor voltage each tank's pump sees `[fore, aft]` [V].
    pub voltage: [f64; 2],
    /// Vent ratio `[fore, aft]` [1], 0 … `vent_ratio_max`.
    pub vent_ratio: [f64; 2],
    /// The tank the shared pump feeds (with a pump per tank: the last one pumped).
    #[serde(with = "crate::types::tank_serde")]
    pub selector: Tank,
}

impl Default for Command {
    fn default() -> Self {
        Self {
            voltage: [0.0; 2],
            vent_ratio: [0.0; 2],
            selector: Tank::Aft,
        }
    }
}

impl Command {
    /// Everything off: pump stopped, vents closed, the selector where it is.
    pub fn off(selector: Tank) -> Self {
        Self {
            selector,
            ..Self::default()
        }
    }

    /// The vehicle model's inputs for this command (no stall cut).
    pub fn inputs(&self, topology: Topology) -> Inputs {
        let voltage = match topology {
            Topology::PumpPerTank => self.voltage,
            Topology::SharedPump => [self.voltage[0].max(self.voltage[1]), 0.0],
        };
        Inputs {
            voltage,
            vent_ratio: self.vent_ratio,
            selector: self.selector,
            cut_at_stall: [false; 2],
        }
    }

    /// The pump throttles, 0–1 of the supply `supply_v`: `[shared pump or fore pump, aft
    /// pump]` (the output map's `pump` or `pump_fore`, `pump_aft`).
    pub fn throttle(&self, topology: Topology, supply_v: f64) -> [f64; 2] {
        let f = |v: f64| (v / supply_v).clamp(0.0, 1.0);
        match topology {
            Topology::PumpPerTank => [f(self.voltage[0]), f(self.voltage[1])],
            Topology::SharedPump => [f(self.voltage[0].max(self.voltage[1])), 0.0],
        }
    }

    /// The vent openings, 0–1 of `vent_ratio_max` (the output map's `vent_fore`, `vent_aft`).
    pub fn vent_opening(&self, vent_ratio_max: f64) -> [f64; 2] {
        self.vent_ratio
            .map(|k| (k / vent_ratio_max).clamp(0.0, 1.0))
    }

    /// Whether any pump is powered.
    pub fn pumping(&self) -> bool {
        self.voltage.iter().any(|&v| v > 0.0)
    }
}

/// `Tank` as `"fore"` / `"aft"` in the controller's serialised state.
pub(crate) mod tank_serde {
    use serde::{Deserialize, Deserializer, Serializer};
    use vbs_model::params::Tank;

    pub fn serialize<S: Serializer>(t: &Tank, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(t.name())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Tank, D::Error> {
        match String::deserialize(d)?.as_str() {
            "fore" => Ok(Tank::Fore),
            "aft" => Ok(Tank::Aft),
            other => Err(serde::de::Error::custom(format!(
                "\"{other}\": not a tank (allowed: fore, aft)"
            ))),
        }
    }
}
