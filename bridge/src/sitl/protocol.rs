//! ArduPilot SITL's JSON interface, both directions, without I/O (ArduPilot's
//! `libraries/SITL/examples/JSON/readme.md`; its client `libraries/SITL/SIM_JSON.cpp`).
//!
//! **In** (a UDP datagram from the firmware, little-endian, packed): `u16 magic` (18458 with 16
//! PWM channels, 29569 with 32 when `SERVO_32_ENABLE` is set), `u16 frame_rate` [Hz],
//! `u32 frame_count`, `u16 pwm[16 or 32]` [µs]; 40 or 72 bytes.
//!
//! **Out** (a datagram back to the sender): one JSON object between newlines, `\n{…}\n`, with
//! `timestamp` [s], `imu` {`gyro`, `accel_body`}, `position`, `velocity`, `attitude`. SIM_JSON's
//! parser is no JSON parser: it finds `key":` with `strstr` and reads the value right after the
//! colon (`[` with `sscanf("[%f, %f, %f]")`), so a space after a colon is refused, and a key that
//! is a substring of an earlier key would be found in the wrong place. [`StateReply::encode`]
//! writes exactly the readme's example layout: no spaces, the keys in its order, nothing else.

/// Magic of a 16-channel frame.
pub const MAGIC_16: u16 = 18458;
/// Magic of a 32-channel frame.
pub const MAGIC_32: u16 = 29569;
/// Bytes before the PWM array.
pub const HEADER_LEN: usize = 8;
/// Bytes of a 16-channel frame.
pub const LEN_16: usize = HEADER_LEN + 2 * 16;
/// Bytes of a 32-channel frame.
pub const LEN_32: usize = HEADER_LEN + 2 * 32;

/// One servo output frame from the firmware.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ServoFrame {
    /// The physics rate the firmware runs at (`SIM_RATE_HZ`) [Hz]: a step is 1/frame_rate.
    pub frame_rate: u16,
    /// Counts the frames the firmware sent; starts again at a SITL restart.
    pub frame_count: u32,
    /// Pulse widths of outputs 1–16 (or 1–32) [µs]; 0: no pulse (an output not driven yet).
    pub pwm: Vec<u16>,
}

impl ServoFrame {
    /// The pulse width of servo `n` (1-based) [µs], None where there is no pulse (0) or no
    /// such channel.
    pub fn servo(&self, n: u32) -> Option<f64> {
        let i = usize::try_from(n).ok()?.checked_sub(1)?;
        self.pwm.get(i).copied().filter(|&p| p != 0).map(f64::from)
    }

    /// The frame as the firmware sends it (for tests and the byte-for-byte client).
    pub fn encode(&self) -> Vec<u8> {
        let magic = if self.pwm.len() > 16 {
            MAGIC_32
        } else {
            MAGIC_16
        };
        let n = if magic == MAGIC_32 { 32 } else { 16 };
        let mut b = Vec::with_capacity(HEADER_LEN + 2 * n);
        b.extend_from_slice(&magic.to_le_bytes());
        b.extend_from_slice(&self.frame_rate.to_le_bytes());
        b.extend_from_slice(&self.frame_count.to_le_bytes());
        for k in 0..n {
            b.extend_from_slice(&self.pwm.get(k).copied().unwrap_or(0).to_le_bytes());
        }
        b
    }
}

/// Why a datagram is not a servo frame.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BadFrame {
    /// Shorter than a header.
    #[error("{0} bytes: shorter than a frame header (8 bytes)")]
    Short(usize),
    /// Not a magic of the interface.
    #[error(
        "magic {0}: not ArduPilot's JSON interface (allowed: 18458 with 16 channels, 29569 with 32)"
    )]
    Magic(u16),
    /// Not the length the magic says.
    #[error("{got} bytes with magic {magic}: a frame of that magic has {want}")]
    Length {
        /// The magic.
        magic: u16,
        /// The length received.
        got: usize,
        /// The length of such a frame.
        want: usize,
    },
    /// A frame rate of 0: no step.
    #[error("frame_rate 0: no time step")]
    ZeroRate,
}

/// Read a datagram as a servo frame.
pub fn parse_frame(b: &[u8]) -> Result<ServoFrame, BadFrame> {
    if b.len() < HEADER_LEN {
        return Err(BadFrame::Short(b.len()));
    }
    let u16_at = |i: usize| u16::from_le_bytes([b[i], b[i + 1]]);
    let magic = u16_at(0);
    let (want, n) = match magic {
        MAGIC_16 => (LEN_16, 16),
        MAGIC_32 => (LEN_32, 32),
        m => return Err(BadFrame::Magic(m)),
    };
    if b.len() != want {
        return Err(BadFrame::Length {
            magic,
            got: b.len(),
            want,
        });
    }
    let frame_rate = u16_at(2);
    if frame_rate == 0 {
        return Err(BadFrame::ZeroRate);
    }
    Ok(ServoFrame {
        frame_rate,
        frame_count: u32::from_le_bytes([b[4], b[5], b[6], b[7]]),
        pwm: (0..n).map(|k| u16_at(HEADER_LEN + 2 * k)).collect(),
    })
}

/// The state the firmware is sent: NED earth frame, FRD body frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateReply {
    /// Physics time [s].
    pub timestamp_s: f64,
    /// Body rates (roll, pitch, yaw) [rad/s].
    pub gyro: [f64; 3],
    /// Specific force at the IMU, body axes [m/s²] (at rest: (0, 0, −g) rotated into the body).
    pub accel_body: [f64; 3],
    /// Position (north, east, down) [m].
    pub position: [f64; 3],
    /// Velocity (north, east, down) [m/s].
    pub velocity: [f64; 3],
    /// Euler angles (roll, pitch, yaw) [rad], ArduPilot's signs (pitch nose up positive).
    pub attitude: [f64; 3],
}

