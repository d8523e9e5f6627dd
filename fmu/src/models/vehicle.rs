//! VbsVehicle: the notional vehicle, both actuators and the 3-DOF body, monolithic.

use super::actuator::{
    Limits, TankOut, TankOutRefs, buoyancy_change, vent_ratio_input, voltage_input,
};
use super::model::{
    FmuModel, LoggedEvent, Model, Saturated, drain_events, options, stepper_methods,
};
use super::table::{Table, bit, group};
use crate::vars::{
    Causality, Var, actuator_outputs, actuator_parameters, body_parameters, environment_parameters,
    supply_parameter,
};
use vbs_model::actuator::Actuator;
use vbs_model::maneuver::{
    ENERGY0, Inputs, Q, Start, Stepper, THETA, U, VOLUME0, Vehicle, W, X, Z,
};
use vbs_model::params::{Params, Rule, Tank, Topology};
use vbs_model::vehicle::Body;
use vbs_model::words::Reader;

/// The sides, in the order of the model's arrays.
const SIDES: [&str; 2] = ["fore", "aft"];

/// The variable table.
pub fn variables(p: &Params) -> Vec<Var> {
    let mut v = Vec::new();
    for side in SIDES {
        let prefix = format!("{side}.");
        v.push(voltage_input(
            &prefix,
            &format!("Motor voltage of the {side} pump"),
        ));
        v.push(vent_ratio_input(
            &prefix,
            &format!("Vent area ratio of the {side} tank"),
        ));
    }
    v.extend(body_outputs());
    for side in SIDES {
        v.extend(actuator_outputs(&format!("{side}.")));
        v.push(Var::output(
            format!("{side}.depth"),
            Some("m"),
            format!("Depth of the {side} tank"),
        ));
    }
    v.extend(start_parameters(p));
    for side in [Tank::Fore, Tank::Aft] {
        v.extend(actuator_parameters(Some(side), p));
    }
    v.extend(environment_parameters(p, true));
    // Added later: last, so that the value references of the others stay.
    for side in [Tank::Fore, Tank::Aft] {
        v.extend(supply_parameter(Some(side), p));
    }
    v.extend(body_parameters(p));
    v.push(Var::bool_parameter(
        "shared_pump",
        p.actuator.topology == Topology::SharedPump,
        "One pump for both tanks, its flow directed by the selector valve (the pool prototype's topology); false: a pump per tank (the notional vehicle's). With a shared pump it is the fore side's motor and pump parameters (fore.*) that describe it",
    ));
    v.push(Var::int_input(
        "selector",
        (0, 1),
        SELECTOR_AT_BOOT,
        "The tank the shared pump feeds: 1 fore, 0 aft (at boot: aft), as the selector column of vbs simulate's CSV and the selector servo. The pump runs at the larger of fore.voltage and aft.voltage (a controller puts it on the side it feeds and 0 on the other); ignored with a pump per tank",
    ));
    v
}

/// `selector` at boot: the aft tank (the model's default), 0.
pub const SELECTOR_AT_BOOT: i32 = 0;

/// The tank of a `selector` value: 1 fore, 0 aft (as vbs simulate's CSV and the selector
/// servo say it, docs/interfaces.md; the table allows only 0 and 1).
pub fn selector_tank(x: f64) -> Tank {
    if x == 1.0 { Tank::Fore } else { Tank::Aft }
}

/// The `selector` value of a tank (the inverse of [`selector_tank`]).
pub fn selector_value(t: Tank) -> f64 {
    match t {
        Tank::Fore => 1.0,
        Tank::Aft => 0.0,
    }
}

/// The outputs of the body (shared with VbsHull).
pub fn body_outputs() -> Vec<Var> {
    vec![
        Var::output("x", Some("m"), "Horizontal position X (earth frame)"),
        Var::output(
            "depth",
            Some("m"),
            "Depth Z of the centre of buoyancy (earth frame, down)",
        ),
        Var::output("pitch", Some("rad"), "Pitch angle theta, nose up > 0").display("deg"),
        Var::output("u", Some("m/s"), "Surge velocity (body frame)"),
        Var::output("w", Some("m/s"), "Heave velocity (body frame, down)"),
        Var::output("q", Some("rad/s"), "Pitch rate").display("deg/s"),
        Var::output(
            "xg",
            Some("m"),
            "Centre of gravity forward of the centre of buoyancy",
        ),
        Var::output(
            "zg",
            Some("m"),
            "Centre of gravity below the centre of buoyancy",
        ),
        Var::output("heave_velocity", Some("m/s"), "dZ/dt in the earth frame"),
    ]
}

