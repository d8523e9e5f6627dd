//! The command line: clap types only. Parsing turns into validated configurations in the
//! command modules; `main.rs` alone maps outcomes to exit codes. A module of the crate's library
//! too, so that `cargo xtask man` writes the man pages from these definitions.

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;
use vbs_model::scenario::InitialDepth;
use vbs_sweep::analysis::{self, Analysis};

/// The VBS model on the desktop: design analyses, simulations, the thesis' figures, fitting.
#[derive(Debug, Parser)]
#[command(name = "vbs", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Design analyses of one actuator (docs/model.md §4–6).
    #[command(subcommand)]
    Analyze(Analyze),
    /// Simulate the vehicle: a named scenario of the params file or a scenario file.
    Simulate(SimulateArgs),
    /// Draw the thesis' figures (PNG and SVG, each beside a CSV of its data).
    Figures(FiguresArgs),
    /// Print the parameter set in use, with units and provenance.
    Params(ParamsArgs),
    /// Fit the model's unknown parameters to a log (a pool recording or a simulated one).
    ///
    /// Without --params, the parameter set the log's metadata names (a file here or a built-in
    /// set), else the notional vehicle.
    Fit(FitArgs),
    /// Sweep a design: a grid or a seeded random design over params keys and analysis flags,
    /// each case a scenario or an analysis, one CSV row per case (in case order).
    Sweep(SweepArgs),
    /// Print a shell completion script for vbs (bash, zsh, fish, elvish, powershell).
    ///
    /// Install: bash `vbs completions bash > ~/.local/share/bash-completion/completions/vbs`;
    /// zsh `vbs completions zsh > ~/.zfunc/_vbs` (with `fpath+=~/.zfunc` before `compinit`);
    /// fish `vbs completions fish > ~/.config/fish/completions/vbs.fish`.
    Completions(CompletionsArgs),
}

/// `vbs completions`.
#[derive(Debug, Args)]
pub struct CompletionsArgs {
    /// The shell to complete in.
    #[arg(value_enum, value_name = "SHELL")]
    pub shell: clap_complete::Shell,
}

