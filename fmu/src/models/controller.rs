//! VbsController: the depth and pitch controller of `vbs-control` (docs/model.md §13) as a
//! sampled controller FMU — measurements and setpoints in, the actuator commands out, each
//! named as the VbsVehicle variable it connects to, so that a master wires the two by name.
//!
//! Sampling, as `vbs simulate`'s closed loop does it (vbs-control's `closed_loop`): the
//! controller steps at `k × period` from the start; at each step it reads the inputs in force
//! at that instant (the depth every `depth_sample_period`, pitch and pitch rate every
//! `attitude_sample_period`, the pump current every step) and its command holds until the
//! next. The command of the step at the FMU's time follows the inputs set at that time (direct
//! feedthrough), so a master that sets the measurement and then reads the command, as a
//! Gauss–Seidel master does, closes the loop without a delay; the step is taken for good when
//! a doStep leaves that instant. A communication step of one `period` reproduces `vbs
//! simulate`; a longer one holds the measurements over it.

use super::model::{FmuModel, LoggedEvent, Model};
use super::table::{Table, group};
use crate::vars::{
    Causality, Var, actuator_parameters, body_parameters, environment_parameters, supply_parameter,
};
use vbs_control::{Command, Controller, Design, LawKind, Measurement, Setpoint};
use vbs_model::params::{Params, Rule, Topology};
use vbs_model::words::Reader;

/// The control period of `vbs simulate`'s closed loop [s].
pub const PERIOD_S: f64 = 1.0 / vbs_control::hold::CONTROL_RATE_HZ;

/// The variable table.
pub fn variables(p: &Params) -> Vec<Var> {
    let mut v = vec![
        Var::input(
            "depth",
            Some("m"),
            "Measured depth of the centre of buoyancy (VbsVehicle's depth; read as the pressure sensor reads it: 0 above the surface)",
        ),
        Var::input(
            "pitch",
            Some("rad"),
            "Measured pitch, nose up > 0 (VbsVehicle's pitch)",
        )
        .display("deg"),
        Var::input("q", Some("rad/s"), "Measured pitch rate (VbsVehicle's q)").display("deg/s"),
        Var::input(
            "fore.current",
            Some("A"),
            "Measured current of the fore pump (VbsVehicle's fore.current; with a shared pump the current is attributed to the tank it feeds: the two are summed)",
        ),
        Var::input(
            "aft.current",
            Some("A"),
            "Measured current of the aft pump (VbsVehicle's aft.current)",
        ),
        Var::input(
            "depth_setpoint",
            Some("m"),
            "The depth to hold (of the centre of buoyancy)",
        ),
        Var::input("pitch_setpoint", Some("rad"), "The pitch to hold").display("deg"),
    ];
    for side in ["fore", "aft"] {
        v.push(Var::output(
            format!("{side}.voltage"),
            Some("V"),
            format!("Command: the {side} pump's voltage (with a shared pump: the pump's, on the tank it feeds, 0 on the other); to VbsVehicle's {side}.voltage"),
        ));
        v.push(
            Var::output(
                format!("{side}.vent_ratio"),
                None,
                format!("Command: the {side} vent's area ratio (0 closed … vent_ratio_max); to VbsVehicle's {side}.vent_ratio"),
            )
            .bounds(Some(0.0), Some(1.0)),
        );
    }
    v.push(Var::int_output(
        "selector",
        (0, 1),
        "Command: the tank the shared pump feeds, 1 fore, 0 aft (it moves only while the pump is off); to VbsVehicle's selector",
    ));
    for (name, unit, what) in [
        ("estimated_depth", Some("m"), "The observer's depth"),
        (
            "estimated_descent_rate",
            Some("m/s"),
            "The observer's descent rate (down > 0)",
        ),
        (
            "estimated_buoyancy",
            Some("N"),
            "The observer's unmodelled net buoyancy beta (up > 0)",
        ),
        ("estimated_pitch", Some("rad"), "The observer's pitch"),
        (
            "estimated_moment",
            Some("N.m"),
            "The observer's unmodelled pitch moment mu",
        ),
        (
            "fore.estimated_water",
            Some("m3"),
            "The observer's water in the fore tank",
        ),
        (
            "aft.estimated_water",
            Some("m3"),
            "The observer's water in the aft tank",
        ),
        (
            "fore.water_target",
            Some("m3"),
            "The law's water target for the fore tank",
        ),
        (
            "aft.water_target",
            Some("m3"),
            "The law's water target for the aft tank",
        ),
        (
            "depth_reference",
            Some("m"),
            "The law's depth reference (law vbs)",
        ),
        (
            "pitch_reference",
            Some("rad"),
            "The law's pitch reference (law vbs)",
        ),
    ] {
        let mut var = Var::output(name, unit, what);
        if unit == Some("rad") {
            var = var.display("deg");
        } else if unit == Some("m3") {
            var = var.display("ml");
        }
        v.push(var);
    }
    v.push(
        Var::parameter(
            "period",
            Some("s"),
            PERIOD_S,
            "The control period: the controller steps at k x period from the start (vbs simulate's: 0.05 s, 20 Hz)",
        )
        .bounds(Some(1e-3), Some(1.0)),
    );
    v.push(
        Var::parameter(
            "depth_sample_period",
            Some("s"),
            0.1,
            "How often the depth is measured, rounded to whole periods (the pool vehicle's telemetry: 10 Hz)",
        )
        .range(Rule::Positive),
    );
    v.push(
        Var::parameter(
            "attitude_sample_period",
            Some("s"),
            0.05,
            "How often pitch and pitch rate are measured, rounded to whole periods (20 Hz)",
        )
        .range(Rule::Positive),
    );
    v.push(Var::int_parameter(
        "law",
        (0, 1),
        0,
        "The law: 0 the project's (the model-based cascade with its observer and energy-aware servo), 1 the plain PID baseline (docs/model.md section 13)",
    ));
    v.push(Var::bool_parameter(
        "shared_pump",
        p.actuator.topology == Topology::SharedPump,
        "One pump for both tanks behind a selector valve (as VbsVehicle's shared_pump); false: a pump per tank",
    ));
    for side in ["fore", "aft"] {
        v.push(
            Var::parameter(
                format!("{side}.initial_fill"),
                None,
                p.actuator.initial_fill,
                format!("The {side} tank's fill at the start, as the controller assumes it (VbsVehicle's {side}.initial_fill)"),
            )
            .range(Rule::UnitInterval),
        );
    }
    // The params the controller is designed from: one actuator for both tanks, the
    // environment, the hull and the components (the names of VbsActuator's and VbsVehicle's).
    v.extend(
        actuator_parameters(None, p)
            .into_iter()
            .filter(|v| v.name != "initial_fill"),
    );
    v.extend(supply_parameter(None, p));
    v.extend(environment_parameters(p, true));
    v.extend(body_parameters(p));
    v
}

