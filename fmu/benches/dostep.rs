//! doStep cost of VbsVehicle through the Rust `fmi` importer: maneuver 1 (60 s) at 1 ms and
//! 10 ms communication steps (inputs as a master would set them: 18 V on the fore pump and
//! the aft vent at 7.8e-5 from t = 0, the pump cut at 29.2 s; depth and pitch read after each
//! step), against the same polling of the model in-process (the baseline) in the same run.
//!
//! `cargo bench -p vbs-fmu --bench dostep` (needs `cargo xtask fmu` first).
//!
//! Wall times on a shared machine are noisy; the stable measure of a doStep's cost is its
//! instruction count. `VBS_DOSTEP_ONCE=1` runs the FMU once at each step (no repetitions, no
//! in-process baseline) for callgrind, and `VBS_FMU=PATH` loads another build of the FMU
//! (an older one, to compare):
//!
//! ```sh
//! VBS_DOSTEP_ONCE=1 valgrind --tool=callgrind --callgrind-out-file=cg.out \
//!     target/release/deps/dostep-*[^.d]
//! callgrind_annotate --inclusive=yes cg.out | grep fmi2DoStep
//! ```
#![allow(clippy::unwrap_used, clippy::expect_used)]

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use std::time::Instant;
use vbs_fmu::Kind;
use vbs_model::maneuver::{Inputs, Start, Stepper, THETA, Vehicle, Z};
use vbs_model::params::Params;

fn vr(name: &str) -> u32 {
    Kind::Vehicle
        .variables()
        .unwrap()
        .iter()
        .position(|v| v.name == name)
        .unwrap() as u32
}

fn fmu_run(imp: &Fmi2Import, dt: f64) -> (f64, f64) {
    let (volt, vent, depth, pitch) = (
        vr("fore.voltage"),
        vr("aft.vent_ratio"),
        vr("depth"),
        vr("pitch"),
    );
    let mut inst = imp.instantiate_cs("bench", false, false).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.set_real(&[volt, vent], &[18.0, 7.8e-5]).unwrap();
    let n = (60.0 / dt).round() as u64;
    let cut = (29.2 / dt).round() as u64;
    let mut out = [0.0; 2];
    let t0 = Instant::now();
    for k in 0..n {
        if k == cut {
            inst.set_real(&[volt], &[0.0]).unwrap();
        }
        inst.do_step(k as f64 * dt, dt, true).unwrap();
        inst.get_real(&[depth, pitch], &mut out).unwrap();
    }
    (t0.elapsed().as_secs_f64(), out[0])
}

fn native_run(dt: f64) -> (f64, f64) {
    let p = Params::notional().unwrap();
    let v = Vehicle::from_params(&p).unwrap();
    let on = Inputs {
        voltage: [18.0, 0.0],
        vent_ratio: [0.0, 7.8e-5],
        ..Inputs::default()
    };
    let off = Inputs {
        voltage: [0.0, 0.0],
        ..on
    };
    let mut s = Stepper::new(
        v,
        Start {
            depth: 5.0,
            pitch: None,
            fill: [0.4, 0.4],
        },
        on,
        vbs_model::ode::Options::with_rtol(1e-8),
    )
    .unwrap();
    let n = (60.0 / dt).round() as u64;
    let cut = (29.2 / dt).round() as u64;
    let mut z = 0.0;
    let t0 = Instant::now();
    for k in 0..n {
        if k == cut {
            s.set_inputs(k as f64 * dt, off).expect("at the horizon");
        }
        let t = (k + 1) as f64 * dt;
        s.cover(t).unwrap();
        let y = s.state_at(t);
        z = y[Z] + 0.0 * y[THETA];
    }
    (t0.elapsed().as_secs_f64(), z)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let path = std::env::var_os("VBS_FMU").map_or_else(
        || std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/VbsVehicle.fmu"),
        std::path::PathBuf::from,
    );
    let imp: Fmi2Import = fmi::import::from_path(&path).expect("run `cargo xtask fmu` first");
    if std::env::var_os("VBS_DOSTEP_ONCE").is_some() {
        for dt in [0.001_f64, 0.01] {
            let (t, z) = fmu_run(&imp, dt);
            println!(
                "  {:>4} ms steps, once: {:.3} s, final depth {z:.6} m",
                dt * 1e3,
                t
            );
        }
        return;
    }
    println!("VbsVehicle, maneuver 1 (60 s), median of 7 runs after one warm-up, this machine:");
    for dt in [0.001_f64, 0.01] {
        let n = (60.0 / dt).round();
        let _ = (fmu_run(&imp, dt), native_run(dt));
        let mut f = Vec::new();
        let mut m = Vec::new();
        let (mut zf, mut zm) = (0.0, 0.0);
        for _ in 0..7 {
            let (a, z) = fmu_run(&imp, dt);
            f.push(a);
            zf = z;
            let (b, z) = native_run(dt);
            m.push(b);
            zm = z;
        }
        let (tf, tm) = (median(f), median(m));
        println!(
            "  {:>4} ms steps: FMU {:.2} µs per doStep ({:.0}x real time); model polled in-process {:.2} µs per step; FMU/model = {:.2}; final depth {zf:.6} m (model {zm:.6} m)",
            dt * 1e3,
            tf / n * 1e6,
            60.0 / tf,
            tm / n * 1e6,
            tf / tm
        );
    }
}
