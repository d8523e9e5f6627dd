//! `vbs-bridge sitl-physics` against ArduPilot's side of the JSON interface, byte for byte
//! (issue 22), without ArduSub: the client here builds the datagrams SIM_JSON.cpp sends
//! (`servo_packet_16` / `servo_packet_32` of SIM_JSON.h: packed, little-endian) and reads the
//! replies as SIM_JSON.cpp does (newlines made NULs, the text between the last two NULs, each
//! key found with `strstr` from its section, the value read right after `key":` with `atof`
//! or `sscanf("[%f, %f, %f]")`). Then: the state equals `vbs simulate` (the model's batch run)
//! of the same PWM inputs; the specific force and rates agree with the state's derivatives;
//! floating, diving from the surface and surfacing again come through.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;
use vbs_bridge::sim_vehicle::{DEFAULT_POOL_DEPTH_M, InitialFill};
use vbs_bridge::sitl::run::{Observer, bind, run};
use vbs_bridge::sitl::{DownAxis, PhysicsConfig, SitlPhysics};
use vbs_model::maneuver::{Change, Inputs, Plan, THETA, Vehicle, Z};
use vbs_model::ode::Options;
use vbs_model::params::{Params, Tank};

// ---- ArduPilot's side (libraries/SITL/SIM_JSON.h, SIM_JSON.cpp) ----

/// `servo_packet_16` / `servo_packet_32`: `uint16 magic, uint16 frame_rate, uint32
/// frame_count, uint16 pwm[N]`, packed, on a little-endian machine.
fn servo_packet(frame_rate: u16, frame_count: u32, pwm: &[u16]) -> Vec<u8> {
    let (magic, n): (u16, usize) = if pwm.len() == 32 {
        (29569, 32)
    } else {
        assert_eq!(pwm.len(), 16);
        (18458, 16)
    };
    let mut b = Vec::new();
    b.extend_from_slice(&magic.to_le_bytes());
    b.extend_from_slice(&frame_rate.to_le_bytes());
    b.extend_from_slice(&frame_count.to_le_bytes());
    for p in &pwm[..n] {
        b.extend_from_slice(&p.to_le_bytes());
    }
    assert_eq!(b.len(), 8 + 2 * n);
    b
}

/// The longest prefix of `s` that C's `strtod` reads as a decimal number (after leading
/// white space), and the rest; None when there is none.
fn strtod(s: &str) -> Option<(f64, &str)> {
    let t = s.trim_start_matches([' ', '\t', '\n', '\r']);
    let b = t.as_bytes();
    let mut i = 0;
    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
        i += 1;
    }
    let digits = |i: &mut usize| {
        let s = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i - s
    };
    let mut n = digits(&mut i);
    if i < b.len() && b[i] == b'.' {
        i += 1;
        n += digits(&mut i);
    }
    if n == 0 {
        return None;
    }
    if i < b.len() && (b[i] == b'e' || b[i] == b'E') {
        let mut j = i + 1;
        if j < b.len() && (b[j] == b'+' || b[j] == b'-') {
            j += 1;
        }
        if digits(&mut j) > 0 {
            i = j;
        }
    }
    Some((t[..i].parse().ok()?, &t[i..]))
}

/// `sscanf(p, "[%f, %f, %f]", …) == 3`: `[` must be the very first character; each `%f` skips
/// white space; `", "` is a comma then any white space.
fn scan_vec3(p: &str) -> Option<[f64; 3]> {
    let mut rest = p.strip_prefix('[')?;
    let mut v = [0.0; 3];
    for (k, x) in v.iter_mut().enumerate() {
        let (value, r) = strtod(rest)?;
        *x = value;
        rest = r;
        if k < 2 {
            rest = rest.strip_prefix(',')?;
        }
    }
    Some(v)
}

