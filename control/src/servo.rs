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
        let now = Situation {
            water,
            tank_depth: plant.tank_depths(obs.heave[0], obs.pitch[0]),
            err: [target[0] - water[0], target[1] - water[1]],
            vmax: tuning.max_voltage_v.min(plant.supply_v),
        };
        let mut cmd = Command::off(self.selector);
        self.vent(plant, tuning, &now, &mut cmd);
        let wants = self.pump_wants(plant, tuning, &now);
        let switching = match plant.topology {
            Topology::PumpPerTank => {
                for (k, tank) in TANKS.iter().enumerate() {
                    self.pumping[k] = wants.want[k];
                    if wants.want[k] {
                        cmd.voltage[k] = wants.volts[k];
                        self.selector = *tank;
                    }
                }
                cmd.selector = self.selector;
                false
            }
            Topology::SharedPump => {
                self.share_pump(plant, tuning, &now, wants, was_on, dt, &mut cmd)
            }
        };
        let pumping = cmd.pumping();
        let venting = cmd.vent_ratio.iter().any(|&k| k > 0.0);
        let why = match (pumping, venting) {
            (true, true) => Why::PumpingAndVenting,
            (true, false) => Why::Pumping,
            (false, true) => Why::Venting,
            _ if switching => Why::Switching,
            _ if wants.at_limit => Why::AtFillLimit,
            _ => Why::Holding,
        };
        (cmd, why)
    }

    /// Venting (free: the captive air pushes the water out) of each tank with too much water,
    /// at the vent ratio that empties the error in the tuning's vent time.
    fn vent(&mut self, plant: &Plant, tuning: &ServoTuning, now: &Situation, cmd: &mut Command) {
        let kappa_step = plant.vent_ratio_max / 800.0;
        for k in 0..2 {
            let e = now.err[k];
            self.venting[k] = if self.venting[k] {
                e < -tuning.stop_fraction * tuning.vent_dead_band_m3
            } else {
                e < -tuning.vent_dead_band_m3
            } && now.water[k] > 0.0;
            if self.venting[k] {
                self.pumping[k] = false;
                let pg = plant.act.gas_pressure(now.water[k]);
                let pz = plant.act.ambient_pressure(now.tank_depth[k]);
                let kappa = plant.vent_ratio_for_flow(-e / tuning.vent_time_s, pg, pz);
                cmd.vent_ratio[k] = if kappa > 0.0 {
                    kappa.clamp(kappa_step, plant.vent_ratio_max)
                } else {
                    0.0
                };
            }
        }
    }

    /// Which tanks want the pump, and at what voltage: the one that fills the error in the
    /// tuning's pump time, at least what starts the pump, never past the fill limit.
    fn pump_wants(&self, plant: &Plant, tuning: &ServoTuning, now: &Situation) -> PumpWants {
        let mut w = PumpWants {
            want: [false; 2],
            volts: [0.0; 2],
            at_limit: false,
        };
        for k in 0..2 {
            let e = now.err[k];
            let short = if self.pumping[k] {
                e > tuning.stop_fraction * tuning.pump_dead_band_m3
            } else {
                e > tuning.pump_dead_band_m3
            };
            if !short || self.venting[k] {
                continue;
            }
            let limit = plant.fill_limit(now.vmax, now.tank_depth[k]) - tuning.fill_margin;
            if now.water[k] >= limit * plant.tank_volume {
                w.at_limit = true;
                continue;
            }
            let pg = plant.act.gas_pressure(now.water[k]);
            let pz = plant.act.ambient_pressure(now.tank_depth[k]);
            let e_flow = plant.voltage_for_flow(e / tuning.pump_time_s, pg, pz);
            w.want[k] = true;
            w.volts[k] = e_flow.clamp(min_voltage(plant, tuning, now.vmax, pg, pz), now.vmax);
        }
        w
    }

    /// The shared pump: one tank at a time, a dwell before switching to the other, the pump
    /// stopped while the selector moves and settles. Whether it is switching.
    #[allow(clippy::too_many_arguments)]
    fn share_pump(
        &mut self,
        plant: &Plant,
        tuning: &ServoTuning,
        now: &Situation,
        wants: PumpWants,
        was_on: bool,
        dt: f64,
        cmd: &mut Command,
    ) -> bool {
        let PumpWants {
            want, mut volts, ..
        } = wants;
        let err = now.err;
        let cur = index(self.selector);
        let other = 1 - cur;
        let margin = tuning
            .switch_margin_m3
            .max(tuning.switch_fraction * err[0].min(err[1]));
        if want[0] && want[1] {
            // Both short: no more than the margin per dwell into either.
            let cap = margin / tuning.min_dwell_s.max(dt);
            for (k, v) in volts.iter_mut().enumerate() {
                let pg = plant.act.gas_pressure(now.water[k]);
                let pz = plant.act.ambient_pressure(now.tank_depth[k]);
                let e_cap = plant.voltage_for_flow(cap, pg, pz);
                *v = v
                    .min(e_cap)
                    .max(min_voltage(plant, tuning, now.vmax, pg, pz));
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
        let mut switching = false;
        match choice {
            // Stop the pump first; the selector moves at the next step.
            Some(k) if k != cur && was_on => switching = true,
            Some(k) => {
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
            }
            None => self.dwell_s = 0.0,
        }
        cmd.selector = self.selector;
        switching
    }
}

/// What a step of the servo works from: the estimated water, the tanks' depths, the errors
/// against the targets [m³], the highest voltage allowed.
struct Situation {
    water: [f64; 2],
    tank_depth: [f64; 2],
    err: [f64; 2],
    vmax: f64,
}

/// The tanks that want the pump, at what voltage, and whether one is held at its fill limit.
#[derive(Clone, Copy)]
struct PumpWants {
    want: [bool; 2],
    volts: [f64; 2],
    at_limit: bool,
}

/// The lowest voltage worth commanding: what starts the pump against the tank (with the
/// tuning's factor), at least the tuning's minimum, at most `vmax`.
fn min_voltage(plant: &Plant, tuning: &ServoTuning, vmax: f64, pg: f64, pz: f64) -> f64 {
    (tuning.min_start_factor * plant.start_voltage(pg, pz))
        .max(tuning.min_voltage_v)
        .min(vmax)
}

/// `[fore, aft]` index of a tank.
pub fn index(t: Tank) -> usize {
    match t {
        Tank::Fore => 0,
        Tank::Aft => 1,
    }
}
