//! `vbs-bridge sitl-physics`: the vehicle model as ArduPilot SITL's physics (docs/interfaces.md
//! §5.5). [`SitlSetup::from_args`] checks every option and starts the model before any
//! socket is opened.

use super::{Failure, VehicleSetup, stop_flag, usage, work};
use crate::cli::SitlArgs;
use std::io::Write;
use std::time::Instant;
use vbs_bridge::sim_vehicle::DEFAULT_POOL_DEPTH_M;
use vbs_bridge::sitl::run::{ComponentLink, Observer};
use vbs_bridge::sitl::{PhysicsConfig, PumpComponent, SitlPhysics};
use vbs_model::params::Topology;

/// The physics, checked and at time 0.
pub struct SitlSetup {
    /// The physics.
    pub physics: SitlPhysics,
    /// The pump component, if asked for.
    pub component: Option<ComponentLink>,
    /// How it starts, in words.
    pub start: String,
}

impl SitlSetup {
    /// Every option checked, the vehicle started (a floating start where it cannot float is
    /// refused here).
    pub fn from_args(a: &SitlArgs) -> Result<Self, Failure> {
        let v = VehicleSetup::from_args(&a.vehicle)?;
        let per_tank = v.params.params.actuator.topology == Topology::PumpPerTank;
        let pool_depth = v
            .pool_depth
            .or(v.params.params.environment.floor_depth)
            .unwrap_or(DEFAULT_POOL_DEPTH_M);
        let physics = SitlPhysics::new(&PhysicsConfig {
            pool_depth,
            params: v.params.params,
            floating: v.floating,
            initial_depth: v.initial_depth,
            initial_fill: v.initial_fill,
            down: a.position_down.into(),
            dither_seed: (!a.no_dither).then_some(v.seed),
        })
        .map_err(usage)?;
        let start = super::sim_vehicle::describe_start(
            v.floating,
            physics.state().as_slice(),
            physics.fills(),
            pool_depth,
        );
        let component = a.mavlink.map(|addr| {
            ComponentLink::new(
                addr,
                PumpComponent::new(per_tank, v.noise.current_a, v.seed),
            )
        });
        Ok(Self {
            physics,
            component,
            start,
        })
    }
}

/// The status on stderr and the outputs' CSV.
struct Watch {
    quiet: bool,
    csv: Option<std::io::BufWriter<std::fs::File>>,
    csv_error: Option<String>,
    last_pwm: Vec<u16>,
    last_status: Instant,
}

impl Observer for Watch {
    fn frame(&mut self, p: &SitlPhysics, count: u32) {
        if let Some(w) = self.csv.as_mut()
            && p.pwm() != self.last_pwm.as_slice()
        {
            if self.last_pwm.is_empty() {
                // The header once the first frame says how many channels it has (16 or 32).
                let mut head = "t_s,frame_count".to_string();
                for k in 1..=p.pwm().len() {
                    head.push_str(&format!(",servo{k}_us"));
                }
                if let Err(e) = writeln!(w, "{head}") {
                    self.csv_error.get_or_insert(e.to_string());
                }
            }
            self.last_pwm = p.pwm().to_vec();
            let mut line = format!("{},{count}", p.time());
            for v in p.pwm() {
                line.push_str(&format!(",{v}"));
            }
            if let Err(e) = writeln!(w, "{line}").and_then(|()| w.flush()) {
                self.csv_error.get_or_insert(e.to_string());
            }
        }
        if !self.quiet && self.last_status.elapsed().as_secs_f64() >= 10.0 {
            self.last_status = Instant::now();
            let y = p.state();
            let i = p.pump_currents();
            eprintln!(
                "vbs-bridge sitl-physics: t {:.1} s, {} steps, depth {:.3} m, pitch {:.2}°, pump {:.2} A, {} repeated, {} lost, {} restarts, {} bad",
                p.time(),
                p.stats.steps,
                y[vbs_model::maneuver::Z],
                y[vbs_model::maneuver::THETA].to_degrees(),
                i[0] + i[1],
                p.stats.repeated,
                p.stats.lost,
                p.stats.restarts,
                p.stats.bad
            );
        }
    }

    fn notice(&mut self, text: &str) {
        eprintln!("vbs-bridge sitl-physics: {text}");
    }
}

/// Run `vbs-bridge sitl-physics`.
pub fn run(a: &SitlArgs) -> Result<(), Failure> {
    let SitlSetup {
        mut physics,
        mut component,
        start,
    } = SitlSetup::from_args(a)?;
    let csv = match &a.outputs_csv {
        Some(path) => {
            let f = std::fs::File::create(path).map_err(|e| {
                usage(format!(
                    "--outputs-csv {}: cannot create it: {e}",
                    path.display()
                ))
            })?;
            let w = std::io::BufWriter::new(f);
            Some(w)
        }
        None => None,
    };
    let socket = vbs_bridge::sitl::run::bind(a.listen).map_err(usage)?;
    let stop = stop_flag()?;
    if !a.quiet {
        eprintln!(
            "vbs-bridge sitl-physics: on udp {} ({}), {start}; pump current {}; Ctrl-C stops",
            a.listen,
            match a.position_down {
                crate::cli::PositionDown::Pressure =>
                    "position down: the depth of equal pressure in ArduSub SITL's sea water",
                crate::cli::PositionDown::Depth => "position down: the CB's depth",
            },
            match &a.mavlink {
                Some(m) => format!("as MAVLink component 1/25 on tcp {m}"),
                None => "not sent (no --mavlink)".into(),
            }
        );
    }
    let mut watch = Watch {
        quiet: a.quiet,
        csv,
        csv_error: None,
        last_pwm: Vec::new(),
        last_status: Instant::now(),
    };
    let r =
        vbs_bridge::sitl::run::run(&mut physics, &socket, component.as_mut(), &stop, &mut watch);
    if let Some(e) = watch.csv_error {
        return Err(work(format!("--outputs-csv: {e}")));
    }
    r.map_err(work)?;
    if !a.quiet {
        let s = physics.stats;
        eprintln!(
            "vbs-bridge sitl-physics: stopped at t = {:.2} s: {} steps, {} repeated, {} lost, {} restarts, {} bad datagrams{}",
            physics.time(),
            s.steps,
            s.repeated,
            s.lost,
            s.restarts,
            s.bad,
            component
                .as_ref()
                .map(|c| format!(
                    ", {} pump samples sent (vehicle clock offset {} ms)",
                    c.component.stats.samples,
                    c.component
                        .offset_ms()
                        .map_or("unknown".into(), |o| format!("{o:.0}"))
                ))
                .unwrap_or_default()
        );
    }
    Ok(())
}