/// What SIM_JSON.cpp took from one reply.
#[derive(Debug, Clone, PartialEq)]
struct Fdm {
    timestamp: f64,
    gyro: [f32; 3],
    accel_body: [f32; 3],
    position: [f64; 3],
    attitude: [f32; 3],
    velocity: [f32; 3],
}

fn f32s(v: [f64; 3]) -> [f32; 3] {
    v.map(|x| x as f32)
}

/// `JSON::recv_fdm` and `parse_sensors` on one datagram: its keytable's mandatory keys and
/// `attitude`, or the message SIM_JSON prints.
fn sim_json(datagram: &[u8]) -> Result<Fdm, String> {
    // "convert '\n' into nul", then the text between the last two NULs.
    let b: Vec<u8> = datagram
        .iter()
        .map(|&c| if c == b'\n' { 0 } else { c })
        .collect();
    let p2 = b.iter().rposition(|&c| c == 0).filter(|&i| i > 0);
    let Some(p2) = p2 else {
        return Err("no complete message (kept in its buffer)".into());
    };
    let Some(p1) = b[..p2].iter().rposition(|&c| c == 0) else {
        return Err("no complete message (kept in its buffer)".into());
    };
    let json = std::str::from_utf8(&b[p1 + 1..p2]).map_err(|e| e.to_string())?;
    let find = |section: &str, key: &str| -> Option<&str> {
        let p = json.find(section)?;
        let p = &json[(p + section.len() + 1).min(json.len())..];
        let k = p.find(key)?;
        Some(&p[(k + key.len() + 2).min(p.len())..])
    };
    let vec3 = |section: &str, key: &str| -> Result<[f64; 3], String> {
        let p = find(section, key).ok_or(format!("Failed to find key {section}/{key}"))?;
        scan_vec3(p).ok_or(format!("Failed to parse Vector3f for {section}/{key}"))
    };
    let timestamp = find("", "timestamp")
        .ok_or("Failed to find key /timestamp")?
        .to_string();
    Ok(Fdm {
        // atof: 0 where nothing reads.
        timestamp: strtod(&timestamp).map_or(0.0, |(v, _)| v),
        gyro: f32s(vec3("imu", "gyro")?),
        accel_body: f32s(vec3("imu", "accel_body")?),
        position: vec3("", "position")?,
        attitude: f32s(vec3("", "attitude").map_err(|_| "Did not receive attitude or quaternion")?),
        velocity: f32s(vec3("", "velocity")?),
    })
}

#[test]
fn the_client_reads_as_sim_json_does_and_refuses_a_space_after_a_colon() {
    // The readme's example as SIM_JSON reads it, and the one rule that broke a physics: a
    // space after the colon (the "Failed to parse Vector3f for imu/gyro").
    let good = b"\n{\"timestamp\":2500,\"imu\":{\"gyro\":[0,0,0],\"accel_body\":[0,0,0]},\"position\":[0,0,0],\"attitude\":[0,0,0],\"velocity\":[0,0,0]}\n";
    assert_eq!(sim_json(good).unwrap().timestamp, 2500.0);
    let spaced = String::from_utf8_lossy(good).replace("\"gyro\":", "\"gyro\": ");
    assert_eq!(
        sim_json(spaced.as_bytes()).unwrap_err(),
        "Failed to parse Vector3f for imu/gyro"
    );
    // Without its closing newline the message is not complete yet.
    assert!(sim_json(&good[..good.len() - 1]).is_err());
    assert_eq!(strtod("-1.5e-3,"), Some((-1.5e-3, ",")));
    assert_eq!(scan_vec3("[1, 2.5,-3e1]"), Some([1.0, 2.5, -30.0]));
}

// ---- The physics ----

const RATE: u16 = 400;

fn params() -> Params {
    Params::demo_platform().unwrap()
}

fn config(down: DownAxis, floating: bool) -> PhysicsConfig {
    PhysicsConfig {
        params: params(),
        floating,
        initial_depth: 1.0,
        initial_fill: if floating {
            InitialFill::FromParams
        } else {
            InitialFill::Neutral
        },
        pool_depth: DEFAULT_POOL_DEPTH_M,
        down,
        dither_seed: None,
    }
}

