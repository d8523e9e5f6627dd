//! The whole vehicle in motion: the body of [`crate::vehicle`] with two actuators, in either
//! topology — a pump per tank (the notional vehicle) or one pump whose flow a selector valve
//! directs to one tank (the pool prototype) — integrated monolithically.
//!
//! State (`STATES` = 14): `[X, Z, θ, u, w, q, ω₀, i₀, Vw_fore, ω₁, i₁, Vw_aft, ∫E₀i₀, ∫E₁i₁]`.
//! Pump 0 feeds the fore tank (or, shared, the selected tank); pump 1 feeds the aft tank (and
//! stays at rest with a shared pump). The two energies are quadratures.

use crate::actuator::{
    Actuator, EventKind, Feed, MotorEval, PUMP_SLOTS, PumpModes, Rotor, TANK_SLOTS, TankModes,
};
use crate::events::EventRecord;
use crate::ode::{Dynamics, Matrix, Options, Stats, Vector};
use crate::params::{Params, Tank, Topology};
use crate::sim::{Flow, Grid, Hybrid, SimError, cut_voltage};
use crate::surface::{self, MAX_SPHERES};
use crate::vehicle::{Body, FloatError, VehicleError};
use crate::words::{Reader, Words};

mod jacobian;
mod run;

pub use run::{Change, Plan, RunResult, Sample, Start, run};

/// Number of states.
pub const STATES: usize = 14;
/// Number of states the right-hand side depends on (the rest are the energy quadratures).
pub const FEEDBACK: usize = 12;
/// Index of X [m].
pub const X: usize = 0;
/// Index of the depth Z [m].
pub const Z: usize = 1;
/// Index of the pitch θ [rad].
pub const THETA: usize = 2;
/// Index of u [m/s].
pub const U: usize = 3;
/// Index of w [m/s].
pub const W: usize = 4;
/// Index of q [rad/s].
pub const Q: usize = 5;
/// Index of pump p's speed: `OMEGA0 + 3 p`.
pub const OMEGA0: usize = 6;
/// Index of pump p's current: `CURRENT0 + 3 p`.
pub const CURRENT0: usize = 7;
/// Index of tank k's water volume: `VOLUME0 + 3 k` (k = 0 fore, 1 aft).
pub const VOLUME0: usize = 8;
/// Index of pump p's electrical energy: `ENERGY0 + p`.
pub const ENERGY0: usize = 12;

/// See [`Dynamics::elimination_order`] for [`Vehicle`].
const ELIMINATION_ORDER: [usize; STATES] = [
    CURRENT0,
    OMEGA0,
    CURRENT0 + 3,
    OMEGA0 + 3,
    X,
    Z,
    THETA,
    U,
    W,
    Q,
    VOLUME0,
    VOLUME0 + 3,
    ENERGY0,
    ENERGY0 + 1,
];

/// Event slots: pumps (2 × 2), tanks (2 × 3), surface crossings of the fore tank, the aft
/// tank and the CB, the spheres' wet/dry kinks (2 × [`MAX_SPHERES`]) and the hull's fore and
/// aft corners meeting the floor (docs/model.md §7.9).
pub const SLOTS: usize = 2 * PUMP_SLOTS + 2 * TANK_SLOTS + 3 + 2 * MAX_SPHERES + 2;
const TANK_SLOT0: usize = 2 * PUMP_SLOTS;
const SURFACE_SLOT0: usize = TANK_SLOT0 + 2 * TANK_SLOTS;
const KINK_SLOT0: usize = SURFACE_SLOT0 + 3;
const FLOOR_SLOT0: usize = KINK_SLOT0 + 2 * MAX_SPHERES;
/// The surface slot of the CB (its crossings are the `surface` events; the tanks' are kinks of
/// their ambient pressure, located but not reported).
const CB: usize = 2;

/// Index of a tank in `[fore, aft]` arrays.
pub fn tank_index(t: Tank) -> usize {
    match t {
        Tank::Fore => 0,
        Tank::Aft => 1,
    }
}

const TANKS: [Tank; 2] = [Tank::Fore, Tank::Aft];