/// A number as SIM_JSON reads it (`atof`/`sscanf("%f")`): Rust's shortest round-trip decimal,
/// with an exponent for very small or large magnitudes (`1e-300`, which both read), never a
/// space; a non-finite value (which a finite model never gives, and SIM_JSON could not read)
/// is sent as 0.
fn num(out: &mut String, v: f64) {
    use std::fmt::Write;
    let v = if v.is_finite() { v } else { 0.0 };
    let _ = write!(out, "{v:?}");
}

fn vec3(out: &mut String, key: &str, v: [f64; 3]) {
    out.push('"');
    out.push_str(key);
    out.push_str("\":[");
    for (k, x) in v.iter().enumerate() {
        if k > 0 {
            out.push(',');
        }
        num(out, *x);
    }
    out.push(']');
}

impl StateReply {
    /// The datagram: `\n{"timestamp":T,"imu":{"gyro":[…],"accel_body":[…]},"position":[…],
    /// "attitude":[…],"velocity":[…]}\n`, the readme's layout.
    pub fn encode(&self) -> Vec<u8> {
        let mut s = String::with_capacity(256);
        s.push_str("\n{\"timestamp\":");
        num(&mut s, self.timestamp_s);
        s.push_str(",\"imu\":{");
        vec3(&mut s, "gyro", self.gyro);
        s.push(',');
        vec3(&mut s, "accel_body", self.accel_body);
        s.push_str("},");
        vec3(&mut s, "position", self.position);
        s.push(',');
        vec3(&mut s, "attitude", self.attitude);
        s.push(',');
        vec3(&mut s, "velocity", self.velocity);
        s.push_str("}\n");
        s.into_bytes()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_of_16_and_32_channels_read_back_and_bad_ones_say_why() {
        let f = ServoFrame {
            frame_rate: 1200,
            frame_count: 7,
            pwm: (1..=16).map(|k| 1000 + k).collect(),
        };
        let b = f.encode();
        assert_eq!(b.len(), 40);
        assert_eq!(&b[..2], &18458u16.to_le_bytes());
        assert_eq!(parse_frame(&b).unwrap(), f);
        assert_eq!(f.servo(9), Some(1009.0));
        assert_eq!(f.servo(0), None);
        assert_eq!(f.servo(17), None);
        let f32 = ServoFrame {
            pwm: (1..=32).map(|k| 1000 + k).collect(),
            ..f.clone()
        };
        let b32 = f32.encode();
        assert_eq!(b32.len(), 72);
        assert_eq!(parse_frame(&b32).unwrap(), f32);
        assert_eq!(f32.servo(32), Some(1032.0));
        assert_eq!(parse_frame(&b[..7]), Err(BadFrame::Short(7)));
        assert_eq!(
            parse_frame(&b[..39]),
            Err(BadFrame::Length {
                magic: MAGIC_16,
                got: 39,
                want: 40
            })
        );
        let mut wrong = b.clone();
        wrong[0] ^= 1;
        assert!(matches!(parse_frame(&wrong), Err(BadFrame::Magic(_))));
        let mut long = b32.clone();
        long.push(0);
        assert!(matches!(parse_frame(&long), Err(BadFrame::Length { .. })));
        let mut zero = b;
        zero[2] = 0;
        zero[3] = 0;
        assert_eq!(parse_frame(&zero), Err(BadFrame::ZeroRate));
        // No pulse is no command.
        let off = ServoFrame {
            pwm: vec![0; 16],
            ..f
        };
        assert_eq!(off.servo(9), None);
    }

    /// What SIM_JSON.cpp's parser needs: the value straight after `key":`, `[` first for a
    /// vector, newlines around the object, and every required key once.
    #[test]
    fn the_reply_is_the_readmes_layout_with_no_space_after_a_colon() {
        let r = StateReply {
            timestamp_s: 2.5,
            gyro: [0.0, -0.01, 0.0],
            accel_body: [0.1, 0.0, -9.81],
            position: [0.0, 0.0, 1.25],
            velocity: [0.0, 0.0, 0.001],
            attitude: [0.0, 0.05, 0.0],
        };
        let text = String::from_utf8(r.encode()).unwrap();
        assert_eq!(
            text,
            "\n{\"timestamp\":2.5,\"imu\":{\"gyro\":[0.0,-0.01,0.0],\"accel_body\":[0.1,0.0,-9.81]},\"position\":[0.0,0.0,1.25],\"attitude\":[0.0,0.05,0.0],\"velocity\":[0.0,0.0,0.001]}\n"
        );
        assert!(!text.contains(": "));
        let v: serde_json::Value = serde_json::from_str(text.trim()).unwrap();
        assert_eq!(v["imu"]["accel_body"][2], -9.81);
        for key in [
            "timestamp",
            "gyro",
            "accel_body",
            "position",
            "attitude",
            "velocity",
        ] {
            assert_eq!(text.matches(key).count(), 1, "{key}");
        }
        // Tiny and huge values stay numbers sscanf reads.
        let tiny = StateReply {
            timestamp_s: 1e-300,
            ..r
        };
        let t = String::from_utf8(tiny.encode()).unwrap();
        assert!(t.contains("\"timestamp\":1e-300"), "{t}");
        assert!("1e-300".parse::<f64>().is_ok());
    }
}