/// The demo platform's output map (data/demo_platform.toml): servo 9 pump, 10 selector
/// (1100 aft, 1900 fore), 11 fore vent, 12 aft vent; 1100 µs off / closed, 1900 full / open.
fn pwm16(pump: u16, selector: u16, vent_fore: u16, vent_aft: u16) -> Vec<u16> {
    let mut p = vec![0u16; 16];
    p[..4].copy_from_slice(&[1500, 1500, 1500, 1500]); // thrusters, neutral
    p[8] = pump;
    p[9] = selector;
    p[10] = vent_fore;
    p[11] = vent_aft;
    p
}

struct Quiet;
impl Observer for Quiet {}

/// The physics on a UDP socket of its own (an ephemeral port) in a thread; stopped and
/// handed back by `finish`.
struct Server {
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
    thread: std::thread::JoinHandle<SitlPhysics>,
}

impl Server {
    fn start(cfg: &PhysicsConfig) -> Self {
        let mut physics = SitlPhysics::new(cfg).unwrap();
        let socket = bind("127.0.0.1:0".parse().unwrap()).unwrap();
        let addr = socket.local_addr().unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let s = Arc::clone(&stop);
        let thread = std::thread::spawn(move || {
            run(&mut physics, &socket, None, &s, &mut Quiet).unwrap();
            physics
        });
        Self { addr, stop, thread }
    }

    fn finish(self) -> SitlPhysics {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().unwrap()
    }
}

/// ArduPilot's socket: sends a datagram, waits for the reply (SIM_JSON's recv blocks).
struct Firmware(UdpSocket);

impl Firmware {
    fn new() -> Self {
        let s = UdpSocket::bind("127.0.0.1:0").unwrap();
        s.set_read_timeout(Some(Duration::from_secs(5))).unwrap();
        Self(s)
    }
    fn exchange(&self, to: SocketAddr, datagram: &[u8]) -> Vec<u8> {
        self.0.send_to(datagram, to).unwrap();
        let mut buf = [0u8; 2048];
        let (n, from) = self.0.recv_from(&mut buf).expect("a reply");
        assert_eq!(from, to, "the reply comes from the physics' port");
        buf[..n].to_vec()
    }
    /// Nothing comes back within `ms`.
    fn silent(&self, ms: u64) -> bool {
        self.0
            .set_read_timeout(Some(Duration::from_millis(ms)))
            .unwrap();
        let mut buf = [0u8; 2048];
        let r = self.0.recv_from(&mut buf).is_err();
        self.0
            .set_read_timeout(Some(Duration::from_secs(5)))
            .unwrap();
        r
    }
}

#[test]
fn frames_of_16_and_32_channels_are_answered_in_what_sim_json_reads() {
    let server = Server::start(&config(DownAxis::Depth, true));
    let fw = Firmware::new();
    let dt = 1.0 / f64::from(RATE);
    let off = pwm16(1100, 1100, 1100, 1100);
    let r0 = fw.exchange(server.addr, &servo_packet(RATE, 0, &off));
    assert_eq!(r0.first(), Some(&b'\n'));
    assert_eq!(r0.last(), Some(&b'\n'));
    let s0 = sim_json(&r0).unwrap();
    assert_eq!(s0.timestamp, dt);
    // Floating at rest: the accelerometer reads gravity's reaction, (0, 0, -g) in a level body
    // rotated by the static pitch, not zero; no rates; position down the CB's depth.
    let g = params().environment.g;
    let theta = f64::from(s0.attitude[1]);
    assert!(
        (f64::from(s0.accel_body[0]) - g * theta.sin()).abs() < 1e-4,
        "{s0:?}"
    );
    assert!(
        (f64::from(s0.accel_body[2]) + g * theta.cos()).abs() < 1e-4,
        "{s0:?}"
    );
    assert_eq!(s0.gyro, [0.0, s0.gyro[1], 0.0]);
    assert!(s0.gyro[1].abs() < 1e-6);
    assert!(s0.position[2] > 0.0 && s0.position[2] < 0.1, "{s0:?}");
    // 32 channels (SERVO_32_ENABLE): the VBS outputs are where they are with 16.
    let mut p32 = pwm16(1900, 1900, 1100, 1100);
    p32.resize(32, 1234);
    let r1 = fw.exchange(server.addr, &servo_packet(RATE, 1, &p32));
    assert_eq!(sim_json(&r1).unwrap().timestamp, 2.0 * dt);
    let physics = server.finish();
    let p = params();
    assert_eq!(
        physics.inputs(),
        Inputs {
            voltage: [p.supply_voltage(), 0.0],
            selector: Tank::Fore,
            ..Inputs::default()
        },
        "servo 9 at 1900 µs: the pump at the supply voltage; servo 10 at 1900: the fore tank"
    );
    assert_eq!(physics.pwm().len(), 32);
    assert_eq!(physics.stats.steps, 2);
}

