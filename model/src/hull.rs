//! The bare hull driven from outside: the body with the tanks' water masses as inputs (from
//! actuator models), for co-simulation. State `[X, Z, θ, u, w, q]`. Event slots: the CB
//! crossing the surface (the `surface` event) and the spheres' wet/dry kinks (located, not
//! reported).

use crate::events::{EventKind, EventRecord};
use crate::ode::{Dynamics, Options, Vector};
use crate::sim::{Flow, Hybrid, SimError, Stepper};
use crate::surface::{self, MAX_SPHERES};
use crate::vehicle::Body;
use crate::words::{Reader, Words};

/// Number of states of a [`HullRun`].
pub const HULL_STATES: usize = 6;
/// Number of event slots of a [`HullRun`]: the surface, then two kinks a sphere.
pub const HULL_SLOTS: usize = 1 + 2 * MAX_SPHERES;

/// A [`HullRun`] advanced by a caller's clock.
pub type HullStepper = Stepper<HullRun, HULL_STATES, HULL_SLOTS>;

/// Where the hull is with respect to the surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct HullModes {
    /// The CB is above the surface (Z < 0).
    pub above: bool,
    /// Each sphere's `[top, bottom]` under water.
    pub wet: [[bool; 2]; MAX_SPHERES],
}

impl Words for HullModes {
    fn put(&self, out: &mut Vec<f64>) {
        self.above.put(out);
        self.wet.put(out);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        Some(Self {
            above: Words::take(r)?,
            wet: Words::take(r)?,
        })
    }
}

/// The hull with its inputs and modes.
#[derive(Debug, Clone)]
pub struct HullRun {
    /// The body.
    pub body: Body,
    /// Water mass in each tank `[fore, aft]` [kg].
    pub water_mass: [f64; 2],
    /// Modes.
    pub modes: HullModes,
    /// Events so far.
    pub events: Vec<EventRecord>,
}

impl HullRun {
    /// A hull at rest at `depth` and `pitch` with water masses `water_mass`.
    pub fn stepper(
        body: Body,
        water_mass: [f64; 2],
        depth: f64,
        pitch: f64,
        opts: Options,
    ) -> Result<HullStepper, SimError> {
        let mut y = Vector::<HULL_STATES>::zeros();
        y[1] = depth;
        y[2] = pitch;
        let sys = Self {
            body,
            water_mass,
            modes: HullModes::default(),
            events: Vec::new(),
        };
        Stepper::start(sys, 0.0, y, opts)
    }

    /// Water volumes from the masses.
    #[inline]
    pub fn water(&self) -> [f64; 2] {
        [
            self.water_mass[0] / self.body.rho,
            self.water_mass[1] / self.body.rho,
        ]
    }
}

impl Dynamics<HULL_STATES, HULL_SLOTS> for HullRun {
    fn rhs(&self, y: &Vector<HULL_STATES>, dy: &mut Vector<HULL_STATES>) {
        let nu = [y[3], y[4], y[5]];
        let acc = self.body.accelerations(self.water(), y[1], y[2], nu);
        let kin = Body::kinematics(y[2], nu);
        for k in 0..3 {
            dy[k] = kin[k];
            dy[3 + k] = acc[k];
        }
    }

    fn scales(&self) -> Vector<HULL_STATES> {
        Vector::<HULL_STATES>::from([1.0, 1.0, 1.0, 0.1, 0.1, 0.1])
    }

    fn event_functions(&self, y: &Vector<HULL_STATES>, g: &mut [f64; HULL_SLOTS]) {
        g[0] = if self.modes.above { -y[1] } else { y[1] };
        let (s, c) = y[2].sin_cos();
        surface::kink_functions(&self.body.spheres, &self.modes.wet, y[1], s, c, &mut g[1..]);
    }
}

impl Hybrid<HULL_STATES, HULL_SLOTS> for HullRun {
    type Inputs = [f64; 2];
    type Modes = HullModes;

    fn inputs(&self) -> [f64; 2] {
        self.water_mass
    }

    fn modes(&self) -> HullModes {
        self.modes
    }

    fn restore(&mut self, modes: HullModes, inputs: [f64; 2]) {
        self.modes = modes;
        self.water_mass = inputs;
    }

    fn resolve(
        &mut self,
        _t: f64,
        previous: Option<(HullModes, [f64; 2])>,
        y: &mut Vector<HULL_STATES>,
    ) {
        // New water masses do not move the hull: only a start reads the modes off the pose.
        if previous.is_none() {
            let (s, c) = y[2].sin_cos();
            self.modes = HullModes {
                above: y[1] < 0.0,
                wet: surface::wetness(&self.body.spheres, y[1], s, c),
            };
        }
    }

    fn on_event(&mut self, slot: usize, t: f64, _y: &mut Vector<HULL_STATES>) -> Flow {
        if slot == 0 {
            self.modes.above = !self.modes.above;
            self.events.push(EventRecord {
                t,
                kind: EventKind::Surface,
                tank: None,
            });
        } else {
            let (n, side) = ((slot - 1) / 2, (slot - 1) % 2);
            self.modes.wet[n][side] = !self.modes.wet[n][side];
        }
        Flow::Continue
    }

    fn events(&self) -> &[EventRecord] {
        &self.events
    }

    fn events_mut(&mut self) -> &mut Vec<EventRecord> {
        &mut self.events
    }
}