/// The vehicle's inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// Pump voltages [V]: `[fore, aft]` with a pump per tank; `[pump, 0]` with a shared pump.
    pub voltage: [f64; 2],
    /// Vent area ratios `[fore, aft]` [1].
    pub vent_ratio: [f64; 2],
    /// Which tank the shared pump feeds (ignored with a pump per tank). Aft at boot.
    pub selector: Tank,
    /// Remove a pump's voltage at its stall (docs/model.md §3), per pump.
    pub cut_at_stall: [bool; 2],
}

impl Default for Inputs {
    fn default() -> Self {
        Self {
            voltage: [0.0; 2],
            vent_ratio: [0.0; 2],
            selector: Tank::Aft,
            cut_at_stall: [false; 2],
        }
    }
}

/// The discrete state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Modes {
    /// Pumps 0 and 1.
    pub pumps: [PumpModes; 2],
    /// Tanks fore and aft.
    pub tanks: [TankModes; 2],
    /// Above the surface (Z < 0): fore tank, aft tank, CB.
    pub above: [bool; 3],
    /// Each sphere's `[top, bottom]` under water (the free surface's kinks).
    pub wet: [[bool; 2]; MAX_SPHERES],
    /// The hull's `[fore, aft]` corner in the floor (its normal force acts).
    pub floor: [bool; 2],
}

/// The coupled system: body, actuators, topology, inputs and modes.
#[derive(Debug, Clone)]
pub struct Vehicle {
    /// The body.
    pub body: Body,
    /// The fore tank's actuator (its tank, and its pump, or the shared pump).
    pub act: Actuator,
    /// The aft tank's actuator (its tank, and its pump with a pump per tank).
    pub act_aft: Actuator,
    /// Pump per tank or shared.
    pub topology: Topology,
    /// Inputs in force.
    pub inputs: Inputs,
    /// Modes in force.
    pub modes: Modes,
    /// Events so far.
    pub events: Vec<EventRecord>,
}

/// Outputs at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleOutputs {
    /// Depth of each tank `[fore, aft]` [m].
    pub tank_depth: [f64; 2],
    /// Fill fraction `[fore, aft]`.
    pub fill: [f64; 2],
    /// Tank pressure `[fore, aft]` [Pa].
    pub tank_pressure: [f64; 2],
    /// Net water flow into each tank [m³/s].
    pub flow: [f64; 2],
    /// Motor current attributed to each tank (the shared pump's to the tank it feeds) [A].
    pub current: [f64; 2],
    /// Motor voltage attributed to each tank [V].
    pub voltage: [f64; 2],
    /// Pump speed attributed to each tank [rad/s].
    pub pump_speed: [f64; 2],
    /// Whether the pump feeding each tank is stalled.
    pub stalled: [bool; 2],
    /// `dZ/dt` in the earth frame [m/s].
    pub heave_velocity: f64,
    /// CG forward of the CB [m].
    pub xg: f64,
    /// CG below the CB [m].
    pub zg: f64,
    /// Electrical energy drawn by all pumps [J].
    pub energy: f64,
    /// The floor's normal force on the hull, both corners [N] (0 off the floor).
    pub floor_force: f64,
}

impl Vehicle {
    /// The vehicle of a parameter set, at rest, inputs off.
    pub fn from_params(p: &Params) -> Result<Self, VehicleError> {
        let act = Actuator::from_params(p);
        Ok(Self {
            body: Body::from_params(p)?,
            act,
            act_aft: act,
            topology: p.actuator.topology,
            inputs: Inputs::default(),
            modes: Modes::default(),
            events: Vec::new(),
        })
    }

    /// The actuator of tank (or pump) `k`: 0 fore, 1 aft.
    #[inline]
    pub fn actuator(&self, k: usize) -> &Actuator {
        if k == 0 { &self.act } else { &self.act_aft }
    }

    /// The tank pump `p` feeds, if any.
    #[inline]
    pub fn destination(&self, pump: usize) -> Option<usize> {
        match (self.topology, pump) {
            (Topology::PumpPerTank, p) => Some(p),
            (Topology::SharedPump, 0) => Some(tank_index(self.inputs.selector)),
            (Topology::SharedPump, _) => None,
        }
    }

    /// The pump feeding tank `k`, if any.
    #[inline]
    pub fn feeder(&self, k: usize) -> Option<usize> {
        (0..2).find(|&p| self.destination(p) == Some(k))
    }