#[test]
fn repeated_lost_and_reset_frame_counts_and_garbage() {
    let server = Server::start(&config(DownAxis::Depth, true));
    let fw = Firmware::new();
    let dt = 1.0 / f64::from(RATE);
    let pump = pwm16(1900, 1100, 1100, 1100);
    let first = fw.exchange(server.addr, &servo_packet(RATE, 0, &pump));
    let second = fw.exchange(server.addr, &servo_packet(RATE, 1, &pump));
    // SIM_JSON resends the servos with the same frame_count when no reply came within a
    // second: the same reply again, nothing stepped.
    let again = fw.exchange(server.addr, &servo_packet(RATE, 1, &pump));
    assert_eq!(again, second);
    // Frames lost on the way (counts 2-4): one step all the same, the firmware's clock is
    // the timestamps.
    let after_loss = sim_json(&fw.exchange(server.addr, &servo_packet(RATE, 5, &pump))).unwrap();
    assert_eq!(after_loss.timestamp, 3.0 * dt);
    // Garbage: short, a wrong magic, a 16-channel magic on 72 bytes and on 41, a datagram of
    // 2000 bytes: no reply, counted, and the next frame answered.
    let mut wrong_magic = servo_packet(RATE, 6, &pump);
    wrong_magic[0] ^= 0x55;
    let mut long16 = servo_packet(RATE, 6, &pump);
    long16.resize(72, 0);
    let mut odd = servo_packet(RATE, 6, &pump);
    odd.push(0);
    for junk in [
        vec![0x1a, 0x48, 1],
        wrong_magic,
        long16,
        odd,
        vec![0xff; 2000],
    ] {
        fw.0.send_to(&junk, server.addr).unwrap();
        assert!(fw.silent(100), "a reply to {} bytes of garbage", junk.len());
    }
    let next = sim_json(&fw.exchange(server.addr, &servo_packet(RATE, 6, &pump))).unwrap();
    assert_eq!(next.timestamp, 4.0 * dt);
    // SITL restarted (frame_count back to 0): the vehicle starts again at time 0, the same
    // first reply byte for byte.
    let restarted = fw.exchange(server.addr, &servo_packet(RATE, 0, &pump));
    assert_eq!(restarted, first);
    let physics = server.finish();
    let s = physics.stats;
    assert_eq!(
        (s.steps, s.repeated, s.lost, s.restarts, s.bad),
        (5, 1, 3, 1, 5)
    );
}

