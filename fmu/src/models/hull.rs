//! VbsHull: the vehicle body alone, water masses in, pose and each tank's depth out — the
//! stand-in for an external vehicle simulator in co-simulation with two VbsActuators.

use super::model::{FmuModel, LoggedEvent, Model, drain_events, options, stepper_methods};
use super::table::{Table, group};
use super::vehicle::{
    BodyOut, BodyOutRefs, TankDepth, TankDepthRefs, body_outputs, floating_pose, start_parameters,
};
use crate::vars::{Causality, Var, body_parameters, environment_parameters};
use vbs_model::hull::HullStepper;
use vbs_model::params::{Params, Rule};
use vbs_model::vehicle::{Body, HullRun};
use vbs_model::words::Reader;

/// The variable table.
pub fn variables(p: &Params) -> Vec<Var> {
    // Both tanks of the notional vehicle start at its initial fill: 0.1 kg each.
    let w0 = p.environment.rho * p.actuator.initial_fill * p.actuator.tank_volume;
    let (wf, wa) = (w0, w0);
    let mut v = vec![
        Var {
            start: Some(wf),
            ..Var::input(
                "fore.water_mass",
                Some("kg"),
                "Water mass in the fore tank (from its actuator)",
            )
            .range(Rule::NonNegative)
        },
        Var {
            start: Some(wa),
            ..Var::input(
                "aft.water_mass",
                Some("kg"),
                "Water mass in the aft tank (from its actuator)",
            )
            .range(Rule::NonNegative)
        },
    ];
    v.extend(body_outputs());
    v.push(Var::output(
        "fore.depth",
        Some("m"),
        "Depth of the fore tank (to its actuator)",
    ));
    v.push(Var::output(
        "aft.depth",
        Some("m"),
        "Depth of the aft tank (to its actuator)",
    ));
    v.extend(start_parameters(p));
    v.push(
        Var::parameter(
            "initial_fore_water_mass",
            Some("kg"),
            wf,
            "Water mass in the fore tank for the initial trim, and the input's value until set",
        )
        .range(Rule::NonNegative),
    );
    v.push(
        Var::parameter(
            "initial_aft_water_mass",
            Some("kg"),
            wa,
            "Water mass in the aft tank for the initial trim, and the input's value until set",
        )
        .range(Rule::NonNegative),
    );
    v.extend(environment_parameters(p, false));
    // Added later: last, so that the value references of the others stay.
    v.extend(body_parameters(p));
    v
}

group!(
    /// The input of one side of VbsHull.
    WaterIn, WaterInRefs, Causality::Input; water_mass
);

/// The built model.
#[derive(Debug, Clone)]
pub struct HullFmu {
    /// The body and its integrator.
    pub stepper: HullStepper,
    inputs: [WaterInRefs; 2],
    body: BodyOutRefs,
    depths: [TankDepthRefs; 2],
}

impl HullFmu {
    fn masses(&self, values: &[f64]) -> [f64; 2] {
        self.inputs.map(|r| r.read(values).water_mass)
    }
}

impl FmuModel for HullFmu {
    /// Built from the parameters and inputs; an input the master has not set takes its
    /// initial water mass.
    fn build(table: &Table<'_>) -> Result<Self, String> {
        let p = table.params(None)?;
        let body = Body::from_params(&p).map_err(|e| e.to_string())?;
        let initial = [
            table.value("initial_fore_water_mass")?,
            table.value("initial_aft_water_mass")?,
        ];
        let inputs = [
            WaterInRefs::resolve(table, "fore.")?,
            WaterInRefs::resolve(table, "aft.")?,
        ];
        let mut mass = [0.0; 2];
        for k in 0..2 {
            mass[k] = if table.is_set(inputs[k].water_mass) {
                inputs[k].read(table.values()).water_mass
            } else {
                initial[k]
            };
        }
        let vw0 = [
            initial[0] / p.environment.rho,
            initial[1] / p.environment.rho,
        ];
        let (depth, pitch) = if table.flag("initial_floating")? {
            floating_pose(&body, vw0)?
        } else if table.flag("trim_initial_pitch")? {
            (table.value("initial_depth")?, body.static_pitch(vw0))
        } else {
            (table.value("initial_depth")?, table.value("initial_pitch")?)
        };
        let stepper =
            HullRun::stepper(body, mass, depth, pitch, options()).map_err(|e| e.to_string())?;
        Ok(Self {
            stepper,
            inputs,
            body: BodyOutRefs::resolve(table, "")?,
            depths: [
                TankDepthRefs::resolve(table, "fore.")?,
                TankDepthRefs::resolve(table, "aft.")?,
            ],
        })
    }

    fn set_inputs(&mut self, t: f64, values: &[f64]) -> Result<(), String> {
        let mass = self.masses(values);
        self.stepper.set_inputs(t, mass).map_err(|e| e.to_string())
    }

    stepper_methods!();

    fn outputs(&self, t: f64, values: &mut [f64]) {
        let (y, mp, tanks) = self.stepper.at(t, |h, y| {
            (
                *y,
                h.body.mass_properties(h.water()),
                h.body.tank_depths(y[1], y[2]),
            )
        });
        let body = BodyOut {
            x: y[0],
            depth: y[1],
            pitch: y[2],
            u: y[3],
            w: y[4],
            q: y[5],
            xg: mp.xg,
            zg: mp.zg,
            heave_velocity: Body::kinematics(y[2], [y[3], y[4], y[5]])[1],
        };
        self.body.write(&body, values);
        for (refs, depth) in self.depths.iter().zip(tanks) {
            refs.write(&TankDepth { depth }, values);
        }
    }
}
