//! Unit tests of the virtual vehicle.

use super::*;
use crate::frame::Encoder;
use crate::record::{GCS_COMPONENT_ID, GCS_SYSTEM_ID};
use crate::signing::SigningKey;
use mavlink::dialects::ardupilotmega::*;
use vbs_model::maneuver::{THETA, Z};
use vbs_model::params::Params;

fn decode_all(bytes: &[u8]) -> Vec<MavMessage> {
    let mut p = FrameParser::new();
    let mut v = Vec::new();
    p.push(bytes, |it| {
        if let Item::Frame(f) = it {
            v.push(f.decode().unwrap());
        }
    });
    v
}

fn gcs_hb() -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        mavtype: MavType::MAV_TYPE_GCS,
        ..HEARTBEAT_DATA::default()
    })
}

fn set_servo(servo: f32, pwm: f32) -> MavMessage {
    MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
        command: MavCmd::MAV_CMD_DO_SET_SERVO,
        param1: servo,
        param2: pwm,
        target_system: 1,
        target_component: 1,
        ..COMMAND_LONG_DATA::default()
    })
}

#[test]
fn telemetry_rates_and_a_neutral_start_at_rest() {
    let cfg = SimConfig::new(Params::demo_platform().unwrap());
    let mut v = VirtualVehicle::new(&cfg).unwrap();
    // The rates this test has always counted, asked for as a ground station asks (the
    // vehicle starts at ArduSub's defaults, see the streams' own test).
    let mut g = Encoder::new(GCS_SYSTEM_ID, GCS_COMPONENT_ID, None);
    for (id, us) in [
        (30.0, 50_000.0),
        (137.0, 100_000.0),
        (147.0, 100_000.0),
        (36.0, 200_000.0),
    ] {
        let c = MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            command: MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
            param1: id,
            param2: us,
            target_system: 1,
            target_component: 1,
            ..COMMAND_LONG_DATA::default()
        });
        v.receive(0.0, &g.encode(&c)).unwrap();
    }
    v.advance(10.0 - 1e-9).unwrap();
    let msgs = decode_all(&v.take_output());
    let count = |f: fn(&MavMessage) -> bool| msgs.iter().filter(|m| f(m)).count();
    assert_eq!(count(|m| matches!(m, MavMessage::ATTITUDE(_))), 200);
    assert_eq!(count(|m| matches!(m, MavMessage::SCALED_PRESSURE2(_))), 100);
    assert_eq!(count(|m| matches!(m, MavMessage::BATTERY_STATUS(_))), 100);
    assert_eq!(count(|m| matches!(m, MavMessage::SERVO_OUTPUT_RAW(_))), 50);
    assert_eq!(count(|m| matches!(m, MavMessage::HEARTBEAT(_))), 10);
    // Neutral and at rest: after 10 s the depth has hardly changed.
    let y = v.state();
    assert!((y[Z] - 1.0).abs() < 1e-3, "depth {}", y[Z]);
    // The pressure reads p_atm + rho g Z (within the noise).
    let p: Vec<f64> = msgs
        .iter()
        .filter_map(|m| match m {
            MavMessage::SCALED_PRESSURE2(p) => Some(f64::from(p.press_abs) * 100.0),
            _ => None,
        })
        .collect();
    let mean = p.iter().sum::<f64>() / p.len() as f64;
    assert!((mean - (101325.0 + 9810.0)).abs() < 10.0, "{mean}");
}

