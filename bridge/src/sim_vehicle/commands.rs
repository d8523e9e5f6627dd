//! COMMAND_LONG as ArduSub answers it: DO_SET_SERVO (refused with ArduSub's STATUSTEXT on an
//! output its SERVOn_FUNCTION gives to something else), AUTOPILOT_VERSION on request, and
//! COMMAND_ACK for everything.

use super::{ACCEPTED_PWM_US, SimVehicleError, Stream, VirtualVehicle};
use mavlink::dialects::ardupilotmega::{
    COMMAND_ACK_DATA, COMMAND_LONG_DATA, MavCmd, MavMessage, MavResult, MavSeverity,
};

/// The MAVLink id of AUTOPILOT_VERSION.
pub const AUTOPILOT_VERSION_ID: f32 = 148.0;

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

impl VirtualVehicle {
    pub(super) fn command(
        &mut self,
        t: f64,
        c: &COMMAND_LONG_DATA,
        sys: u8,
        comp: u8,
    ) -> Result<(), SimVehicleError> {
        let (result, param2) = match c.command {
            MavCmd::MAV_CMD_DO_SET_SERVO => self.set_servo(t, c.param1, c.param2)?,
            MavCmd::MAV_CMD_REQUEST_MESSAGE if c.param1 == AUTOPILOT_VERSION_ID => {
                self.send_autopilot_version();
                (MavResult::MAV_RESULT_ACCEPTED, 0)
            }
            // Superseded by REQUEST_MESSAGE, yet ground stations still send it (MAVProxy does).
            #[allow(deprecated)]
            MavCmd::MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES => {
                self.send_autopilot_version();
                (MavResult::MAV_RESULT_ACCEPTED, 0)
            }
            MavCmd::MAV_CMD_REQUEST_MESSAGE => (MavResult::MAV_RESULT_FAILED, 0),
            _ => (MavResult::MAV_RESULT_UNSUPPORTED, 0),
        };
        if c.command == MavCmd::MAV_CMD_DO_SET_SERVO {
            if result == MavResult::MAV_RESULT_ACCEPTED {
                self.stats.accepted += 1;
            } else {
                self.stats.refused += 1;
            }
        }
        self.send(&MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
            command: c.command,
            result,
            progress: 0,
            result_param2: param2,
            target_system: sys,
            target_component: comp,
        }));
        Ok(())
    }

    fn set_servo(
        &mut self,
        t: f64,
        servo: f32,
        pwm: f32,
    ) -> Result<(MavResult, i32), SimVehicleError> {
        if !(servo.is_finite()
            && servo.fract() == 0.0
            && (1.0..=16.0).contains(&servo)
            && pwm.is_finite()
            && (ACCEPTED_PWM_US.0..=ACCEPTED_PWM_US.1).contains(&pwm))
        {
            return Ok((MavResult::MAV_RESULT_DENIED, 0));
        }
        let n = servo as u32;
        if !servo_free(self.params.servo_function(n)) {
            self.text(
                MavSeverity::MAV_SEVERITY_INFO,
                &format!("ServoRelayEvent: Channel {n} is already in use"),
            );
            return Ok((MavResult::MAV_RESULT_FAILED, n as i32));
        }
        if self.failsafe {
            return Ok((MavResult::MAV_RESULT_TEMPORARILY_REJECTED, n as i32));
        }
        self.pwm[n as usize] = pwm.round() as u16;
        self.apply(t)?;
        // Report the outputs at the instant they changed, besides the stream: the log then
        // carries each input change at its exact vehicle time.
        self.emit(Stream::Servo, t)?;
        Ok((MavResult::MAV_RESULT_ACCEPTED, n as i32))
    }
}
