//! MAVLink 2 message signing (docs/interfaces.md §5.4): the key file, signing what is sent and
//! verifying what is received.
//!
//! The signature itself, the 48-bit timestamp (10 µs units since 2015-01-01 00:00 UTC, kept
//! strictly increasing) and the replay check per (link id, system, component) stream are the
//! `mavlink` crate's (`mav2-message-signing`, [`mavlink::SigningData`]); we checked it against
//! the specification: SHA-256 over key ‖ header ‖ payload ‖ CRC ‖ link id ‖ timestamp, first 6
//! bytes; a stream's timestamps must increase; a new stream may not be more than a minute
//! older than the newest timestamp seen. We sign with link id 0.

use mavlink::{MAVLinkV2MessageRaw, SigningConfig, SigningData};
use sha2::{Digest, Sha256};
use std::path::Path;

/// A 32-byte secret key.
#[derive(Clone, PartialEq, Eq)]
pub struct SigningKey(pub [u8; 32]);

impl std::fmt::Debug for SigningKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SigningKey(…)")
    }
}

/// Why a key file cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum KeyError {
    /// The file cannot be read.
    #[error("--signing-key {path}: cannot read it: {source}")]
    Read {
        /// The path.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file holds nothing but white space.
    #[error(
        "--signing-key {path}: the file is empty (allowed: 64 hex digits, or a passphrase whose SHA-256 is the key)"
    )]
    Empty {
        /// The path.
        path: String,
    },
}

impl SigningKey {
    /// The key of a key file's text: 64 hex digits are the key itself, anything else (white
    /// space around it stripped) is a passphrase whose SHA-256 is the key, as MAVProxy's
    /// `signing setup PASSPHRASE` derives it. None for an empty text.
    pub fn from_text(text: &str) -> Option<Self> {
        let t = text.trim();
        if t.is_empty() {
            return None;
        }
        if t.len() == 64 && t.bytes().all(|b| b.is_ascii_hexdigit()) {
            let mut k = [0u8; 32];
            for (i, byte) in k.iter_mut().enumerate() {
                let hex = &t[2 * i..2 * i + 2];
                *byte = u8::from_str_radix(hex, 16).unwrap_or(0);
            }
            return Some(Self(k));
        }
        let digest = Sha256::digest(t.as_bytes());
        let mut k = [0u8; 32];
        k.copy_from_slice(&digest);
        Some(Self(k))
    }

    /// Read a key file.
    pub fn from_file(path: &Path) -> Result<Self, KeyError> {
        let text = std::fs::read_to_string(path).map_err(|source| KeyError::Read {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_text(&text).ok_or_else(|| KeyError::Empty {
            path: path.display().to_string(),
        })
    }

    /// The key as 64 hex digits.
    pub fn to_hex(&self) -> String {
        self.0.iter().map(|b| format!("{b:02x}")).collect()
    }
}

/// The outcome of checking a received frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Check {
    /// Not signed (MAVLink 1, or MAVLink 2 without the signed flag).
    Unsigned,
    /// Signed, and the signature and timestamp are good.
    Verified,
    /// Signed, but the signature is wrong or the timestamp is a replay.
    Bad,
}

/// Signs outgoing and verifies incoming frames with one key.
pub struct Signer {
    data: SigningData,
}

impl Signer {
    /// A signer with `key`, link id 0.
    pub fn new(key: &SigningKey) -> Self {
        Self {
            data: SigningData::from_config(SigningConfig::new(key.0, 0, true, true)),
        }
    }

    /// Sign a raw message serialised with the signed flag set.
    pub fn sign(&self, raw: &mut MAVLinkV2MessageRaw) {
        self.data.sign_message(raw);
    }

    /// Check a received frame (the whole frame, CRC already checked).
    pub fn check(&self, frame: &[u8], signed: bool) -> Check {
        if !signed {
            return Check::Unsigned;
        }
        if frame.len() > mavlink::consts::MAX_FRAME_SIZE {
            return Check::Bad;
        }
        let mut buf = [0u8; mavlink::consts::MAX_FRAME_SIZE];
        buf[..frame.len()].copy_from_slice(frame);
        let raw = MAVLinkV2MessageRaw::from_bytes_unparsed(buf);
        if self.data.verify_signature(&raw) {
            Check::Verified
        } else {
            Check::Bad
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::{Encoder, FrameParser, Item};
    use mavlink::dialects::ardupilotmega::{HEARTBEAT_DATA, MavMessage};

    #[test]
    fn key_text_hex_or_passphrase() {
        let hex = "00112233445566778899aabbccddeeff00112233445566778899AABBCCDDEEFF";
        let k = SigningKey::from_text(&format!("  {hex}\n")).unwrap();
        assert_eq!(k.0[1], 0x11);
        assert_eq!(k.0[31], 0xFF);
        assert_eq!(k.to_hex(), hex.to_lowercase());
        // MAVProxy: hashlib.sha256(b"pool test").digest()
        let p = SigningKey::from_text("pool test\n").unwrap();
        assert_eq!(
            p.to_hex(),
            "0248eb55669efb5eaa80b4c4f7d239428d192d69f9a5f36fe39b347bd8c43e99"
        );
        assert_eq!(p.to_hex().len(), 64);
        assert!(SigningKey::from_text(" \n\t").is_none());
    }

    #[test]
    fn signed_frames_verify_and_replays_and_other_keys_do_not() {
        let k = SigningKey::from_text("secret").unwrap();
        let mut e = Encoder::new(1, 1, Some(Signer::new(&k)));
        let hb = MavMessage::HEARTBEAT(HEARTBEAT_DATA::default());
        let f1 = e.encode(&hb);
        let f2 = e.encode(&hb);
        let rx = Signer::new(&k);
        let other = Signer::new(&SigningKey::from_text("other").unwrap());
        let mut frames = Vec::new();
        let mut p = FrameParser::new();
        let mut both = f1.clone();
        both.extend_from_slice(&f2);
        p.push(&both, |it| {
            if let Item::Frame(f) = it {
                frames.push((f.bytes.to_vec(), f.signed));
            }
        });
        assert_eq!(frames.len(), 2);
        assert!(frames[0].1 && frames[1].1);
        assert_eq!(other.check(&frames[0].0, true), Check::Bad);
        assert_eq!(rx.check(&frames[0].0, true), Check::Verified);
        assert_eq!(rx.check(&frames[1].0, true), Check::Verified);
        assert_eq!(rx.check(&frames[0].0, true), Check::Bad, "a replay");
        assert_eq!(rx.check(&frames[0].0, false), Check::Unsigned);
    }
}
