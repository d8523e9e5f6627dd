//! The command line (clap types). A module of the library too, so that `cargo xtask man` writes
//! the man pages from these definitions.

use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;

/// vbs-bridge: MAVLink over serial to the pool prototype, recorded to MCAP; and the virtual
/// prototype behind a pseudo-terminal.
///
/// Exit codes: 0 success, 1 a failure of the work (a plan command never acked, the log not
/// written), 2 bad usage or input (a bad port, plan, key or parameter file).
#[derive(Debug, Parser)]
#[command(name = "vbs-bridge", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Record a MAVLink link to an MCAP file, optionally running a command plan.
    Record(RecordArgs),
    /// Run the virtual prototype behind a pseudo-terminal or a serial port.
    SimVehicle(SimArgs),
    /// Be ArduPilot SITL's physics (`--model JSON`): the vehicle model flown by the real
    /// firmware.
    SitlPhysics(SitlArgs),
    /// Print a shell completion script for vbs-bridge (bash, zsh, fish, elvish, powershell).
    ///
    /// Install as `vbs completions` (docs/guide.md, "Completions and man pages").
    Completions(CompletionsArgs),
    /// Serve a recorded log to Foxglove as it was recorded, the model beside it with --params.
    Replay(ReplayArgs),
    /// Hold depth and pitch with the VBS alone: the recorder with the controller in place of
    /// a plan (the pump stopped and the vents opened at the end, below --max-depth, on a lost
    /// link and on Ctrl-C).
    Hold(HoldArgs),
}

/// `vbs-bridge completions`.
#[derive(Debug, Args)]
pub struct CompletionsArgs {
    /// The shell to complete in.
    #[arg(value_enum, value_name = "SHELL")]
    pub shell: clap_complete::Shell,
}

/// `vbs-bridge replay`.
#[derive(Debug, Args)]
pub struct ReplayArgs {
    /// The MCAP log (a `vbs-bridge record` or `vbs simulate` log).
    #[arg(value_name = "LOG.mcap")]
    pub log: PathBuf,
    /// Where to serve it (Foxglove WebSocket; default 127.0.0.1:8765).
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_value = crate::live::DEFAULT_ADDR, default_missing_value = crate::live::DEFAULT_ADDR)]
    pub live: std::net::SocketAddr,
    /// Replay this many times faster than recorded.
    #[arg(
        long,
        default_value_t = 1.0,
        value_name = "X",
        allow_negative_numbers = true,
        value_parser = factor
    )]
    pub speed: f64,
    /// Run the model of this parameter file beside the log (its own model topics, if any,
    /// are then recomputed, not served).
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Override one parameter, `section.key=value` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
}

/// `vbs-bridge record`.
#[derive(Debug, Args)]
pub struct RecordArgs {
    /// The link, the log and how they are made.
    #[command(flatten)]
    pub link: LinkArgs,
    /// Stop after this many seconds (default: until Ctrl-C or SIGTERM).
    #[arg(long, value_name = "S", allow_negative_numbers = true, value_parser = seconds)]
    pub duration: Option<f64>,
    /// A timed command plan (TOML, `[[command]]` tables).
    #[arg(long, value_name = "PLAN.toml")]
    pub script: Option<PathBuf>,
}

