//! # vbs-link
//!
//! The one codec between what a vehicle's servo outputs say and what the model's tanks see:
//! servo pulse widths ↔ output fractions ↔ the model's [`Inputs`] ↔ the `/vbs/actuators`
//! echo of the log. The bridge (decoding SERVO_OUTPUT_RAW), the virtual prototype (applying
//! DO_SET_SERVO), `vbs simulate`'s MCAP log (commands and echo of its inputs) and the fit
//! (inputs rebuilt from a log) all go through it, so none of them has its own reading of the
//! output map.
//!
//! It sits over `vbs-model` (the inputs and the topology: physics, no I/O) and
//! `vbs-telemetry` (the output map and the record type: no physics), keeping both walls.
//!
//! The meaning of the outputs (a shared pump and its selector, or a pump per tank; vents):
//! - pump throttle 0–1 of the supply voltage (`supply_voltage`, else `nominal_voltage`);
//! - vent opening 0–1 of the fully open vent ratio `vent_ratio_max`;
//! - the selector is a two-way valve: it feeds the fore tank at or above
//!   [`SELECTOR_FORE_FROM`] of its range (1500 µs), the aft tank below (aft at boot); the
//!   shared pump's voltage is attributed to the tank it feeds.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

use vbs_model::maneuver::Inputs;
use vbs_model::params::{Params, Tank, Topology};
use vbs_telemetry::Actuators;
use vbs_telemetry::output_map::{Output, OutputMap, fraction};

/// The selector feeds the fore tank from this fraction of its range up (1500 µs).
pub const SELECTOR_FORE_FROM: f64 = 0.5;

/// Each output's position as a fraction 0–1 of its range (what a plan commands and
/// SERVO_OUTPUT_RAW reports, through the output map).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Fractions {
    /// Pump throttles: `[shared pump or fore pump, aft pump]` (the second only with a pump
    /// per tank).
    pub pump: [f64; 2],
    /// The selector, 0 aft … 1 fore (shared pump only).
    pub selector: f64,
    /// Vent openings `[fore, aft]`.
    pub vent: [f64; 2],
}

impl Fractions {
    /// Whether the selector feeds the fore tank.
    pub fn selects_fore(&self) -> bool {
        self.selector >= SELECTOR_FORE_FROM
    }
}

/// What the codec knows of a vehicle: which servo drives what and what full range means.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Which servo drives what.
    pub map: OutputMap,
    /// Pump per tank or shared.
    pub topology: Topology,
    /// Pump supply voltage at full throttle [V].
    pub supply_v: f64,
    /// Vent area ratio of a fully open vent [1].
    pub vent_ratio_max: f64,
}

impl Link {
    /// From a parameter set: the default output map of its topology (docs/interfaces.md §6: 9 pump or fore
    /// pump, 10 selector or aft pump, 11 fore vent, 12 aft vent), its supply voltage and vent
    /// ratio.
    pub fn from_params(p: &Params) -> Self {
        let topology = p.actuator.topology;
        Self {
            map: match topology {
                Topology::SharedPump => OutputMap::shared_pump(),
                Topology::PumpPerTank => OutputMap::pump_per_tank(),
            },
            topology,
            supply_v: p.supply_voltage(),
            vent_ratio_max: p.actuator.vent_ratio_max,
        }
    }