/// Parameter selection, shared by every command.
#[derive(Debug, Args, Clone, Default)]
pub struct ParamsSel {
    /// Parameter file (TOML, values with units and provenance); default: the built-in
    /// notional vehicle (data/notional_vehicle.toml).
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Override one value, `section.key=value` (repeatable), e.g.
    /// `--set actuator.initial_fill=0.5` or `--set vehicle.keel.mass=0.02`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Output selection, shared by the analyses.
#[derive(Debug, Args, Clone, Default)]
pub struct OutputSel {
    /// Print the result as JSON on stdout (else a readable summary).
    #[arg(long)]
    pub json: bool,
    /// Also draw the analysis' plot to this file (.png or .svg).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

/// The analyses: each one's own flags (shared with `vbs sweep`, which parses them alike),
/// the parameter set and the output.
#[derive(Debug, Subcommand)]
pub enum Analyze {
    /// Stall fill-fraction limit, eq. 14.
    FillLimit {
        /// The analysis' own options.
        #[command(flatten)]
        a: analysis::FillLimit,
        /// The parameter set.
        #[command(flatten)]
        p: ParamsSel,
        /// The output.
        #[command(flatten)]
        out: OutputSel,
    },
    /// Maximum bidirectional force, eq. 13 (Fig. 2).
    Force {
        /// The analysis' own options.
        #[command(flatten)]
        a: analysis::Force,
        /// The parameter set.
        #[command(flatten)]
        p: ParamsSel,
        /// The output.
        #[command(flatten)]
        out: OutputSel,
    },
    /// Venting time between two fills (Fig. 5).
    VentTime {
        /// The analysis' own options.
        #[command(flatten)]
        a: analysis::VentTime,
        /// The parameter set.
        #[command(flatten)]
        p: ParamsSel,
        /// The output.
        #[command(flatten)]
        out: OutputSel,
    },
    /// Efficiency along a fill at constant voltage, eqs. 15–16 (Figs. 6–7).
    Efficiency {
        /// The analysis' own options.
        #[command(flatten)]
        a: analysis::Efficiency,
        /// The parameter set.
        #[command(flatten)]
        p: ParamsSel,
        /// The output.
        #[command(flatten)]
        out: OutputSel,
    },
    /// Against a consumable compressed-air system, eqs. 19–21 (Figs. 8–9).
    Cabs {
        /// The analysis' own options.
        #[command(flatten)]
        a: analysis::Cabs,
        /// The parameter set.
        #[command(flatten)]
        p: ParamsSel,
        /// The output.
        #[command(flatten)]
        out: OutputSel,
    },
    /// Size the tank from two of V0,NB, Fmax, Vt: eq. 29 (Fig. 11).
    Size {
        /// The analysis' own options.
        #[command(flatten)]
        a: analysis::Size,
        /// The parameter set.
        #[command(flatten)]
        p: ParamsSel,
        /// The output.
        #[command(flatten)]
        out: OutputSel,
    },
}

impl Analyze {
    /// The analysis, its parameter selection and its output selection.
    pub fn parts(&self) -> (Analysis, &ParamsSel, &OutputSel) {
        match self {
            Analyze::FillLimit { a, p, out } => (Analysis::FillLimit(a.clone()), p, out),
            Analyze::Force { a, p, out } => (Analysis::Force(a.clone()), p, out),
            Analyze::VentTime { a, p, out } => (Analysis::VentTime(a.clone()), p, out),
            Analyze::Efficiency { a, p, out } => (Analysis::Efficiency(a.clone()), p, out),
            Analyze::Cabs { a, p, out } => (Analysis::Cabs(a.clone()), p, out),
            Analyze::Size { a, p, out } => (Analysis::Size(a.clone()), p, out),
        }
    }
}

/// `vbs simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// A scenario of the params file (`pitch`, `pitch_depth`, `depth` for the notional
    /// vehicle) or a scenario file (TOML).
    #[arg(long, value_name = "NAME|FILE.toml")]
    pub scenario: String,
    /// Simulated time [s] (default: the scenario's duration).
    #[arg(long, value_name = "S", allow_negative_numbers = true, value_parser = seconds)]
    pub duration: Option<f64>,
    /// Start at rest at this depth of the CB [m], or `float`: at the floating equilibrium of
    /// the initial fills (default: the scenario's `initial_depth`).
    #[arg(long, value_name = "Z|float", allow_negative_numbers = true)]
    pub initial_depth: Option<InitialDepth>,
    /// Relative tolerance of the integration.
    #[arg(long, default_value_t = 1e-8)]
    pub rtol: f64,
    /// Write the trajectory: a .csv (one row per output interval) or a .mcap log in the
    /// schema of the pool recordings.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Output interval [s].
    #[arg(long, default_value_t = 0.01, value_name = "S", allow_negative_numbers = true, value_parser = seconds)]
    pub output_interval: f64,
    /// Also draw the run to this file (.png or .svg): depth with the free surface, pitch, the
    /// tanks' fills and the pump currents against time, the events marked (sampled every
    /// output interval).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// MCAP log time of t = 0 [ns since the Unix epoch] (default: now).
    #[arg(long)]
    pub epoch_ns: Option<u64>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// No progress bar or warnings on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// The law of a closed-loop scenario (one with setpoints): `vbs` (the project's) or `pid`
    /// (the plain PID baseline).
    #[arg(long, value_name = "vbs|pid", default_value = "vbs")]
    pub controller: vbs_control::LawKind,
    /// Closed loop: the sensors' noise, as a multiple of the virtual prototype's (0: none).
    #[arg(long, value_name = "K", default_value_t = 0.0)]
    pub noise: f64,
    /// Closed loop: the noise's seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Closed loop: the time from a measurement to the controller [s].
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    pub latency: f64,
    /// The parameter set.
    #[command(flatten)]
    pub p: ParamsSel,
}

/// `vbs figures`.
#[derive(Debug, Args)]
pub struct FiguresArgs {
    /// Directory to write the figures into (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out/figures")]
    pub out: PathBuf,
    /// Only these figures (comma-separated numbers, e.g. `3,5,11`).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<u32>,
    /// No progress on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// The parameter set.
    #[command(flatten)]
    pub p: ParamsSel,
}

/// `vbs params`.
#[derive(Debug, Args)]
pub struct ParamsArgs {
    /// Print as JSON.
    #[arg(long)]
    pub json: bool,
    /// Print a complete parameter file instead: every key with its value, unit, provenance,
    /// allowed range and what it is, the components and the scenarios; loadable as it is
    /// (`--params FILE`), the template to edit for a new vehicle.
    #[arg(long, conflicts_with = "json")]
    pub toml: bool,
    /// The parameter set.
    #[command(flatten)]
    pub p: ParamsSel,
}

/// `vbs fit`.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// The logs: MCAP files recorded by `vbs-bridge record` or written by `vbs simulate`. One
    /// log is fitted alone; several jointly (the free parameters shared by every run, the
    /// `--per-run` ones fitted once per run, each run with its own start, noise and inputs).
    #[arg(value_name = "LOG.mcap", required = true, num_args = 1..)]
    pub logs: Vec<PathBuf>,
    /// The parameters to fit, by their keys (comma-separated; e.g.
    /// `actuator.nozzle_efficiency,vehicle.enclosure.buoyancy`). Default: the vent nozzle
    /// efficiency, the buoyancy and position of the largest non-tank component, and the
    /// motor torque constant, resistance and pump displacement.
    #[arg(long, value_delimiter = ',', value_name = "KEY,...")]
    pub free: Vec<String>,
    /// Of several logs, the parameters fitted once per run (comma-separated; `none`: none).
    /// Default: the trim, the buoyancy and position of the largest non-tank component; each
    /// run's fills at the start are fitted too where its start needs them.
    #[arg(long, value_delimiter = ',', value_name = "KEY,...")]
    pub per_run: Vec<String>,
    /// Held-out logs, each predicted with the shared estimates fixed and only its per-run
    /// parameters fitted: RMSE and NRMSE per signal, whether the model explains it.
    #[arg(long, value_name = "HELD.mcap", num_args = 1..)]
    pub validate: Vec<PathBuf>,
    /// Of several logs, refit without each run in turn: how far each shared estimate moves,
    /// and how well the left-out run is predicted.
    #[arg(long)]
    pub leave_one_out: bool,
    /// The 95 % intervals of the shared parameters: `linear` (from the Jacobian at the
    /// optimum) or `profile` (from the profile likelihood, the others re-optimised along each:
    /// where the model is strongly nonlinear; a parameter whose profile stays flat is not
    /// identifiable).
    #[arg(long, default_value = "linear", value_parser = ["linear", "profile"])]
    pub intervals: String,
    /// Draw each profile (Δχ² against the parameter, the 3.84 threshold) into this directory,
    /// `KEY_profile.png` (needs `--intervals profile`).
    #[arg(long, value_name = "DIR")]
    pub plot_profiles: Option<PathBuf>,
    /// Write the parameter set with the fitted values to this file (each marked in its
    /// provenance with the logs and its 95 % interval), loadable by every command.
    #[arg(long, value_name = "FITTED.toml")]
    pub params_out: Option<PathBuf>,
    /// The fills of both tanks at the start of the log: `params` (the params'
    /// `actuator.initial_fill`), `neutral` (where W = B), `H` or `HF,HA` (default: the fills
    /// the log's metadata gives, as `vbs simulate` writes them, else `params`).
    #[arg(long, value_name = "params|neutral|H|HF,HA")]
    pub initial_fill: Option<String>,
    /// How the logged run starts: `rest` (at rest at the first logged depth and pitch, fitted
    /// alongside), `float` (at rest floating at the surface: the floating equilibrium of each
    /// parameter set and its fills), or `auto` (float when the first logged samples have the
    /// vehicle at the surface; a log whose metadata says how it started is taken at its word).
    #[arg(long, default_value = "auto", value_parser = ["auto", "rest", "float"])]
    pub start: String,
    /// Depth noise [m] (default: estimated from the log).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub sigma_depth: Option<f64>,
    /// Pitch noise [rad] (default: estimated from the log).
    #[arg(long, value_name = "RAD", allow_negative_numbers = true)]
    pub sigma_pitch: Option<f64>,
    /// Pump current noise [A] (default: estimated from the log).
    #[arg(long, value_name = "A", allow_negative_numbers = true)]
    pub sigma_current: Option<f64>,
    /// Largest number of optimiser starts (more where the first ends poorly).
    #[arg(long, default_value_t = 4)]
    pub starts: usize,
    /// Where to draw the fit and its residuals (PNG; default: beside the log, `LOG_fit.png`).
    #[arg(long, value_name = "FILE.png")]
    pub plot: Option<PathBuf>,
    /// Draw no plot.
    #[arg(long, conflicts_with = "plot")]
    pub no_plot: bool,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// No progress on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// The parameter set (default: the one the log names in its metadata, if it is a file
    /// here or a built-in set; else the notional vehicle).
    #[command(flatten)]
    pub p: ParamsSel,
}