/// `vbs-bridge hold`: one of --setpoints or --depth.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("what").required(true).args(["setpoints", "depth"])))]
pub struct HoldArgs {
    /// The link, the log and how they are made (as `record`'s).
    #[command(flatten)]
    pub link: LinkArgs,
    /// The setpoints: a scenario file with `setpoints = [{ t_s, depth_m, pitch_deg }, ...]`
    /// (data/hold_pool.toml; its times in vehicle seconds since the first frame; its other
    /// keys but `params` are `vbs simulate`'s and not used here).
    #[arg(long, value_name = "FILE.toml")]
    pub setpoints: Option<PathBuf>,
    /// Hold this depth of the centre of buoyancy [m] (with --pitch) for the whole duration.
    #[arg(long, value_name = "M", allow_negative_numbers = true, value_parser = metres, requires = "pitch")]
    pub depth: Option<f64>,
    /// ... and this pitch, nose up positive [deg].
    #[arg(long, value_name = "DEG", allow_negative_numbers = true, value_parser = degrees, requires = "depth")]
    pub pitch: Option<f64>,
    /// How long to hold, in vehicle seconds (see --speed); then the pump is stopped and the
    /// vents opened (the vehicle surfaces).
    #[arg(long, value_name = "S", allow_negative_numbers = true, value_parser = seconds)]
    pub duration: f64,
    /// The law: vbs (the project's, docs/model.md §13) or pid (the plain PID baseline).
    #[arg(long, default_value = "vbs", value_name = "vbs|pid")]
    pub controller: String,
    /// A depth below this stops the hold: pump stopped, vents opened [m] (default: the
    /// params' environment.floor_depth, else 3.35 m, less 0.35 m).
    #[arg(long, value_name = "M", allow_negative_numbers = true, value_parser = metres)]
    pub max_depth: Option<f64>,
}

/// What `record` and `hold` share: the link, the log and how they are made.
#[derive(Debug, Clone, Args)]
pub struct LinkArgs {
    /// Serial port of the vehicle (e.g. /dev/ttyACM0, /dev/serial/by-id/…, a pty).
    #[arg(long, value_name = "PATH")]
    pub port: String,
    /// Baud rate.
    #[arg(long, default_value_t = 57600)]
    pub baud: u32,
    /// The MCAP file to write.
    #[arg(long, value_name = "FILE.mcap")]
    pub out: PathBuf,
    /// MAVLink 2 signing key file (64 hex digits, or a passphrase).
    #[arg(long, value_name = "FILE")]
    pub signing_key: Option<PathBuf>,
    /// Parameter file (default: the built-in demo platform, data/demo_platform.toml).
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Override one parameter, `section.key=value` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Absolute pressure at the surface, for depth [Pa] (default: the params' p_atm).
    #[arg(long, value_name = "PA", allow_negative_numbers = true, value_parser = pascals)]
    pub surface_pressure: Option<f64>,
    /// A telemetry rate to ask the vehicle for, `MESSAGE=HZ` (repeatable; HZ of vehicle time,
    /// 0: leave the vehicle's): ATTITUDE (default 20), SCALED_PRESSURE2 (10), SERVO_OUTPUT_RAW
    /// (10), BATTERY_STATUS (20: ArduSub sends its monitors in turn, so the pump's comes at
    /// 10), SYS_STATUS (2).
    #[arg(long = "rate", value_name = "MESSAGE=HZ")]
    pub rates: Vec<String>,
    /// The BATTERY_STATUS id of the pump's current (ArduSub numbers its monitors from 0:
    /// BATT_MONITOR is id 0, BATT2_MONITOR id 1).
    #[arg(long, default_value_t = 1, value_name = "ID")]
    pub pump_battery_id: u8,
    /// Decode everything received at once, even a stale backlog (by default what arrives
    /// after the port opens is decoded once a fresh heartbeat shows it current).
    #[arg(long)]
    pub keep_backlog: bool,
    /// GCS heartbeat rate [Hz] (of the vehicle's clock, see --speed).
    #[arg(long, default_value_t = 1.0, value_name = "HZ", value_parser = hertz)]
    pub heartbeat_hz: f64,
    /// The vehicle's clock runs this many times faster than real time: a virtual prototype
    /// started with `sim-vehicle --speed X`. The plan's times, --duration and the heartbeat
    /// rate are then in vehicle time (so a plan means the same maneuver at any speed).
    #[arg(
        long,
        default_value_t = 1.0,
        value_name = "X",
        allow_negative_numbers = true,
        value_parser = factor
    )]
    pub speed: f64,
    /// Chunk compression of the log: none keeps, after a kill, every message that reached the
    /// disk; zstd stores it in about half the bytes (0.44 of the size measured on the
    /// identification plan's recording) and loses, after a kill, what came after the last
    /// flush (at most 0.5 s).
    #[arg(long, value_enum, default_value_t = LogCompression::None)]
    pub compression: LogCompression,
    /// Once the log is written, draw it to this file (.png or .svg): the measured depth,
    /// pitch, pump current and commanded inputs against time, the events marked.
    #[arg(long, value_name = "FILE.png|FILE.svg")]
    pub plot: Option<PathBuf>,
    /// No status line on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Serve the recording live to Foxglove as it is written (Foxglove's WebSocket protocol;
    /// open a "Foxglove WebSocket" connection to ws://ADDR): every /vbs/* topic of the log,
    /// with the model beside it when --params is given. Default address 127.0.0.1:8765
    /// (loopback; 0.0.0.0:8765 to serve the deck's network).
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = crate::live::DEFAULT_ADDR)]
    pub live: Option<std::net::SocketAddr>,
}

