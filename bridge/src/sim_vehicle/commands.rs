//! COMMAND_LONG as ArduSub answers it: DO_SET_SERVO (refused with ArduSub's STATUSTEXT on an
//! output its SERVOn_FUNCTION gives to something else), SET_MESSAGE_INTERVAL, REQUEST_MESSAGE
//! (AUTOPILOT_VERSION, MESSAGE_INTERVAL, or one of the messages it streams), and COMMAND_ACK
//! for everything.

use super::streams::Refusal;
use super::{ACCEPTED_PWM_US, SimVehicleError, Stream, VirtualVehicle};
use crate::ardupilot::servo_free;
use mavlink::dialects::ardupilotmega::{
    COMMAND_ACK_DATA, COMMAND_LONG_DATA, MESSAGE_INTERVAL_DATA, MavCmd, MavMessage, MavResult,
    MavSeverity,
};

/// The MAVLink id of AUTOPILOT_VERSION.
pub const AUTOPILOT_VERSION_ID: f32 = 148.0;
/// The MAVLink id of MESSAGE_INTERVAL.
pub const MESSAGE_INTERVAL_ID: f32 = 244.0;

impl VirtualVehicle {
    pub(super) fn command(
        &mut self,
        t: f64,
        c: &COMMAND_LONG_DATA,
        sys: u8,
        comp: u8,
    ) -> Result<(), SimVehicleError> {
        // ArduSub queues its STATUSTEXT about a command and sends it after the COMMAND_ACK.
        let mut texts = Vec::new();
        let (result, param2) = match c.command {
            MavCmd::MAV_CMD_DO_SET_SERVO => self.set_servo(t, c.param1, c.param2, &mut texts)?,
            MavCmd::MAV_CMD_REQUEST_MESSAGE if c.param1 == AUTOPILOT_VERSION_ID => {
                self.send_autopilot_version();
                (MavResult::MAV_RESULT_ACCEPTED, 0)
            }
            MavCmd::MAV_CMD_REQUEST_MESSAGE if c.param1 == MESSAGE_INTERVAL_ID => {
                let id = c.param2 as u32;
                let interval_us = self.schedule.message_interval_us(id);
                self.send(&MavMessage::MESSAGE_INTERVAL(MESSAGE_INTERVAL_DATA {
                    interval_us,
                    message_id: id as u16,
                }));
                if interval_us == 0 {
                    (MavResult::MAV_RESULT_FAILED, 0)
                } else {
                    (MavResult::MAV_RESULT_ACCEPTED, 0)
                }
            }
            MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL => {
                match self
                    .schedule
                    .set_message_interval(t, c.param1 as u32, c.param2, c.param3)
                {
                    Ok(()) => (MavResult::MAV_RESULT_ACCEPTED, 0),
                    Err(Refusal::TooFast(text)) => {
                        texts.push(text);
                        (MavResult::MAV_RESULT_DENIED, 0)
                    }
                    Err(_) => (MavResult::MAV_RESULT_DENIED, 0),
                }
            }
            // Superseded by REQUEST_MESSAGE, yet ground stations still send it (MAVProxy does).
            #[allow(deprecated)]
            MavCmd::MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES => {
                self.send_autopilot_version();
                (MavResult::MAV_RESULT_ACCEPTED, 0)
            }
            MavCmd::MAV_CMD_REQUEST_MESSAGE => match Stream::of_id(c.param1 as u32) {
                Some(s) => {
                    self.emit(s, t)?;
                    (MavResult::MAV_RESULT_ACCEPTED, 0)
                }
                None => (MavResult::MAV_RESULT_FAILED, 0),
            },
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
        for text in texts {
            self.text(MavSeverity::MAV_SEVERITY_INFO, &text);
        }
        Ok(())
    }

    fn set_servo(
        &mut self,
        t: f64,
        servo: f32,
        pwm: f32,
        texts: &mut Vec<String>,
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
            texts.push(format!("ServoRelayEvent: Channel {n} is already in use"));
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
