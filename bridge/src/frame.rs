//! MAVLink framing over a byte stream: a parser that finds MAVLink 2 and MAVLink 1 frames in
//! whatever arrives (chunked anyhow, with garbage in between), checks each candidate's CRC with
//! the ardupilotmega dialect's CRC_EXTRA, resynchronises on the next byte after a bad candidate
//! (so a valid frame hidden behind a stray 0xFD or 0xFE is never lost), and hands back every
//! byte it was given: each valid frame, and the bytes between them as junk. Concatenating
//! everything it hands back gives the input stream exactly.
//!
//! Also the encoder of outgoing frames (MAVLink 2, optionally signed).

use crate::signing::Signer;
use mavlink::dialects::ardupilotmega::MavMessage;
use mavlink::{MAVLinkV2MessageRaw, MavHeader, MavlinkVersion, Message};
use std::sync::OnceLock;

/// MAVLink 2 start-of-frame marker.
pub const STX_V2: u8 = 0xFD;
/// MAVLink 1 start-of-frame marker.
pub const STX_V1: u8 = 0xFE;
/// MAVLink 2 incompatibility flag: the frame is signed.
pub const IFLAG_SIGNED: u8 = 0x01;
const V2_HEADER: usize = 10;
const V1_HEADER: usize = 6;
const SIGNATURE: usize = 13;
/// Largest MAVLink frame (MAVLink 2, 255-byte payload, signed).
pub const MAX_FRAME: usize = V2_HEADER + 255 + 2 + SIGNATURE;
/// Junk is handed back in pieces of at most this many bytes.
const MAX_JUNK: usize = 4096;

/// The CRC_EXTRA byte of a message id of the ardupilotmega dialect (None: unknown id).
pub fn crc_extra(msgid: u32) -> Option<u8> {
    static TABLE: OnceLock<Vec<u16>> = OnceLock::new();
    let table = TABLE.get_or_init(|| {
        let ids = MavMessage::all_ids();
        let max = ids.iter().copied().max().unwrap_or(0) as usize;
        let mut t = vec![u16::MAX; max + 1];
        for &id in ids {
            t[id as usize] = u16::from(MavMessage::extra_crc(id));
        }
        t
    });
    match table.get(msgid as usize) {
        Some(&v) if v != u16::MAX => Some(v as u8),
        _ => None,
    }
}

/// One valid (CRC-checked) frame.
#[derive(Debug, Clone, Copy)]
pub struct Frame<'a> {
    /// The whole frame, byte for byte.
    pub bytes: &'a [u8],
    /// MAVLink 1 or 2.
    pub version: MavlinkVersion,
    /// Packet sequence number.
    pub sequence: u8,
    /// Sender system id.
    pub system_id: u8,
    /// Sender component id.
    pub component_id: u8,
    /// Message id.
    pub message_id: u32,
    /// The payload (MAVLink 2 may have truncated trailing zeros).
    pub payload: &'a [u8],
    /// The frame carries a signature (MAVLink 2 only; not yet verified).
    pub signed: bool,
}

impl Frame<'_> {
    /// Decode the payload into a message of the ardupilotmega dialect.
    pub fn decode(&self) -> Result<MavMessage, mavlink::error::ParserError> {
        MavMessage::parse(self.version, self.message_id, self.payload)
    }
}

/// What the parser hands back, in stream order.
#[derive(Debug, Clone, Copy)]
pub enum Item<'a> {
    /// A valid frame.
    Frame(Frame<'a>),
    /// Bytes that are not part of any valid frame (garbage, CRC-failed frames, unknown ids).
    Junk(&'a [u8]),
}

/// Counters of the parser.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ParseStats {
    /// Bytes given to the parser.
    pub bytes: u64,
    /// Valid frames.
    pub frames: u64,
    /// Of which MAVLink 1.
    pub frames_v1: u64,
    /// Complete candidates of a known message id whose CRC did not match.
    pub crc_errors: u64,
    /// Candidates refused before the CRC: unknown incompatibility flags or message id.
    pub rejected: u64,
    /// Bytes handed back as junk.
    pub junk_bytes: u64,
}

/// The incremental frame parser.
#[derive(Debug, Default)]
pub struct FrameParser {
    buf: Vec<u8>,
    start: usize,
    junk: Vec<u8>,
    /// Counters.
    pub stats: ParseStats,
}

enum Candidate {
    /// Not enough bytes yet to decide.
    Incomplete,
    /// Not a frame: skip the marker byte (a CRC mismatch, or refused before the CRC).
    Reject {
        /// The CRC did not match.
        crc_error: bool,
    },
    /// A frame of this many bytes.
    Valid(usize),
}

