//! What the bridge knows of ArduPilot's conventions (as ArduSub applies them): which servo
//! functions DO_SET_SERVO may drive, and their names.

/// Whether ArduSub lets DO_SET_SERVO drive an output of function `f` (its ServoRelayEvents:
/// disabled, RC pass-through, sprayer, gripper, the RCINn channels).
pub fn servo_free(f: u16) -> bool {
    matches!(f, 0 | 1 | 22 | 23 | 28 | 51..=66 | 140..=155)
}

/// The name ArduPilot gives a servo function (for messages).
pub fn function_name(f: u16) -> String {
    match f {
        0 => "Disabled".into(),
        1 => "RCPassThru".into(),
        6 => "MountPan".into(),
        7 => "MountTilt".into(),
        8 => "MountRoll".into(),
        22 => "SprayerPump".into(),
        23 => "SprayerSpinner".into(),
        28 => "Gripper".into(),
        33..=40 => format!("Motor{}", f - 32),
        51..=66 => format!("RCIN{}", f - 50),
        82..=85 => format!("Motor{}", f - 73),
        140..=155 => format!("RCIN{}Scaled", f - 139),
        181 => "Lights1".into(),
        182 => "Lights2".into(),
        183 => "VideoSwitch".into(),
        _ => format!("function {f}"),
    }
}
