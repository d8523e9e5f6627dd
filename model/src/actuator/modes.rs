//! The actuator's modes (docs/model.md §3): its event functions, what each event does, and
//! the modes resolved at a start or after an input change.

use super::*;

impl Actuator {
    /// The event functions of a pump's slots (`PUMP_SLOT_*`) into `g[..PUMP_SLOTS]`; each fires
    /// when it crosses from `≥ 0` to `< 0`. Values are normalised to order one.
    pub fn pump_event_functions(
        &self,
        pm: &PumpModes,
        voltage: f64,
        omega: f64,
        i: f64,
        feed: Feed,
        g: &mut [f64],
    ) {
        let [w_scale, i_scale, _] = self.scales();
        g[PUMP_SLOT_ROTOR] = match pm.rotor {
            Rotor::Free => omega / w_scale,
            Rotor::Held => (self.rest_torque(feed) - self.ke * i) / (self.ke * i_scale),
        };
        g[PUMP_SLOT_STALL] = if voltage > 0.0 {
            let nl = self.no_load_speed(voltage);
            if pm.armed {
                (omega - self.stall.stall_fraction * nl) / nl
            } else {
                (self.stall.run_fraction * nl - omega) / nl
            }
        } else {
            1.0
        };
    }

    /// The event functions of a tank's slots (`TANK_SLOT_*`) into `g[..TANK_SLOTS]`, for a tank
    /// with `vw` at `feed` receiving pump flow `inflow`.
    pub fn tank_event_functions(
        &self,
        tm: &TankModes,
        kappa: f64,
        vw: f64,
        feed: Feed,
        inflow: f64,
        g: &mut [f64],
    ) {
        g[TANK_SLOT_BLADDER] = if tm.empty {
            let q_scale = self.pump_flow(self.scales()[0]).max(f64::MIN_POSITIVE);
            (self.vent_flow(kappa, feed.pg, feed.pz) - inflow) / q_scale
        } else {
            vw / self.tank_volume
        };
        g[TANK_SLOT_PRESSURE] = if tm.over_pressure {
            (feed.pg - self.pressure_limit) / self.pressure_limit
        } else {
            (self.pressure_limit - feed.pg) / self.pressure_limit
        };
        g[TANK_SLOT_AMBIENT] = if tm.ambient_above {
            (feed.pz - feed.pg) / self.p_atm
        } else {
            (feed.pg - feed.pz) / self.p_atm
        };
    }

    /// A pump slot fired: switch modes, put ω exactly on its boundary, say what happened.
    pub fn handle_pump_event(
        &self,
        slot: usize,
        pm: &mut PumpModes,
        omega: &mut f64,
        i: f64,
        feed: Feed,
    ) -> Option<EventKind> {
        match slot {
            PUMP_SLOT_ROTOR => match pm.rotor {
                Rotor::Free => {
                    *omega = 0.0;
                    if self.ke * i - self.rest_torque(feed) < 0.0 {
                        pm.rotor = Rotor::Held;
                        Some(EventKind::PumpStop)
                    } else {
                        None
                    }
                }
                Rotor::Held => {
                    pm.rotor = Rotor::Free;
                    Some(EventKind::PumpStart)
                }
            },
            PUMP_SLOT_STALL => {
                if pm.armed {
                    pm.armed = false;
                    pm.stalled = true;
                    Some(EventKind::Stall)
                } else {
                    pm.armed = true;
                    pm.stalled = false;
                    None
                }
            }
            _ => None,
        }
    }

    /// A tank slot fired: switch modes, put Vw exactly on its boundary, say what happened.
    pub fn handle_tank_event(
        &self,
        slot: usize,
        tm: &mut TankModes,
        kappa: f64,
        vw: &mut f64,
        z: f64,
        inflow: f64,
    ) -> Option<EventKind> {
        match slot {
            TANK_SLOT_BLADDER => {
                if tm.empty {
                    tm.empty = false;
                    None
                } else {
                    *vw = 0.0;
                    let feed = self.feed(0.0, z);
                    if inflow - self.vent_flow(kappa, feed.pg, feed.pz) < 0.0 {
                        tm.empty = true;
                        Some(EventKind::Empty)
                    } else {
                        None
                    }
                }
            }
            TANK_SLOT_PRESSURE => {
                tm.over_pressure = !tm.over_pressure;
                tm.over_pressure.then_some(EventKind::PressureLimit)
            }
            TANK_SLOT_AMBIENT => {
                tm.ambient_above = !tm.ambient_above;
                tm.ambient_above.then_some(EventKind::InflowThroughPump)
            }
            _ => None,
        }
    }

