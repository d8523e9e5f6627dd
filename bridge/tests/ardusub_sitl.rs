//! The whole chain on the real firmware (issue 22): ArduSub SITL flying the VBS vehicle with
//! `vbs-bridge sitl-physics` as its physics (scripts/ardusub_sitl.sh), `vbs-bridge record`
//! running the identification plan (data/identification_plan.toml) over the script's pty
//! from a floating start, then `vbs fit` (vbs-fit) of that log. The physics runs the "pool
//! vehicle" of data/virtual_pool_vehicle.sets (the file's values 5 to 20 % off); the fit
//! starts from the file and must recover them within 3 %, the truth inside its 95 %
//! intervals.
//!
//! Runs when `VBS_ARDUSUB` names ArduSub SITL's binary (PATH/build/sitl/bin/ardusub, built
//! with ../shared/tools/build_ardusub.sh); skipped, saying so, otherwise (CI has no ArduSub).
//! `VBS_ARDUSUB_SPEEDUP` (default 1) runs SITL and the recorder that many times faster than
//! real time. They take the plan's 61 s of vehicle time and 15 s, and use SITL instances 3 and 4
//! (tcp 5790/5792, udp 9032; 5800/5802, 9042) so as not to meet a SITL someone runs by hand.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{bridge, repo, truth_sets};
use mavlink::dialects::ardupilotmega::{MavMessage, MavModeFlag};
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use vbs_bridge::frame::{FrameParser, Item};
use vbs_fit::{FitOptions, default_free, extract, fit};
use vbs_model::params::Params;

/// The script's process group, stopped as Ctrl-C would (SIGTERM to the script, which stops
/// what it started).
struct Script(Child);

impl Drop for Script {
    fn drop(&mut self) {
        let _ = Command::new("kill")
            .args(["-TERM", &self.0.id().to_string()])
            .status();
        let _ = self.0.wait();
    }
}

/// `VBS_ARDUSUB`, or None after saying why the test is skipped.
fn ardusub() -> Option<String> {
    let Ok(ardusub) = std::env::var("VBS_ARDUSUB") else {
        eprintln!(
            "skipped: VBS_ARDUSUB is not set (it names ArduSub SITL's binary, PATH/build/sitl/bin/ardusub, from ../shared/tools/build_ardusub.sh)"
        );
        return None;
    };
    assert!(
        std::path::Path::new(&ardusub).is_file(),
        "VBS_ARDUSUB={ardusub} is no file"
    );
    Some(ardusub)
}

