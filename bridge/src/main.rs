//! `vbs-bridge`: the MAVLink link to the pool prototype, recorded to MCAP, and the virtual
//! prototype. This is the only place that turns outcomes into exit codes: 0 success, 1 a
//! failure of the work, 2 bad usage or input. Each command is a module of `commands`.

mod commands;

use clap::Parser;
use commands::Failure;
use std::process::ExitCode;
use vbs_bridge::cli;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    let outcome = match args.command {
        cli::Command::Record(a) => commands::record::run(&a),
        cli::Command::SimVehicle(a) => commands::sim_vehicle::run(&a),
        cli::Command::SitlPhysics(a) => commands::sitl_physics::run(&a),
        cli::Command::Completions(a) => commands::completions::run(&a),
        cli::Command::Replay(a) => commands::replay::run(&a),
        cli::Command::Hold(a) => commands::hold::run(&a),
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Usage(m)) => {
            eprintln!("vbs-bridge: {m}");
            ExitCode::from(2)
        }
        Err(Failure::Work(m)) => {
            eprintln!("vbs-bridge: {m}");
            ExitCode::from(1)
        }
    }
}