impl FrameParser {
    /// A parser with an empty buffer.
    pub fn new() -> Self {
        Self::default()
    }

    /// Bytes held back: the start of a frame not yet complete (or junk not yet handed back).
    pub fn pending(&self) -> usize {
        self.buf.len() - self.start + self.junk.len()
    }

    /// Feed bytes; `f` receives every complete frame and the junk before it, in order.
    pub fn push(&mut self, bytes: &[u8], mut f: impl FnMut(Item<'_>)) {
        self.stats.bytes += bytes.len() as u64;
        if self.start > 0 && self.start == self.buf.len() {
            self.buf.clear();
            self.start = 0;
        } else if self.start > 4 * MAX_FRAME {
            self.buf.drain(..self.start);
            self.start = 0;
        }
        self.buf.extend_from_slice(bytes);
        self.scan(false, &mut f);
    }

    /// The stream ended (the port closed): decide every candidate still waiting for bytes
    /// (as junk, rescanning what follows its marker) and hand back all that is left.
    pub fn finish(&mut self, mut f: impl FnMut(Item<'_>)) {
        self.scan(true, &mut f);
        self.flush_junk(&mut f);
        self.buf.clear();
        self.start = 0;
    }

    /// Hand back the junk collected so far (the recorder calls it before each flush, so that
    /// garbage is not held back longer than a flush interval).
    pub fn flush_junk(&mut self, mut f: impl FnMut(Item<'_>)) {
        if !self.junk.is_empty() {
            self.stats.junk_bytes += self.junk.len() as u64;
            f(Item::Junk(&self.junk));
            self.junk.clear();
        }
    }

    fn scan(&mut self, at_end: bool, f: &mut impl FnMut(Item<'_>)) {
        loop {
            let rest = &self.buf[self.start..];
            if rest.is_empty() {
                return;
            }
            // Skip to the next marker; what is before it is junk.
            let skip = rest
                .iter()
                .position(|&b| b == STX_V2 || b == STX_V1)
                .unwrap_or(rest.len());
            if skip > 0 {
                self.add_junk(skip, f);
                continue;
            }
            match candidate(rest) {
                Candidate::Incomplete if !at_end => return,
                Candidate::Incomplete => self.add_junk(1, f),
                Candidate::Reject { crc_error } => {
                    if crc_error {
                        self.stats.crc_errors += 1;
                    } else {
                        self.stats.rejected += 1;
                    }
                    self.add_junk(1, f);
                }
                Candidate::Valid(len) => {
                    let v1 = rest[0] == STX_V1;
                    self.flush_junk(&mut *f);
                    self.stats.frames += 1;
                    if v1 {
                        self.stats.frames_v1 += 1;
                    }
                    let bytes = &self.buf[self.start..self.start + len];
                    f(Item::Frame(parse_header(bytes)));
                    self.start += len;
                }
            }
        }
    }

    fn add_junk(&mut self, n: usize, f: &mut impl FnMut(Item<'_>)) {
        let mut n = n;
        while n > 0 {
            let take = n.min(MAX_JUNK - self.junk.len());
            self.junk
                .extend_from_slice(&self.buf[self.start..self.start + take]);
            self.start += take;
            n -= take;
            if self.junk.len() >= MAX_JUNK {
                self.flush_junk(&mut *f);
            }
        }
    }
}

/// Decide about the candidate frame at the start of `rest` (a marker byte).
fn candidate(rest: &[u8]) -> Candidate {
    let v2 = rest[0] == STX_V2;
    let header = if v2 { V2_HEADER } else { V1_HEADER };
    if rest.len() < 3 {
        return Candidate::Incomplete;
    }
    let payload_len = usize::from(rest[1]);
    let mut len = header + payload_len + 2;
    if v2 {
        let flags = rest[2];
        if flags & !IFLAG_SIGNED != 0 {
            return Candidate::Reject { crc_error: false };
        }
        if flags & IFLAG_SIGNED != 0 {
            len += SIGNATURE;
        }
    }
    if rest.len() < header {
        return Candidate::Incomplete;
    }
    let msgid = if v2 {
        u32::from_le_bytes([rest[7], rest[8], rest[9], 0])
    } else {
        u32::from(rest[5])
    };
    let Some(extra) = crc_extra(msgid) else {
        return Candidate::Reject { crc_error: false };
    };
    if rest.len() < len {
        return Candidate::Incomplete;
    }
    let crc_at = header + payload_len;
    let expected = u16::from_le_bytes([rest[crc_at], rest[crc_at + 1]]);
    if mavlink::calculate_crc(&rest[1..crc_at], extra) == expected {
        Candidate::Valid(len)
    } else {
        Candidate::Reject { crc_error: true }
    }
}

/// The header fields of a frame known to be complete and valid.
fn parse_header(bytes: &[u8]) -> Frame<'_> {
    if bytes[0] == STX_V2 {
        let n = usize::from(bytes[1]);
        Frame {
            bytes,
            version: MavlinkVersion::V2,
            sequence: bytes[4],
            system_id: bytes[5],
            component_id: bytes[6],
            message_id: u32::from_le_bytes([bytes[7], bytes[8], bytes[9], 0]),
            payload: &bytes[V2_HEADER..V2_HEADER + n],
            signed: bytes[2] & IFLAG_SIGNED != 0,
        }
    } else {
        let n = usize::from(bytes[1]);
        Frame {
            bytes,
            version: MavlinkVersion::V1,
            sequence: bytes[2],
            system_id: bytes[3],
            component_id: bytes[4],
            message_id: u32::from(bytes[5]),
            payload: &bytes[V1_HEADER..V1_HEADER + n],
            signed: false,
        }
    }
}

/// The frame that `bytes` hold whole, as the parser handed it back (None if they are not one:
/// too short for the length their header gives).
pub fn frame_of(bytes: &[u8]) -> Option<Frame<'_>> {
    let v2 = *bytes.first()? == STX_V2;
    if !v2 && bytes[0] != STX_V1 {
        return None;
    }
    let header = if v2 { V2_HEADER } else { V1_HEADER };
    if bytes.len() < header + usize::from(*bytes.get(1)?) + 2 {
        return None;
    }
    Some(parse_header(bytes))
}

/// Decode a whole frame known to be valid (its header and payload); None if it is not one or
/// its payload does not decode.
pub fn decode_frame(bytes: &[u8]) -> Option<MavMessage> {
    let v2 = *bytes.first()? == STX_V2;
    let header = if v2 { V2_HEADER } else { V1_HEADER };
    if bytes.len() < header + usize::from(*bytes.get(1)?) + 2 {
        return None;
    }
    parse_header(bytes).decode().ok()
}

/// Encodes outgoing messages as MAVLink 2 frames from one system and component, with a
/// running sequence number, signed when a signer is set.
pub struct Encoder {
    system_id: u8,
    component_id: u8,
    sequence: u8,
    signer: Option<Signer>,
}

impl Encoder {
    /// An encoder for `system_id`/`component_id`, signing with `signer` if given.
    pub fn new(system_id: u8, component_id: u8, signer: Option<Signer>) -> Self {
        Self {
            system_id,
            component_id,
            sequence: 0,
            signer,
        }
    }

    /// The signer, if any.
    pub fn signer(&self) -> Option<&Signer> {
        self.signer.as_ref()
    }

    /// The frame of `msg`, appended to `out`.
    pub fn encode_into(&mut self, msg: &MavMessage, out: &mut Vec<u8>) {
        let header = MavHeader {
            system_id: u32::from(self.system_id),
            component_id: self.component_id,
            sequence: self.sequence,
        };
        self.sequence = self.sequence.wrapping_add(1);
        let mut raw = MAVLinkV2MessageRaw::new();
        match &self.signer {
            Some(s) => {
                raw.serialize_message_for_signing(header, msg);
                s.sign(&mut raw);
            }
            None => raw.serialize_message(header, msg),
        }
        out.extend_from_slice(raw.raw_bytes());
    }

    /// The frame of `msg`.
    pub fn encode(&mut self, msg: &MavMessage) -> Vec<u8> {
        let mut v = Vec::with_capacity(64);
        self.encode_into(msg, &mut v);
        v
    }
}

/// A MAVLink 1 frame of `msg` (for tests and peers that speak MAVLink 1).
pub fn encode_v1(system_id: u8, component_id: u8, sequence: u8, msg: &MavMessage) -> Vec<u8> {
    let mut payload = [0u8; 255];
    let n = msg.ser(MavlinkVersion::V1, &mut payload);
    let id = msg.message_id();
    let mut v = vec![
        STX_V1,
        n as u8,
        sequence,
        system_id,
        component_id,
        (id & 0xFF) as u8,
    ];
    v.extend_from_slice(&payload[..n]);
    let crc = mavlink::calculate_crc(&v[1..], MavMessage::extra_crc(id));
    v.extend_from_slice(&crc.to_le_bytes());
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use mavlink::dialects::ardupilotmega::{ATTITUDE_DATA, HEARTBEAT_DATA};

    fn att(k: u32) -> MavMessage {
        MavMessage::ATTITUDE(ATTITUDE_DATA {
            time_boot_ms: k,
            pitch: k as f32 * 0.01,
            ..ATTITUDE_DATA::default()
        })
    }

    fn collect(p: &mut FrameParser, bytes: &[u8], chunk: usize) -> (Vec<Vec<u8>>, Vec<u8>) {
        let mut frames = Vec::new();
        let mut all = Vec::new();
        for c in bytes.chunks(chunk.max(1)) {
            p.push(c, |it| match it {
                Item::Frame(f) => {
                    frames.push(f.bytes.to_vec());
                    all.extend_from_slice(f.bytes);
                }
                Item::Junk(j) => all.extend_from_slice(j),
            });
        }
        p.finish(|it| match it {
            Item::Frame(f) => {
                frames.push(f.bytes.to_vec());
                all.extend_from_slice(f.bytes);
            }
            Item::Junk(j) => all.extend_from_slice(j),
        });
        (frames, all)
    }

    #[test]
    fn crc_matches_the_mavlink_crate() {
        let mut e = Encoder::new(1, 1, None);
        let f = e.encode(&att(7));
        let mut p = FrameParser::new();
        let (frames, _) = collect(&mut p, &f, 1000);
        assert_eq!(frames, vec![f.clone()]);
        let mut raw = [0u8; mavlink::consts::MAX_FRAME_SIZE];
        raw[..f.len()].copy_from_slice(&f);
        let raw = MAVLinkV2MessageRaw::from_bytes_unparsed(raw);
        assert!(raw.has_valid_crc::<MavMessage>());
        assert_eq!(crc_extra(0), Some(50));
        assert_eq!(crc_extra(9999), None);
    }

    #[test]
    fn any_chunking_gives_the_same_frames_and_every_byte_back() {
        let mut e = Encoder::new(1, 1, None);
        let mut stream = vec![1, 2, 0xFD, 0xFE, 3];
        let mut want = Vec::new();
        for k in 0..20 {
            let f = e.encode(&att(k));
            stream.extend_from_slice(&f);
            want.push(f);
            if k % 3 == 0 {
                stream.extend_from_slice(&[0xFD, 9, 0, 0, 0xFE, 0xFD]);
            }
        }
        let v1 = encode_v1(1, 1, 0, &MavMessage::HEARTBEAT(HEARTBEAT_DATA::default()));
        stream.extend_from_slice(&v1);
        want.push(v1);
        stream.extend_from_slice(&[0xFD, 200]); // a cut-off candidate at the end
        for chunk in [1, 2, 7, 64, 10_000] {
            let mut p = FrameParser::new();
            let (frames, all) = collect(&mut p, &stream, chunk);
            assert_eq!(frames, want, "chunk {chunk}");
            assert_eq!(
                all, stream,
                "chunk {chunk}: every byte handed back, in order"
            );
            assert_eq!(p.stats.frames_v1, 1);
            assert_eq!(
                p.stats.junk_bytes + want.iter().map(|f| f.len() as u64).sum::<u64>(),
                stream.len() as u64
            );
        }
    }

    #[test]
    fn a_corrupted_frame_is_a_crc_error_and_the_next_one_survives() {
        let mut e = Encoder::new(1, 1, None);
        let mut bad = e.encode(&att(1));
        let good = e.encode(&att(2));
        bad[12] ^= 0x55;
        let mut stream = bad.clone();
        stream.extend_from_slice(&good);
        let mut p = FrameParser::new();
        let (frames, _) = collect(&mut p, &stream, 5);
        assert_eq!(frames, vec![good]);
        assert_eq!(p.stats.crc_errors, 1);
        assert_eq!(p.stats.junk_bytes, bad.len() as u64);
    }

    #[test]
    fn a_false_marker_whose_length_swallows_a_frame_does_not_lose_it() {
        // 0xFD, length 40, flags 0: the candidate spans the real frame after it.
        let mut e = Encoder::new(1, 1, None);
        let good = e.encode(&att(3));
        let mut stream = vec![0xFD, 40, 0, 0, 1, 1, 1, 30, 0, 0];
        stream.extend_from_slice(&good);
        stream.extend_from_slice(&[0u8; 40]);
        let mut p = FrameParser::new();
        let (frames, all) = collect(&mut p, &stream, 3);
        assert_eq!(frames, vec![good]);
        assert_eq!(all, stream);
    }
}
