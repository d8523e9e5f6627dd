//! The controller: `new(&Params, Design)` and `step(&Measurement, &Setpoint) -> Command`, its
//! state serialisable (docs/model.md §13).

use crate::law::{Cascade, CascadeTuning, Demand};
use crate::observer::{Observer, ObserverTuning};
use crate::pid::{Pid, PidGains};
use crate::plant::Plant;
use crate::servo::{Servo, ServoTuning, Why};
use crate::types::{Command, Measurement, Setpoint};
use serde::{Deserialize, Serialize};
use vbs_model::params::{Params, Tank};
use vbs_model::vehicle::VehicleError;

/// Which law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum LawKind {
    /// The project's: the model-based cascade with its observer and the energy-aware servo.
    #[default]
    Vbs,
    /// The plain PID baseline.
    Pid,
}

impl LawKind {
    /// Its name on the command line (`vbs`, `pid`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Vbs => "vbs",
            Self::Pid => "pid",
        }
    }
}

impl std::str::FromStr for LawKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "vbs" => Ok(Self::Vbs),
            "pid" => Ok(Self::Pid),
            other => Err(format!(
                "\"{other}\": unknown controller (allowed: vbs, the project's law; pid, the plain PID baseline)"
            )),
        }
    }
}

/// How the controller is designed: the law, its rate, the water it starts with, and the
/// tunings (each derived from the params by [`Design::for_params`] unless given).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Design {
    /// The law.
    pub law: LawKind,
    /// Control period [s] (the step's `dt`).
    pub period_s: f64,
    /// The water in the tanks at the start `[fore, aft]` [m³].
    pub initial_water: [f64; 2],
    /// The observer's noise model.
    pub observer: ObserverTuning,
    /// The cascade's tuning (law `vbs`).
    pub cascade: CascadeTuning,
    /// The PID's gains (law `pid`).
    pub pid: PidGains,
    /// The water servo of law `vbs`.
    pub servo: ServoTuning,
    /// The water servo of law `pid` (plain: a small dead band, no energy-aware pulses).
    pub pid_servo: ServoTuning,
}

/// Why a design is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// The params do not describe a vehicle.
    #[error(transparent)]
    Vehicle(#[from] VehicleError),
    /// A value of the design is out of range.
    #[error("{0}")]
    Invalid(String),
}

impl Design {
    /// The design for a vehicle's params, law `law`, at `rate_hz`, starting with the params'
    /// `initial_fill` in both tanks.
    pub fn for_params(p: &Params, law: LawKind, rate_hz: f64) -> Result<Self, DesignError> {
        let plant = Plant::from_params(p)?;
        let h = p.actuator.initial_fill * p.actuator.tank_volume;
        let pid_servo = ServoTuning {
            pump_dead_band_m3: 0.02e-6,
            vent_dead_band_m3: 0.02e-6,
            stop_fraction: 0.5,
            pump_time_s: 0.5,
            vent_time_s: 0.5,
            min_start_factor: 1.5,
            min_voltage_v: 0.0,
            ..ServoTuning::default()
        };
        Ok(Self {
            law,
            period_s: 1.0 / rate_hz,
            initial_water: [h, h],
            observer: ObserverTuning::default(),
            cascade: CascadeTuning::for_plant(&plant),
            pid: PidGains::for_plant(&plant),
            servo: ServoTuning::default(),
            pid_servo,
        })
    }

    /// The same design starting with fills `fill` `[fore, aft]` of tanks of `tank_volume`.
    pub fn with_initial_fill(mut self, fill: [f64; 2], tank_volume: f64) -> Self {
        self.initial_water = [fill[0] * tank_volume, fill[1] * tank_volume];
        self
    }
}

/// The controller's dynamic state (serialisable: what an FMU saves).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// The observer.
    pub observer: Observer,
    /// The cascade (law `vbs`).
    pub cascade: Cascade,
    /// The PID (law `pid`).
    pub pid: Pid,
    /// The water servo.
    pub servo: Servo,
    /// The command in force since the last step.
    pub command: Command,
    /// Time since the start [s].
    pub t_s: f64,
    /// The last demand.
    pub demand: Demand,
    /// What the servo did last.
    pub why: Why,
}

