//! Development aid: the demo platform through data/hold_pool.toml with either law, the
//! segments' figures printed (`cargo run --release -p vbs-control --example hold_try -- vbs`).
#![allow(clippy::unwrap_used)] // a tuning aid that cannot run its loop should stop loudly
use vbs_control::closed_loop::{self, LoopOptions, Noise, Sensors};
use vbs_control::hold::{self, HoldScenario};
use vbs_control::{Design, LawKind};
use vbs_model::params::Params;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let law: LawKind = args.get(1).map_or("vbs", |s| s.as_str()).parse().unwrap();
    let mismatch = args.iter().any(|a| a == "mismatch");
    let noisy = args.iter().any(|a| a == "noise") || mismatch;
    let csv = args.iter().find(|a| a.ends_with(".csv")).cloned();
    let file = args
        .iter()
        .find(|a| a.ends_with(".toml"))
        .cloned()
        .unwrap_or("data/hold_pool.toml".into());
    let p = Params::demo_platform().unwrap();
    let mut truth = p.clone();
    if mismatch {
        for line in include_str!("../../data/virtual_pool_vehicle.sets").lines() {
            let l = line.trim();
            if l.is_empty() || l.starts_with('#') {
                continue;
            }
            truth.apply_override(l).unwrap();
        }
    }
    if args.iter().any(|a| a == "plant") {
        let pl = vbs_control::plant::Plant::from_params(&p).unwrap();
        let c = vbs_control::law::CascadeTuning::for_plant(&pl);
        let pg = pl.act.gas_pressure(0.8 * pl.tank_volume);
        let pz = pl.act.ambient_pressure(1.5);
        eprintln!(
            "neutral {:.2} ml, heave mass {:.3} kg, drag {:.2} N s2/m2, pitch I {:.4}, K {:.4} N m/rad, period {:.2} s, split moment {:.1} N m/m3, v_max {:.4}, a_max {:.5}, start V {:.3}, flow at 1 V {:.3} ml/s, 11.1 V {:.2} ml/s, vent max {:.2} ml/s",
            pl.neutral_water * 1e6,
            pl.heave_mass,
            pl.heave_drag,
            pl.pitch_inertia,
            pl.pitch_stiffness,
            pl.pitch_period(),
            pl.split_moment,
            c.v_max,
            c.a_max,
            pl.start_voltage(pg, pz),
            pl.pump_flow(1.0, pg, pz) * 1e6,
            pl.pump_flow(11.1, pg, pz) * 1e6,
            pl.act.vent_flow(pl.vent_ratio_max, pg, pz) * 1e6
        );
        for e in [0.5, 1.0, 2.0, 4.0, 11.1] {
            let q = pl.pump_flow(e, pg, pz);
            let i = pl.pump_current(e, q);
            let a = &pl.act;
            eprintln!(
                "  {e} V: {:.3} ml/s, {:.3} J/ml, start {:.3} J",
                q * 1e6,
                e * i / (q * 1e6),
                a.j * (e / a.kb).powi(2)
            );
        }
        return;
    }
    let text = std::fs::read_to_string(&file).unwrap();
    let hs = HoldScenario::parse(&text, &file, &truth).unwrap();
    let design = Design::for_params(&p, law, 20.0)
        .unwrap()
        .with_initial_fill(hs.plan.start.fill, p.actuator.tank_volume);
    let mut design = design;
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<f64>().ok());
    if let (Some(w), Some(z)) = (env("PID_W"), env("PID_Z")) {
        let plant = vbs_control::plant::Plant::from_params(&p).unwrap();
        let mh = plant.heave_mass;
        design.pid.kp_depth = mh * w * w / plant.rho_g;
        design.pid.kd_depth = 2.0 * z * mh * w / plant.rho_g;
        design.pid.ki_depth = design.pid.kp_depth * w / env("PID_I").unwrap_or(8.0);
    }
    if let Some(f) = env("PID_F") {
        design.pid.derivative_filter_s = f;
    }
    if let Some(f) = env("PID_DB") {
        design.pid_servo.pump_dead_band_m3 = f * 1e-6;
        design.pid_servo.vent_dead_band_m3 = f * 1e-6;
    }
    if let Some(f) = env("PID_ZONE") {
        design.pid.integral_zone_m = f;
    }
    if let Some(f) = env("PID_OUT") {
        design.pid.depth_output_max_m3 = f * 1e-6;
    }
    if let Some(f) = env("OBS_HA") {
        design.observer.heave_accel_sigma = f;
    }
    if let Some(f) = env("OBS_BW") {
        design.observer.buoyancy_walk_n = f;
    }
    if let Some(f) = env("OBS_PA") {
        design.observer.pitch_accel_sigma = f;
    }
    if let Some(f) = env("OBS_MW") {
        design.observer.moment_walk_nm = f;
    }
    if let Some(f) = env("DB") {
        design.servo.pump_dead_band_m3 = f * 1e-6;
        design.servo.vent_dead_band_m3 = f * 1e-6;
    }
    if let Some(f) = env("OMEGA") {
        design.cascade.omega = f;
    }
    let mut opts = LoopOptions::default();
    if noisy {
        opts.sensors = Sensors {
            noise: Noise::virtual_prototype(env("NOISE").unwrap_or(1.0), 1000.0, 9.81),
            seed: 1,
            latency_s: env("LAT").unwrap_or(0.1),
            ..Sensors::default()
        };
        if let Some(k) = env("NOISE_D") {
            opts.sensors.noise.depth_m *= k;
        }
        if let Some(k) = env("NOISE_P") {
            opts.sensors.noise.pitch_rad *= k;
            opts.sensors.noise.rate_rad_s *= k;
        }
    }
    let t0 = std::time::Instant::now();
    let r = closed_loop::run(&truth, &p, design, &hs.plan, &opts, |_| {}).unwrap();
    eprintln!(
        "wall {:.2} s, steps {}, changes {}",
        t0.elapsed().as_secs_f64(),
        r.run.stats.steps,
        r.changes.len()
    );
    for s in hold::segments(&hs.plan, &r) {
        println!("{}", serde_json::to_string(&s).unwrap());
    }
    if let Some(path) = csv {
        let mut out = String::from(
            "t,depth,pitch_deg,sp_depth,sp_pitch,energy,vf,va,kf,ka,sel,wf,wa,tf,ta,beta,mu,zref,vref,force,est_z,est_v\n",
        );
        for k in &r.ticks {
            let s = &k.status;
            out += &format!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                k.t,
                k.depth_m,
                k.pitch_rad.to_degrees(),
                k.setpoint.depth_m,
                k.setpoint.pitch_rad.to_degrees(),
                k.energy_j,
                k.command.voltage[0],
                k.command.voltage[1],
                k.command.vent_ratio[0],
                k.command.vent_ratio[1],
                matches!(k.command.selector, vbs_model::params::Tank::Fore) as u8,
                s.water[0] * 1e6,
                s.water[1] * 1e6,
                s.target[0] * 1e6,
                s.target[1] * 1e6,
                s.heave[2],
                s.pitch[2],
                s.reference[0],
                s.reference[1],
                s.force_n,
                s.heave[0],
                s.heave[1]
            );
        }
        std::fs::write(path, out).unwrap();
    }
}
