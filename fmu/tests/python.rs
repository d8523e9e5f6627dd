//! The FMUs in the Python masters of the test venv: fmpy (validate, simulate_fmu against
//! `vbs simulate`, serialized states; the declared limits; FMI 3.0 against FMI 2.0, early
//! return, states across processes; VbsController wired to VbsVehicle against `vbs
//! simulate`'s closed loop) and libcosimpy (libcosim: VbsVehicle alone, 2 × VbsActuator +
//! VbsHull converging to it, and the closed loop). The scripts are tests/fmu/check_*.py; each
//! gets the FMU directory, the `vbs` binary, a work directory and a directory with the start
//! values that make VbsVehicle and VbsController the demo platform (`vbs_fmu::start`).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn python() -> PathBuf {
    let p = std::env::var_os("VBS_PYTHON")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join(".venv/bin/python"));
    assert!(
        p.exists(),
        "{} is missing: run ./scripts/python-env.sh (scripts/test.sh does)",
        p.display()
    );
    p
}

fn run(script: &str) {
    let root = root();
    let fmus = root.join("target/fmu");
    assert!(
        fmus.join("VbsVehicle.fmu").exists(),
        "run `cargo xtask fmu` first (scripts/test.sh does)"
    );
    let vbs = root.join("target/release/vbs");
    assert!(
        vbs.exists(),
        "{} is missing: build the workspace in release first",
        vbs.display()
    );
    let work = std::env::temp_dir().join(format!("vbs-fmu-{script}-{}", std::process::id()));
    let start = work.join("start");
    std::fs::create_dir_all(&start).unwrap();
    let demo = vbs_model::params::Params::demo_platform().unwrap();
    for kind in [vbs_fmu::Kind::Vehicle, vbs_fmu::Kind::Controller] {
        let json = vbs_fmu::start::start_values_json(kind, &demo).unwrap();
        std::fs::write(start.join(format!("{}.json", kind.info().name)), json).unwrap();
    }
    let out = Command::new(python())
        .arg(root.join("tests/fmu").join(script))
        .args([&fmus, &vbs, &work, &start])
        .output()
        .expect("python runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    println!("{stdout}");
    assert!(
        out.status.success(),
        "{script} failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
            .lines()
            .rev()
            .take(40)
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
fn fmpy_validates_simulates_and_restores() {
    run("check_fmpy.py");
}

#[test]
fn fmpy_sees_the_declared_limits_and_the_hardware_saturates() {
    run("check_limits.py");
}

#[test]
fn libcosim_runs_the_vehicle_and_the_coupled_system() {
    run("check_libcosim.py");
}

#[test]
fn the_controller_fmu_wired_to_the_vehicle_fmu_is_vbs_simulates_closed_loop() {
    run("check_controller.py");
}

#[test]
fn fmi3_fmus_validate_equal_their_fmi2_twins_return_early_and_restore_across_processes() {
    run("check_fmi3.py");
}