/// initial_depth, initial_pitch, trim_initial_pitch (shared with VbsHull).
pub fn start_parameters(p: &Params) -> Vec<Var> {
    let depth = p
        .scenarios
        .get("pitch")
        .and_then(|t| t.get("initial_depth"))
        .and_then(|v| v.as_float())
        .unwrap_or(5.0);
    vec![
        Var::parameter(
            "initial_depth",
            Some("m"),
            depth,
            "Initial depth of the centre of buoyancy",
        )
        .range(Rule::Finite),
        Var::parameter(
            "initial_pitch",
            Some("rad"),
            0.0,
            "Initial pitch (ignored while trim_initial_pitch is true)",
        )
        .display("deg")
        .range(Rule::Finite),
        Var::bool_parameter(
            "trim_initial_pitch",
            true,
            "Start at the static pitch of the initial water (initial_pitch ignored)",
        ),
        Var::bool_parameter(
            "initial_floating",
            false,
            "Start at rest floating at the surface, at the stable floating equilibrium of the initial water (initial_depth, initial_pitch and trim_initial_pitch ignored)",
        ),
    ]
}

/// The floating start of `body` with water `vw`, or the error the master sees.
pub fn floating_pose(body: &Body, vw: [f64; 2]) -> Result<(f64, f64), String> {
    body.floating_equilibrium(vw)
        .map_err(|e| format!("initial_floating: {e}"))
}

group!(
    /// The inputs of one side of VbsVehicle.
    SideIn, SideInRefs, Causality::Input; voltage, vent_ratio
);

group!(
    /// The outputs of the body (VbsVehicle's and VbsHull's).
    BodyOut, BodyOutRefs, Causality::Output;
    x, depth, pitch, u, w, q, xg, zg, heave_velocity,
);

group!(
    /// The depth of one tank (VbsVehicle's and VbsHull's `fore.depth`, `aft.depth`).
    TankDepth, TankDepthRefs, Causality::Output; depth
);

/// One side's value references.
#[derive(Debug, Clone, Copy)]
struct SideRefs {
    prefix: &'static str,
    inputs: SideInRefs,
    tank: TankOutRefs,
    depth: TankDepthRefs,
}

/// How the inputs reach the vehicle: each side's, and with a shared pump the selector's.
#[derive(Debug, Clone, Copy)]
struct InputMap {
    sides: [SideRefs; 2],
    limits: [Limits; 2],
    /// The value reference of `selector` when the pump is shared.
    shared: Option<usize>,
}

impl InputMap {
    /// The model's inputs: with a pump per tank, each side's voltage and vent; with a shared
    /// pump, the larger of the two voltages on the pump (within the fore side's supply),
    /// feeding the tank of `selector`.
    fn inputs(&self, values: &[f64]) -> Inputs {
        let mut u = Inputs::default();
        for (k, side) in self.sides.iter().enumerate() {
            let s = side.inputs.read(values);
            let applied = self.limits[k].apply(s.voltage, s.vent_ratio);
            u.voltage[k] = applied.voltage;
            u.vent_ratio[k] = applied.vent_ratio;
        }
        if let Some(sel) = self.shared {
            let [f, a] = self.sides.map(|s| s.inputs.read(values).voltage);
            u.voltage = [self.limits[0].apply(f.max(a), 0.0).voltage, 0.0];
            u.selector = selector_tank(values[sel]);
        }
        u
    }
}

/// The built model.
#[derive(Debug, Clone)]
pub struct VehicleFmu {
    /// The vehicle and its integrator.
    pub stepper: Stepper,
    vw0: [f64; 2],
    body: BodyOutRefs,
    map: InputMap,
}

