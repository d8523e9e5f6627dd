//! `vbs-bridge sim-vehicle`: the virtual prototype behind a pseudo-terminal or a serial port
//! (docs/interfaces.md §5.2). [`SimSetup::from_args`] checks every option and boots the
//! vehicle before any port is opened.

use super::{Failure, VehicleSetup, check_speed, signing_key, stop_flag, usage, work};
use crate::cli::SimArgs;
use std::io::Write;
use vbs_bridge::port::{open_serial, pty_pair, slave_path};
use vbs_bridge::sim_vehicle::{SimConfig, VirtualVehicle};

/// The virtual prototype, checked and booted.
pub struct SimSetup {
    /// The vehicle at vehicle time 0.
    pub vehicle: VirtualVehicle,
    /// How it starts, in words (for stderr).
    pub start: String,
}

/// `--param NAME=VALUE`.
fn ardupilot_param(p: &str) -> Result<(String, f32), Failure> {
    let (name, value) = p.split_once('=').ok_or_else(|| {
        usage(format!(
            "--param {p}: not NAME=VALUE (e.g. SERVO10_FUNCTION=7, BATT2_MONITOR=0)"
        ))
    })?;
    let value: f32 = value
        .trim()
        .parse()
        .map_err(|_| usage(format!("--param {p}: {value} is not a number")))?;
    Ok((name.trim().to_string(), value))
}

/// How a vehicle starts, in words.
pub fn describe_start(floating: bool, y0: &[f64], fills: [f64; 2], pool_depth: f64) -> String {
    format!(
        "{} at CB depth {:.4} m, pitch {:.2}°, fills {:.3} fore {:.3} aft, in a pool {} m deep",
        if floating { "floating" } else { "at rest" },
        y0[vbs_model::maneuver::Z],
        y0[vbs_model::maneuver::THETA].to_degrees(),
        fills[0],
        fills[1],
        pool_depth
    )
}

impl SimSetup {
    /// Every option checked, the vehicle booted (a vehicle that cannot float where asked to
    /// is refused here).
    pub fn from_args(a: &SimArgs) -> Result<Self, Failure> {
        check_speed(a.speed, "0 < X ≤ 1000")?;
        let v = VehicleSetup::from_args(&a.vehicle)?;
        let key = signing_key(a.signing_key.as_deref())?;
        let mut cfg = SimConfig::new(v.params.params);
        if let Some(d) = v.pool_depth {
            cfg.pool_depth = d;
        }
        cfg.seed = v.seed;
        cfg.noise = v.noise;
        cfg.initial_depth = v.initial_depth;
        cfg.floating = v.floating;
        cfg.initial_fill = v.initial_fill;
        cfg.signing = key;
        super::check(
            "--leak",
            a.leak,
            "a loss of buoyancy ≥ 0 N/s",
            a.leak >= 0.0,
        )?;
        cfg.leak_n_per_s = a.leak;
        for p in &a.ardupilot_params {
            cfg.ardupilot_params.push(ardupilot_param(p)?);
        }
        let vehicle = VirtualVehicle::new(&cfg).map_err(usage)?;
        let start = describe_start(
            v.floating,
            vehicle.state().as_slice(),
            vehicle.fills(),
            vehicle.pool_depth(),
        );
        Ok(Self { vehicle, start })
    }
}

/// Run `vbs-bridge sim-vehicle`.
pub fn run(a: &SimArgs) -> Result<(), Failure> {
    let SimSetup { mut vehicle, start } = SimSetup::from_args(a)?;
    let v = &mut vehicle;
    let stop = stop_flag()?;
    let set_timeout = |p: &mut serialport::TTYPort, d| {
        let _ = serialport::SerialPort::set_timeout(p, d);
    };
    let quiet = a.quiet;
    let announce = |path: &str| {
        if !quiet {
            eprintln!(
                "vbs-bridge sim-vehicle: virtual prototype on {path} (speed {}×, seed {}), {start}; Ctrl-C stops",
                a.speed, a.vehicle.seed
            );
        }
    };
    let result = if a.pty {
        let (master, slave) = pty_pair().map_err(Failure::Work)?;
        let path = slave_path(&slave).ok_or_else(|| work("the pseudo-terminal has no path"))?;
        let mut out = std::io::stdout();
        let _ = writeln!(out, "{path}");
        let _ = out.flush();
        announce(&path);
        // Nobody reads: what does not fit is dropped, what waits in the pty stays (a reader
        // opening late finds a backlog there, as with an autopilot).
        let on_full = |_: &mut serialport::TTYPort| {};
        vbs_bridge::sim_vehicle::run(v, master, a.speed, &stop, set_timeout, on_full, || None)
    } else {
        let path = a.port.clone().unwrap_or_default();
        let port = open_serial(&path, a.baud).map_err(usage)?;
        announce(&path);
        let baud = a.baud;
        vbs_bridge::sim_vehicle::run(
            v,
            port,
            a.speed,
            &stop,
            set_timeout,
            |_| {},
            || open_serial(&path, baud).ok(),
        )
    };
    result.map_err(work)?;
    if !quiet {
        let s = v.stats;
        eprintln!(
            "vbs-bridge sim-vehicle: stopped at t = {:.1} s: {} frames sent, {} commands accepted, {} refused, {} ignored (unsigned), {} GCS heartbeats, {} failsafes, {} parameters set, {} refused, {} MAVFTP requests refused, {} touchdowns on the pool floor",
            v.time(),
            s.sent,
            s.accepted,
            s.refused,
            s.ignored_unsigned,
            s.gcs_heartbeats,
            s.failsafes,
            s.params_set,
            s.params_refused,
            s.ftp_naks,
            s.floor_contacts
        );
    }
    Ok(())
}