    /// A rest state at depth `z`, pitch `theta` and fills `[fore, aft]`.
    pub fn rest_state(&self, z: f64, theta: f64, fill: [f64; 2]) -> Vector<STATES> {
        let mut y = Vector::<STATES>::zeros();
        y[Z] = z;
        y[THETA] = theta;
        y[VOLUME0] = fill[0] * self.act.tank_volume;
        y[VOLUME0 + 3] = fill[1] * self.act_aft.tank_volume;
        y
    }

    /// The tank volumes `[fore, aft]` [m³].
    pub fn tank_volumes(&self) -> [f64; 2] {
        [self.act.tank_volume, self.act_aft.tank_volume]
    }

    /// At rest floating at the surface with fills `fill` (see [`Start::floating`]).
    pub fn floating_start(&self, fill: [f64; 2]) -> Result<Start, FloatError> {
        Start::floating(&self.body, self.tank_volumes(), fill)
    }

    /// The rest state a run starts from: `start`'s depth and fills, and its pitch or else the
    /// static pitch of those fills.
    pub fn start_state(&self, start: &Start) -> Vector<STATES> {
        let water = [
            start.fill[0] * self.act.tank_volume,
            start.fill[1] * self.act_aft.tank_volume,
        ];
        let pitch = start.pitch.unwrap_or_else(|| self.body.static_pitch(water));
        self.rest_state(start.depth, pitch, start.fill)
    }

    #[inline]
    fn water(y: &Vector<STATES>) -> [f64; 2] {
        [y[VOLUME0], y[VOLUME0 + 3]]
    }

    #[inline]
    fn feeds(&self, y: &Vector<STATES>) -> ([f64; 2], [Feed; 2]) {
        let (s, c) = y[THETA].sin_cos();
        self.feeds_at(y, s, c)
    }

    /// [`Vehicle::feeds`] with the pitch given as `(sin θ, cos θ)`.
    #[inline]
    fn feeds_at(&self, y: &Vector<STATES>, s: f64, c: f64) -> ([f64; 2], [Feed; 2]) {
        let zt = self.body.tank_depths_at(y[Z], s, c);
        let vw = Self::water(y);
        (
            zt,
            [self.act.feed(vw[0], zt[0]), self.act_aft.feed(vw[1], zt[1])],
        )
    }

    #[inline]
    fn motors(&self, y: &Vector<STATES>, feeds: &[Feed; 2]) -> [Option<MotorEval>; 2] {
        let mut out = [None; 2];
        for (p, o) in out.iter_mut().enumerate() {
            if let Some(k) = self.destination(p) {
                *o = Some(self.actuator(p).motor(
                    &self.modes.pumps[p],
                    self.inputs.voltage[p],
                    y[OMEGA0 + 3 * p],
                    y[CURRENT0 + 3 * p],
                    feeds[k],
                ));
            }
        }
        out
    }

    #[inline]
    fn inflows(&self, motors: &[Option<MotorEval>; 2]) -> [f64; 2] {
        let mut inflow = [0.0; 2];
        for (p, m) in motors.iter().enumerate() {
            if let (Some(m), Some(k)) = (m, self.destination(p)) {
                inflow[k] += m.flow;
            }
        }
        inflow
    }

    /// Derived outputs at state `y`.
    pub fn outputs(&self, y: &Vector<STATES>) -> VehicleOutputs {
        let (zt, feeds) = self.feeds(y);
        let motors = self.motors(y, &feeds);
        let inflow = self.inflows(&motors);
        let mut out = VehicleOutputs {
            tank_depth: zt,
            fill: [0.0; 2],
            tank_pressure: [feeds[0].pg, feeds[1].pg],
            flow: [0.0; 2],
            current: [0.0; 2],
            voltage: [0.0; 2],
            pump_speed: [0.0; 2],
            stalled: [false; 2],
            heave_velocity: Body::kinematics(y[THETA], [y[U], y[W], y[Q]])[1],
            xg: 0.0,
            zg: 0.0,
            energy: y[ENERGY0] + y[ENERGY0 + 1],
            floor_force: 0.0,
        };
        let vw = Self::water(y);
        for k in 0..2 {
            out.fill[k] = vw[k] / self.actuator(k).tank_volume;
            out.flow[k] = self
                .actuator(k)
                .tank(
                    &self.modes.tanks[k],
                    self.inputs.vent_ratio[k],
                    feeds[k],
                    inflow[k],
                )
                .0;
            if let Some(p) = self.feeder(k) {
                out.current[k] = y[CURRENT0 + 3 * p];
                out.voltage[k] = self.inputs.voltage[p];
                out.pump_speed[k] = y[OMEGA0 + 3 * p];
                let pm = &self.modes.pumps[p];
                out.stalled[k] =
                    pm.stalled || (pm.rotor == Rotor::Held && self.inputs.voltage[p] > 0.0);
            }
        }
        let mp = self.body.mass_properties(vw);
        out.xg = mp.xg;
        out.zg = mp.zg;
        if let Some(f) = &self.body.floor {
            let (s, c) = y[THETA].sin_cos();
            let n = f.normal_forces(y[Z], s, c, [y[U], y[W], y[Q]], self.modes.floor);
            out.floor_force = n[0] + n[1];
        }
        out
    }