/// A schedule of servo outputs (time from which [s], pump, selector, fore vent, aft vent
/// [µs]): from floating at rest, the pump fills the tanks alternately (0.5 s each) until the
/// vehicle dives from the surface; it is left to sink, then both vents open and it rises
/// back to the surface.
const SCHEDULE: [(f64, [u16; 4]); 3] = [
    (0.0, [1100, 1100, 1100, 1100]),
    (PUMP_UNTIL_S, [1100, 1100, 1100, 1100]),
    (VENT_FROM_S, [1100, 1100, 1900, 1900]),
];
const PUMP_UNTIL_S: f64 = 14.0;
const VENT_FROM_S: f64 = 40.0;
const DURATION_S: f64 = 80.0;

fn pwm_at(t: f64) -> [u16; 4] {
    // The fill alternates fore / aft every 0.5 s from 1 s.
    if (1.0..PUMP_UNTIL_S).contains(&t) {
        let fore = (((t - 1.0) / 0.5).floor() as i64) % 2 == 0;
        return [1900, if fore { 1900 } else { 1100 }, 1100, 1100];
    }
    SCHEDULE
        .iter()
        .rev()
        .find(|(from, _)| t >= *from)
        .map(|(_, p)| *p)
        .unwrap()
}

/// The model's inputs of the schedule at `t`, from the meaning of the pulses (docs/interfaces.md
/// §4: 1100 µs off / closed / aft, 1900 full / open / fore) rather than the bridge's codec.
fn inputs_at(t: f64, p: &Params) -> Inputs {
    let [pump, sel, vf, va] = pwm_at(t);
    let frac = |us: u16| (f64::from(us) - 1100.0) / 800.0;
    let vent_max = vbs_link::Link::from_params(p).vent_ratio_max;
    Inputs {
        voltage: [frac(pump) * p.supply_voltage(), 0.0],
        vent_ratio: [frac(vf) * vent_max, frac(va) * vent_max],
        selector: if sel > 1500 { Tank::Fore } else { Tank::Aft },
        cut_at_stall: [false; 2],
    }
}

/// The frames of the schedule, fed to the physics as the firmware's datagrams and read back
/// as SIM_JSON does; every reply with the physics time it stands for.
fn fly(down: DownAxis) -> (Vec<Fdm>, SitlPhysics) {
    let mut physics = SitlPhysics::new(&config(down, true)).unwrap();
    let n = (DURATION_S * f64::from(RATE)).round() as u32;
    let mut out = Vec::with_capacity(n as usize);
    for k in 0..n {
        // The outputs a frame carries are those in force from the physics time it starts.
        let t = f64::from(k) / f64::from(RATE);
        let [pump, sel, vf, va] = pwm_at(t + 1e-9);
        let reply = physics
            .on_datagram(&servo_packet(RATE, k, &pwm16(pump, sel, vf, va)))
            .unwrap();
        out.push(sim_json(&reply.encode()).unwrap());
    }
    (out, physics)
}