#[test]
fn obeys_set_servo_with_acks_and_the_failsafe_stops_the_pump() {
    let cfg = SimConfig::new(Params::demo_platform().unwrap());
    let mut v = VirtualVehicle::new(&cfg).unwrap();
    let mut gcs = Encoder::new(GCS_SYSTEM_ID, GCS_COMPONENT_ID, None);
    v.receive(0.5, &gcs.encode(&gcs_hb())).unwrap();
    v.receive(0.6, &gcs.encode(&set_servo(10.0, 1900.0)))
        .unwrap();
    v.receive(0.7, &gcs.encode(&set_servo(9.0, 1900.0)))
        .unwrap();
    v.receive(0.8, &gcs.encode(&set_servo(3.0, 5000.0)))
        .unwrap();
    let msgs = decode_all(&v.take_output());
    let acks: Vec<_> = msgs
        .iter()
        .filter_map(|m| match m {
            MavMessage::COMMAND_ACK(a) => Some((a.result, a.result_param2)),
            _ => None,
        })
        .collect();
    assert_eq!(
        acks,
        vec![
            (MavResult::MAV_RESULT_ACCEPTED, 10),
            (MavResult::MAV_RESULT_ACCEPTED, 9),
            (MavResult::MAV_RESULT_DENIED, 0)
        ]
    );
    assert_eq!((v.servo(9), v.servo(10)), (1900, 1900));
    // Pumping into the fore tank: the current flows and the fore tank fills.
    v.advance(2.0).unwrap();
    let fill0 = v.stepper.outputs_at(2.0).fill[0];
    v.advance(3.4).unwrap();
    let o = v.stepper.outputs_at(3.4);
    assert!(o.current[0] > 0.1, "{:?}", o.current);
    assert!(o.fill[0] > fill0);
    assert!(!v.in_failsafe());
    // No heartbeat since 0.5 s: the failsafe at 3.5 s.
    v.advance(3.6).unwrap();
    assert!(v.in_failsafe());
    assert_eq!(v.servo(9), 1100);
    assert_eq!(v.servo(10), 1900, "the selector stays");
    let msgs = decode_all(&v.take_output());
    assert!(msgs.iter().any(|m| matches!(m, MavMessage::STATUSTEXT(t) if t.severity == MavSeverity::MAV_SEVERITY_CRITICAL)));
    v.receive(3.7, &gcs.encode(&set_servo(9.0, 1900.0)))
        .unwrap();
    assert_eq!(v.servo(9), 1100, "refused in failsafe");
    v.receive(4.0, &gcs.encode(&gcs_hb())).unwrap();
    assert!(!v.in_failsafe());
    v.receive(4.1, &gcs.encode(&set_servo(9.0, 1500.0)))
        .unwrap();
    assert_eq!(v.servo(9), 1500);
    assert_eq!(v.stats.failsafes, 1);
}

#[test]
fn a_heartbeat_that_waited_in_the_port_while_the_vehicle_was_held_up_keeps_the_failsafe_off() {
    let cfg = SimConfig::new(Params::demo_platform().unwrap());
    let mut v = VirtualVehicle::new(&cfg).unwrap();
    let mut gcs = Encoder::new(GCS_SYSTEM_ID, GCS_COMPONENT_ID, None);
    v.receive(0.5, &gcs.encode(&gcs_hb())).unwrap();
    // The process was held up 4.5 s (vehicle time); a heartbeat waited for it.
    v.receive(5.0, &gcs.encode(&gcs_hb())).unwrap();
    assert!(!v.in_failsafe());
    assert_eq!(v.stats.failsafes, 0);
    // Without one, the failsafe trips 3 s after the last.
    v.receive(8.5, &gcs.encode(&set_servo(9.0, 1500.0)))
        .unwrap();
    assert!(v.in_failsafe());
    assert_eq!(v.stats.failsafes, 1);
}

#[test]
fn with_a_key_unsigned_commands_are_ignored() {
    let key = SigningKey::from_text("pool").unwrap();
    let mut cfg = SimConfig::new(Params::demo_platform().unwrap());
    cfg.signing = Some(key.clone());
    let mut v = VirtualVehicle::new(&cfg).unwrap();
    let mut plain = Encoder::new(GCS_SYSTEM_ID, GCS_COMPONENT_ID, None);
    let mut signed = Encoder::new(GCS_SYSTEM_ID, GCS_COMPONENT_ID, Some(Signer::new(&key)));
    v.receive(0.1, &plain.encode(&set_servo(9.0, 1900.0)))
        .unwrap();
    assert_eq!(v.servo(9), 1100);
    assert_eq!(v.stats.ignored_unsigned, 1);
    v.receive(0.2, &signed.encode(&set_servo(9.0, 1900.0)))
        .unwrap();
    assert_eq!(v.servo(9), 1900);
    let out = v.take_output();
    let mut p = FrameParser::new();
    let mut all_signed = true;
    p.push(&out, |it| {
        if let Item::Frame(f) = it {
            all_signed &= f.signed;
        }
    });
    assert!(all_signed, "telemetry is signed");
}