impl FmuModel for VehicleFmu {
    fn build(table: &Table<'_>) -> Result<Self, String> {
        let mut pf = table.params(Some(Tank::Fore))?;
        let mut pa = table.params(Some(Tank::Aft))?;
        let shared = table.flag("shared_pump")?;
        let topology = if shared {
            Topology::SharedPump
        } else {
            Topology::PumpPerTank
        };
        pf.actuator.topology = topology;
        pa.actuator.topology = topology;
        let mut vehicle = Vehicle::from_params(&pf).map_err(|e| e.to_string())?;
        vehicle.act_aft = Actuator::from_params(&pa);
        let limits = [Limits::of(&pf), Limits::of(&pa)];
        let fill = [pf.actuator.initial_fill, pa.actuator.initial_fill];
        let start = if table.flag("initial_floating")? {
            let vw = [
                fill[0] * vehicle.act.tank_volume,
                fill[1] * vehicle.act_aft.tank_volume,
            ];
            let (depth, pitch) = floating_pose(&vehicle.body, vw)?;
            Start {
                depth,
                pitch: Some(pitch),
                fill,
            }
        } else {
            Start {
                depth: table.value("initial_depth")?,
                pitch: if table.flag("trim_initial_pitch")? {
                    None
                } else {
                    Some(table.value("initial_pitch")?)
                },
                fill,
            }
        };
        // The tanks within their rating at the start (after the pose: a start without one
        // is refused for that first).
        table.check_start(&pf, Some(Tank::Fore))?;
        table.check_start(&pa, Some(Tank::Aft))?;
        let vw0 = [
            fill[0] * vehicle.act.tank_volume,
            fill[1] * vehicle.act_aft.tank_volume,
        ];
        let side = |prefix: &'static str| -> Result<SideRefs, String> {
            Ok(SideRefs {
                prefix,
                inputs: SideInRefs::resolve(table, prefix)?,
                tank: TankOutRefs::resolve(table, prefix)?,
                depth: TankDepthRefs::resolve(table, prefix)?,
            })
        };
        let map = InputMap {
            sides: [side("fore.")?, side("aft.")?],
            limits,
            shared: if shared {
                Some(table.vr("selector", Causality::Input)?)
            } else {
                None
            },
        };
        let u = map.inputs(table.values());
        let stepper = Stepper::new(vehicle, start, u, options()).map_err(|e| e.to_string())?;
        Ok(Self {
            stepper,
            vw0,
            body: BodyOutRefs::resolve(table, "")?,
            map,
        })
    }

    fn set_inputs(&mut self, t: f64, values: &[f64]) -> Result<(), String> {
        let u = self.map.inputs(values);
        self.stepper.set_inputs(t, u).map_err(|e| e.to_string())
    }

    fn saturated(&self, values: &[f64]) -> Vec<Saturated> {
        let mut out = Vec::new();
        let m = &self.map;
        let Some(sel) = m.shared else {
            for (side, limits) in m.sides.iter().zip(&m.limits) {
                let s = side.inputs.read(values);
                out.extend(limits.beyond(side.prefix, s.voltage, s.vent_ratio));
            }
            return out;
        };
        // Each tank's own vent valve; the one pump within the fore side's supply.
        for (side, limits) in m.sides.iter().zip(&m.limits) {
            let s = side.inputs.read(values);
            out.extend(limits.beyond(side.prefix, 0.0, s.vent_ratio));
        }
        let volts = m.sides.map(|s| s.inputs.read(values).voltage);
        let k = usize::from(volts[1] > volts[0]);
        out.extend(
            m.limits[0]
                .beyond(m.sides[k].prefix, volts[k], 0.0)
                .into_iter()
                .map(|mut b| {
                    b.text = b.text.replace(
                        &format!("{}supply_voltage", m.sides[k].prefix),
                        "fore.supply_voltage (the shared pump's)",
                    );
                    b
                }),
        );
        let fed = selector_tank(values[sel]);
        let other = usize::from(fed == Tank::Fore);
        if volts[other] > 0.0 {
            let input = format!("{}voltage", m.sides[other].prefix);
            out.push(Saturated {
                text: format!(
                    "{input} = {} while selector = {} feeds the {fed} tank: the shared pump runs at the larger of fore.voltage and aft.voltage ({} V) into the {fed} tank (said once)",
                    volts[other],
                    values[sel],
                    volts[0].max(volts[1])
                ),
                input: format!("{input} (selector)"),
            });
        }
        out
    }

    stepper_methods!();

    fn outputs(&self, t: f64, values: &mut [f64]) {
        let (o, y) = self.stepper.at(t, |v, y| (v.outputs(y), *y));
        let body = BodyOut {
            x: y[X],
            depth: y[Z],
            pitch: y[THETA],
            u: y[U],
            w: y[W],
            q: y[Q],
            xg: o.xg,
            zg: o.zg,
            heave_velocity: o.heave_velocity,
        };
        self.body.write(&body, values);
        for (k, side) in self.map.sides.iter().enumerate() {
            let act = self.stepper.system.actuator(k);
            let vw = y[VOLUME0 + 3 * k];
            let tank = TankOut {
                water_volume: vw,
                fill_fraction: o.fill[k],
                flow_rate: o.flow[k],
                tank_pressure: o.tank_pressure[k],
                current: o.current[k],
                pump_speed: o.pump_speed[k],
                buoyancy_change: buoyancy_change(act, vw, self.vw0[k]),
                water_mass: act.rho * vw,
                power: o.voltage[k] * o.current[k],
                energy: y[ENERGY0 + k],
                stalled: bit(o.stalled[k]),
            };
            side.tank.write(&tank, values);
            side.depth.write(
                &TankDepth {
                    depth: o.tank_depth[k],
                },
                values,
            );
        }
    }
}
