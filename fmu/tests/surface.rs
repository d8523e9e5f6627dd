//! The free surface through the Rust `fmi` importer: VbsVehicle started floating
//! (`initial_floating`) dives and surfaces again on the same trajectory as `vbs simulate` of
//! the same timed inputs (the agreement rule: 1e-6 relative, floors 1e-6 m and 1e-5°);
//! VbsHull starts at the floating equilibrium of its initial water; no equilibrium (heavy)
//! is fmi2Error with a message naming W − B.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use std::path::PathBuf;
use vbs_fmu::Kind;
use vbs_model::params::Params;
use vbs_model::vehicle::Body;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn import(kind: Kind) -> Fmi2Import {
    let p = root().join(format!("target/fmu/{}.fmu", kind.info().name));
    assert!(
        p.exists(),
        "{} is missing: run `cargo xtask fmu` first",
        p.display()
    );
    fmi::import::from_path(p).expect("the FMU imports")
}

fn vr(kind: Kind, name: &str) -> u32 {
    kind.variables()
        .unwrap()
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no {name}")) as u32
}

/// Both tanks at 0.2 (the notional vehicle 0.49 N light: it floats); both pumps at 14 V from
/// 1 s to 12 s (heavy: it dives), off; both vents open 25–30 s (light again: it rises and
/// surfaces). The same as the scenario file below.
const INPUTS: [(f64, [f64; 4]); 5] = [
    (0.0, [0.0, 0.0, 0.0, 0.0]),
    (1.0, [14.0, 0.0, 14.0, 0.0]),
    (12.0, [0.0, 0.0, 0.0, 0.0]),
    (25.0, [0.0, 7.8e-5, 0.0, 7.8e-5]),
    (30.0, [0.0, 0.0, 0.0, 0.0]),
];
const SCENARIO: &str = "initial_depth = \"float\"\ninitial_fill = 0.2\nduration = 60.0\n\
[[step]]\nt_s = 1.0\nfore = { voltage = 14.0 }\naft = { voltage = 14.0 }\n\
[[step]]\nt_s = 12.0\nfore = { voltage = 0.0 }\naft = { voltage = 0.0 }\n\
[[step]]\nt_s = 25.0\nfore = { vent_ratio = 7.8e-5 }\naft = { vent_ratio = 7.8e-5 }\n\
[[step]]\nt_s = 30.0\nfore = { vent_ratio = 0.0 }\naft = { vent_ratio = 0.0 }\n";

fn floating_vehicle(imp: &Fmi2Import, name: &str, fill: f64) -> InstanceCS {
    let k = Kind::Vehicle;
    let mut inst = imp.instantiate_cs(name, false, true).expect("instantiates");
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.set_boolean(&[vr(k, "initial_floating")], &[1])
        .unwrap();
    inst.set_real(
        &[vr(k, "fore.initial_fill"), vr(k, "aft.initial_fill")],
        &[fill, fill],
    )
    .unwrap();
    inst.enter_initialization_mode().unwrap();
    inst
}

/// `vbs simulate` of the scenario: (t, depth, pitch in degrees) every 10 ms.
fn reference() -> Vec<(f64, f64, f64)> {
    let dir = std::env::temp_dir().join(format!("vbs-fmu-surface-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (scenario, csv) = (dir.join("dive.toml"), dir.join("dive.csv"));
    std::fs::write(&scenario, SCENARIO).unwrap();
    let vbs = root().join("target/release/vbs");
    assert!(vbs.exists(), "build the workspace in release first");
    let out = std::process::Command::new(vbs)
        .args(["simulate", "--quiet", "--scenario"])
        .arg(&scenario)
        .arg("--out")
        .arg(&csv)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (t, z, th) = (col("t_s"), col("depth_m"), col("pitch_deg"));
    lines
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            let f = |i: usize| v[i].parse::<f64>().unwrap();
            (f(t), f(z), f(th))
        })
        .collect()
}