    /// Whether the hull rests on (touches) the floor: a corner is in it.
    pub fn on_floor(&self) -> bool {
        self.modes.floor[0] || self.modes.floor[1]
    }

    /// How far the hull's lowest corner is above the floor at the start `start` [m]
    /// (negative: into it); None in open water.
    pub fn floor_clearance(&self, start: &Start) -> Option<f64> {
        let f = self.body.floor.as_ref()?;
        let y = self.start_state(start);
        let (s, c) = y[THETA].sin_cos();
        let d = f.penetrations(y[Z], s, c);
        Some(-d[0].max(d[1]))
    }
}

impl Dynamics<STATES, SLOTS> for Vehicle {
    fn rhs(&self, y: &Vector<STATES>, dy: &mut Vector<STATES>) {
        let (s, c) = y[THETA].sin_cos();
        let (_, feeds) = self.feeds_at(y, s, c);
        let motors = self.motors(y, &feeds);
        let inflow = self.inflows(&motors);
        for p in 0..2 {
            let (dw, di) = motors[p].map_or((0.0, 0.0), |m| (m.domega, m.di));
            dy[OMEGA0 + 3 * p] = dw;
            dy[CURRENT0 + 3 * p] = di;
            dy[ENERGY0 + p] = self.inputs.voltage[p] * y[CURRENT0 + 3 * p];
        }
        for k in 0..2 {
            dy[VOLUME0 + 3 * k] = self
                .actuator(k)
                .tank(
                    &self.modes.tanks[k],
                    self.inputs.vent_ratio[k],
                    feeds[k],
                    inflow[k],
                )
                .0;
        }
        let nu = [y[U], y[W], y[Q]];
        let mp = self.body.mass_properties(Self::water(y));
        let acc = self
            .body
            .accelerations_in_contact(&mp, y[Z], s, c, nu, self.modes.floor);
        let kin = Body::kinematics_at(s, c, nu);
        dy[X] = kin[0];
        dy[Z] = kin[1];
        dy[THETA] = kin[2];
        dy[U] = acc[0];
        dy[W] = acc[1];
        dy[Q] = acc[2];
    }

    fn scales(&self) -> Vector<STATES> {
        let [w0, i0, v0] = self.act.scales();
        let [w1, i1, v1] = self.act_aft.scales();
        let (e0, e1) = (
            self.act.nominal_voltage * i0,
            self.act_aft.nominal_voltage * i1,
        );
        Vector::<STATES>::from([1.0, 1.0, 1.0, 0.1, 0.1, 0.1, w0, i0, v0, w1, i1, v1, e0, e1])
    }

    fn feedback_states(&self) -> usize {
        FEEDBACK
    }

    /// Each pump's current and speed first, then the body, then the tanks' water: a motor
    /// touches the rest only through its tank's pressures (the depth, the pitch, the water),
    /// so eliminating it first fills nothing in and the factors stay sparse. The water goes
    /// last so that a tank whose bladder is empty (its row is the diagonal alone) is never
    /// swapped into another row by the pivoting: its stages stay exactly 0, and so does its
    /// water, as with the states' own order.
    fn elimination_order(&self) -> Option<[usize; STATES]> {
        Some(ELIMINATION_ORDER)
    }

    /// Analytic (`maneuver::jacobian`): no right-hand-side evaluations.
    fn jacobian(&self, y: &Vector<STATES>, f0: &Vector<STATES>, jac: &mut Matrix<STATES>) -> u64 {
        self.analytic_jacobian(y, f0, jac);
        0
    }