/// What the controller knows and did at its last step (for logs: `/vbs/control`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Status {
    /// Estimated depth [m], descent rate [m/s], unmodelled buoyancy β [N].
    pub heave: [f64; 3],
    /// Estimated pitch [rad], rate [rad/s], unmodelled moment μ [N m].
    pub pitch: [f64; 3],
    /// Estimated water `[fore, aft]` [m³].
    pub water: [f64; 2],
    /// Water targets `[fore, aft]` [m³].
    pub target: [f64; 2],
    /// The vertical force asked for [N], down positive.
    pub force_n: f64,
    /// The references (law `vbs`): depth [m], its speed [m/s], pitch [rad].
    pub reference: [f64; 3],
    /// Why the servo did what it did.
    pub why: Why,
}

/// The controller.
#[derive(Debug, Clone)]
pub struct Controller {
    plant: Plant,
    design: Design,
    state: State,
}

impl Controller {
    /// The controller of the vehicle `params` with design `design`.
    pub fn new(params: &Params, design: Design) -> Result<Self, DesignError> {
        if !(design.period_s.is_finite() && design.period_s > 0.0 && design.period_s <= 1.0) {
            return Err(DesignError::Invalid(format!(
                "control period {} s (allowed: 0 < period <= 1 s, i.e. a rate of at least 1 Hz)",
                design.period_s
            )));
        }
        let plant = Plant::from_params(params)?;
        let vt = plant.tank_volume;
        if design.initial_water.iter().any(|w| !(0.0..vt).contains(w)) {
            return Err(DesignError::Invalid(format!(
                "initial water {:?} m^3 (allowed: 0 <= each < the tank volume {vt} m^3)",
                design.initial_water
            )));
        }
        let state = State {
            observer: Observer::new(design.initial_water, &design.observer),
            cascade: Cascade::new(),
            pid: Pid::new(),
            servo: Servo::new(Tank::Aft),
            command: Command::default(),
            t_s: 0.0,
            demand: Demand {
                water: design.initial_water,
                force_n: 0.0,
            },
            why: Why::Holding,
        };
        Ok(Self {
            plant,
            design,
            state,
        })
    }

    /// One control step, a period after the last: take in the measurement, return the command
    /// to hold until the next step.
    pub fn step(&mut self, m: &Measurement, sp: &Setpoint) -> Command {
        let dt = self.design.period_s;
        let st = &mut self.state;
        st.t_s += dt;
        st.observer
            .step(&self.plant, &self.design.observer, dt, &st.command, m);
        if !st.observer.started {
            // Nothing is known of the vehicle yet: everything stays off.
            st.command = Command::off(st.servo.selector);
            return st.command;
        }
        let (demand, servo) = match self.design.law {
            LawKind::Vbs => (
                st.cascade
                    .demand(&self.plant, &self.design.cascade, &st.observer, sp, dt),
                &self.design.servo,
            ),
            LawKind::Pid => (
                st.pid
                    .demand(&self.plant, &self.design.pid, &st.observer, m, sp, dt),
                &self.design.pid_servo,
            ),
        };
        let (cmd, why) = st
            .servo
            .command(&self.plant, servo, &st.observer, demand.water, dt);
        st.demand = demand;
        st.why = why;
        st.command = cmd;
        cmd
    }

    /// What it knows and did at its last step.
    pub fn status(&self) -> Status {
        let st = &self.state;
        Status {
            heave: st.observer.heave,
            pitch: st.observer.pitch,
            water: st.observer.water,
            target: st.demand.water,
            force_n: st.demand.force_n,
            reference: [st.cascade.z_ref, st.cascade.v_ref, st.cascade.theta_ref],
            why: st.why,
        }
    }

    /// The dynamic state (to save).
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Restore a saved state (of a controller of the same params and design).
    pub fn set_state(&mut self, state: State) {
        self.state = state;
    }

    /// The design.
    pub fn design(&self) -> &Design {
        &self.design
    }

    /// The plant it was designed from.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }
}