#[test]
fn seeded_noise_is_reproducible() {
    let cfg = SimConfig::new(Params::demo_platform().unwrap());
    let run = || {
        let mut v = VirtualVehicle::new(&cfg).unwrap();
        v.advance(2.0).unwrap();
        v.take_output()
    };
    assert_eq!(run(), run());
    let mut other = cfg.clone();
    other.seed = 7;
    let mut v = VirtualVehicle::new(&other).unwrap();
    v.advance(2.0).unwrap();
    assert_ne!(v.take_output(), run());
}

fn pressures(msgs: &[MavMessage]) -> Vec<f64> {
    msgs.iter()
        .filter_map(|m| match m {
            MavMessage::SCALED_PRESSURE2(p) => Some(f64::from(p.press_abs) * 100.0),
            _ => None,
        })
        .collect()
}

#[test]
fn a_floating_start_rests_at_the_model_s_floating_equilibrium_and_reads_its_depth() {
    let params = Params::demo_platform().unwrap();
    let mut cfg = SimConfig::new(params.clone());
    cfg.floating = true;
    cfg.initial_fill = InitialFill::FromParams;
    let mut v = VirtualVehicle::new(&cfg).unwrap();
    // The model's own floating equilibrium at the params' fills (0.4 both).
    let want = Vehicle::from_params(&params)
        .unwrap()
        .floating_start([params.actuator.initial_fill; 2])
        .unwrap();
    let y0 = v.state();
    assert_eq!((y0[Z], y0[THETA]), (want.depth, want.pitch.unwrap()));
    assert!(want.depth > 0.0 && want.depth < 0.1, "{want:?}");
    v.advance(10.0).unwrap();
    let y = v.state();
    assert!((y[Z] - want.depth).abs() < 1e-4, "drifted to {}", y[Z]);
    assert!((y[THETA] - y0[THETA]).abs() < 1e-4, "pitch {}", y[THETA]);
    // press_abs = p_atm + rho g Z (noise sigma 20 Pa over ~100 samples: 2 Pa).
    let p = pressures(&decode_all(&v.take_output()));
    let mean = p.iter().sum::<f64>() / p.len() as f64;
    let expect =
        params.environment.p_atm + params.environment.rho * params.environment.g * want.depth;
    assert!((mean - expect).abs() < 10.0, "{mean} vs {expect}");
}

#[test]
fn the_depth_sensor_above_the_surface_reads_the_atmosphere() {
    let params = Params::demo_platform().unwrap();
    let mut cfg = SimConfig::new(params.clone());
    cfg.noise = Noise::scaled(0.0);
    cfg.initial_depth = -0.5; // the CB half a metre above the water, falling
    let mut v = VirtualVehicle::new(&cfg).unwrap();
    v.advance(0.1).unwrap();
    assert!(v.state()[Z] < -0.4);
    let p = pressures(&decode_all(&v.take_output()));
    assert!(!p.is_empty());
    for x in p {
        // f32 hPa: 101325 Pa to 1e-2 Pa.
        assert!((x - params.environment.p_atm).abs() < 0.01, "{x}");
    }
}

#[test]
fn heavy_at_the_fills_there_is_no_floating_start_and_the_error_names_w_minus_b() {
    let mut cfg = SimConfig::new(Params::demo_platform().unwrap());
    cfg.floating = true;
    cfg.initial_fill = InitialFill::Both(0.9);
    let e = VirtualVehicle::new(&cfg).err().unwrap().to_string();
    assert!(
        e.contains("--initial-depth float at fills 0.9000 fore, 0.9000 aft"),
        "{e}"
    );
    assert!(e.contains("W - B = 0.4675"), "{e}");
    assert!(e.contains("allowed: fills at which it is light"), "{e}");
}

#[test]
fn initial_fill_forms() {
    assert_eq!(InitialFill::parse("neutral"), Ok(InitialFill::Neutral));
    assert_eq!(InitialFill::parse("0.5"), Ok(InitialFill::Both(0.5)));
    assert_eq!(
        InitialFill::parse("0.4,0.6"),
        Ok(InitialFill::Each(0.4, 0.6))
    );
    assert!(
        InitialFill::parse("1.5")
            .unwrap_err()
            .contains("outside 0-1")
    );
    assert!(InitialFill::parse("x").unwrap_err().contains("allowed"));
}

fn gcs() -> Encoder {
    Encoder::new(GCS_SYSTEM_ID, GCS_COMPONENT_ID, None)
}

fn param_id(name: &str) -> mavlink::types::CharArray<16> {
    name.into()
}