    fn event_functions(&self, y: &Vector<STATES>, g: &mut [f64; SLOTS]) {
        let (s, c) = y[THETA].sin_cos();
        let (zt, feeds) = self.feeds_at(y, s, c);
        for p in 0..2 {
            let gs = &mut g[PUMP_SLOTS * p..PUMP_SLOTS * (p + 1)];
            match self.destination(p) {
                Some(k) => self.actuator(p).pump_event_functions(
                    &self.modes.pumps[p],
                    self.inputs.voltage[p],
                    y[OMEGA0 + 3 * p],
                    y[CURRENT0 + 3 * p],
                    feeds[k],
                    gs,
                ),
                None => gs.fill(1.0),
            }
        }
        let motors = self.motors(y, &feeds);
        let inflow = self.inflows(&motors);
        for k in 0..2 {
            self.actuator(k).tank_event_functions(
                &self.modes.tanks[k],
                self.inputs.vent_ratio[k],
                y[VOLUME0 + 3 * k],
                feeds[k],
                inflow[k],
                &mut g[TANK_SLOT0 + TANK_SLOTS * k..TANK_SLOT0 + TANK_SLOTS * (k + 1)],
            );
        }
        for (j, d) in [zt[0], zt[1], y[Z]].into_iter().enumerate() {
            g[SURFACE_SLOT0 + j] = if self.modes.above[j] { -d } else { d };
        }
        surface::kink_functions(
            &self.body.spheres,
            &self.modes.wet,
            y[Z],
            s,
            c,
            &mut g[KINK_SLOT0..FLOOR_SLOT0],
        );
        match &self.body.floor {
            Some(f) => {
                let d = f.penetrations(y[Z], s, c);
                for j in 0..2 {
                    g[FLOOR_SLOT0 + j] = if self.modes.floor[j] { d[j] } else { -d[j] };
                }
            }
            None => g[FLOOR_SLOT0..].fill(1.0),
        }
    }
}

impl Hybrid<STATES, SLOTS> for Vehicle {
    type Inputs = Inputs;
    type Modes = Modes;

    fn inputs(&self) -> Inputs {
        self.inputs
    }

    fn modes(&self) -> Modes {
        self.modes
    }

    fn restore(&mut self, modes: Modes, inputs: Inputs) {
        self.modes = modes;
        self.inputs = inputs;
    }

    fn events(&self) -> &[EventRecord] {
        &self.events
    }

    fn events_mut(&mut self) -> &mut Vec<EventRecord> {
        &mut self.events
    }

    fn resolve(&mut self, t: f64, previous: Option<(Modes, Inputs)>, y: &mut Vector<STATES>) {
        let (zt, feeds) = self.feeds(y);
        for p in 0..2 {
            let k = self.destination(p);
            let mut omega = y[OMEGA0 + 3 * p];
            self.modes.pumps[p] = match k {
                Some(k) => self.actuator(p).resolve_pump(
                    previous.as_ref().map(|(m, u)| (&m.pumps[p], u.voltage[p])),
                    self.inputs.voltage[p],
                    &mut omega,
                    y[CURRENT0 + 3 * p],
                    feeds[k],
                ),
                None => PumpModes::default(),
            };
            y[OMEGA0 + 3 * p] = omega;
        }
        let motors = self.motors(y, &feeds);
        let inflow = self.inflows(&motors);
        for k in 0..2 {
            let mut vw = y[VOLUME0 + 3 * k];
            let (tm, warnings) = self.actuator(k).resolve_tank(
                previous.as_ref().map(|(m, _)| &m.tanks[k]),
                self.inputs.vent_ratio[k],
                &mut vw,
                zt[k],
                inflow[k],
            );
            y[VOLUME0 + 3 * k] = vw;
            self.modes.tanks[k] = tm;
            for kind in warnings {
                self.events.push(EventRecord {
                    t,
                    kind,
                    tank: Some(TANKS[k]),
                });
            }
        }
        // Inputs do not move the body: only a start reads the surface modes off the pose.
        if previous.is_none() {
            for (j, d) in [zt[0], zt[1], y[Z]].into_iter().enumerate() {
                self.modes.above[j] = d < 0.0;
            }
            let (s, c) = y[THETA].sin_cos();
            self.modes.wet = surface::wetness(&self.body.spheres, y[Z], s, c);
            self.modes.floor = match &self.body.floor {
                Some(f) => f.penetrations(y[Z], s, c).map(|d| d > 0.0),
                None => [false; 2],
            };
        }
    }

