//! The pump's current on the vehicle's MAVLink, without I/O: the SITL physics as a MAVLink
//! component of the vehicle (system 1, component [`COMPONENT_ID`]) on a second serial port of
//! ArduSub SITL, which routes what it sends to the other ports (the recorder's among them, once
//! the recorder's heartbeat has taught ArduSub that route).
//!
//! The route is the one a pool vehicle has with a Lua script reading the pump's current
//! sensor: NAMED_VALUE_FLOAT `PUMP_I` [A] (with a pump per tank also `PUMP_IF`, `PUMP_IA`)
//! stamped with the vehicle's `time_boot_ms`, at [`SAMPLE_HZ`] of vehicle time, which the
//! recorder logs to `/vbs/pump` at that time (docs/interfaces.md §6). (A BATTERY_STATUS has
//! no time: the recorder would place it at the latest stamped message before it, up to a
//! stream interval early.) The vehicle's clock is ArduSub's: SITL's clock advances by the
//! timestamps the physics sends, so `time_boot_ms` is the physics time plus an offset, learnt
//! from the autopilot's own stamped messages on this port (the largest `time_boot_ms − t`
//! seen: a message is read no earlier than the physics time it was sent at). Nothing is sent
//! before the offset is known. No heartbeat: the recorder takes the first sender it hears as
//! the vehicle, and this component is not one.

use crate::frame::{Encoder, FrameParser, Item};
use mavlink::dialects::ardupilotmega::{MavMessage, NAMED_VALUE_FLOAT_DATA};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// This component's id: MAV_COMP_ID_USER1 (a component of the vehicle's system; not the
/// autopilot's 1, which ArduSub would drop as its own messages looped back).
pub const COMPONENT_ID: u8 = 25;
/// The vehicle's system id.
pub const SYSTEM_ID: u8 = 1;
/// The autopilot's component id.
pub const AUTOPILOT_COMPONENT: u8 = 1;
/// Samples of the pump's current per second of vehicle time (the virtual prototype's rate of
/// its pump monitor).
pub const SAMPLE_HZ: f64 = 10.0;

/// Counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ComponentStats {
    /// Current samples sent.
    pub samples: u64,
    /// Stamped messages of the autopilot read (for its clock).
    pub clock_messages: u64,
    /// Frames from the autopilot.
    pub frames_in: u64,
}

/// The component's core.
pub struct PumpComponent {
    encoder: Encoder,
    parser: FrameParser,
    offset_ms: Option<f64>,
    next_sample_s: f64,
    per_tank: bool,
    noise_a: f64,
    rng: ChaCha8Rng,
    /// Counters.
    pub stats: ComponentStats,
}

/// The `time_boot_ms` of a stamped message.
fn stamp_ms(m: &MavMessage) -> Option<u32> {
    Some(match m {
        MavMessage::ATTITUDE(a) => a.time_boot_ms,
        MavMessage::SYSTEM_TIME(s) => s.time_boot_ms,
        MavMessage::SCALED_PRESSURE(s) => s.time_boot_ms,
        MavMessage::SCALED_PRESSURE2(s) => s.time_boot_ms,
        MavMessage::SCALED_IMU(s) => s.time_boot_ms,
        MavMessage::GLOBAL_POSITION_INT(g) => g.time_boot_ms,
        MavMessage::NAMED_VALUE_FLOAT(n) => n.time_boot_ms,
        _ => return None,
    })
}