#[test]
fn battery_status_and_sys_status_say_only_what_the_model_knows_and_show_no_fault() {
    let params = Params::demo_platform().unwrap();
    let mut v = VirtualVehicle::new(&SimConfig::new(params.clone())).unwrap();
    let mut g = gcs();
    v.receive(0.1, &g.encode(&gcs_hb())).unwrap();
    v.receive(0.2, &g.encode(&set_servo(9.0, 1900.0))).unwrap();
    v.take_output();
    v.receive(2.0, &g.encode(&gcs_hb())).unwrap();
    v.advance(2.9).unwrap();
    let energy = v.stepper.outputs_at(2.9).energy;
    let msgs = decode_all(&v.take_output());
    let batt: Vec<&BATTERY_STATUS_DATA> = msgs
        .iter()
        .filter_map(|m| match m {
            MavMessage::BATTERY_STATUS(b) => Some(b),
            _ => None,
        })
        .collect();
    assert!(!batt.is_empty());
    for b in &batt {
        assert_eq!(b.fault_bitmask, MavBatteryFault::empty(), "no fault bits");
        // 2100 mAh, full at boot: a few mAh drawn leave 100 %.
        assert_eq!(
            b.charge_state,
            MavBatteryChargeState::MAV_BATTERY_CHARGE_STATE_OK
        );
        assert_eq!(
            (b.battery_remaining, b.time_remaining),
            (100, 0),
            "time unknown"
        );
        assert_eq!(b.temperature, i16::MAX, "unknown");
        assert_eq!(b.voltages[0], 11_100, "the supply, 11.1 V");
        assert!(b.voltages[1..].iter().all(|&c| c == u16::MAX));
        assert!(
            b.current_battery > 50,
            "the pump runs: {} cA",
            b.current_battery
        );
    }
    // Consumed: the pumps' energy over the supply voltage, in mAh (an ideal ESC).
    let last = batt.last().unwrap();
    let want = energy / 11.1 / 3.6;
    assert!(want > 0.1, "{want}");
    assert!(
        (f64::from(last.current_consumed) - want).abs() <= 1.0,
        "{} vs {want}",
        last.current_consumed
    );
    assert!((f64::from(last.energy_consumed) - energy / 100.0).abs() <= 1.0);
    let sys: Vec<&SYS_STATUS_DATA> = msgs
        .iter()
        .filter_map(|m| match m {
            MavMessage::SYS_STATUS(s) => Some(s),
            _ => None,
        })
        .collect();
    assert!(!sys.is_empty());
    for s in sys {
        assert_eq!(
            s.onboard_control_sensors_health,
            s.onboard_control_sensors_present | MavSysStatusSensor::MAV_SYS_STATUS_GEOFENCE,
            "all healthy, the fence not breached (as ArduPilot says it)"
        );
        assert!(
            s.onboard_control_sensors_present
                .contains(MavSysStatusSensor::MAV_SYS_STATUS_SENSOR_BATTERY)
        );
        assert_eq!((s.voltage_battery, s.battery_remaining), (11_100, 100));
        assert!(s.current_battery > 50);
    }
    // A capacity not known: the charge left is unknown, as MAVLink marks it.
    let mut cfg = SimConfig::new(params);
    cfg.battery_capacity_mah = 0.0;
    let v = VirtualVehicle::new(&cfg).unwrap();
    let MavMessage::BATTERY_STATUS(b) = v.battery_status(1, 1, 1.0, 1000.0) else {
        panic!()
    };
    assert_eq!(b.battery_remaining, -1);
    assert_eq!(
        b.charge_state,
        MavBatteryChargeState::MAV_BATTERY_CHARGE_STATE_UNDEFINED
    );
    // 1000 J at 11.1 V is 25.0 mAh (1000 / 11.1 / 3.6).
    assert_eq!(b.current_consumed, 25);
    assert_eq!(v.remaining(1, 1000.0), None);
    let mut cfg = SimConfig::new(Params::demo_platform().unwrap());
    cfg.battery_capacity_mah = 50.0;
    let v = VirtualVehicle::new(&cfg).unwrap();
    assert_eq!(v.remaining(1, 1000.0), Some(50), "25 of 50 mAh drawn");
}

fn values(msgs: &[MavMessage]) -> Vec<PARAM_VALUE_DATA> {
    msgs.iter()
        .filter_map(|m| match m {
            MavMessage::PARAM_VALUE(p) => Some(p.clone()),
            _ => None,
        })
        .collect()
}

