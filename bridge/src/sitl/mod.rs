//! The vehicle model as ArduPilot SITL's physics (`vbs-bridge sitl-physics`, docs/interfaces.md
//! §5.5): ArduSub SITL started with `--model JSON` sends its servo outputs every frame and
//! takes the vehicle's state back, so the real firmware — its parameters, servo map,
//! failsafes and MAVLink — flies the VBS vehicle.
//!
//! - [`protocol`]: the JSON interface's frames and replies, byte for byte.
//! - [`physics`]: the model stepped frame by frame; the state in NED/FRD.
//! - [`component`]: the pump's current as a MAVLink component of the vehicle.
//! - [`run`]: the sockets.

pub mod component;
pub mod physics;
pub mod protocol;
pub mod run;

pub use component::PumpComponent;
pub use physics::{DownAxis, PhysicsConfig, SitlPhysics};
pub use protocol::{ServoFrame, StateReply, parse_frame};