/// `--compression`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LogCompression {
    /// Uncompressed chunks.
    None,
    /// zstd-compressed chunks.
    Zstd,
}

impl From<LogCompression> for vbs_telemetry::Compression {
    fn from(c: LogCompression) -> Self {
        match c {
            LogCompression::None => vbs_telemetry::Compression::None,
            LogCompression::Zstd => vbs_telemetry::Compression::Zstd,
        }
    }
}

/// `vbs-bridge sim-vehicle`: one of --pty or --port.
#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("link").required(true).args(["pty", "port"])))]
pub struct SimArgs {
    /// Make a pseudo-terminal and print its path as the first line of stdout.
    #[arg(long)]
    pub pty: bool,
    /// Serve on this serial port instead.
    #[arg(long, value_name = "PATH")]
    pub port: Option<String>,
    /// Baud rate with --port.
    #[arg(long, default_value_t = 57600)]
    pub baud: u32,
    /// The vehicle.
    #[command(flatten)]
    pub vehicle: VehicleArgs,
    /// Run the model and every clock this many times faster than real time.
    #[arg(
        long,
        default_value_t = 1.0,
        value_name = "X",
        allow_negative_numbers = true,
        value_parser = factor
    )]
    pub speed: f64,
    /// Set one of the vehicle's ArduSub parameters at boot, `NAME=VALUE` (repeatable), e.g.
    /// `SERVO10_FUNCTION=7` (stock ArduSub's camera mount on output 10), `BATT2_MONITOR=0`
    /// (no pump monitor), `BATT_CAPACITY=0` (capacity unknown).
    #[arg(long = "param", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub ardupilot_params: Vec<String>,
    /// MAVLink 2 signing key file: sign telemetry, obey only signed commands.
    #[arg(long, value_name = "FILE")]
    pub signing_key: Option<PathBuf>,
    /// No status on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// A slow loss of buoyancy, for testing the live model's divergence warning: the vehicle
    /// grows heavier by N newtons each second (an external force, in steps of 0.1 s).
    #[arg(long, value_name = "N/s", default_value_t = 0.0, allow_negative_numbers = true, value_parser = factor)]
    pub leak: f64,
}

