//! The water servo: per-tank water targets in, pump and vent commands out, within every limit
//! of the actuator (docs/model.md §13.4).
//!
//! - A tank short of its target by more than the dead band is pumped, one over it vented; each
//!   stops when what is left of its error falls below the stop fraction of the dead band
//!   (hysteresis: no chatter), and never both on one tank.
//! - The pump's voltage is the one whose steady flow delivers the error in `pump_time_s`
//!   ([`Plant::voltage_for_flow`], the model's motor against the tank's estimated pressure), at
//!   least `min_start_factor` times the voltage at which it starts against that pressure and at
//!   most the supply; a tank at its fill limit (the stall limit at the supply voltage, or the
//!   rating, less a margin) is not pumped.
//! - The vent's ratio is the one whose flow lets the excess out in `vent_time_s` (eqs. 4–5
//!   inverted), between one step of the valve's servo (1/800 of its range) and
//!   `vent_ratio_max`; an empty tank is not vented.
//! - A shared pump feeds one tank at a time: the selector is switched only with the pump off,
//!   and the pump waits `selector_settle_s` after a switch; it stays on a tank while that tank
//!   is still short, unless the other is shorter by `switch_margin_m3` and it has pumped at
//!   least `min_dwell_s`.

use crate::observer::Observer;
use crate::plant::{Plant, TANKS};
use crate::types::Command;
use serde::{Deserialize, Serialize};
use vbs_model::params::{Tank, Topology};

/// How the servo acts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ServoTuning {
    /// Pump a tank short of its target by more than this [m³].
    pub pump_dead_band_m3: f64,
    /// Vent a tank over its target by more than this [m³].
    pub vent_dead_band_m3: f64,
    /// Stop when the error left is below this fraction of the dead band [1].
    pub stop_fraction: f64,
    /// The pump delivers the error in about this time [s] (sets its voltage).
    pub pump_time_s: f64,
    /// The vent lets the excess out in about this time [s] (sets its ratio).
    pub vent_time_s: f64,
    /// The pump's voltage is at least this many times its start voltage [1].
    pub min_start_factor: f64,
    /// ... and at least this [V].
    pub min_voltage_v: f64,
    /// ... and at most this [V] (the supply if larger).
    pub max_voltage_v: f64,
    /// A shared pump waits this long after a selector switch before it pumps [s].
    pub selector_settle_s: f64,
    /// A shared pump switches tanks when the other is shorter by this [m³], or by
    /// `switch_fraction` of the smaller shortfall if more (a fill far from its targets
    /// switches less often) ...
    pub switch_margin_m3: f64,
    /// ... (that fraction) [1]; while both tanks are short, the pump's flow is at most the
    /// margin over the dwell (the split it leaves between switches stays within the margin).
    pub switch_fraction: f64,
    /// ... and it has pumped this one at least this long [s].
    pub min_dwell_s: f64,
    /// Stay this far below the fill limit [1 of the tank].
    pub fill_margin: f64,
}

impl Default for ServoTuning {
    fn default() -> Self {
        Self {
            pump_dead_band_m3: 0.05e-6,
            vent_dead_band_m3: 0.05e-6,
            stop_fraction: 0.2,
            pump_time_s: 1.0,
            vent_time_s: 1.0,
            min_start_factor: 3.0,
            min_voltage_v: 0.5,
            max_voltage_v: f64::INFINITY,
            selector_settle_s: 0.3,
            switch_margin_m3: 0.3e-6,
            switch_fraction: 0.3,
            min_dwell_s: 0.3,
            fill_margin: 0.02,
        }
    }
}

/// The servo's state (serialisable).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Servo {
    /// Where the selector is (the shared pump's tank).
    #[serde(with = "crate::types::tank_serde")]
    pub selector: Tank,
    /// Time since the selector last moved [s].
    pub since_switch_s: f64,
    /// Time the pump has fed its present tank [s].
    pub dwell_s: f64,
    /// Each tank being pumped `[fore, aft]`.
    pub pumping: [bool; 2],
    /// Each tank being vented.
    pub venting: [bool; 2],
}

/// Why the servo did what it did (for logs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Why {
    /// Within the dead bands: nothing moves.
    Holding,
    /// Pumping a tank short of its target.
    Pumping,
    /// Venting a tank over its target.
    Venting,
    /// Pumping one tank and venting the other.
    PumpingAndVenting,
    /// The shared pump's selector is moving (pump off).
    Switching,
    /// A tank is short but at its fill limit.
    AtFillLimit,
}

impl Servo {
    /// At rest, the selector at `selector`.
    pub fn new(selector: Tank) -> Self {
        Self {
            selector,
            since_switch_s: f64::INFINITY,
            dwell_s: 0.0,
            pumping: [false; 2],
            venting: [false; 2],
        }
    }