    fn on_event(&mut self, slot: usize, t: f64, y: &mut Vector<STATES>) -> Flow {
        let (zt, feeds) = self.feeds(y);
        if slot < TANK_SLOT0 {
            let (p, s) = (slot / PUMP_SLOTS, slot % PUMP_SLOTS);
            let Some(k) = self.destination(p) else {
                return Flow::Continue;
            };
            let mut omega = y[OMEGA0 + 3 * p];
            let act = *self.actuator(p);
            let kind = act.handle_pump_event(
                s,
                &mut self.modes.pumps[p],
                &mut omega,
                y[CURRENT0 + 3 * p],
                feeds[k],
            );
            y[OMEGA0 + 3 * p] = omega;
            if let Some(kind) = kind {
                self.events.push(EventRecord {
                    t,
                    kind,
                    tank: Some(TANKS[k]),
                });
                if kind == EventKind::Stall && self.inputs.cut_at_stall[p] {
                    let mut cut = self.inputs;
                    cut.voltage[p] = 0.0;
                    cut_voltage(self, t, cut, Some(TANKS[k]), y);
                }
            }
        } else if slot < SURFACE_SLOT0 {
            let (k, s) = (
                (slot - TANK_SLOT0) / TANK_SLOTS,
                (slot - TANK_SLOT0) % TANK_SLOTS,
            );
            let motors = self.motors(y, &feeds);
            let inflow = self.inflows(&motors);
            let mut vw = y[VOLUME0 + 3 * k];
            let act = *self.actuator(k);
            let kind = act.handle_tank_event(
                s,
                &mut self.modes.tanks[k],
                self.inputs.vent_ratio[k],
                &mut vw,
                zt[k],
                inflow[k],
            );
            y[VOLUME0 + 3 * k] = vw;
            if let Some(kind) = kind {
                self.events.push(EventRecord {
                    t,
                    kind,
                    tank: Some(TANKS[k]),
                });
            }
        } else if slot < KINK_SLOT0 {
            let j = slot - SURFACE_SLOT0;
            self.modes.above[j] = !self.modes.above[j];
            if j == CB {
                self.events.push(EventRecord {
                    t,
                    kind: EventKind::Surface,
                    tank: None,
                });
            }
        } else if slot < FLOOR_SLOT0 {
            let (n, side) = ((slot - KINK_SLOT0) / 2, (slot - KINK_SLOT0) % 2);
            self.modes.wet[n][side] = !self.modes.wet[n][side];
        } else {
            // A corner meets or leaves the floor; the hull touches down when the first goes
            // in and lifts off when the last comes out.
            let before = self.on_floor();
            let j = slot - FLOOR_SLOT0;
            self.modes.floor[j] = !self.modes.floor[j];
            // The other corner may cross at the same instant (a level hull touching down):
            // the integrator locates one slot at a time and would not see the other's
            // crossing from a restart where its function has already changed sign.
            if let Some(f) = &self.body.floor {
                let (s, c) = y[THETA].sin_cos();
                let d = f.penetrations(y[Z], s, c)[1 - j];
                let g = if self.modes.floor[1 - j] { d } else { -d };
                if g < 0.0 {
                    self.modes.floor[1 - j] = !self.modes.floor[1 - j];
                }
            }
            if self.on_floor() != before {
                self.events.push(EventRecord {
                    t,
                    kind: EventKind::Floor,
                    tank: None,
                });
            }
        }
        Flow::Continue
    }
}

impl Words for Modes {
    fn put(&self, out: &mut Vec<f64>) {
        self.pumps.put(out);
        self.tanks.put(out);
        self.above.put(out);
        self.wet.put(out);
        self.floor.put(out);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        Some(Self {
            pumps: Words::take(r)?,
            tanks: Words::take(r)?,
            above: Words::take(r)?,
            wet: Words::take(r)?,
            floor: Words::take(r)?,
        })
    }
}