group!(
    /// The controller's inputs.
    Inputs, InputRefs, Causality::Input;
    depth, pitch, q, fore_current, aft_current, depth_setpoint, pitch_setpoint
);

group!(
    /// The command.
    CommandOut, CommandRefs, Causality::Output;
    fore_voltage, fore_vent_ratio, aft_voltage, aft_vent_ratio, selector
);

group!(
    /// What the controller knows and did.
    StatusOut, StatusRefs, Causality::Output;
    estimated_depth, estimated_descent_rate, estimated_buoyancy, estimated_pitch,
    estimated_moment, fore_estimated_water, aft_estimated_water, fore_water_target,
    aft_water_target, depth_reference, pitch_reference
);

/// The built model.
#[derive(Debug, Clone)]
pub struct ControllerFmu {
    /// The controller as of its last step taken for good.
    ctrl: Controller,
    /// The index of the next step to take (at `next × period`).
    next: u64,
    /// The inputs in force.
    inputs: Inputs,
    period: f64,
    depth_every: u64,
    attitude_every: u64,
    /// ρ g of the controller's params (the depth read as the pressure sensor reads it).
    rho: f64,
    g: f64,
    input_refs: InputRefs,
    command: CommandRefs,
    status: StatusRefs,
}

impl ControllerFmu {
    /// The step at `next × period` on `ctrl`, with the inputs in force.
    fn tick(&self, ctrl: &mut Controller, k: u64) -> Command {
        let u = &self.inputs;
        let mut m = Measurement::default();
        if k.is_multiple_of(self.depth_every) {
            let p = self.rho * self.g * u.depth.max(0.0);
            m.depth_m = Some((p / (self.rho * self.g)).max(0.0));
        }
        if k.is_multiple_of(self.attitude_every) {
            m.pitch_rad = Some(u.pitch);
            m.pitch_rate_rad_s = Some(u.q);
        }
        m.pump_current_a = Some(u.fore_current + u.aft_current);
        let sp = Setpoint {
            depth_m: u.depth_setpoint,
            pitch_rad: u.pitch_setpoint,
        };
        ctrl.step(&m, &sp)
    }

    /// Whether model time `t` is the time of step `k`.
    fn at_tick(&self, k: u64, t: f64) -> bool {
        (k as f64 * self.period - t).abs() <= 1e-9 * self.period
    }
}