/// `vbs-bridge sitl-physics`.
#[derive(Debug, Args)]
pub struct SitlArgs {
    /// Where the firmware's servo frames come (UDP; ArduPilot sends to port 9002).
    #[arg(long, default_value = "127.0.0.1:9002", value_name = "ADDR:PORT")]
    pub listen: std::net::SocketAddr,
    /// A SITL serial port (TCP, e.g. 127.0.0.1:5762 for ArduSub's SERIAL1) to join the
    /// vehicle's MAVLink as a component sending the pump's current (NAMED_VALUE_FLOAT PUMP_I
    /// on the vehicle's clock); none by default.
    #[arg(long, value_name = "ADDR:PORT")]
    pub mavlink: Option<std::net::SocketAddr>,
    /// The vehicle.
    #[command(flatten)]
    pub vehicle: VehicleArgs,
    /// What position and velocity down are: `pressure` (the depth at which ArduSub SITL's
    /// sea-water barometer reads the pool's pressure at the CB, so the firmware's sensors read
    /// what the vehicle's would in the params' water) or `depth` (the CB's depth itself).
    #[arg(long, value_enum, default_value_t = PositionDown::Pressure)]
    pub position_down: PositionDown,
    /// Send position down exactly (by default it is dithered by up to one centimetre, SITL's
    /// altitude resolution, so that ArduSub's barometer, which truncates the altitude to
    /// whole centimetres, reads the depth without a bias).
    #[arg(long)]
    pub no_dither: bool,
    /// Write the firmware's outputs to this CSV whenever one changes (time, frame count and
    /// the 16 or 32 pulse widths).
    #[arg(long, value_name = "FILE.csv")]
    pub outputs_csv: Option<PathBuf>,
    /// No status on stderr.
    #[arg(long)]
    pub quiet: bool,
}

/// `--position-down`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PositionDown {
    /// The depth of equal pressure in ArduSub SITL's sea water.
    Pressure,
    /// The CB's depth.
    Depth,
}

impl From<PositionDown> for crate::sitl::DownAxis {
    fn from(p: PositionDown) -> Self {
        match p {
            PositionDown::Pressure => crate::sitl::DownAxis::Pressure,
            PositionDown::Depth => crate::sitl::DownAxis::Depth,
        }
    }
}

/// The vehicle's options, shared by `sim-vehicle` and `sitl-physics`: same names, same
/// meanings.
#[derive(Debug, Args)]
pub struct VehicleArgs {
    /// Parameter file (default: the built-in demo platform).
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Override one parameter, `section.key=value` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub seed: u64,
    /// Scale of the sensor noise (0: none, 1: the default).
    #[arg(long, default_value_t = 1.0, value_name = "K", value_parser = factor)]
    pub noise: f64,
    /// Where it starts, at rest: `float` (floating at the surface, as a pool session starts)
    /// or the depth of the centre of buoyancy [m].
    #[arg(
        long,
        default_value = "float",
        value_name = "float|M",
        allow_negative_numbers = true
    )]
    pub initial_depth: String,
    /// Initial fills: `neutral` (equal, W = B), `H` (both) or `HF,HA` (default: the params'
    /// actuator.initial_fill floating, neutral at a depth).
    #[arg(long, value_name = "neutral|H|HF,HA")]
    pub initial_fill: Option<String>,
    /// The pool's depth [m]: the hull comes to rest on its floor (default: the params'
    /// environment.floor_depth, else 3.35, the thesis' 11 ft pool).
    #[arg(long, value_name = "M", allow_negative_numbers = true, value_parser = metres)]
    pub pool_depth: Option<f64>,
}

/// A number with its unit in the refusal: `60s` is refused as "expected seconds, a number".
fn number_of(s: &str, what: &str) -> Result<f64, String> {
    s.trim().parse::<f64>().map_err(|_| {
        format!(
            "\"{s}\" is not a number (expected {what}, a plain number such as 60 or 0.5, no unit)"
        )
    })
}

/// A time [s].
pub fn seconds(s: &str) -> Result<f64, String> {
    number_of(s, "seconds")
}

/// A pressure [Pa].
pub fn pascals(s: &str) -> Result<f64, String> {
    number_of(s, "pascals")
}

/// A rate [Hz].
pub fn hertz(s: &str) -> Result<f64, String> {
    number_of(s, "hertz")
}

/// An angle [deg].
pub fn degrees(s: &str) -> Result<f64, String> {
    number_of(s, "degrees")
}

/// A length or depth [m].
pub fn metres(s: &str) -> Result<f64, String> {
    number_of(s, "metres")
}

/// A dimensionless factor.
pub fn factor(s: &str) -> Result<f64, String> {
    number_of(s, "a factor")
}