    /// The command that moves the estimated water `obs.water` towards `target` `[fore, aft]`
    /// [m³], `dt` after the last.
    pub fn command(
        &mut self,
        plant: &Plant,
        tuning: &ServoTuning,
        obs: &Observer,
        target: [f64; 2],
        dt: f64,
    ) -> (Command, Why) {
        self.since_switch_s += dt;
        let was_on = self.pumping.iter().any(|&p| p);
        let water = obs.water;
        let zt = plant.tank_depths(obs.heave[0], obs.pitch[0]);
        let err = [target[0] - water[0], target[1] - water[1]];
        let vmax = tuning.max_voltage_v.min(plant.supply_v);
        let kappa_step = plant.vent_ratio_max / 800.0;
        let mut cmd = Command::off(self.selector);
        let mut at_limit = false;
        // Venting (free: the captive air pushes the water out).
        for k in 0..2 {
            let e = err[k];
            self.venting[k] = if self.venting[k] {
                e < -tuning.stop_fraction * tuning.vent_dead_band_m3
            } else {
                e < -tuning.vent_dead_band_m3
            } && water[k] > 0.0;
            if self.venting[k] {
                self.pumping[k] = false;
                let pg = plant.act.gas_pressure(water[k]);
                let pz = plant.act.ambient_pressure(zt[k]);
                let kappa = plant.vent_ratio_for_flow(-e / tuning.vent_time_s, pg, pz);
                cmd.vent_ratio[k] = if kappa > 0.0 {
                    kappa.clamp(kappa_step, plant.vent_ratio_max)
                } else {
                    0.0
                };
            }
        }
        // Pumping: which tanks want it, at what voltage.
        let mut want = [false; 2];
        let mut volts = [0.0; 2];
        for k in 0..2 {
            let e = err[k];
            let short = if self.pumping[k] {
                e > tuning.stop_fraction * tuning.pump_dead_band_m3
            } else {
                e > tuning.pump_dead_band_m3
            };
            if !short || self.venting[k] {
                continue;
            }
            let limit = plant.fill_limit(vmax, zt[k]) - tuning.fill_margin;
            if water[k] >= limit * plant.tank_volume {
                at_limit = true;
                continue;
            }
            let pg = plant.act.gas_pressure(water[k]);
            let pz = plant.act.ambient_pressure(zt[k]);
            let e_min = (tuning.min_start_factor * plant.start_voltage(pg, pz))
                .max(tuning.min_voltage_v)
                .min(vmax);
            let e_flow = plant.voltage_for_flow(e / tuning.pump_time_s, pg, pz);
            want[k] = true;
            volts[k] = e_flow.clamp(e_min, vmax);
        }
        let mut switching = false;
        match plant.topology {
            Topology::PumpPerTank => {
                for k in 0..2 {
                    self.pumping[k] = want[k];
                    if want[k] {
                        cmd.voltage[k] = volts[k];
                        self.selector = TANKS[k];
                    }
                }
                cmd.selector = self.selector;
            }
            Topology::SharedPump => {
                let cur = index(self.selector);
                let other = 1 - cur;
                let margin = tuning
                    .switch_margin_m3
                    .max(tuning.switch_fraction * err[0].min(err[1]));
                if want[0] && want[1] {
                    // Both short: no more than the margin per dwell into either.
                    let cap = margin / tuning.min_dwell_s.max(dt);
                    for k in 0..2 {
                        let pg = plant.act.gas_pressure(water[k]);
                        let pz = plant.act.ambient_pressure(zt[k]);
                        let e_cap = plant.voltage_for_flow(cap, pg, pz);
                        let e_min = (tuning.min_start_factor * plant.start_voltage(pg, pz))
                            .max(tuning.min_voltage_v)
                            .min(vmax);
                        volts[k] = volts[k].min(e_cap).max(e_min);
                    }
                }
                let choice = if want[cur]
                    && !(want[other]
                        && err[other] > err[cur] + margin
                        && self.dwell_s >= tuning.min_dwell_s)
                {
                    Some(cur)
                } else if want[other] {
                    Some(other)
                } else {
                    None
                };
                self.pumping = [false; 2];
                if let Some(k) = choice.filter(|&k| k != cur && was_on) {
                    // Stop the pump first; the selector moves at the next step.
                    let _ = k;
                    switching = true;
                } else if let Some(k) = choice {
                    if k != cur {
                        self.selector = TANKS[k];
                        self.since_switch_s = 0.0;
                        self.dwell_s = 0.0;
                    }
                    if self.since_switch_s >= tuning.selector_settle_s {
                        self.pumping[k] = true;
                        cmd.voltage[k] = volts[k];
                        self.dwell_s += dt;
                    } else {
                        switching = true;
                    }
                } else {
                    self.dwell_s = 0.0;
                }
                cmd.selector = self.selector;
            }
        }
        let pumping = cmd.pumping();
        let venting = cmd.vent_ratio.iter().any(|&k| k > 0.0);
        let why = match (pumping, venting) {
            (true, true) => Why::PumpingAndVenting,
            (true, false) => Why::Pumping,
            (false, true) => Why::Venting,
            _ if switching => Why::Switching,
            _ if at_limit => Why::AtFillLimit,
            _ => Why::Holding,
        };
        (cmd, why)
    }
}

/// `[fore, aft]` index of a tank.
pub fn index(t: Tank) -> usize {
    match t {
        Tank::Fore => 0,
        Tank::Aft => 1,
    }
}
