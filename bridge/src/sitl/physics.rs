//! The vehicle model as ArduPilot SITL's physics: servo frames in, the state out, no I/O.
//!
//! Each new frame steps the model by 1/frame_rate with the inputs its PWM give through the
//! output map of the parameter set (the rule of the bridge and the virtual prototype:
//! [`crate::decode::LinkModel`]; PWM 0, no pulse, is off). A repeated frame_count is answered
//! again without stepping; a frame_count that goes back is a SITL restart, and the vehicle
//! starts again from its initial state at time 0; a count that jumps ahead (frames lost on the
//! way) is one step all the same, since the firmware's clock is the timestamps sent back.

use super::protocol::{BadFrame, ServoFrame, StateReply, parse_frame};
use crate::decode::LinkModel;
use crate::sim_vehicle::{InitialFill, start_in_pool};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::Distribution;
use vbs_model::maneuver::{Inputs, Q, Stepper, THETA, U, W, X, Z};
use vbs_model::ode::{Dynamics, Options, Vector};
use vbs_model::params::Params;

/// ArduSub SITL's water barometer (AP_Baro_SITL with `SimpleUnderWaterAtmosphere`): the
/// pressure it reads at a depth `d` below its sea level is `P0 + ρ_sea g d`.
pub mod ardusub_barometer {
    /// Its surface pressure, ArduPilot's `SSL_AIR_PRESSURE` [Pa].
    pub const P0_PA: f64 = 101_325.015_76;
    /// Its water density (`seaDensity`, 1.024 g/cm³) [kg/m³].
    pub const RHO: f64 = 1024.0;
    /// Its gravity, ArduPilot's `GRAVITY_MSS` [m/s²].
    pub const G: f64 = 9.806_65;
}

/// What `position` and `velocity` down say.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DownAxis {
    /// The depth at which ArduSub SITL's barometer (sea water from 101325 Pa) reads the pool's
    /// pressure at the CB, `(p_atm + ρ g Z − P0)/(ρ_sea g₀)`, and its rate: the firmware's
    /// sensors then read what the vehicle's do in the params' water (a pool: 2.3 % shallower
    /// than Z). The default.
    #[default]
    Pressure,
    /// The CB's depth Z itself (ArduSub's barometer then reads sea water: 2.4 % deeper in a
    /// pool's depth conversion).
    Depth,
}

/// How the physics starts.
#[derive(Debug, Clone)]
pub struct PhysicsConfig {
    /// The parameters.
    pub params: Params,
    /// Start floating at the surface at the initial fills (else at rest at `initial_depth`).
    pub floating: bool,
    /// The CB's depth at the start, unless floating [m].
    pub initial_depth: f64,
    /// The fills at the start.
    pub initial_fill: InitialFill,
    /// The pool's depth, where its floor is [m] (the virtual prototype's `--pool-depth`).
    pub pool_depth: f64,
    /// What position down is.
    pub down: DownAxis,
    /// Dither position down by one step of SITL's altitude (seeded), or not (None).
    pub dither_seed: Option<u64>,
}

/// SITL keeps the vehicle's altitude as whole centimetres, truncated toward zero
/// (`Aircraft::update_position`: `location.alt = int32(home.alt − 100 · down)`), and its
/// barometers read that altitude: a depth is read `floor(100 d)/100`, on average half a
/// centimetre shallow. Position down sent as `d + STEP · U`, U uniform in [0, 1) afresh each
/// frame, is read `d` on average (E[floor(x + U)] = x), with a standard deviation of at most
/// 5 mm (4.1 mm on average over depths) [m].
pub const ALTITUDE_STEP_M: f64 = 0.01;

/// Why the physics cannot run.
#[derive(Debug, thiserror::Error)]
pub enum PhysicsError {
    /// The vehicle cannot start as asked (its parameters, its fills, no floating equilibrium).
    #[error("{0}")]
    Start(String),
    /// The model failed.
    #[error("the model failed at t = {t:.4} s: {message}")]
    Model {
        /// Physics time.
        t: f64,
        /// The model's words.
        message: String,
    },
}

/// Counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct PhysicsStats {
    /// Frames that stepped the model.
    pub steps: u64,
    /// Repeated frames answered again.
    pub repeated: u64,
    /// Frames missing between two received (counts skipped).
    pub lost: u64,
    /// SITL restarts (frame_count going back).
    pub restarts: u64,
    /// Datagrams that are no frame (counted, ignored).
    pub bad: u64,
}

/// The physics.
pub struct SitlPhysics {
    initial: Stepper,
    stepper: Stepper,
    model: LinkModel,
    down: DownAxis,
    t: f64,
    last: Option<(u32, StateReply)>,
    pwm: Vec<u16>,
    inputs: Inputs,
    dither: Option<ChaCha8Rng>,
    /// Counters.
    pub stats: PhysicsStats,
}

impl SitlPhysics {
    /// The vehicle at time 0, at rest where the configuration says, every output off.
    pub fn new(cfg: &PhysicsConfig) -> Result<Self, PhysicsError> {
        let (vehicle, start) = start_in_pool(
            &cfg.params,
            cfg.floating,
            cfg.initial_depth,
            cfg.initial_fill,
            cfg.pool_depth,
        )
        .map_err(|e| PhysicsError::Start(e.to_string()))?;
        let stepper = Stepper::new(vehicle, start, Inputs::default(), Options::with_rtol(1e-8))
            .map_err(|e| PhysicsError::Model {
                t: 0.0,
                message: e.to_string(),
            })?;
        Ok(Self {
            initial: stepper.clone(),
            stepper,
            model: LinkModel::from_params(&cfg.params, None),
            down: cfg.down,
            t: 0.0,
            last: None,
            pwm: Vec::new(),
            inputs: Inputs::default(),
            dither: cfg.dither_seed.map(ChaCha8Rng::seed_from_u64),
            stats: PhysicsStats::default(),
        })
    }

    /// Physics time [s] (the timestamp of the last reply).
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The model's state now.
    pub fn state(&self) -> Vector<{ vbs_model::maneuver::STATES }> {
        self.stepper.state_at(self.t)
    }

    /// The model's inputs in force.
    pub fn inputs(&self) -> Inputs {
        self.inputs
    }

    /// The PWM of the last frame [µs] (0: no pulse).
    pub fn pwm(&self) -> &[u16] {
        &self.pwm
    }

    /// The pump motor currents now `[fore, aft]` [A] (a shared pump's on the tank it feeds).
    pub fn pump_currents(&self) -> [f64; 2] {
        self.stepper.outputs_at(self.t).current
    }

    /// The tanks' volumes `[fore, aft]` [m³].
    pub fn tank_volumes(&self) -> [f64; 2] {
        self.stepper.system.tank_volumes()
    }

    /// The tanks' fill fractions now `[fore, aft]`.
    pub fn fills(&self) -> [f64; 2] {
        self.stepper.outputs_at(self.t).fill
    }

    /// The pump supply voltage (a full throttle) [V].
    pub fn supply_v(&self) -> f64 {
        self.model.supply_v
    }

    /// The topology's link model.
    pub fn link_model(&self) -> &LinkModel {
        &self.model
    }

    /// A datagram from the firmware: the reply to send back, or why it is none (counted).
    pub fn on_datagram(&mut self, bytes: &[u8]) -> Result<StateReply, PhysicsFault> {
        let frame = parse_frame(bytes).map_err(|e| {
            self.stats.bad += 1;
            PhysicsFault::Bad(e)
        })?;
        self.on_frame(&frame).map_err(PhysicsFault::Model)
    }