#[test]
fn the_state_equals_vbs_simulate_of_the_same_pwm_and_the_imu_agrees_with_its_derivatives() {
    let p = params();
    let (fdm, physics) = fly(DownAxis::Depth);
    assert_eq!(physics.stats.steps, fdm.len() as u64);

    // `vbs simulate` of the same inputs: the model's batch run, the changes at the frames'
    // times (every 0.5 s of the alternation, each schedule row).
    let vehicle = Vehicle::from_params(&p).unwrap();
    let start = vehicle
        .floating_start([p.actuator.initial_fill; 2])
        .unwrap();
    let mut changes = Vec::new();
    let mut t = 0.0;
    let mut last = inputs_at(0.0, &p);
    while t < DURATION_S {
        t += 0.5;
        let u = inputs_at(t + 1e-9, &p);
        if u != last {
            changes.push(Change { t, inputs: u });
            last = u;
        }
    }
    let plan = Plan {
        start,
        initial: inputs_at(0.0, &p),
        changes,
        duration: DURATION_S,
    };
    let run = vbs_model::maneuver::run(vehicle, &plan, Options::with_rtol(1e-8), Some(0.5), |_| {})
        .unwrap();
    let mut compared = 0;
    let (mut max_dz, mut max_dth, mut deepest) = (0.0f64, 0.0f64, 0.0f64);
    for s in &run.samples {
        let k = (s.t * f64::from(RATE)).round() as usize;
        if k == 0 || k > fdm.len() {
            continue;
        }
        let f = &fdm[k - 1];
        assert!((f.timestamp - s.t).abs() < 1e-9);
        max_dz = max_dz.max((f.position[2] - s.y[Z]).abs());
        max_dth = max_dth.max((f64::from(f.attitude[1]) - s.y[THETA]).abs().to_degrees());
        deepest = deepest.max(s.y[Z]);
        compared += 1;
    }
    assert_eq!(compared, 160);
    // Position is a double in SIM_JSON; attitude a float (its rounding, 6e-8 relative, is
    // below 1e-5° at these angles).
    assert!(max_dz < 1e-6, "depth differs by {max_dz:e} m");
    assert!(max_dth < 1e-5, "pitch differs by {max_dth:e}°");

    // Floating, diving from the surface and surfacing again all came through: at rest at
    // the surface first, deeper than 1 m after the fill, back at the surface at the end.
    let floating = fdm[0].position[2];
    assert!(floating < 0.1, "floating CB at {floating} m");
    eprintln!(
        "floating at {floating:.4} m, deepest {deepest:.3} m, at the end {:.4} m; depth within {max_dz:.1e} m, pitch {max_dth:.1e}° of vbs simulate",
        fdm.last().unwrap().position[2]
    );
    assert!(deepest > 1.0, "dived to {deepest} m only");
    let end = fdm.last().unwrap();
    assert!(
        end.position[2] < floating + 0.05,
        "not back at the surface: CB at {} m",
        end.position[2]
    );

    // The IMU against the state's derivatives, by central differences of the replies over
    // two frames: d(pitch)/dt = q; the velocity's rate less gravity, in body axes, is the
    // specific force (the CB's, the body origin).
    let h = 1.0 / f64::from(RATE);
    let g = p.environment.g;
    let (mut worst_q, mut worst_a) = (0.0f64, 0.0f64);
    for k in (1..fdm.len() - 1).step_by(37) {
        let (a, b, c) = (&fdm[k - 1], &fdm[k], &fdm[k + 1]);
        // Away from input changes (each at a multiple of 0.5 s), where the rates jump.
        let t = b.timestamp;
        if ((t * 2.0).round() - t * 2.0).abs() * 0.5 < 3.0 * h {
            continue;
        }
        let dtheta = (f64::from(c.attitude[1]) - f64::from(a.attitude[1])) / (2.0 * h);
        worst_q = worst_q.max((dtheta - f64::from(b.gyro[1])).abs());
        let th = f64::from(b.attitude[1]);
        let (s, co) = th.sin_cos();
        let an = (f64::from(c.velocity[0]) - f64::from(a.velocity[0])) / (2.0 * h);
        let ad = (f64::from(c.velocity[2]) - f64::from(a.velocity[2])) / (2.0 * h);
        // NED acceleration less gravity (0, 0, g), into FRD body axes pitched by θ.
        let (fx, fz) = (an, ad - g);
        let body = [co * fx - s * fz, s * fx + co * fz];
        worst_a = worst_a
            .max((body[0] - f64::from(b.accel_body[0])).abs())
            .max((body[1] - f64::from(b.accel_body[2])).abs());
    }
    // Central differences over 5 ms of float values: the float rounding of the velocities
    // (6e-8 of ~0.3 m/s, over 5 ms: 4e-6 m/s²) and of θ, and the truncation, are far below
    // these bounds; a wrong sign or frame would be ~g or the whole rate.
    assert!(
        worst_q < 1e-4,
        "gyro differs from dθ/dt by {worst_q:e} rad/s"
    );
    assert!(
        worst_a < 2e-3,
        "accel_body differs from dv/dt − g by {worst_a:e} m/s²"
    );
}

