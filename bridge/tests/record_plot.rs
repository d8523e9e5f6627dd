//! `vbs-bridge record --plot` (issue 28): a short session with the virtual prototype, the log
//! just written drawn (measured depth, pitch, pump current, commanded inputs) and its summary
//! in the one JSON style of every `--json` (cli/tests/support/json_style.rs, shared).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;
#[path = "../../cli/tests/support/json_style.rs"]
mod json_style;

use common::*;
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use vbs_figures::log::{Measured, figure};
use vbs_telemetry::read_log;

/// A child process killed when the test ends, however it ends.
struct Guard(Child);

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// The demo platform's shared pump: the selector to fore, the pump on for 1.6 s, then off.
const PLAN: &str = r#"
[[command]]
t_s = 0.2
output = "selector"
value = 1
[[command]]
t_s = 0.4
output = "pump"
value = 1.0
[[command]]
t_s = 2.0
output = "pump"
value = 0
"#;

#[test]
fn a_recording_is_drawn_once_written_and_its_summary_is_the_one_json_style() {
    let dir = tempdir("record-plot");
    let plan = dir.join("plan.toml");
    std::fs::write(&plan, PLAN).unwrap();
    let mut c = Command::new(bridge())
        .args([
            "sim-vehicle",
            "--pty",
            "--quiet",
            "--speed",
            "4",
            "--seed",
            "5",
            "--initial-depth",
            "1.0",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(c.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let _sim = Guard(c);
    let pty = line.trim().to_string();
    let out = dir.join("run.mcap");
    let png = dir.join("run.png");
    let o = Command::new(bridge())
        .args(["record", "--port", &pty, "--speed", "4", "--duration", "3"])
        .arg("--out")
        .arg(&out)
        .arg("--script")
        .arg(&plan)
        .arg("--plot")
        .arg(&png)
        .arg("--quiet")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    json_style::assert_style("vbs-bridge record", &stdout);
    // The PNG: a picture of the figure's size.
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let log = read_log(&std::fs::read(&out).unwrap()).unwrap();
    let m = Measured::from_log(&log, "run.mcap").unwrap();
    let fig = figure("run", &m);
    let (w, h) = fig.size();
    let ihdr = |k: usize| u32::from_be_bytes(bytes[k..k + 4].try_into().unwrap());
    assert_eq!((ihdr(16), ihdr(20)), (w, h));
    // What it drew: 3 s of vehicle time from 1 m deep, the shared pump's current and the
    // commanded inputs from /vbs/actuators (the throttle on at 0.4 s and off at 2 s).
    let span = m.depth.t.last().unwrap() - m.depth.t[0];
    assert!((2.0..=3.5).contains(&span), "{span} s of depth");
    assert!(
        (m.depth.v[0] - 1.0).abs() < 0.05,
        "starts at {} m",
        m.depth.v[0]
    );
    assert_eq!(m.current.len(), 1);
    assert_eq!(m.current[0].label, "pump");
    assert!(
        m.current[0].v.iter().any(|&i| i > 0.1),
        "the pump drew current"
    );
    assert_eq!(m.input_source, Some("/vbs/actuators"));
    let throttle = m
        .inputs
        .iter()
        .find(|t| t.label == "pump throttle")
        .unwrap();
    let on: Vec<f64> = throttle
        .t
        .iter()
        .zip(&throttle.v)
        .filter(|(_, v)| **v > 0.5)
        .map(|(t, _)| *t)
        .collect();
    assert!(!on.is_empty(), "{throttle:?}");
    assert!(
        on[0] > 0.3 && *on.last().unwrap() < 2.2,
        "throttle on {on:?}"
    );
    let titles: Vec<&str> = fig.panels.iter().map(|p| p.title.as_str()).collect();
    assert_eq!(titles[3], "(d) Commanded inputs (/vbs/actuators)");
    let legend: Vec<&str> = fig.panels[3]
        .series
        .iter()
        .map(|s| s.label.as_str())
        .collect();
    assert!(legend.contains(&"pump throttle") && legend.contains(&"selector (1 fore, 0 aft)"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_plot_it_cannot_write_is_refused_before_the_port_is_opened() {
    let o = Command::new(bridge())
        .args([
            "record",
            "--port",
            "/dev/does-not-exist",
            "--out",
            "/tmp/never.mcap",
            "--plot",
            "/tmp/never.jpg",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("--plot /tmp/never.jpg") && err.contains(".png"),
        "{err}"
    );
    assert!(!std::path::Path::new("/tmp/never.mcap").exists());
}
