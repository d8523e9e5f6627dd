//! The recorder's CPU use at 115200 baud at full line rate (not a criterion bench: it takes
//! half a minute, so it stays out of `cargo test`):
//!
//!     cargo bench -p vbs-bridge --bench line_rate            # 30 s
//!     VBS_LINE_RATE_S=60 cargo bench -p vbs-bridge --bench line_rate
//!
//! It makes a pty, starts `vbs-bridge record` on it and writes the virtual vehicle's telemetry
//! into the other end at 11 520 bytes/s (115200 baud, 8N1: ten bits a byte), in chunks of one
//! millisecond's bytes (a USB serial adapter hands over data every 1–16 ms; 1 ms is the worst
//! case). It reads the recorder's user + system CPU time from /proc/PID/stat before and after
//! and reports the share of one core. Target: under 2 %.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use vbs_bridge::port::{pty_pair, slave_path};
use vbs_bridge::sim_vehicle::{SimConfig, VirtualVehicle};
use vbs_model::params::Params;

const BYTES_PER_S: f64 = 115_200.0 / 10.0;

fn cpu_seconds(pid: u32, tick: f64) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).unwrap();
    // Fields after the command name (which may hold spaces) start after the last ')'.
    let rest = &stat[stat.rfind(')').unwrap() + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the whole line: 12 and 13 after the name.
    (f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap()) / tick
}

fn main() {
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let seconds: f64 = std::env::var("VBS_LINE_RATE_S")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(30.0);
    let tick: f64 = Command::new("getconf")
        .arg("CLK_TCK")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(100.0);
    // Telemetry enough for the run (the vehicle's own mix, ~2.0 kB per vehicle second).
    let mut v = VirtualVehicle::new(&SimConfig::new(Params::demo_platform().unwrap())).unwrap();
    let mut data = Vec::new();
    let mut t = 0.0;
    while (data.len() as f64) < BYTES_PER_S * (seconds + 3.0) {
        t += 10.0;
        v.advance(t).unwrap();
        data.extend(v.take_output());
    }
    let (mut master, slave) = pty_pair().unwrap();
    let path = slave_path(&slave).unwrap();
    let out = std::env::temp_dir().join(format!("vbs-line-rate-{}.mcap", std::process::id()));
    let mut rec = Command::new(env!("CARGO_BIN_EXE_vbs-bridge"))
        .args(["record", "--port", &path, "--baud", "115200", "--quiet"])
        .arg("--out")
        .arg(&out)
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let start = Instant::now();
    let mut sent = 0usize;
    let mut cpu0 = None;
    let mut t_cpu0 = 0.0;
    loop {
        let el = start.elapsed().as_secs_f64();
        if el >= seconds + 1.0 {
            break;
        }
        if cpu0.is_none() && el >= 1.0 {
            cpu0 = Some(cpu_seconds(rec.id(), tick));
            t_cpu0 = el;
        }
        let due = ((el * BYTES_PER_S) as usize).min(data.len());
        if due > sent {
            master.write_all(&data[sent..due]).unwrap();
            sent = due;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    let wall = start.elapsed().as_secs_f64() - t_cpu0;
    let cpu = cpu_seconds(rec.id(), tick) - cpu0.unwrap();
    Command::new("kill")
        .args(["-TERM", &rec.id().to_string()])
        .status()
        .unwrap();
    let status = rec.wait().unwrap();
    let log = vbs_telemetry::read_log(&std::fs::read(&out).unwrap()).unwrap();
    let frames = log.topic("/mavlink/raw").count();
    let _ = std::fs::remove_file(&out);
    let share = 100.0 * cpu / wall;
    println!(
        "line_rate: {sent} bytes in {:.1} s ({:.0} B/s, {frames} frames recorded, exit {status}): recorder CPU {cpu:.2} s over {wall:.1} s = {share:.2} % of one core (target < 2 %)",
        start.elapsed().as_secs_f64(),
        sent as f64 / start.elapsed().as_secs_f64()
    );
    assert!(share < 2.0, "the recorder used {share:.2} % of a core");
}
