//! fmusim, the FMI project's reference importer (modelica/Reference-FMUs), on every FMU:
//! FMI 2.0, and FMI 3.0 without early return, with it, and with it in Event Mode. Runs only
//! when `VBS_FMUSIM` names the fmusim binary (it is not in the test venv: built from source,
//! e.g. /work/tools-build/.fmusim/bin/fmusim on the project's machine); otherwise each test
//! says why it is skipped and passes.
//!
//! What is checked: each run exits 0 with no error in the FMU's log; every communication
//! point of every FMI 3.0 run is the FMI 2.0 run's, to the 16 digits fmusim writes; with early
//! return the extra rows fmusim records are at the model's events (maneuver 1's aft tank
//! empty and fore pump stall, at `vbs simulate`'s times); a state fmusim saved at 1.5 s,
//! loaded by another fmusim process and run to 3 s, gives the uninterrupted run's rows.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;
use vbs_fmu::Kind;

/// fmusim, if `VBS_FMUSIM` names it (None: skipped, said on stderr).
fn fmusim(test: &str) -> Option<PathBuf> {
    let Some(p) = std::env::var_os("VBS_FMUSIM") else {
        eprintln!(
            "{test}: skipped: VBS_FMUSIM is not set (set it to the fmusim binary of modelica/Reference-FMUs to run the FMUs in the reference importer)"
        );
        return None;
    };
    let p = PathBuf::from(p);
    assert!(p.is_file(), "VBS_FMUSIM = {} is not a file", p.display());
    Some(p)
}

fn fmu(kind: Kind, version: u8) -> PathBuf {
    let dir = if version == 3 { "fmi3/" } else { "" };
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(format!("../target/fmu/{dir}{}.fmu", kind.info().name));
    assert!(
        p.exists(),
        "{} is missing: run `cargo xtask fmu` first",
        p.display()
    );
    p
}

fn work(test: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vbs-fmusim-{test}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The inputs of each FMU as fmusim's CSV (a repeated time is a step change), over 40 s.
fn inputs(kind: Kind) -> &'static str {
    match kind {
        Kind::Actuator => "\"time\",\"voltage\",\"vent_ratio\",\"depth\"\n0,18,0,1\n40,18,0,1\n",
        Kind::Hull => {
            "\"time\",\"fore.water_mass\",\"aft.water_mass\"\n0,0.1,0.1\n5,0.1,0.1\n5,0.12,0.1\n40,0.12,0.1\n"
        }
        // Maneuver 1 (thesis Fig. 14): fore pump at 18 V, aft vent open.
        Kind::Vehicle => {
            "\"time\",\"fore.voltage\",\"aft.vent_ratio\"\n0,18,7.8e-5\n40,18,7.8e-5\n"
        }
        Kind::Controller => {
            "\"time\",\"depth\",\"depth_setpoint\"\n0,1,1\n2,1,1\n2,1,1.5\n40,1.2,1.5\n"
        }
    }
}

/// One fmusim run's rows: (time, the other fields as written).
type Rows = Vec<(f64, Vec<String>)>;

/// Run fmusim on `fmu` with `args`, check it succeeded without an FMU error, read its CSV.
fn run(fmusim: &Path, fmu: &Path, dir: &Path, tag: &str, args: &[&str]) -> Rows {
    let (csv, log) = (
        dir.join(format!("{tag}.csv")),
        dir.join(format!("{tag}.log")),
    );
    let out = Command::new(fmusim)
        .args(["--interface-type", "cs", "--logging-on", "--log-file"])
        .arg(&log)
        .arg("--output-file")
        .arg(&csv)
        .args(args)
        .arg(fmu)
        .output()
        .unwrap();
    let log_text = std::fs::read_to_string(&log).unwrap_or_default();
    assert!(
        out.status.success(),
        "{tag}: fmusim failed ({}): {}\n{log_text}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    let bad: Vec<&str> = log_text
        .lines()
        .filter(|l| l.starts_with("[Error]") || l.starts_with("[Fatal]"))
        .collect();
    assert!(bad.is_empty(), "{tag}: the FMU logged errors: {bad:?}");
    let text = std::fs::read_to_string(&csv).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let mut f = l.split(',').map(str::to_string);
            let t: f64 = f.next().unwrap().parse().unwrap();
            (t, f.collect())
        })
        .collect()
}

/// The rows at the communication points (multiples of `h`: the first row at each), and the
/// times of the others (fmusim writes a row before and after an event: an early return off
/// the grid, or an input's step change handled in Event Mode at a point).
fn split(rows: &Rows, h: f64) -> (Rows, Vec<f64>) {
    let on = |t: f64| ((t / h).round() * h - t).abs() < 1e-9;
    let (mut grid, mut off): (Rows, Vec<f64>) = (Vec::new(), Vec::new());
    for (t, r) in rows {
        if on(*t) && grid.last().is_none_or(|(last, _)| last != t) {
            grid.push((*t, r.clone()));
        } else if off.last() != Some(t) {
            off.push(*t);
        }
    }
    (grid, off)
}