fn texts(msgs: &[MavMessage]) -> Vec<String> {
    let mut a = crate::decode::TextAssembler::default();
    msgs.iter()
        .filter_map(|m| match m {
            MavMessage::STATUSTEXT(t) => Some(a.push(t)),
            _ => None,
        })
        .flatten()
        .map(|(_, t)| t)
        .collect()
}

#[test]
fn the_parameter_protocol_lists_reads_and_sets_as_ardusub_does() {
    let params = Params::demo_platform().unwrap();
    let mut v = VirtualVehicle::new(&SimConfig::new(params.clone())).unwrap();
    v.take_output();
    let mut g = gcs();
    let n = v.params().params.len();
    v.receive(
        0.1,
        &g.encode(&MavMessage::PARAM_REQUEST_LIST(PARAM_REQUEST_LIST_DATA {
            target_system: 1,
            target_component: 1,
        })),
    )
    .unwrap();
    let list = values(&decode_all(&v.take_output()));
    assert_eq!(list.len(), n);
    for (i, p) in list.iter().enumerate() {
        assert_eq!((p.param_index as usize, p.param_count as usize), (i, n));
    }
    let by_name = |list: &[PARAM_VALUE_DATA], name: &str| {
        list.iter()
            .find(|p| crate::decode::param_name(p.param_id.as_ref()) == name)
            .cloned()
    };
    let nozzle = by_name(&list, "ACT_NOZZLE_EFF").unwrap();
    assert_eq!(nozzle.param_value, 0.1);
    assert_eq!(nozzle.param_type, MavParamType::MAV_PARAM_TYPE_REAL32);
    assert_eq!(by_name(&list, "C_ENCLOSURE_B").unwrap().param_value, 10.5);
    assert_eq!(by_name(&list, "SERVO16_FUNCTION").unwrap().param_value, 7.0);
    // Read by name and by index; a name it does not have is not answered.
    let read = |v: &mut VirtualVehicle, g: &mut Encoder, name: &str, index: i16| {
        v.receive(
            0.2,
            &g.encode(&MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
                param_index: index,
                target_system: 1,
                target_component: 1,
                param_id: param_id(name),
            })),
        )
        .unwrap();
        values(&decode_all(&v.take_output()))
    };
    let r = read(&mut v, &mut g, "ACT_MOTOR_R", -1);
    assert_eq!(r.len(), 1);
    assert_eq!((r[0].param_value, r[0].param_count as usize), (0.35, n));
    assert_eq!(list[r[0].param_index as usize].param_value, 0.35);
    let r = read(&mut v, &mut g, "", 3);
    assert_eq!(r[0].param_id, list[3].param_id);
    assert!(read(&mut v, &mut g, "NO_SUCH_PARAM", -1).is_empty());
    assert!(read(&mut v, &mut g, "", n as i16).is_empty());
    // A read-only one is refused: its unchanged value comes back, with the reason.
    let set = |v: &mut VirtualVehicle, g: &mut Encoder, t: f64, name: &str, value: f32| {
        v.receive(
            t,
            &g.encode(&MavMessage::PARAM_SET(PARAM_SET_DATA {
                param_value: value,
                target_system: 1,
                target_component: 1,
                param_id: param_id(name),
                param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
            })),
        )
        .unwrap();
        decode_all(&v.take_output())
    };
    let m = set(&mut v, &mut g, 0.3, "ACT_TANK_VOL", 3e-4);
    assert_eq!(values(&m)[0].param_value, 2.5e-4, "unchanged");
    assert!(
        texts(&m)[0].starts_with("Param write denied (ACT_TANK_VOL): read-only"),
        "{:?}",
        texts(&m)
    );
    let m = set(&mut v, &mut g, 0.3, "ACT_SUPPLY_V", -3.0);
    assert_eq!(values(&m)[0].param_value, 11.1, "out of range: unchanged");
    assert!(texts(&m)[0].contains("allowed"), "{:?}", texts(&m));
    // The supply voltage may change live: the pump at full throttle now sees 7.4 V.
    let m = set(&mut v, &mut g, 0.4, "ACT_SUPPLY_V", 7.4);
    assert_eq!(values(&m)[0].param_value, 7.4);
    v.receive(0.5, &g.encode(&gcs_hb())).unwrap();
    v.receive(0.5, &g.encode(&set_servo(9.0, 1900.0))).unwrap();
    v.advance(0.6).unwrap();
    let o = v.stepper.outputs_at(0.6);
    // (7.4 as the f32 a PARAM_SET carries)
    assert!(
        (o.voltage[0] + o.voltage[1] - 7.4).abs() < 1e-6,
        "{:?}",
        o.voltage
    );
    assert_eq!(v.stats.params_set, 1);
    assert_eq!(v.stats.params_refused, 2);
}