/// `vbs sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The sweep (TOML): `params`, `set`, `run`, `args`, and a `[grid]` or `[random]` design
    /// (optionally `[trace]` for a scenario's outputs over time).
    #[arg(value_name = "SPEC.toml")]
    pub spec: PathBuf,
    /// The rows: a CSV file (header, then one row per case).
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,
    /// Threads (default: all cores).
    #[arg(long, value_name = "N")]
    pub jobs: Option<usize>,
    /// Run only the K-th of N contiguous slices of the cases (1 <= K <= N); cases keep their
    /// indices.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Print a summary as JSON: cases, failures, wall time, rate; for a random design each
    /// output's mean, standard deviation and 5/50/95 % quantiles.
    #[arg(long)]
    pub json: bool,
    /// Draw the sweep to this file (.png or .svg): a random design's traced outputs over time
    /// (median and 5-95 % band; needs a `[trace]`), or a grid's outputs over its one or two
    /// swept keys (lines, or a heat map).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// The outputs a grid's plot draws, one panel each (default: the first numeric output).
    #[arg(
        long,
        value_delimiter = ',',
        value_name = "OUTPUT,...",
        requires = "plot"
    )]
    pub plot_output: Vec<String>,
    /// How a grid over two keys is drawn: `lines` (the output against one key, a line per
    /// value of the other) or `heatmap` (default: lines up to 8 values of the other key, else
    /// a heat map).
    #[arg(long, value_name = "lines|heatmap", value_parser = ["lines", "heatmap"], requires = "plot")]
    pub plot_as: Option<String>,
    /// Exit 1 if any case failed (default: only if every case failed; a sweep whose cases
    /// partly ran exits 0, its failed rows saying why).
    #[arg(long)]
    pub fail_on_error: bool,
    /// No progress bar or warnings on stderr.
    #[arg(long)]
    pub quiet: bool,
}

/// A time [s]: `60s` is refused as "expected seconds, a number", not as an "invalid float
/// literal".
pub fn seconds(s: &str) -> Result<f64, String> {
    s.trim().parse::<f64>().map_err(|_| {
        format!(
            "\"{s}\" is not a number (expected seconds, a plain number such as 60 or 0.5, no unit)"
        )
    })
}