impl Words for Inputs {
    fn put(&self, out: &mut Vec<f64>) {
        out.extend(self.voltage);
        out.extend(self.vent_ratio);
        self.selector.put(out);
        self.cut_at_stall.put(out);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        let mut voltage = [0.0; 2];
        for v in &mut voltage {
            *v = r.finite().filter(|v| *v >= 0.0)?;
        }
        let mut vent_ratio = [0.0; 2];
        for k in &mut vent_ratio {
            *k = r.finite().filter(|k| (0.0..1.0).contains(k))?;
        }
        Some(Self {
            voltage,
            vent_ratio,
            selector: Words::take(r)?,
            cut_at_stall: Words::take(r)?,
        })
    }
}

/// The vehicle advanced step by step by a caller that owns the clock (an FMU's doStep, the
/// virtual prototype's real-time loop): see [`crate::sim::Stepper`].
pub type Stepper = crate::sim::Stepper<Vehicle, STATES, SLOTS>;

impl Stepper {
    /// Start `vehicle` at `start` with inputs `inputs` at t = 0.
    pub fn new(
        mut vehicle: Vehicle,
        start: Start,
        inputs: Inputs,
        opts: Options,
    ) -> Result<Self, SimError> {
        let y = vehicle.start_state(&start);
        vehicle.inputs = inputs;
        Self::start(vehicle, 0.0, y, opts)
    }

    /// Derived outputs at `t` (in the last step).
    pub fn outputs_at(&self, t: f64) -> VehicleOutputs {
        self.at(t, |v, y| v.outputs(y))
    }

    /// The events up to `t`.
    pub fn events_until(&self, t: f64) -> impl Iterator<Item = &EventRecord> {
        self.system.events.iter().take_while(move |e| e.t <= t)
    }
}

#[cfg(test)]
mod stepper_tests {
    use super::*;
    use crate::params::Params;
    use crate::scenario::Scenario;

    /// Polling a Stepper at any interval gives the batch run's trajectory, and an input
    /// change at a past time rewinds correctly.
    #[test]
    fn stepper_agrees_with_the_batch_run() {
        let p = Params::notional().unwrap();
        let plan = Scenario::named(&p, "pitch").unwrap().plan;
        let v = Vehicle::from_params(&p).unwrap();
        let batch = run(
            v.clone(),
            &plan,
            Options::with_rtol(1e-8),
            Some(0.5),
            |_| {},
        )
        .unwrap();
        for dt in [0.001, 0.05, 0.5] {
            let mut s = Stepper::new(
                v.clone(),
                plan.start,
                plan.initial,
                Options::with_rtol(1e-8),
            )
            .unwrap();
            let mut k = 0u64;
            for b in &batch.samples {
                while (k as f64) * dt < b.t - 1e-12 {
                    k += 1;
                    s.cover(k as f64 * dt).unwrap();
                }
                s.cover(b.t).unwrap();
                let y = s.state_at(b.t);
                assert!(
                    (y[Z] - b.y[Z]).abs() < 1e-9,
                    "dt {dt} t {}: {} vs {}",
                    b.t,
                    y[Z],
                    b.y[Z]
                );
                assert!((y[THETA] - b.y[THETA]).abs() < 1e-9);
            }
            let kinds: Vec<_> = s.system.events.iter().map(|e| e.kind).collect();
            let batch_kinds: Vec<_> = batch.events.iter().map(|e| e.kind).collect();
            assert_eq!(kinds, batch_kinds, "dt {dt}");
        }
    }