#[test]
fn a_floating_vehicle_dives_and_surfaces_as_vbs_simulate_does() {
    let reference = reference();
    let imp = import(Kind::Vehicle);
    let k = Kind::Vehicle;
    let inputs = [
        "fore.voltage",
        "fore.vent_ratio",
        "aft.voltage",
        "aft.vent_ratio",
    ]
    .map(|n| vr(k, n));
    let outs = [vr(k, "depth"), vr(k, "pitch")];
    let mut inst = floating_vehicle(&imp, "dive", 0.2);
    inst.exit_initialization_mode().unwrap();
    let mut next = 0;
    let (mut min_depth, mut max_depth, mut worst) = (f64::INFINITY, 0.0f64, (0.0f64, 0.0f64));
    for (n, &(t, z_ref, th_ref)) in reference.iter().enumerate() {
        if n > 0 {
            inst.do_step(reference[n - 1].0, t - reference[n - 1].0, true)
                .unwrap();
        }
        while next < INPUTS.len() && INPUTS[next].0 <= t + 1e-9 {
            inst.set_real(&inputs, &INPUTS[next].1).unwrap();
            next += 1;
        }
        let mut v = [0.0; 2];
        inst.get_real(&outs, &mut v).unwrap();
        let (z, th) = (v[0], v[1].to_degrees());
        min_depth = min_depth.min(z);
        max_depth = max_depth.max(z);
        let (dz, dth) = ((z - z_ref).abs(), (th - th_ref).abs());
        worst = (worst.0.max(dz), worst.1.max(dth));
        assert!(
            dz <= (1e-6 * z_ref.abs()).max(1e-6) && dth <= (1e-6 * th_ref.abs()).max(1e-5),
            "t = {t}: depth {z} vs {z_ref}, pitch {th} vs {th_ref} deg"
        );
    }
    println!("worst |dZ| {:.1e} m, |dθ| {:.1e}°", worst.0, worst.1);
    assert!(max_depth > 1.0, "it dives: {max_depth} m");
    assert!(
        min_depth < 0.1,
        "it floats at the start and the end: {min_depth} m"
    );
}

#[test]
fn the_hull_starts_at_the_floating_equilibrium_of_its_initial_water() {
    let k = Kind::Hull;
    let imp = import(k);
    let mut inst = imp.instantiate_cs("hull", false, true).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.set_boolean(&[vr(k, "initial_floating")], &[1])
        .unwrap();
    let water = [0.03, 0.06];
    inst.set_real(
        &[
            vr(k, "initial_fore_water_mass"),
            vr(k, "initial_aft_water_mass"),
        ],
        &water,
    )
    .unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let mut v = [0.0; 2];
    inst.get_real(&[vr(k, "depth"), vr(k, "pitch")], &mut v)
        .unwrap();
    let body = Body::from_params(&Params::notional().unwrap()).unwrap();
    let (z, th) = body
        .floating_equilibrium([water[0] / 1000.0, water[1] / 1000.0])
        .unwrap();
    assert_eq!((v[0], v[1]), (z, th));
    // Left alone it stays there.
    inst.do_step(0.0, 30.0, true).unwrap();
    let mut w = [0.0; 2];
    inst.get_real(&[vr(k, "depth"), vr(k, "pitch")], &mut w)
        .unwrap();
    assert!(
        (w[0] - z).abs() < 1e-9 && (w[1] - th).abs() < 1e-8,
        "{w:?} vs {z}, {th}"
    );
}

/// What the FMUs logged (the fmi crate's C logger forwards to the `log` crate).
static LOG: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());

struct Capture;
impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        LOG.lock().unwrap().push(format!("{}", r.args()));
    }
    fn flush(&self) {}
}

#[test]
fn no_floating_equilibrium_is_an_error_naming_w_minus_b() {
    let _ = log::set_boxed_logger(Box::new(Capture));
    log::set_max_level(log::LevelFilter::Trace);
    let imp = import(Kind::Vehicle);
    let mut inst = floating_vehicle(&imp, "heavy", 0.9);
    let r = inst.exit_initialization_mode();
    assert!(r.is_err(), "full tanks are heavy: {r:?}");
    let log = LOG.lock().unwrap();
    assert!(
        log.iter()
            .any(|m| m.contains("initial_floating") && m.contains("W - B = ")),
        "{log:?}"
    );
}