    /// The pump modes consistent with a state and voltage, at a start (`previous` None) or
    /// after an input change (`previous`: the modes and voltage before it).
    pub fn resolve_pump(
        &self,
        previous: Option<(&PumpModes, f64)>,
        voltage: f64,
        omega: &mut f64,
        i: f64,
        feed: Feed,
    ) -> PumpModes {
        // A held rotor does not turn: the integrator's round-off can leave it a hair off 0
        // (1e-87 rad/s), which must not release it silently and stop it again at once (a
        // spurious `pump_stop` at every input change).
        let was_held = previous.is_some_and(|(m, _)| m.rotor == Rotor::Held);
        if *omega < 0.0 || was_held {
            *omega = 0.0;
        }
        let mut pm = previous.map(|(m, _)| *m).unwrap_or_default();
        pm.rotor = if *omega == 0.0 && self.ke * i - self.rest_torque(feed) < 0.0 {
            Rotor::Held
        } else {
            Rotor::Free
        };
        if previous.is_none_or(|(_, v)| v != voltage) {
            pm.stalled = false;
            pm.armed =
                voltage > 0.0 && *omega > self.stall.run_fraction * self.no_load_speed(voltage);
        }
        pm
    }

    /// The tank modes consistent with a state, at a start (`previous` None: no warnings, the
    /// rest state is no event) or after an input change (warnings that newly apply).
    pub fn resolve_tank(
        &self,
        previous: Option<&TankModes>,
        kappa: f64,
        vw: &mut f64,
        z: f64,
        inflow: f64,
    ) -> (TankModes, Vec<EventKind>) {
        if *vw < 0.0 {
            *vw = 0.0;
        }
        let feed = self.feed(*vw, z);
        let mut tm = previous.copied().unwrap_or_default();
        tm.empty = *vw == 0.0 && inflow - self.vent_flow(kappa, feed.pg, feed.pz) < 0.0;
        let over = feed.pg > self.pressure_limit;
        let above = feed.pz > feed.pg;
        let mut warnings = Vec::new();
        if previous.is_some() {
            if over && !tm.over_pressure {
                warnings.push(EventKind::PressureLimit);
            }
            if above && !tm.ambient_above {
                warnings.push(EventKind::InflowThroughPump);
            }
        }
        tm.over_pressure = over;
        tm.ambient_above = above;
        (tm, warnings)
    }

    /// The event functions of one actuator's five slots (`SLOT_*`: pump, then tank).
    pub fn event_functions(&self, m: &Modes, u: &Input, z: f64, x: &[f64; 3], g: &mut [f64]) {
        let feed = self.feed(x[VOLUME], z);
        self.pump_event_functions(
            &m.pump,
            u.voltage,
            x[OMEGA],
            x[CURRENT],
            feed,
            &mut g[..PUMP_SLOTS],
        );
        let inflow = self.pump_flow(x[OMEGA]);
        self.tank_event_functions(
            &m.tank,
            u.vent_ratio,
            x[VOLUME],
            feed,
            inflow,
            &mut g[PUMP_SLOTS..EVENT_SLOTS],
        );
    }

    /// One actuator's slot `slot` fired (see [`Actuator::handle_pump_event`] and
    /// [`Actuator::handle_tank_event`]).
    pub fn handle_event(
        &self,
        slot: usize,
        m: &mut Modes,
        u: &Input,
        z: f64,
        x: &mut [f64; 3],
    ) -> Option<EventKind> {
        if slot < PUMP_SLOTS {
            let feed = self.feed(x[VOLUME], z);
            let (mut omega, i) = (x[OMEGA], x[CURRENT]);
            let kind = self.handle_pump_event(slot, &mut m.pump, &mut omega, i, feed);
            x[OMEGA] = omega;
            kind
        } else {
            let inflow = self.pump_flow(x[OMEGA]);
            let mut vw = x[VOLUME];
            let kind = self.handle_tank_event(
                slot - PUMP_SLOTS,
                &mut m.tank,
                u.vent_ratio,
                &mut vw,
                z,
                inflow,
            );
            x[VOLUME] = vw;
            kind
        }
    }

    /// The modes of one actuator consistent with a state and inputs, at a start or after an
    /// input change (`previous`: the modes and inputs before it), with the warnings that newly
    /// apply (none at a start).
    pub fn resolve_modes(
        &self,
        previous: Option<(&Modes, &Input)>,
        u: &Input,
        z: f64,
        x: &mut [f64; 3],
    ) -> (Modes, Vec<EventKind>) {
        if x[VOLUME] < 0.0 {
            x[VOLUME] = 0.0;
        }
        let feed = self.feed(x[VOLUME], z);
        let mut omega = x[OMEGA];
        let pump = self.resolve_pump(
            previous.map(|(m, pu)| (&m.pump, pu.voltage)),
            u.voltage,
            &mut omega,
            x[CURRENT],
            feed,
        );
        x[OMEGA] = omega;
        let mut vw = x[VOLUME];
        let (tank, warnings) = self.resolve_tank(
            previous.map(|(m, _)| &m.tank),
            u.vent_ratio,
            &mut vw,
            z,
            self.pump_flow(x[OMEGA]),
        );
        x[VOLUME] = vw;
        (Modes { pump, tank }, warnings)
    }
}
