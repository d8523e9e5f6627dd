//! The servo output map of docs/interfaces.md §6: which output drives what, and how pulse widths
//! map to fractions. 1100 µs is 0 (off, closed, aft), 1900 µs is 1 (full, open, fore).

use serde::Serialize;

/// Pulse width of fraction 0 [µs].
pub const PWM_MIN: f64 = 1100.0;
/// Pulse width of fraction 1 [µs].
pub const PWM_MAX: f64 = 1900.0;

/// What an output drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Output {
    /// The shared pump's ESC (throttle 0–1 of the supply voltage).
    Pump,
    /// The tank selector (≥ 1500 µs fore, below aft).
    Selector,
    /// The fore pump (a pump per tank).
    PumpFore,
    /// The aft pump (a pump per tank).
    PumpAft,
    /// The fore vent (0 closed … 1 at `vent_ratio_max`).
    VentFore,
    /// The aft vent.
    VentAft,
}

impl Output {
    /// The name a plan uses.
    pub fn name(self) -> &'static str {
        match self {
            Output::Pump => "pump",
            Output::Selector => "selector",
            Output::PumpFore => "pump_fore",
            Output::PumpAft => "pump_aft",
            Output::VentFore => "vent_fore",
            Output::VentAft => "vent_aft",
        }
    }
}

/// Servo numbers of the outputs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutputMap {
    /// `(servo number, output)`.
    pub outputs: Vec<(u32, Output)>,
}

impl OutputMap {
    /// The default map of a shared pump: 9 ESC, 10 selector, 11 fore vent, 12 aft vent.
    pub fn shared_pump() -> Self {
        Self {
            outputs: vec![
                (9, Output::Pump),
                (10, Output::Selector),
                (11, Output::VentFore),
                (12, Output::VentAft),
            ],
        }
    }

    /// The default map with a pump per tank: 9 fore pump, 10 aft pump, 11 and 12 the vents.
    pub fn pump_per_tank() -> Self {
        Self {
            outputs: vec![
                (9, Output::PumpFore),
                (10, Output::PumpAft),
                (11, Output::VentFore),
                (12, Output::VentAft),
            ],
        }
    }

    /// The servo number of an output.
    pub fn servo(&self, o: Output) -> Option<u32> {
        self.outputs.iter().find(|(_, x)| *x == o).map(|(n, _)| *n)
    }

    /// The output of a servo number.
    pub fn output(&self, servo: u32) -> Option<Output> {
        self.outputs
            .iter()
            .find(|(n, _)| *n == servo)
            .map(|(_, o)| *o)
    }

    /// As JSON text, `{"9": "pump", …}`, for the file metadata.
    pub fn to_json(&self) -> String {
        let m: serde_json::Map<String, serde_json::Value> = self
            .outputs
            .iter()
            .map(|(n, o)| (n.to_string(), serde_json::Value::from(o.name())))
            .collect();
        serde_json::Value::Object(m).to_string()
    }
}

/// Fraction 0–1 of a pulse width (clamped).
pub fn fraction(pwm_us: f64) -> f64 {
    ((pwm_us - PWM_MIN) / (PWM_MAX - PWM_MIN)).clamp(0.0, 1.0)
}

/// Pulse width of a fraction 0–1 (clamped).
pub fn pwm(fraction: f64) -> f64 {
    PWM_MIN + (PWM_MAX - PWM_MIN) * fraction.clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_and_pulse_widths() {
        let m = OutputMap::shared_pump();
        assert_eq!(m.servo(Output::Selector), Some(10));
        assert_eq!(m.output(12), Some(Output::VentAft));
        assert_eq!(fraction(1500.0), 0.5);
        assert_eq!(pwm(1.0), 1900.0);
        assert_eq!(fraction(pwm(0.25)), 0.25);
        assert_eq!(fraction(900.0), 0.0);
        assert!(m.to_json().contains("\"9\":\"pump\""));
    }
}
