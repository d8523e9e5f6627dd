//! What a run reports: the kinds of event and the record of one (time, kind, tank).

use crate::params::Tank;

/// What happened at an event (the `kind` of the event records `vbs simulate` reports).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum EventKind {
    /// The rotor was released and starts turning.
    PumpStart,
    /// The rotor came to rest and is held by the check valve (or stalled at ω = 0).
    PumpStop,
    /// The powered pump stalled: speed below the stall fraction of `E/Kb` after the run fraction.
    Stall,
    /// The voltage was removed (at a stall, by the scenario's `cut_at_stall`).
    VoltageCut,
    /// The bladder is empty: venting stopped at Vw = 0.
    Empty,
    /// The tank pressure reached its rating Pg,f (warning; the model goes on).
    PressureLimit,
    /// The ambient pressure exceeds the tank pressure: water can drive the pump forward and
    /// the vent flows backwards (warning: deeper than the precharge supports).
    InflowThroughPump,
    /// The CB crossed the water surface (Z = 0), either way.
    Surface,
    /// The hull touched the floor, or lifted off it (docs/model.md §7.9): the first of its
    /// corners went into the floor, or the last one left it.
    Floor,
}

impl EventKind {
    /// The name used in JSON and logs.
    pub fn name(self) -> &'static str {
        match self {
            EventKind::PumpStart => "pump_start",
            EventKind::PumpStop => "pump_stop",
            EventKind::Stall => "stall",
            EventKind::VoltageCut => "voltage_cut",
            EventKind::Empty => "empty",
            EventKind::PressureLimit => "pressure_limit",
            EventKind::InflowThroughPump => "inflow_through_pump",
            EventKind::Surface => "surface",
            EventKind::Floor => "floor",
        }
    }

    /// Whether the event is a warning about the model's validity or the hardware's limits.
    pub fn is_warning(self) -> bool {
        matches!(
            self,
            EventKind::PressureLimit | EventKind::InflowThroughPump
        )
    }
}

/// An event as reported: when, what, which tank.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventRecord {
    /// Time [s].
    pub t: f64,
    /// What happened.
    pub kind: EventKind,
    /// The tank, where there is more than one.
    pub tank: Option<Tank>,
}
