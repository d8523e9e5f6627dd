//! The telemetry the virtual vehicle sends: each message sampled from the model's state at
//! its own vehicle time, with seeded sensor noise.

use super::{MODE_MANUAL, SimVehicleError, Stream, VirtualVehicle};
use crate::decode::{PUMP_BATTERY_ID, PUMP_CURRENT_AFT_NAME, PUMP_CURRENT_FORE_NAME};
use mavlink::dialects::ardupilotmega::{
    ATTITUDE_DATA, BATTERY_STATUS_DATA, HEARTBEAT_DATA, MavAutopilot, MavBatteryChargeState,
    MavBatteryFault, MavBatteryFunction, MavBatteryMode, MavBatteryType, MavMessage, MavModeFlag,
    MavState, MavSysStatusSensor, MavSysStatusSensorExtended, MavType, NAMED_VALUE_FLOAT_DATA,
    SCALED_PRESSURE2_DATA, SERVO_OUTPUT_RAW_DATA, SYS_STATUS_DATA,
};
use vbs_model::maneuver::{Q, THETA, Z};
use vbs_model::params::Topology;

impl VirtualVehicle {
    pub(super) fn emit(&mut self, s: Stream, t: f64) -> Result<(), SimVehicleError> {
        self.cover(t)?;
        let ms = (t * 1000.0).round() as u32;
        match s {
            Stream::Heartbeat => {
                let msg = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
                    custom_mode: MODE_MANUAL,
                    mavtype: MavType::MAV_TYPE_SUBMARINE,
                    autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
                    base_mode: MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                    system_status: if self.failsafe {
                        MavState::MAV_STATE_CRITICAL
                    } else {
                        MavState::MAV_STATE_ACTIVE
                    },
                    mavlink_version: 3,
                });
                self.send(&msg);
            }
            Stream::Attitude => {
                let y = self.stepper.state_at(t);
                let (na, nr) = (self.noise.angle_rad, self.noise.rate_rad_s);
                let msg = MavMessage::ATTITUDE(ATTITUDE_DATA {
                    time_boot_ms: ms,
                    roll: self.gauss(na) as f32,
                    pitch: (y[THETA] + self.gauss(na)) as f32,
                    yaw: self.gauss(na) as f32,
                    rollspeed: self.gauss(nr) as f32,
                    pitchspeed: (y[Q] + self.gauss(nr)) as f32,
                    yawspeed: self.gauss(nr) as f32,
                });
                self.send(&msg);
            }
            Stream::Pressure => {
                let y = self.stepper.state_at(t);
                let p = self.stepper.system.act.ambient_pressure(y[Z]);
                let p = p + self.gauss(self.noise.pressure_pa);
                let msg = MavMessage::SCALED_PRESSURE2(SCALED_PRESSURE2_DATA {
                    time_boot_ms: ms,
                    press_abs: (p / 100.0) as f32,
                    press_diff: 0.0,
                    temperature: 1500,
                    temperature_press_diff: 0,
                });
                self.send(&msg);
            }
            Stream::Battery => {
                // ArduSub sends its battery monitors in turn, one per message of the stream:
                // id 0 the main battery (BATT_MONITOR), id 1 the pump's (BATT2_MONITOR). The
                // pumps are the only load the model has: both read their current.
                let Some(k) = (1..=2)
                    .map(|d| (self.battery_turn + d) % 2)
                    .find(|&k| self.params.monitor(k) != 0)
                else {
                    return Ok(());
                };
                self.battery_turn = k;
                let o = self.stepper.outputs_at(t);
                let total = o.current[0] + o.current[1] + self.gauss(self.noise.current_a);
                let msg = self.battery_status(k, k, total, o.energy);
                self.send(&msg);
                if k == PUMP_BATTERY_ID && self.model.topology == Topology::PumpPerTank {
                    for (name, i) in [
                        (PUMP_CURRENT_FORE_NAME, o.current[0]),
                        (PUMP_CURRENT_AFT_NAME, o.current[1]),
                    ] {
                        let value = (i + self.gauss(self.noise.current_a)) as f32;
                        self.send(&MavMessage::NAMED_VALUE_FLOAT(NAMED_VALUE_FLOAT_DATA {
                            time_boot_ms: ms,
                            value,
                            name: name.into(),
                        }));
                    }
                }
            }
            Stream::SysStatus => {
                let o = self.stepper.outputs_at(t);
                let msg = self.sys_status(o.current[0] + o.current[1], o.energy);
                self.send(&msg);
            }
            Stream::Servo => {
                let p = &self.pwm;
                let msg = MavMessage::SERVO_OUTPUT_RAW(SERVO_OUTPUT_RAW_DATA {
                    time_usec: (t * 1e6).round() as u64 as u32,
                    port: 0,
                    servo1_raw: p[1],
                    servo2_raw: p[2],
                    servo3_raw: p[3],
                    servo4_raw: p[4],
                    servo5_raw: p[5],
                    servo6_raw: p[6],
                    servo7_raw: p[7],
                    servo8_raw: p[8],
                    servo9_raw: p[9],
                    servo10_raw: p[10],
                    servo11_raw: p[11],
                    servo12_raw: p[12],
                    servo13_raw: p[13],
                    servo14_raw: p[14],
                    servo15_raw: p[15],
                    servo16_raw: p[16],
                });
                self.send(&msg);
            }
        }
        Ok(())
    }

    /// The charge left in battery `monitor` [%], from its capacity (full at boot) and the
    /// charge drawn (the pumps' electrical energy `energy_j` over the supply voltage, as an
    /// ideal ESC draws it); None when the capacity is unknown (0) or the current not measured.
    pub(super) fn remaining(&self, monitor: u8, energy_j: f64) -> Option<i8> {
        let capacity = f64::from(self.params.capacity(monitor));
        let measured = self.params.monitor(monitor) == super::params::MONITOR_VOLTAGE_AND_CURRENT;
        let supply = self.model.supply_v;
        (capacity > 0.0 && measured && supply > 0.0).then(|| {
            let used = energy_j / supply / 3.6;
            (100.0 * (1.0 - used / capacity)).clamp(0.0, 100.0).round() as i8
        })
    }

    /// BATTERY_STATUS `id` of monitor `monitor` carrying `current_a` [A]: the supply's voltage,
    /// the current (or −1, not measured, with a voltage-only monitor), the charge and energy
    /// drawn so far (the pumps' electrical energy `energy_j`, the charge as an ideal ESC draws
    /// it: energy / supply voltage), the charge left from the capacity (`BATTn_CAPACITY`) and
    /// its state, and every field the model does not know marked unknown as MAVLink defines
    /// it (time remaining 0, temperature INT16_MAX; remaining −1 and the charge state
    /// undefined when the capacity is 0); no fault bits.
    pub(super) fn battery_status(
        &self,
        id: u8,
        monitor: u8,
        current_a: f64,
        energy_j: f64,
    ) -> MavMessage {
        let supply = self.model.supply_v;
        let mut voltages = [u16::MAX; 10];
        voltages[0] = (supply * 1000.0).round().clamp(0.0, 65534.0) as u16;
        let measured = self.params.monitor(monitor) == super::params::MONITOR_VOLTAGE_AND_CURRENT;
        let consumed_mah = if supply > 0.0 {
            (energy_j / supply / 3.6).round() as i32
        } else {
            -1
        };
        let remaining = self.remaining(monitor, energy_j);
        MavMessage::BATTERY_STATUS(BATTERY_STATUS_DATA {
            id,
            // In cA; −1 means "not measured", so −0.01 A is sent as 0.
            current_battery: if measured {
                match (current_a * 100.0).round().clamp(-32768.0, 32767.0) as i16 {
                    -1 => 0,
                    c => c,
                }
            } else {
                -1
            },
            voltages,
            current_consumed: if measured { consumed_mah } else { -1 },
            energy_consumed: if measured {
                (energy_j / 100.0).round() as i32
            } else {
                -1
            },
            temperature: i16::MAX,
            battery_function: if id == PUMP_BATTERY_ID {
                MavBatteryFunction::MAV_BATTERY_FUNCTION_PROPULSION
            } else {
                MavBatteryFunction::MAV_BATTERY_FUNCTION_ALL
            },
            mavtype: MavBatteryType::MAV_BATTERY_TYPE_LIPO,
            battery_remaining: remaining.unwrap_or(-1),
            time_remaining: 0,
            charge_state: match remaining {
                None => MavBatteryChargeState::MAV_BATTERY_CHARGE_STATE_UNDEFINED,
                Some(r) if r > 20 => MavBatteryChargeState::MAV_BATTERY_CHARGE_STATE_OK,
                Some(r) if r > 10 => MavBatteryChargeState::MAV_BATTERY_CHARGE_STATE_LOW,
                Some(r) if r > 0 => MavBatteryChargeState::MAV_BATTERY_CHARGE_STATE_CRITICAL,
                Some(_) => MavBatteryChargeState::MAV_BATTERY_CHARGE_STATE_EMERGENCY,
            },
            voltages_ext: [0; 4],
            mode: MavBatteryMode::MAV_BATTERY_MODE_UNKNOWN,
            fault_bitmask: MavBatteryFault::empty(),
        })
    }

    /// SYS_STATUS: the sensors this vehicle has (gyro, accelerometer, the depth sensor, the
    /// attitude estimate, the battery monitor), all healthy; the main battery's voltage,
    /// current (the pumps are the only load the model has) and charge left.
    pub(super) fn sys_status(&self, current_a: f64, energy_j: f64) -> MavMessage {
        let sensors = MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_3D_GYRO
            | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_3D_ACCEL
            | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_ABSOLUTE_PRESSURE
            | MavSysStatusSensor::MAV_SYS_STATUS_AHRS
            | MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_BATTERY;
        let measured = self.params.monitor(0) == super::params::MONITOR_VOLTAGE_AND_CURRENT;
        MavMessage::SYS_STATUS(SYS_STATUS_DATA {
            onboard_control_sensors_present: sensors,
            onboard_control_sensors_enabled: sensors,
            // As ArduPilot: the fence is healthy (not breached), present or not.
            onboard_control_sensors_health: sensors | MavSysStatusSensor::MAV_SYS_STATUS_GEOFENCE,
            load: 0,
            voltage_battery: (self.model.supply_v * 1000.0).round().clamp(0.0, 65534.0) as u16,
            current_battery: if measured {
                (current_a * 100.0).round().clamp(-32768.0, 32767.0) as i16
            } else {
                -1
            },
            drop_rate_comm: 0,
            errors_comm: 0,
            errors_count1: 0,
            errors_count2: 0,
            errors_count3: 0,
            errors_count4: 0,
            battery_remaining: self.remaining(0, energy_j).unwrap_or(-1),
            onboard_control_sensors_present_extended: MavSysStatusSensorExtended::empty(),
            onboard_control_sensors_enabled_extended: MavSysStatusSensorExtended::empty(),
            onboard_control_sensors_health_extended: MavSysStatusSensorExtended::empty(),
        })
    }
}