#[test]
fn position_down_by_pressure_is_where_ardusubs_sea_water_barometer_reads_the_pool() {
    // ArduSub SITL's barometer reads P0 + ρ_sea g₀ · down (101325.01576 Pa, 1024 kg/m³,
    // 9.80665 m/s²: AP_Baro_SITL's SimpleUnderWaterAtmosphere); the pool's pressure at the CB
    // is p_atm + ρ g Z. Sent the pressure depth, the firmware reads the pool's pressure, and
    // the recorder (depth = (p − p_atm)/(ρ g)) the CB's depth.
    let p = params();
    let mut depth = SitlPhysics::new(&config(DownAxis::Depth, false)).unwrap();
    let mut pressure = SitlPhysics::new(&config(DownAxis::Pressure, false)).unwrap();
    let frame = servo_packet(RATE, 0, &pwm16(1100, 1100, 1100, 1100));
    let z = sim_json(&depth.on_datagram(&frame).unwrap().encode()).unwrap();
    let d = sim_json(&pressure.on_datagram(&frame).unwrap().encode()).unwrap();
    let read_pa = 101_325.015_76 + 1024.0 * 9.806_65 * d.position[2];
    let pool_pa = p.environment.p_atm + p.environment.rho * p.environment.g * z.position[2];
    assert!(
        (read_pa - pool_pa).abs() < 1e-6,
        "{read_pa} Pa against {pool_pa}"
    );
    // 1 m deep in fresh water is about 2.3 % shallower in sea water.
    assert!((z.position[2] - 1.0).abs() < 1e-3);
    let ratio = p.environment.rho * p.environment.g / (1024.0 * 9.806_65);
    assert!((ratio - 0.977).abs() < 0.003, "{ratio}");
}

#[test]
fn the_dither_reads_whole_centimetres_as_the_true_depth_on_average() {
    // SITL keeps the altitude as whole centimetres, truncated (Aircraft::update_position:
    // int32(home.alt - 100 * down)): sent exactly, 1.2345 m reads 1.23; dithered by a uniform
    // centimetre it reads 1.2345 on average.
    let mut cfg = config(DownAxis::Depth, false);
    cfg.initial_depth = 1.2345;
    cfg.initial_fill = InitialFill::Neutral;
    cfg.dither_seed = Some(7);
    let mut physics = SitlPhysics::new(&cfg).unwrap();
    let hold = pwm16(1100, 1100, 1100, 1100);
    let n = 4000;
    let (mut sum_read, mut sum_true) = (0.0, 0.0);
    for k in 0..n {
        let f = sim_json(
            &physics
                .on_datagram(&servo_packet(RATE, k, &hold))
                .unwrap()
                .encode(),
        )
        .unwrap();
        // SITL's altitude in cm is home − 100·down truncated toward zero: below home, the
        // depth rounds down (shallower) in whole centimetres.
        let cm = (-100.0 * f.position[2]).trunc();
        sum_read += -cm / 100.0;
        sum_true += physics.state()[Z];
    }
    let bias = (sum_read - sum_true) / f64::from(n);
    // The mean of 4000 draws of a uniform centimetre's truncation: standard error 0.29 cm /
    // sqrt(4000) = 0.046 mm; without the dither the bias would be −4.5 mm here.
    assert!(bias.abs() < 0.25e-3, "bias {bias:e} m");
}

#[test]
fn the_binary_refuses_bad_options_before_opening_a_socket() {
    let o = std::process::Command::new(common::bridge())
        .args([
            "sitl-physics",
            "--initial-fill",
            "1.5",
            "--listen",
            "127.0.0.1:0",
        ])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--initial-fill"), "{e}");
    // A pool shallower than the start.
    let o = std::process::Command::new(common::bridge())
        .args([
            "sitl-physics",
            "--initial-depth",
            "2",
            "--pool-depth",
            "1",
            "--listen",
            "127.0.0.1:0",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--pool-depth 1 m is shallower"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