#[test]
fn a_taken_output_is_refused_with_ardusub_s_text_until_its_function_is_cleared() {
    let mut v = VirtualVehicle::new(&SimConfig::new(Params::demo_platform().unwrap())).unwrap();
    let mut g = gcs();
    v.receive(0.1, &g.encode(&gcs_hb())).unwrap();
    v.take_output();
    v.receive(0.2, &g.encode(&set_servo(16.0, 1500.0))).unwrap();
    let m = decode_all(&v.take_output());
    assert_eq!(
        texts(&m),
        vec!["ServoRelayEvent: Channel 16 is already in use"]
    );
    let ack = m.iter().find_map(|m| match m {
        MavMessage::COMMAND_ACK(a) => Some(a.result),
        _ => None,
    });
    assert_eq!(ack, Some(MavResult::MAV_RESULT_FAILED));
    assert_eq!(v.servo(16), 0);
    v.receive(
        0.3,
        &g.encode(&MavMessage::PARAM_SET(PARAM_SET_DATA {
            param_value: 0.0,
            target_system: 1,
            target_component: 1,
            param_id: param_id("SERVO16_FUNCTION"),
            param_type: MavParamType::MAV_PARAM_TYPE_INT16,
        })),
    )
    .unwrap();
    v.receive(0.4, &g.encode(&set_servo(16.0, 1500.0))).unwrap();
    assert_eq!(v.servo(16), 1500);
    assert!(servo_free(59), "RCIN9 passes DO_SET_SERVO, as ArduSub");
    assert!(!servo_free(7) && !servo_free(181) && servo_free(0));
    assert_eq!(function_name(7), "MountTilt");
}

#[test]
fn mavftp_is_answered_with_a_nak_and_autopilot_version_on_request() {
    let mut v = VirtualVehicle::new(&SimConfig::new(Params::demo_platform().unwrap())).unwrap();
    v.take_output();
    let mut g = gcs();
    let mut payload = [0u8; 251];
    payload[0..2].copy_from_slice(&41u16.to_le_bytes());
    payload[3] = 4; // OpenFileRO
    payload[4] = 16;
    payload[12..28].copy_from_slice(b"@PARAM/param.pck");
    v.receive(
        0.1,
        &g.encode(&MavMessage::FILE_TRANSFER_PROTOCOL(
            FILE_TRANSFER_PROTOCOL_DATA {
                target_network: 0,
                target_system: 1,
                target_component: 1,
                payload,
            },
        )),
    )
    .unwrap();
    let m = decode_all(&v.take_output());
    let nak = m
        .iter()
        .find_map(|m| match m {
            MavMessage::FILE_TRANSFER_PROTOCOL(f) => Some(f.payload),
            _ => None,
        })
        .unwrap();
    assert_eq!(
        u16::from_le_bytes([nak[0], nak[1]]),
        42,
        "the next sequence number"
    );
    assert_eq!(
        (nak[3], nak[4], nak[5], nak[12]),
        (129, 1, 4, 7),
        "NAK of OpenFileRO: unknown command"
    );
    for cmd in [
        COMMAND_LONG_DATA {
            command: MavCmd::MAV_CMD_REQUEST_MESSAGE,
            param1: 148.0,
            target_system: 1,
            target_component: 1,
            ..COMMAND_LONG_DATA::default()
        },
        #[allow(deprecated)]
        COMMAND_LONG_DATA {
            command: MavCmd::MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES,
            param1: 1.0,
            target_system: 1,
            target_component: 1,
            ..COMMAND_LONG_DATA::default()
        },
    ] {
        v.receive(0.2, &g.encode(&MavMessage::COMMAND_LONG(cmd)))
            .unwrap();
        let m = decode_all(&v.take_output());
        let av = m
            .iter()
            .find_map(|m| match m {
                MavMessage::AUTOPILOT_VERSION(a) => Some(a.clone()),
                _ => None,
            })
            .unwrap();
        assert!(
            av.capabilities
                .contains(MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MAVLINK2)
        );
        assert!(
            !av.capabilities
                .contains(MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_FTP),
            "no MAVFTP"
        );
        assert!(m.iter().any(|m| matches!(m, MavMessage::COMMAND_ACK(a) if a.result == MavResult::MAV_RESULT_ACCEPTED)));
    }
    let _ = (THETA, Z);
}

