//! Unit tests of the virtual vehicle.

use super::*;
use crate::frame::Encoder;
use crate::record::{GCS_COMPONENT_ID, GCS_SYSTEM_ID};
use crate::signing::SigningKey;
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
