//! `--plot FILE` is checked before any work: a file the command cannot write (an extension
//! other than .png or .svg) is refused at once with exit 2, naming the extension and what is
//! allowed, instead of after a fit whose result would be lost.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn vbs(args: &[&str]) -> (Output, Duration) {
    let t0 = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_vbs"))
        .args(args)
        .output()
        .expect("vbs runs");
    (out, t0.elapsed())
}

fn repo(rel: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(rel)
        .display()
        .to_string()
}

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("vbs-plot-args-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The shipped identification maneuver on the demo platform, as `vbs simulate` logs it.
fn identification_log(dir: &Path) -> PathBuf {
    let log = dir.join("id.mcap");
    let (o, _) = vbs(&[
        "simulate",
        "--params",
        &repo("data/demo_platform.toml"),
        "--scenario",
        &repo("data/identification_scenario.toml"),
        "--out",
        log.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    log
}

/// Exit 2 with a message naming `.jpg` and the allowed `.png` and `.svg`, nothing on stdout,
/// no file written.
fn refused_at_once(args: &[&str], file: &Path) -> Duration {
    let (o, took) = vbs(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "vbs {args:?}: {err}");
    for needle in ["\".jpg\"", ".png", ".svg", "--plot"] {
        assert!(err.contains(needle), "stderr lacks {needle:?}: {err}");
    }
    assert!(
        o.stdout.is_empty(),
        "stdout: {}",
        String::from_utf8_lossy(&o.stdout)
    );
    assert!(!file.exists());
    took
}

#[test]
fn fit_refuses_a_jpg_plot_before_fitting() {
    let dir = tmpdir("fit");
    let log = identification_log(&dir);
    let log = log.to_str().unwrap();
    let jpg = dir.join("out.jpg");
    let took = refused_at_once(&["fit", log, "--plot", jpg.to_str().unwrap()], &jpg);
    assert!(took < Duration::from_millis(100), "refused after {took:?}");
    // The bound means something: the fit itself (same log, a plot it can write) takes longer.
    let png = dir.join("out.png");
    let (o, fitted) = vbs(&["fit", log, "--plot", png.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(png.is_file());
    assert!(
        fitted > Duration::from_millis(100),
        "the fit took {fitted:?}"
    );
    // A plot directory that cannot be made is refused before the fit as well.
    let blocker = dir.join("a_file");
    std::fs::write(&blocker, b"not a directory").unwrap();
    let inside = blocker.join("sub").join("fit.png");
    let (o, took) = vbs(&["fit", log, "--plot", inside.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("cannot create the directory"), "{err}");
    assert!(took < Duration::from_millis(100), "refused after {took:?}");
}

#[test]
fn every_analysis_refuses_a_jpg_plot_before_its_work() {
    let dir = tmpdir("analyze");
    let jpg = dir.join("out.jpg");
    let p = jpg.to_str().unwrap();
    for args in [
        vec!["analyze", "fill-limit"],
        vec![
            "analyze",
            "force",
            "--depth-limit",
            "30",
            "--pressure-limit",
            "9e5",
        ],
        vec!["analyze", "vent-time", "--vent-ratio", "1e-4"],
        vec!["analyze", "efficiency"],
        vec![
            "analyze",
            "cabs",
            "--depth",
            "30",
            "--fill",
            "0.8",
            "--cabs-pressure",
            "350e5",
        ],
        vec![
            "analyze",
            "size",
            "--neutral-volume",
            "2e-4",
            "--max-force",
            "0.4",
        ],
    ] {
        let mut a = args.clone();
        a.extend(["--plot", p, "--json"]);
        let took = refused_at_once(&a, &jpg);
        assert!(
            took < Duration::from_millis(100),
            "{args:?} refused after {took:?}"
        );
    }
    // Refused before the input is even looked at: a bad vent ratio is not what is reported.
    let (o, _) = vbs(&["analyze", "vent-time", "--vent-ratio", "7", "--plot", p]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("\".jpg\""), "{err}");
}