/// A command handed over with a time behind the vehicle's (a host stall between reading the
/// clock and reading the port) is applied at the vehicle's time: the model is not rewound past
/// telemetry already sent, and the echo of the change carries the time it took effect.
#[test]
fn a_command_received_behind_the_vehicle_s_time_takes_effect_at_that_time() {
    let cfg = SimConfig::new(Params::demo_platform().unwrap());
    let mut v = VirtualVehicle::new(&cfg).unwrap();
    let mut gcs = Encoder::new(GCS_SYSTEM_ID, GCS_COMPONENT_ID, None);
    v.receive(0.5, &gcs.encode(&gcs_hb())).unwrap();
    v.receive(0.6, &gcs.encode(&set_servo(9.0, 1900.0)))
        .unwrap();
    v.advance(2.0).unwrap();
    let sent = decode_all(&v.take_output());
    let last_attitude_ms = sent
        .iter()
        .filter_map(|m| match m {
            MavMessage::ATTITUDE(a) => Some(a.time_boot_ms),
            _ => None,
        })
        .max()
        .unwrap();
    assert!(last_attitude_ms >= 1_900, "{last_attitude_ms}");
    // The selector to fore, "received" at 1.5 s, after the vehicle sent its 2.0 s telemetry.
    v.receive(1.5, &gcs.encode(&set_servo(10.0, 1900.0)))
        .unwrap();
    assert_eq!(v.time(), 2.0);
    let echo_us: Vec<u32> = decode_all(&v.take_output())
        .iter()
        .filter_map(|m| match m {
            MavMessage::SERVO_OUTPUT_RAW(s) if s.servo10_raw == 1900 => Some(s.time_usec),
            _ => None,
        })
        .collect();
    assert_eq!(
        echo_us,
        vec![2_000_000],
        "the echo at the time the change took effect"
    );
    // The model went on from 2.0 s: what it sent before stays true (no rewind).
    assert!(v.stepper.horizon() >= 2.0);
}

#[test]
fn the_vehicle_s_clock_never_runs_back_over_a_stall() {
    let mut c = PausingClock::start(10.0);
    let t0 = c.now();
    std::thread::sleep(std::time::Duration::from_millis(150));
    // Read during the stall, before the loop's tick finds it: 1.5 s of vehicle time.
    let during = c.now();
    assert!(during - t0 > 1.0, "{t0} {during}");
    c.tick(); // the stall is found and paused
    let after = c.now();
    assert!(after >= during, "the clock ran back: {during} then {after}");
    std::thread::sleep(std::time::Duration::from_millis(30));
    c.tick();
    assert!(c.now() >= after);
}