    /// The outputs of this vehicle, in the map's order.
    pub fn outputs(&self) -> impl Iterator<Item = (u32, Output)> + '_ {
        self.map.outputs.iter().copied()
    }

    /// The output names a plan may use with this vehicle.
    pub fn output_names(&self) -> Vec<&'static str> {
        self.outputs().map(|(_, o)| o.name()).collect()
    }

    /// The fraction of output `o` in `f`.
    pub fn get(&self, f: &Fractions, o: Output) -> f64 {
        match o {
            Output::Pump | Output::PumpFore => f.pump[0],
            Output::PumpAft => f.pump[1],
            Output::Selector => f.selector,
            Output::VentFore => f.vent[0],
            Output::VentAft => f.vent[1],
        }
    }

    /// Set output `o` to `fraction` (clamped to 0–1) in `f`.
    pub fn set(&self, f: &mut Fractions, o: Output, fraction: f64) {
        let v = fraction.clamp(0.0, 1.0);
        match o {
            Output::Pump | Output::PumpFore => f.pump[0] = v,
            Output::PumpAft => f.pump[1] = v,
            Output::Selector => f.selector = v,
            Output::VentFore => f.vent[0] = v,
            Output::VentAft => f.vent[1] = v,
        }
    }

    /// Set the output of servo `servo` to the pulse width `pwm_us`; false (and `f` unchanged)
    /// when the servo drives nothing of the VBS.
    pub fn set_servo(&self, f: &mut Fractions, servo: u32, pwm_us: f64) -> bool {
        match self.map.output(servo) {
            Some(o) => {
                self.set(f, o, fraction(pwm_us));
                true
            }
            None => false,
        }
    }

    /// The fractions for pulse widths `pwm(servo)` [µs] (None: not reported, taken as
    /// 1100 µs: off, closed, aft).
    pub fn fractions_of_pwm(&self, pwm: impl Fn(u32) -> Option<f64>) -> Fractions {
        let mut f = Fractions::default();
        for (servo, o) in self.outputs() {
            if let Some(us) = pwm(servo) {
                self.set(&mut f, o, fraction(us));
            }
        }
        f
    }

    /// The model's inputs for output fractions `f` (no stall cut: that is a controller's).
    pub fn inputs(&self, f: &Fractions) -> Inputs {
        let vent_ratio = [
            f.vent[0] * self.vent_ratio_max,
            f.vent[1] * self.vent_ratio_max,
        ];
        match self.topology {
            Topology::SharedPump => Inputs {
                voltage: [f.pump[0] * self.supply_v, 0.0],
                vent_ratio,
                selector: if f.selects_fore() {
                    Tank::Fore
                } else {
                    Tank::Aft
                },
                cut_at_stall: [false; 2],
            },
            Topology::PumpPerTank => Inputs {
                voltage: [f.pump[0] * self.supply_v, f.pump[1] * self.supply_v],
                vent_ratio,
                ..Inputs::default()
            },
        }
    }

    /// The output fractions that give the model inputs `u` (their inverse).
    pub fn fractions(&self, u: &Inputs) -> Fractions {
        let vent = [
            u.vent_ratio[0] / self.vent_ratio_max,
            u.vent_ratio[1] / self.vent_ratio_max,
        ];
        match self.topology {
            Topology::SharedPump => Fractions {
                pump: [u.voltage[0] / self.supply_v, 0.0],
                selector: if u.selector == Tank::Fore { 1.0 } else { 0.0 },
                vent,
            },
            Topology::PumpPerTank => Fractions {
                pump: [u.voltage[0] / self.supply_v, u.voltage[1] / self.supply_v],
                selector: 0.0,
                vent,
            },
        }
    }

    /// The `/vbs/actuators` echo of output fractions `f`, as a vehicle reports them: the
    /// physical inputs each tank sees (the shared pump's voltage on the selected tank, 0 on
    /// the other) and the raw fractions its topology has.
    pub fn echo_of_fractions(&self, f: &Fractions) -> Actuators {
        let u = self.inputs(f);
        let mut a = self.physical_echo(&u);
        self.raw_fields(&mut a, f);
        a
    }

    /// The `/vbs/actuators` echo of model inputs `u` (a simulated vehicle's): the physical
    /// fields are `u` exactly, the raw fractions those that give it.
    pub fn echo(&self, u: &Inputs) -> Actuators {
        let mut a = self.physical_echo(u);
        self.raw_fields(&mut a, &self.fractions(u));
        a
    }

    fn physical_echo(&self, u: &Inputs) -> Actuators {
        let (voltage_fore_v, voltage_aft_v) = match self.topology {
            Topology::SharedPump if u.selector == Tank::Fore => (u.voltage[0], 0.0),
            Topology::SharedPump => (0.0, u.voltage[0]),
            Topology::PumpPerTank => (u.voltage[0], u.voltage[1]),
        };
        Actuators {
            voltage_fore_v,
            voltage_aft_v,
            vent_ratio_fore: u.vent_ratio[0],
            vent_ratio_aft: u.vent_ratio[1],
            ..Actuators::default()
        }
    }

    fn raw_fields(&self, a: &mut Actuators, f: &Fractions) {
        a.vent_fore = Some(f.vent[0]);
        a.vent_aft = Some(f.vent[1]);
        match self.topology {
            Topology::SharedPump => {
                a.pump_throttle = Some(f.pump[0]);
                a.selector = Some(if f.selects_fore() { 1.0 } else { 0.0 });
            }
            Topology::PumpPerTank => {
                a.pump_fore = Some(f.pump[0]);
                a.pump_aft = Some(f.pump[1]);
            }
        }
    }

    /// The model's inputs from an echo's physical fields (what a fit reads, so that simulated
    /// and pool logs are read alike). With a shared pump the selector is the tank that gets
    /// the voltage, or the one in `previous` while the pump is off.
    pub fn inputs_of_echo(&self, a: &Actuators, previous: &Inputs) -> Inputs {
        let (vf, va) = (a.voltage_fore_v, a.voltage_aft_v);
        let mut u = Inputs {
            vent_ratio: [a.vent_ratio_fore, a.vent_ratio_aft],
            ..*previous
        };
        match self.topology {
            Topology::PumpPerTank => u.voltage = [vf, va],
            Topology::SharedPump => {
                if vf > 0.0 {
                    u.selector = Tank::Fore;
                } else if va > 0.0 {
                    u.selector = Tank::Aft;
                }
                u.voltage = [vf.max(va), 0.0];
            }
        }
        u
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vbs_telemetry::output_map::pwm;

    fn shared() -> Link {
        Link::from_params(&Params::demo_platform().unwrap())
    }

    fn per_tank() -> Link {
        Link::from_params(&Params::notional().unwrap())
    }

    #[test]
    fn the_selector_is_a_two_way_valve_at_1500_us() {
        let l = shared();
        for (us, fore) in [
            (1100.0, false),
            (1499.0, false),
            (1500.0, true),
            (1900.0, true),
        ] {
            let f = l.fractions_of_pwm(|n| (n == 10).then_some(us));
            assert_eq!(f.selects_fore(), fore, "{us} µs");
            let u = l.inputs(&f);
            assert_eq!(u.selector == Tank::Fore, fore, "{us} µs");
        }
        // Not reported: aft (the valve's boot position).
        assert!(!l.fractions_of_pwm(|_| None).selects_fore());
    }

    #[test]
    fn fractions_and_inputs_are_each_others_inverse() {
        for l in [shared(), per_tank()] {
            let f = Fractions {
                pump: [
                    0.25,
                    if l.topology == Topology::PumpPerTank {
                        0.75
                    } else {
                        0.0
                    },
                ],
                selector: if l.topology == Topology::SharedPump {
                    1.0
                } else {
                    0.0
                },
                vent: [0.5, 0.125],
            };
            let back = l.fractions(&l.inputs(&f));
            for (a, b) in [
                (back.pump[0], f.pump[0]),
                (back.pump[1], f.pump[1]),
                (back.selector, f.selector),
                (back.vent[0], f.vent[0]),
                (back.vent[1], f.vent[1]),
            ] {
                assert!((a - b).abs() < 1e-15, "{a} vs {b} ({:?})", l.topology);
            }
        }
    }

    #[test]
    fn the_shared_pumps_voltage_is_echoed_on_the_selected_tank_and_read_back() {
        let l = shared();
        let mut f = Fractions::default();
        assert!(l.set_servo(&mut f, 9, pwm(0.5)));
        assert!(l.set_servo(&mut f, 10, 1900.0));
        assert!(l.set_servo(&mut f, 11, 1900.0));
        assert!(!l.set_servo(&mut f, 13, 1900.0), "13 drives nothing here");
        let a = l.echo_of_fractions(&f);
        assert!((a.voltage_fore_v - 0.5 * l.supply_v).abs() < 1e-12);
        assert_eq!(a.voltage_aft_v, 0.0);
        assert_eq!((a.pump_throttle, a.selector), (Some(0.5), Some(1.0)));
        assert!((a.vent_ratio_fore - l.vent_ratio_max).abs() < 1e-18);
        assert!(a.pump_fore.is_none() && a.pump_aft.is_none());
        let u = l.inputs_of_echo(&a, &Inputs::default());
        assert_eq!(u, l.inputs(&f));
        // The simulated echo of those inputs: physical fields exactly the inputs.
        let e = l.echo(&u);
        assert_eq!(e.voltage_fore_v, u.voltage[0]);
        assert_eq!(e.vent_ratio_fore, u.vent_ratio[0]);
        // Pump off: the selector read back is the previous one.
        f.pump[0] = 0.0;
        let off = l.inputs_of_echo(&l.echo_of_fractions(&f), &u);
        assert_eq!((off.voltage, off.selector), ([0.0, 0.0], Tank::Fore));
    }

    #[test]
    fn a_pump_per_tank_has_two_throttles_and_no_selector() {
        let l = per_tank();
        let f = l.fractions_of_pwm(|n| match n {
            9 => Some(1900.0),
            10 => Some(1500.0),
            _ => None,
        });
        let a = l.echo_of_fractions(&f);
        assert_eq!(a.voltage_fore_v, l.supply_v);
        assert!((a.voltage_aft_v - 0.5 * l.supply_v).abs() < 1e-12);
        assert_eq!(
            (a.pump_fore, a.pump_aft, a.selector),
            (Some(1.0), Some(0.5), None)
        );
        assert_eq!(l.inputs_of_echo(&a, &Inputs::default()), l.inputs(&f));
    }
}