    /// A servo frame: step (or not, or restart) and say the state.
    pub fn on_frame(&mut self, f: &ServoFrame) -> Result<StateReply, PhysicsError> {
        match self.last {
            Some((n, reply)) if f.frame_count == n => {
                self.stats.repeated += 1;
                return Ok(reply);
            }
            Some((n, _)) if f.frame_count < n => {
                self.stats.restarts += 1;
                self.stepper = self.initial.clone();
                self.t = 0.0;
                self.inputs = Inputs::default();
            }
            Some((n, _)) => self.stats.lost += u64::from(f.frame_count - n - 1),
            None => {}
        }
        self.pwm.clone_from(&f.pwm);
        let fr = self.model.fractions_of_pwm(|n| f.servo(n));
        let inputs = self.model.inputs(&fr);
        let t0 = self.t;
        let model_err = |t: f64, e: &dyn std::fmt::Display| PhysicsError::Model {
            t,
            message: e.to_string(),
        };
        if inputs != self.inputs {
            self.stepper
                .set_inputs(t0, inputs)
                .map_err(|e| model_err(t0, &e))?;
            self.inputs = inputs;
        }
        let t = t0 + 1.0 / f64::from(f.frame_rate);
        self.stepper.cover(t).map_err(|e| model_err(t, &e))?;
        self.t = t;
        self.stats.steps += 1;
        let mut reply = self.reply();
        if let Some(rng) = self.dither.as_mut() {
            let u: f64 = rand_distr::StandardUniform.sample(rng);
            reply.position[2] += ALTITUDE_STEP_M * u;
        }
        self.last = Some((f.frame_count, reply));
        Ok(reply)
    }

    /// The state now as the firmware is sent it (before any dither of position down).
    pub fn reply(&self) -> StateReply {
        let (y, dy, g) = self.stepper.at(self.t, |v, y| {
            let mut dy = Vector::zeros();
            v.rhs(y, &mut dy);
            (*y, dy, v.body.g)
        });
        let k = kinematics(&y, &dy, g);
        let (down, down_rate) = match self.down {
            DownAxis::Depth => (y[Z], k.velocity_ned[2]),
            DownAxis::Pressure => {
                let env = &self.model;
                let per_m = env.rho * env.g / (ardusub_barometer::RHO * ardusub_barometer::G);
                let offset = (env.p_surface_pa - ardusub_barometer::P0_PA)
                    / (ardusub_barometer::RHO * ardusub_barometer::G);
                (offset + per_m * y[Z], per_m * k.velocity_ned[2])
            }
        };
        StateReply {
            timestamp_s: self.t,
            gyro: [0.0, y[Q], 0.0],
            accel_body: k.specific_force,
            position: [y[X], 0.0, down],
            velocity: [k.velocity_ned[0], 0.0, down_rate],
            attitude: [0.0, y[THETA], 0.0],
        }
    }
}

/// A datagram that gave no reply.
#[derive(Debug, thiserror::Error)]
pub enum PhysicsFault {
    /// Not a servo frame (counted, ignored).
    #[error("not a servo frame: {0}")]
    Bad(BadFrame),
    /// The model failed.
    #[error("{0}")]
    Model(PhysicsError),
}

/// The motion of the body origin (the CB) in the frames the firmware expects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kinematics {
    /// Velocity (north, east, down) [m/s].
    pub velocity_ned: [f64; 3],
    /// The specific force an accelerometer at the origin reads, body axes FRD [m/s²]:
    /// the acceleration `(u̇ + q w, 0, ẇ − q u)` less gravity `(−g sin θ, 0, g cos θ)`.
    pub specific_force: [f64; 3],
}

/// The kinematics of state `y` with derivative `dy` (surge u and heave w along the body's x and
/// z axes, pitch rate q, pitch θ nose up positive; X north, Z down).
pub fn kinematics(
    y: &Vector<{ vbs_model::maneuver::STATES }>,
    dy: &Vector<{ vbs_model::maneuver::STATES }>,
    g: f64,
) -> Kinematics {
    let (s, c) = y[THETA].sin_cos();
    let (u, w, q) = (y[U], y[W], y[Q]);
    Kinematics {
        velocity_ned: [u * c + w * s, 0.0, -u * s + w * c],
        specific_force: [dy[U] + q * w + g * s, 0.0, dy[W] - q * u - g * c],
    }
}