/// Issue 20 item 7: the virtual prototype is a pool. Started at rest at 1 m at its neutral
/// fills (`--initial-depth 1`) and flown the identification plan over the in-memory link, its
/// pump's first 12 s at full throttle make it 0.93 N heavy: it sinks at 0.18 m/s and comes to
/// rest on the 3.35 m floor — its CB the hull's 54.4 mm (half its width and the CB's 4.4 mm
/// above the axis) less the floor's half millimetre above it — saying so by STATUSTEXT; the
/// plan's vent and pump pulses on the floor leave it heavy, and when both vents open at
/// 44.5 s it lifts off (a STATUSTEXT again) and rises. Before the floor it sank to 8 m.
#[test]
fn from_1_m_the_identification_plan_rests_on_the_pool_floor_and_rises_when_the_vents_open() {
    let params = Params::demo_platform().unwrap();
    let mut cfg = SimConfig::new(params.clone());
    cfg.noise = Noise::scaled(1.0);
    assert_eq!(cfg.pool_depth, 3.35);
    let mut v = VirtualVehicle::new(&cfg).unwrap();
    assert!(!v.on_floor());
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/identification_plan.toml"
    ))
    .unwrap();
    let model = crate::decode::LinkModel::from_params(&params, None);
    let plan = crate::plan::Plan::parse(&text, "identification_plan.toml", &model).unwrap();
    let mut gcs = Encoder::new(GCS_SYSTEM_ID, GCS_COMPONENT_ID, None);
    // What the link carried, in order: (vehicle time of the latest depth, depth) and texts.
    let mut depths: Vec<(f64, f64)> = Vec::new();
    let mut texts: Vec<(f64, String)> = Vec::new();
    let mut take = |v: &mut VirtualVehicle| {
        for m in decode_all(&v.take_output()) {
            match m {
                MavMessage::SCALED_PRESSURE2(p) => {
                    let z = (f64::from(p.press_abs) * 100.0 - 101_325.0) / (1000.0 * 9.81);
                    depths.push((f64::from(p.time_boot_ms) / 1000.0, z));
                }
                MavMessage::STATUSTEXT(t) => {
                    let s = String::from_utf8_lossy(t.text.as_slice())
                        .trim_end_matches('\0')
                        .to_string();
                    texts.push((depths.last().map_or(0.0, |d| d.0), s));
                }
                _ => {}
            }
        }
    };
    for c in &plan.commands {
        v.receive(
            c.t_s,
            &gcs.encode(&set_servo(c.servo as f32, c.pwm_us as f32)),
        )
        .unwrap();
        take(&mut v);
    }
    v.advance(80.0).unwrap();
    take(&mut v);
    let floor: Vec<&(f64, String)> = texts.iter().filter(|t| t.1.contains("floor")).collect();
    assert!(floor.len() >= 2, "{texts:?}");
    assert_eq!(floor[0].1, "On the pool floor at 3.35 m", "{texts:?}");
    assert_eq!(floor.last().unwrap().1, "Off the pool floor", "{texts:?}");
    let (touch, lift) = (floor[0].0, floor.last().unwrap().0);
    assert!(touch > 12.0 && touch < 20.0, "touchdown at {touch} s");
    assert!(
        lift > 44.5 && lift < 52.5,
        "lift-off at {lift} s, after the vents open"
    );
    assert_eq!(v.stats.floor_contacts as usize, floor.len().div_ceil(2));
    // Never below the floor: the CB rests 54.4 mm above it (less the half-millimetre
    // penetration), read through 2 mm of sensor noise.
    let deepest = depths.iter().map(|d| d.1).fold(f64::MIN, f64::max);
    let rest = 3.35 - 0.0544;
    assert!(
        deepest < rest + 0.01 && deepest > rest - 0.01,
        "deepest {deepest} m"
    );
    let resting: Vec<f64> = depths
        .iter()
        .filter(|d| d.0 > touch + 2.0 && d.0 < 44.0)
        .map(|d| d.1)
        .collect();
    let mean = resting.iter().sum::<f64>() / resting.len() as f64;
    assert!((mean - (rest + 4e-4)).abs() < 1e-3, "at rest at {mean} m");
    // And it rises: 80 s in, well off the floor and going up.
    let last = depths.last().unwrap().1;
    assert!(last < rest - 0.5, "at {last} m at 80 s");
    assert!(!v.on_floor());
}

/// A pool shallower than the start is refused, saying how deep it must be.
#[test]
fn a_pool_shallower_than_the_start_is_refused() {
    let mut cfg = SimConfig::new(Params::demo_platform().unwrap());
    cfg.initial_depth = 2.0;
    cfg.pool_depth = 2.0;
    let err = VirtualVehicle::new(&cfg).err().unwrap().to_string();
    assert!(
        err.contains("--pool-depth 2 m is shallower than the start")
            && err.contains("2.054 m")
            && err.contains("at most 1.946 m deep"),
        "{err}"
    );
    cfg.pool_depth = 2.06;
    assert!(VirtualVehicle::new(&cfg).is_ok());
    cfg.pool_depth = -1.0;
    let err = VirtualVehicle::new(&cfg).err().unwrap().to_string();
    assert!(err.contains("--pool-depth -1: not a pool"), "{err}");
    // Floating: the pool must be deeper than the floating hull.
    let mut cfg = SimConfig::new(Params::demo_platform().unwrap());
    cfg.floating = true;
    cfg.initial_fill = InitialFill::FromParams;
    cfg.pool_depth = 0.05;
    let err = VirtualVehicle::new(&cfg).err().unwrap().to_string();
    assert!(err.contains("shallower than the start"), "{err}");
}