impl PumpComponent {
    /// A component for a shared pump (`per_tank` false) or a pump per tank, its current
    /// with Gaussian noise of `noise_a` [A] seeded by `seed`.
    pub fn new(per_tank: bool, noise_a: f64, seed: u64) -> Self {
        Self {
            encoder: Encoder::new(SYSTEM_ID, COMPONENT_ID, None),
            parser: FrameParser::new(),
            offset_ms: None,
            next_sample_s: 0.0,
            per_tank,
            noise_a,
            // Its own stream, apart from any other noise of the seed.
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x5175_4c50_554d_5000),
            stats: ComponentStats::default(),
        }
    }

    /// The vehicle's clock less the physics time [ms], once known.
    pub fn offset_ms(&self) -> Option<f64> {
        self.offset_ms
    }

    /// The link was (re)connected, or SITL restarted: its clock is learnt again.
    pub fn reset(&mut self) {
        self.offset_ms = None;
        self.parser = FrameParser::new();
        self.next_sample_s = 0.0;
    }

    /// Bytes from the autopilot, read at physics time `t` [s].
    pub fn receive(&mut self, t: f64, bytes: &[u8]) {
        let mut stamps = Vec::new();
        self.parser.push(bytes, |it| {
            if let Item::Frame(f) = it
                && f.system_id == SYSTEM_ID
                && f.component_id == AUTOPILOT_COMPONENT
            {
                stamps.push(f.decode().ok().as_ref().and_then(stamp_ms));
            }
        });
        for s in stamps {
            self.stats.frames_in += 1;
            if let Some(ms) = s {
                self.stats.clock_messages += 1;
                let off = f64::from(ms) - t * 1e3;
                self.offset_ms = Some(self.offset_ms.map_or(off, |o| o.max(off)));
            }
        }
    }

    fn gauss(&mut self) -> f64 {
        if self.noise_a == 0.0 {
            return 0.0;
        }
        let z: f64 = StandardNormal.sample(&mut self.rng);
        self.noise_a * z
    }

    /// What to send at physics time `t` with the pump currents `[fore, aft]` then [A]: the
    /// samples due (none before the vehicle's clock is known).
    pub fn poll(&mut self, t: f64, currents: [f64; 2], out: &mut Vec<u8>) {
        let Some(offset) = self.offset_ms else {
            return;
        };
        if t < self.next_sample_s {
            return;
        }
        // Whole multiples of the interval of physics time, as a monitor sampling at its rate.
        let interval = 1.0 / SAMPLE_HZ;
        self.next_sample_s = ((t / interval).floor() + 1.0) * interval;
        let ms = (t * 1e3 + offset).round().max(0.0) as u32;
        let named = |name: &str, v: f64, out: &mut Vec<u8>, enc: &mut Encoder| {
            let mut id = [0u8; 10];
            id[..name.len()].copy_from_slice(name.as_bytes());
            enc.encode_into(
                &MavMessage::NAMED_VALUE_FLOAT(NAMED_VALUE_FLOAT_DATA {
                    time_boot_ms: ms,
                    name: id.into(),
                    value: v as f32,
                }),
                out,
            );
        };
        if self.per_tank {
            let noisy = [currents[0] + self.gauss(), currents[1] + self.gauss()];
            named(
                crate::decode::PUMP_CURRENT_FORE_NAME,
                noisy[0],
                out,
                &mut self.encoder,
            );
            named(
                crate::decode::PUMP_CURRENT_AFT_NAME,
                noisy[1],
                out,
                &mut self.encoder,
            );
        }
        // A shared pump's current is on the tank it feeds, 0 on the other: the total is it.
        named(
            crate::decode::PUMP_CURRENT_NAME,
            currents[0] + currents[1] + self.gauss(),
            out,
            &mut self.encoder,
        );
        self.stats.samples += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mavlink::dialects::ardupilotmega::ATTITUDE_DATA;

    /// What the component sent: (system, component, name, time_boot_ms, value).
    fn sent(bytes: &[u8]) -> Vec<(u8, u8, String, u32, f32)> {
        let mut out = Vec::new();
        FrameParser::new().push(bytes, |it| {
            if let Item::Frame(f) = it
                && let Ok(MavMessage::NAMED_VALUE_FLOAT(n)) = f.decode()
            {
                let name = n
                    .name
                    .to_str()
                    .unwrap_or("")
                    .trim_end_matches('\0')
                    .to_string();
                out.push((f.system_id, f.component_id, name, n.time_boot_ms, n.value));
            }
        });
        out
    }

    fn autopilot_attitude(ms: u32) -> Vec<u8> {
        let mut enc = Encoder::new(SYSTEM_ID, AUTOPILOT_COMPONENT, None);
        let mut b = Vec::new();
        enc.encode_into(
            &MavMessage::ATTITUDE(ATTITUDE_DATA {
                time_boot_ms: ms,
                ..ATTITUDE_DATA::default()
            }),
            &mut b,
        );
        b
    }

    #[test]
    fn samples_at_10_hz_on_the_vehicles_clock_once_it_is_known() {
        let mut c = PumpComponent::new(false, 0.0, 1);
        let mut out = Vec::new();
        c.poll(0.5, [1.5, 0.0], &mut out);
        assert!(
            out.is_empty(),
            "nothing before the vehicle's clock is known"
        );
        // The autopilot's ATTITUDE stamped 5 000 ms read at physics time 2.0 s, and one that
        // waited 30 ms on the way (read later than sent): the offset is the largest, 3 000 ms.
        let mut b = autopilot_attitude(5_000);
        b.extend(autopilot_attitude(5_010));
        c.receive(2.04, &b);
        assert_eq!(c.offset_ms(), Some(3_000.0 - 30.0));
        c.receive(2.0, &autopilot_attitude(5_000));
        assert_eq!(c.offset_ms(), Some(3_000.0));
        // Another component's stamped messages (ours echoed back, a camera) teach nothing.
        let mut other = Encoder::new(SYSTEM_ID, 100, None);
        let mut ob = Vec::new();
        other.encode_into(
            &MavMessage::ATTITUDE(ATTITUDE_DATA {
                time_boot_ms: 90_000,
                ..ATTITUDE_DATA::default()
            }),
            &mut ob,
        );
        c.receive(2.0, &ob);
        assert_eq!(c.offset_ms(), Some(3_000.0));
        // Polled every frame of 1200 Hz for 1 s of physics time: 10 samples, each at the
        // vehicle's time of its physics time, from component 1/25, the shared pump's current.
        let mut out = Vec::new();
        for k in 0..1200 {
            let t = 2.0 + f64::from(k) / 1200.0;
            c.poll(t, [1.5 + t, 0.0], &mut out);
        }
        let s = sent(&out);
        assert_eq!(s.len(), 10, "{s:?}");
        for (k, (sys, comp, name, ms, v)) in s.iter().enumerate() {
            assert_eq!((*sys, *comp, name.as_str()), (1, 25, "PUMP_I"));
            let t = 2.0 + 0.1 * k as f64;
            assert!(
                (f64::from(*ms) - (t * 1e3 + 3_000.0)).abs() <= 1.0,
                "{ms} at {t}"
            );
            assert!((f64::from(*v) - (1.5 + t)).abs() < 1e-3, "{v} at {t}");
        }
        assert_eq!(c.stats.samples, 10);
        // A SITL restart or a new link: the clock is learnt again before anything is sent.
        c.reset();
        let mut out = Vec::new();
        c.poll(3.5, [1.0, 0.0], &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn a_pump_per_tank_sends_each_pumps_current_and_the_total() {
        let mut c = PumpComponent::new(true, 0.0, 1);
        c.receive(1.0, &autopilot_attitude(1_000));
        let mut out = Vec::new();
        c.poll(1.0, [0.75, 0.5], &mut out);
        let s = sent(&out);
        let named: Vec<(&str, f32)> = s.iter().map(|x| (x.2.as_str(), x.4)).collect();
        assert_eq!(
            named,
            [("PUMP_IF", 0.75), ("PUMP_IA", 0.5), ("PUMP_I", 1.25)]
        );
    }

    #[test]
    fn the_noise_is_seeded_and_of_the_asked_size() {
        let run = |seed| {
            let mut c = PumpComponent::new(false, 0.01, seed);
            c.receive(0.0, &autopilot_attitude(0));
            let mut out = Vec::new();
            for k in 0..2000 {
                c.poll(f64::from(k) * 0.1, [1.0, 0.0], &mut out);
            }
            sent(&out)
                .iter()
                .map(|x| f64::from(x.4) - 1.0)
                .collect::<Vec<_>>()
        };
        let a = run(3);
        assert_eq!(a, run(3));
        assert_ne!(a, run(4));
        let n = a.len() as f64;
        let mean = a.iter().sum::<f64>() / n;
        let sd = (a.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        // 2000 draws: the sample s.d. within 5 % of 0.01 A (its standard error is 1.6 %).
        assert!((sd - 0.01).abs() < 0.0005, "sd {sd}");
        assert!(mean.abs() < 0.001, "mean {mean}");
    }
}