/// scripts/ardusub_sitl.sh on SITL instance `instance` with the pool vehicle's truth and `extra`
/// sitl-physics options, its work folder `work`; the script and the pty it printed.
fn start_sitl(
    ardusub: &str,
    instance: u32,
    speed: &str,
    work: &std::path::Path,
    extra: &[&str],
    env: &[(&str, &str)],
) -> (Script, String) {
    let sets: Vec<String> = truth_sets()
        .iter()
        .flat_map(|(k, v)| ["--set".to_string(), format!("{k}={v}")])
        .collect();
    let mut script = Script(
        Command::new(repo().join("scripts/ardusub_sitl.sh"))
            .env("ARDUSUB", ardusub)
            .env("VBS_BRIDGE", bridge())
            .env("SITL_INSTANCE", instance.to_string())
            .env("SITL_SPEEDUP", speed)
            .env("SITL_WORK", work)
            .envs(env.iter().copied())
            // Floating at the params' initial fill, as the plan starts (sitl-physics' default).
            .args(["--seed", "1"])
            .args(extra)
            .args(&sets)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap(),
    );
    let mut line = String::new();
    BufReader::new(script.0.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let pty = line.trim().to_string();
    assert!(pty.starts_with("/dev/"), "the script printed {line:?}");
    (script, pty)
}

#[test]
fn ardusub_sitl_flies_the_identification_plan_and_the_fit_recovers_the_physics() {
    let Some(ardusub) = ardusub() else {
        return;
    };
    let speed = std::env::var("VBS_ARDUSUB_SPEEDUP").unwrap_or_else(|_| "1".into());
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("ardusub_sitl");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (script, pty) = start_sitl(&ardusub, 3, &speed, &dir.join("sitl"), &["--quiet"], &[]);
    let out = dir.join("identification.mcap");
    let clock = std::time::Instant::now();
    let o = Command::new(bridge())
        .args(["record", "--quiet", "--port", &pty, "--speed", &speed])
        .args(["--duration", "61"])
        // ArduSub streams SERVO_OUTPUT_RAW at a rate, not at each change: at the recorder's
        // default 10 Hz an input change is placed up to 0.1 s off, and the 0.5 s alternation
        // that dives the vehicle from the surface is then not the one the physics had.
        .args(["--rate", "SERVO_OUTPUT_RAW=50"])
        .arg("--out")
        .arg(&out)
        .arg("--script")
        .arg(repo().join("data/identification_plan.toml"))
        .output()
        .unwrap();
    let summary = String::from_utf8_lossy(&o.stdout).into_owned();
    assert_eq!(
        o.status.code(),
        Some(0),
        "record: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    drop(script);
    let host_s = clock.elapsed().as_secs_f64();
    let report: serde_json::Value = serde_json::from_str(&summary).unwrap();
    eprintln!("record's summary: {summary}");

    // Every command acked; the rates identification asks for achieved (docs/interfaces.md
    // §5.1), the pump's current from the physics' component at its 10 Hz.
    let c = &report["commands"];
    assert_eq!(c["acked"], c["total"], "{summary}");
    assert!(c["total"].as_u64().unwrap() >= 50, "{summary}");
    for r in report["rates"].as_array().unwrap() {
        let (want, got) = (
            r["requested_hz"].as_f64().unwrap(),
            r["achieved_hz"].as_f64().unwrap(),
        );
        assert!(got >= 0.9 * want, "{}: {got} Hz of {want}", r["message"]);
    }
    let pump_hz = report["pump_current_hz"].as_f64().unwrap();
    assert!(pump_hz > 9.0, "pump current at {pump_hz} Hz");

    let bytes = std::fs::read(&out).unwrap();
    let log = vbs_telemetry::read_log(&bytes).unwrap();
    // What the firmware was: ArduSub's heartbeats, armed or not.
    let mut parser = FrameParser::new();
    let (mut heartbeats, mut armed) = (0u32, 0u32);
    for r in log.topic("/mavlink/raw") {
        parser.push(&r.data, |it| {
            if let Item::Frame(f) = it
                && f.component_id == 1
                && let Ok(MavMessage::HEARTBEAT(h)) = f.decode()
            {
                heartbeats += 1;
                if h.base_mode
                    .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED)
                {
                    armed += 1;
                }
            }
        });
    }
    assert!(heartbeats > 50, "{heartbeats} heartbeats of the autopilot");
    let depths: Vec<f64> = log
        .topic("/vbs/depth")
        .filter_map(|r| r.json.as_ref()?["depth_m"].as_f64())
        .collect();
    let deepest = depths.iter().copied().fold(0.0f64, f64::max);
    assert!(
        depths[0] < 0.1 && deepest > 1.0,
        "a dive from the surface: first {} m, deepest {deepest} m",
        depths[0]
    );

    let mut truth = Params::demo_platform().unwrap();
    for (k, v) in truth_sets() {
        truth.set(&k, v).unwrap();
    }
    let base = Params::demo_platform().unwrap();
    let free = default_free(&base);
    let data = extract(&log, &base).unwrap();
    let r = fit(&base, &free, &data, &FitOptions::default(), &|_| {}).unwrap();
    eprintln!(
        "ArduSub SITL (speedup {speed}, {armed} of {heartbeats} heartbeats armed): {:.1} s of host time; depth from {:.3} m to {deepest:.3} m; fit {} (floating start {}), rmse {:?}",
        host_s,
        depths[0],
        if r.converged {
            "converged"
        } else {
            "NOT converged"
        },
        r.floating,
        r.rmse
    );
    let mut bad = Vec::new();
    for (key, e) in &r.estimates {
        let t = truth.get(key).unwrap();
        let rel = (e.value - t) / t;
        let ci = e.ci95;
        let inside = ci.is_some_and(|[lo, hi]| lo <= t && t <= hi);
        eprintln!(
            "  {key}: {:.6} (true {t}, {:+.2} %), 95 % [{}], truth {}",
            e.value,
            100.0 * rel,
            ci.map_or("undetermined".into(), |[lo, hi]| format!(
                "{lo:.6}, {hi:.6}"
            )),
            if inside { "inside" } else { "OUTSIDE" }
        );
        if rel.abs() >= 0.03 || !inside {
            bad.push(key.clone());
        }
    }
    assert!(r.converged, "{:?}", r.warnings);
    assert!(r.floating, "the log's start not taken as floating");
    assert!(
        bad.is_empty(),
        "off by 3 % or more, or outside the interval: {bad:?}; warnings {:?}",
        r.warnings
    );
}

/// The pump switched on by a recording of 3 s, then the ground station silent for 20 s of
/// host time, on SITL instance `instance` (`lua`: with data/vbs_gcs_failsafe.lua): the
/// outputs' rows (`t_s, frame_count, servo1..16`) and the physics' time at the end.
fn pump_left_on(ardusub: &str, instance: u32, name: &str, lua: bool) -> (Vec<Vec<f64>>, f64) {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("outputs.csv");
    let csv_arg = csv.to_string_lossy().into_owned();
    let work = dir.join("sitl");
    let env: &[(&str, &str)] = if lua {
        &[("VBS_LUA_FAILSAFE", "1")]
    } else {
        &[]
    };
    let (script, pty) = start_sitl(
        ardusub,
        instance,
        "1",
        &work,
        &["--outputs-csv", &csv_arg],
        env,
    );
    let plan = dir.join("pump.toml");
    std::fs::write(
        &plan,
        "[[command]]\nt_s = 1.0\noutput = \"pump\"\nvalue = 1.0\n",
    )
    .unwrap();
    let o = Command::new(bridge())
        .args(["record", "--quiet", "--port", &pty, "--duration", "3"])
        .arg("--out")
        .arg(dir.join("pump.mcap"))
        .arg("--script")
        .arg(&plan)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // The ground station gone: 20 s of host time without a heartbeat (on a loaded machine
    // SITL's clock runs slower than the host's: what counts is the vehicle time below).
    std::thread::sleep(std::time::Duration::from_secs(20));
    drop(script);
    let log = std::fs::read_to_string(work.join("sitl-physics.log")).unwrap();
    let end_s: f64 = log
        .lines()
        .find_map(|l| {
            l.split("stopped at t = ")
                .nth(1)?
                .split(' ')
                .next()?
                .parse()
                .ok()
        })
        .unwrap_or_else(|| panic!("no stop line in {log}"));
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    (rows, end_s)
}

/// Servos 9-12 of an outputs row (servo n at column n + 1).
fn vbs(r: &[f64]) -> [f64; 4] {
    [r[10], r[11], r[12], r[13]]
}

/// What ArduSub does to the VBS outputs, read from the physics' record of them
/// (`--outputs-csv`): at boot no pulse (SITL's 1000 µs, then 0) on 9-12, never a trim, until a
/// DO_SET_SERVO names an output, disarmed all along; a DO_SET_SERVO obeyed disarmed;
/// and when the ground station goes silent its GCS failsafe (`FS_GCS_ENABLE 1`, 3 s) leaves the
/// pump running: ArduSub only warns while disarmed, and armed its failsafe changes modes, never
/// an output DO_SET_SERVO set (ArduSub/failsafe.cpp). The fix is on the vehicle
/// (bridge/README.md).
#[test]
fn ardusub_at_boot_and_on_a_gcs_failsafe_leaves_the_pump_running() {
    let Some(ardusub) = ardusub() else {
        return;
    };
    let (rows, end_s) = pump_left_on(&ardusub, 4, "ardusub_failsafe", false);
    // Before the firmware runs SITL sends 1000 µs, then no pulse (0): ArduSub never drives an
    // output of function 0 until a DO_SET_SERVO names it (no trim at boot). Both are below
    // 1100 µs: off in the physics (and on a real ESC: no pulse, no run).
    let on_at = rows
        .iter()
        .position(|r| r[10] == 1900.0)
        .expect("the pump commanded on");
    for r in &rows[..on_at] {
        assert!(
            vbs(r).iter().all(|p| *p == 0.0 || *p == 1000.0),
            "at boot, before the command: {r:?}"
        );
    }
    assert!(
        rows[..on_at].iter().any(|r| vbs(r) == [0.0; 4]),
        "no pulse at boot"
    );
    let trim = &rows[on_at];
    assert_eq!(
        &vbs(trim)[1..],
        &[0.0; 3],
        "outputs never commanded stay without a pulse"
    );
    let on = rows
        .iter()
        .find(|r| r[10] == 1900.0)
        .expect("the pump commanded on");
    let last = rows.last().unwrap();
    assert_eq!(last[10], 1900.0, "the pump stopped: {last:?}");
    let held = end_s - on[0];
    eprintln!(
        "ArduSub SITL: outputs 9-12 without a pulse until the pump's DO_SET_SERVO at {:.2} s (disarmed), the others still without one; the pump still on at the end, {held:.1} s of vehicle time later (the GCS silent from the recording's end soon after it)",
        on[0]
    );
    // The recording ends at most 3 s after the pump went on; the failsafe's 3 s later.
    assert!(held > 8.0, "held {held} s of vehicle time only");
}

/// The fix on the vehicle (data/vbs_gcs_failsafe.lua, installed by the script with
/// `VBS_LUA_FAILSAFE=1`): the pump goes off and the vents stay closed once the ground station
/// has been silent for FS_GCS_TIMEOUT (3 s), and nothing drives them again.
#[test]
fn ardusub_with_the_vbs_lua_failsafe_stops_the_pump_when_the_gcs_goes_silent() {
    let Some(ardusub) = ardusub() else {
        return;
    };
    let (rows, end_s) = pump_left_on(&ardusub, 5, "ardusub_lua_failsafe", true);
    let on_at = rows
        .iter()
        .position(|r| r[10] == 1900.0)
        .expect("the pump commanded on");
    let off_at = rows[on_at..]
        .iter()
        .position(|r| vbs(r) == [1100.0; 4])
        .map(|k| k + on_at)
        .unwrap_or_else(|| panic!("the pump never went off: last {:?}", rows.last()));
    let on_for = rows[off_at][0] - rows[on_at][0];
    eprintln!(
        "ArduSub SITL with data/vbs_gcs_failsafe.lua: pump on at {:.2} s, off with 9-12 at 1100 us at {:.2} s ({on_for:.2} s later: the recording ended soon after the command, then FS_GCS_TIMEOUT 3 s), still off at the end ({end_s:.1} s)",
        rows[on_at][0], rows[off_at][0]
    );
    // Not before the timeout after the last heartbeat (1 Hz: at most 1 s before the command),
    // nor much after the recording's end (3 s of recording) and the timeout.
    assert!((2.0..7.0).contains(&on_for), "the pump ran {on_for} s");
    assert!(
        rows[off_at..].iter().all(|r| vbs(r) == [1100.0; 4]),
        "driven again after the failsafe"
    );
    assert!(end_s - rows[off_at][0] > 5.0, "not watched long enough");
}