    /// docs/model.md §7.8: a neutral vehicle made 0.1 N heavier at t = 1 s by the external
    /// buoyancy sinks at the terminal velocity of the heave drag, `√(F / (½ ρ Cdn π l d/4))`,
    /// and not before the change. In open water: its 59 s at 5.8 cm/s would take it 3.4 m
    /// down, through the pool prototype's floor.
    #[test]
    fn an_external_buoyancy_step_sinks_a_neutral_vehicle_at_its_terminal_velocity() {
        let p = Params::demo_platform().unwrap();
        let mut v = Vehicle::from_params(&p).unwrap();
        v.body.floor = None;
        let h = v.body.neutral_water_volume() / (v.tank_volumes()[0] + v.tank_volumes()[1]);
        let start = Start {
            depth: 1.5,
            pitch: Some(v.body.static_pitch([h * 250e-6; 2])),
            fill: [h, h],
        };
        let mut s = Stepper::new(v, start, Inputs::default(), Options::with_rtol(1e-8)).unwrap();
        s.cover(1.0).unwrap();
        assert!((s.state_at(1.0)[Z] - 1.5).abs() < 1e-9, "neutral: it stays");
        s.change_system(1.0, |v| v.body.external_buoyancy = -0.1)
            .unwrap();
        s.cover(60.0).unwrap();
        let rate = s.outputs_at(60.0).heave_velocity;
        let k = 0.5 * 1000.0 * 1.2 * std::f64::consts::PI * 0.64 * 0.1 / 4.0;
        let terminal = (0.1 / k).sqrt();
        assert!(
            (rate - terminal).abs() < 1e-3 * terminal,
            "{rate} vs {terminal}"
        );
        // Back to neutral: the drag stops it.
        s.change_system(60.0, |v| v.body.external_buoyancy = 0.0)
            .unwrap();
        s.cover(400.0).unwrap();
        assert!(s.outputs_at(400.0).heave_velocity.abs() < 2e-3);
    }

    /// The notional vehicle at rest 5 m deep, 0.4 full, and the fore pump at 12 V.
    fn pumping_fore() -> (Vehicle, Start, Inputs) {
        let p = Params::notional().unwrap();
        let start = Start {
            depth: 5.0,
            pitch: None,
            fill: [0.4, 0.4],
        };
        let on = Inputs {
            voltage: [12.0, 0.0],
            ..Inputs::default()
        };
        (Vehicle::from_params(&p).unwrap(), start, on)
    }

    #[test]
    fn an_input_change_in_the_past_rewinds() {
        let (v, start, on) = pumping_fore();
        let off = Inputs::default();
        // Reference: the batch run switching off at 10 s.
        let plan = Plan {
            start,
            initial: on,
            changes: vec![Change {
                t: 10.0,
                inputs: off,
            }],
            duration: 20.0,
        };
        let batch = run(v.clone(), &plan, Options::with_rtol(1e-8), None, |_| {}).unwrap();
        let mut s = Stepper::new(v, start, on, Options::with_rtol(1e-8)).unwrap();
        s.cover(10.0).unwrap();
        assert!(s.horizon() >= 10.0);
        s.set_inputs(10.0, off).unwrap();
        s.cover(20.0).unwrap();
        let y = s.state_at(20.0);
        assert!(
            (y[Z] - batch.last.y[Z]).abs() < 1e-6,
            "{} vs {}",
            y[Z],
            batch.last.y[Z]
        );
        assert!((y[VOLUME0] - batch.last.y[VOLUME0]).abs() < 1e-6 * 250e-6);
    }

    /// Inputs can be set back to the start of the integrator's last step and no further:
    /// before it the state is no longer known, so the change is refused (it used to be
    /// applied to the state clamped to that start) and the stepper is left as it was.
    #[test]
    fn inputs_before_the_last_step_are_refused() {
        let (v, start, on) = pumping_fore();
        let mut s = Stepper::new(v, start, on, Options::with_rtol(1e-8)).unwrap();
        s.cover(10.0).unwrap();
        let earliest = s.earliest_change();
        assert!(earliest < 10.0 && earliest > 0.0, "{earliest}");
        let (horizon, y) = (s.horizon(), s.state_at(s.horizon()));
        for t in [earliest - 1e-3, 0.0, f64::NAN] {
            let err = s.set_inputs(t, Inputs::default()).unwrap_err();
            assert!(
                matches!(err, SimError::InputsTooLate { earliest: e, .. } if e == earliest),
                "{err}"
            );
            assert!(err.to_string().contains("the start of its last step"));
            assert_eq!(s.horizon(), horizon);
            assert_eq!(s.state_at(horizon), y);
            assert_eq!(s.system.inputs, on);
        }
        // At the start of the last step: taken, the run goes back there.
        s.set_inputs(earliest, Inputs::default()).unwrap();
        assert_eq!(s.horizon(), earliest);
        // After that restart only the horizon itself can take a change.
        assert_eq!(s.earliest_change(), earliest);
        assert!(s.set_inputs(earliest - 1e-9, on).is_err());
        s.set_inputs(earliest + 1.0, on).unwrap();
        assert_eq!(s.horizon(), earliest);
    }
}