impl FmuModel for ControllerFmu {
    fn build(table: &Table<'_>) -> Result<Self, String> {
        let mut p = table.params(None)?;
        p.actuator.topology = if table.flag("shared_pump")? {
            Topology::SharedPump
        } else {
            Topology::PumpPerTank
        };
        let period = table.value("period")?;
        let law = match table.value("law")? {
            1.0 => LawKind::Pid,
            _ => LawKind::Vbs,
        };
        let fill = [
            table.value("fore.initial_fill")?,
            table.value("aft.initial_fill")?,
        ];
        let mut design = Design::for_params(&p, law, 1.0 / period)
            .map_err(|e| format!("the controller's design: {e}"))?
            .with_initial_fill(fill, p.actuator.tank_volume);
        design.period_s = period;
        let ctrl =
            Controller::new(&p, design).map_err(|e| format!("the controller's design: {e}"))?;
        let every = |name: &str| -> Result<u64, String> {
            Ok(((table.value(name)? / period).round() as u64).max(1))
        };
        let input_refs = InputRefs::from_names(
            table,
            &[
                "depth",
                "pitch",
                "q",
                "fore.current",
                "aft.current",
                "depth_setpoint",
                "pitch_setpoint",
            ],
        )?;
        let command = CommandRefs::from_names(
            table,
            &[
                "fore.voltage",
                "fore.vent_ratio",
                "aft.voltage",
                "aft.vent_ratio",
                "selector",
            ],
        )?;
        let status = StatusRefs::from_names(
            table,
            &[
                "estimated_depth",
                "estimated_descent_rate",
                "estimated_buoyancy",
                "estimated_pitch",
                "estimated_moment",
                "fore.estimated_water",
                "aft.estimated_water",
                "fore.water_target",
                "aft.water_target",
                "depth_reference",
                "pitch_reference",
            ],
        )?;
        Ok(Self {
            inputs: input_refs.read(table.values()),
            ctrl,
            next: 0,
            period,
            depth_every: every("depth_sample_period")?,
            attitude_every: every("attitude_sample_period")?,
            rho: p.environment.rho,
            g: p.environment.g,
            input_refs,
            command,
            status,
        })
    }

    fn set_inputs(&mut self, _t: f64, values: &[f64]) -> Result<(), String> {
        self.inputs = self.input_refs.read(values);
        Ok(())
    }

    fn advance(&mut self, t: f64) -> Result<Vec<LoggedEvent>, String> {
        while (self.next as f64) * self.period < t - 1e-9 * self.period {
            let mut ctrl = self.ctrl.clone();
            self.tick(&mut ctrl, self.next);
            self.ctrl = ctrl;
            self.next += 1;
        }
        Ok(Vec::new())
    }

    fn feedthrough(&self) -> bool {
        true
    }

    fn outputs(&self, t: f64, values: &mut [f64]) {
        let pending;
        let ctrl = if self.at_tick(self.next, t) {
            let mut c = self.ctrl.clone();
            self.tick(&mut c, self.next);
            pending = c;
            &pending
        } else {
            &self.ctrl
        };
        let cmd = ctrl.state().command;
        self.command.write(
            &CommandOut {
                fore_voltage: cmd.voltage[0],
                fore_vent_ratio: cmd.vent_ratio[0],
                aft_voltage: cmd.voltage[1],
                aft_vent_ratio: cmd.vent_ratio[1],
                selector: super::vehicle::selector_value(cmd.selector),
            },
            values,
        );
        let s = ctrl.status();
        self.status.write(
            &StatusOut {
                estimated_depth: s.heave[0],
                estimated_descent_rate: s.heave[1],
                estimated_buoyancy: s.heave[2],
                estimated_pitch: s.pitch[0],
                estimated_moment: s.pitch[2],
                fore_estimated_water: s.water[0],
                aft_estimated_water: s.water[1],
                fore_water_target: s.target[0],
                aft_water_target: s.target[1],
                depth_reference: s.reference[0],
                pitch_reference: s.reference[2],
            },
            values,
        );
    }

    fn put_words(&self, out: &mut Vec<f64>) {
        out.push(self.next as f64);
        let u = &self.inputs;
        out.extend([
            u.depth,
            u.pitch,
            u.q,
            u.fore_current,
            u.aft_current,
            u.depth_setpoint,
            u.pitch_setpoint,
        ]);
        let mut bytes = Vec::new();
        // Writing into a Vec cannot fail; an empty state is then refused when read back.
        let _ = ciborium::into_writer(self.ctrl.state(), &mut bytes);
        out.push(bytes.len() as f64);
        for chunk in bytes.chunks(6) {
            let mut w = [0u8; 8];
            w[..chunk.len()].copy_from_slice(chunk);
            out.push(u64::from_le_bytes(w) as f64);
        }
    }

    fn take_words(&mut self, r: &mut Reader<'_>) -> Option<()> {
        let next = r.count()?;
        let mut x = [0.0; 7];
        for v in &mut x {
            *v = r.finite()?;
        }
        let n = r.count()? as usize;
        let mut bytes = Vec::with_capacity(n);
        for _ in 0..n.div_ceil(6) {
            let w = r.count()?;
            if w >= 1 << 48 {
                return None;
            }
            bytes.extend_from_slice(&w.to_le_bytes()[..6]);
        }
        bytes.truncate(n);
        let state: vbs_control::State = ciborium::from_reader(bytes.as_slice()).ok()?;
        self.ctrl.set_state(state);
        self.next = next;
        let [
            depth,
            pitch,
            q,
            fore_current,
            aft_current,
            depth_setpoint,
            pitch_setpoint,
        ] = x;
        self.inputs = Inputs {
            depth,
            pitch,
            q,
            fore_current,
            aft_current,
            depth_setpoint,
            pitch_setpoint,
        };
        Some(())
    }

    fn boxed(&self) -> Model {
        Box::new(self.clone())
    }
}