/// `vbs simulate` of maneuver 1 (`initial_depth = 5.0`, fore pump 18 V, aft vent 7.8e-5):
/// the aft tank's `empty` and the fore pump's `stall` [s] (tests/fmu/check_fmi3.py checks the
/// FMU's early returns against the same run to 1e-6 s).
const MANEUVER1_EVENTS: [f64; 2] = [15.956_965_722, 29.161_064_674];

#[test]
fn fmusim_runs_every_fmu_in_fmi2_and_fmi3_with_and_without_early_return() {
    let Some(fmusim) = fmusim("fmusim_runs_every_fmu") else {
        return;
    };
    let dir = work("all");
    let h = 0.5;
    let common = [
        "--stop-time",
        "40",
        "--output-interval",
        "0.5",
        "--input-file",
    ];
    for kind in Kind::ALL {
        let name = kind.info().name;
        let input = dir.join(format!("{name}.in.csv"));
        std::fs::write(&input, inputs(kind)).unwrap();
        let input = input.to_str().unwrap();
        let mut args: Vec<&str> = common.to_vec();
        args.push(input);
        let two = run(&fmusim, &fmu(kind, 2), &dir, &format!("{name}2"), &args);
        let (reference, off) = split(&two, h);
        assert_eq!(reference.len(), 81, "{name}: FMI 2.0 rows");
        assert!(off.is_empty(), "{name}: FMI 2.0 rows off the grid: {off:?}");
        let moved = (0..reference[0].1.len())
            .filter(|&j| reference.iter().any(|r| r.1[j] != reference[0].1[j]))
            .count();
        assert!(moved >= 2, "{name}: only {moved} outputs moved");
        for (tag, extra) in [
            ("3", &[][..]),
            ("3-early", &["--early-return-allowed"][..]),
            (
                "3-early-events",
                &["--early-return-allowed", "--event-mode-used"][..],
            ),
        ] {
            let mut a = args.clone();
            a.extend_from_slice(extra);
            let rows = run(&fmusim, &fmu(kind, 3), &dir, &format!("{name}{tag}"), &a);
            let (grid, off) = split(&rows, h);
            assert_eq!(
                grid, reference,
                "{name} FMI {tag}: the communication points differ from FMI 2.0's"
            );
            if extra.is_empty() {
                assert!(
                    off.is_empty(),
                    "{name} FMI {tag}: rows off the grid {off:?}"
                );
            } else if kind == Kind::Vehicle {
                assert_eq!(off.len(), 2, "{name} FMI {tag}: early returns at {off:?}");
                for (got, want) in off.iter().zip(MANEUVER1_EVENTS) {
                    assert!(
                        (got - want).abs() < 1e-6,
                        "{name} FMI {tag}: early return at {got} s, the event at {want} s"
                    );
                }
            }
            eprintln!(
                "{name} FMI {tag}: {} rows, {} communication points as FMI 2.0's, rows between them (events) at {off:?}",
                rows.len(),
                grid.len()
            );
        }
    }
}

#[test]
fn fmusim_continues_from_a_state_saved_by_another_fmusim_process() {
    let Some(fmusim) = fmusim("fmusim_continues_from_a_state") else {
        return;
    };
    let dir = work("state");
    let input = dir.join("in.csv");
    std::fs::write(&input, inputs(Kind::Vehicle)).unwrap();
    let input = input.to_str().unwrap();
    for version in [2, 3] {
        let path = fmu(Kind::Vehicle, version);
        let state = dir.join(format!("state{version}.bin"));
        let state = state.to_str().unwrap();
        // 0.25 s: the points from 0 and from 1.5 are the same floating-point numbers.
        let grid = ["--output-interval", "0.25", "--input-file", input];
        let whole = run(
            &fmusim,
            &path,
            &dir,
            &format!("whole{version}"),
            &[&grid[..], &["--stop-time", "3"]].concat(),
        );
        run(
            &fmusim,
            &path,
            &dir,
            &format!("first{version}"),
            &[
                &grid[..],
                &["--stop-time", "1.5", "--final-fmu-state-file", state],
            ]
            .concat(),
        );
        let second = run(
            &fmusim,
            &path,
            &dir,
            &format!("second{version}"),
            &[
                &grid[..],
                &[
                    "--start-time",
                    "1.5",
                    "--stop-time",
                    "3",
                    "--initial-fmu-state-file",
                    state,
                ],
            ]
            .concat(),
        );
        let tail: Rows = whole
            .iter()
            .filter(|(t, _)| *t >= 1.5 - 1e-9)
            .cloned()
            .collect();
        assert_eq!(tail.len(), 7, "FMI {version}: rows 1.5..3 s");
        assert_eq!(
            second, tail,
            "FMI {version}: the run from the saved state differs from the uninterrupted one"
        );
        eprintln!(
            "FMI {version}: state saved at 1.5 s by one fmusim, run to 3 s by another: {} rows as the uninterrupted run's",
            second.len()
        );
    }
}
