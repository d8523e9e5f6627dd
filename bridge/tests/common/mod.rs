//! Helpers shared by the integration tests: a simulated clock, scripted and simulated links,
//! an in-memory MCAP file, the Python of the test venv.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use std::cell::{Cell, RefCell};
use std::collections::VecDeque;
use std::io::{Cursor, ErrorKind, Read, Seek, SeekFrom, Write};
use std::path::PathBuf;
use std::rc::Rc;
use vbs_bridge::decode::LinkModel;
use vbs_bridge::record::{Clock, Connector};
use vbs_bridge::sim_vehicle::VirtualVehicle;
use vbs_model::params::Params;
use vbs_telemetry::FileMetadata;

/// A clock that only moves when told (sleeps and read timeouts advance it).
#[derive(Clone, Default)]
pub struct FakeClock(pub Rc<Cell<f64>>);

impl FakeClock {
    pub fn advance(&self, s: f64) {
        self.0.set(self.0.get() + s);
    }
}

impl Clock for FakeClock {
    fn now(&mut self) -> f64 {
        self.0.get()
    }
    fn sleep(&mut self, s: f64) {
        self.advance(s.max(0.0));
    }
}

/// A link that delivers `(time, bytes)` items at their times and reads as closed from
/// `close_at`; a read with nothing due advances the clock by up to 50 ms (a read timeout).
pub struct ScriptLink {
    pub clock: FakeClock,
    pub items: VecDeque<(f64, Vec<u8>)>,
    pub close_at: f64,
    pub sent: Rc<RefCell<Vec<u8>>>,
}

impl Read for ScriptLink {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let now = self.clock.0.get();
        // Everything due, as a serial driver's buffer would hold it.
        let mut n = 0;
        while let Some((at, bytes)) = self.items.front_mut() {
            if *at > now || n == buf.len() {
                break;
            }
            let k = bytes.len().min(buf.len() - n);
            buf[n..n + k].copy_from_slice(&bytes[..k]);
            bytes.drain(..k);
            n += k;
            if bytes.is_empty() {
                self.items.pop_front();
            }
        }
        if n > 0 {
            return Ok(n);
        }
        if now >= self.close_at {
            return Ok(0);
        }
        let next = self.items.front().map_or(self.close_at, |(at, _)| *at);
        self.clock.advance((next - now).clamp(1e-6, 0.05));
        Err(std::io::Error::new(ErrorKind::TimedOut, "timeout"))
    }
}

impl Write for ScriptLink {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.sent.borrow_mut().extend_from_slice(b);
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Hands out prepared links, each from its time on; fails before that and when none is left.
pub struct ScriptConnector {
    pub clock: FakeClock,
    pub links: VecDeque<(f64, ScriptLink)>,
    pub attempts: u32,
}

impl Connector for ScriptConnector {
    type Link = ScriptLink;
    fn open(&mut self) -> Result<ScriptLink, String> {
        self.attempts += 1;
        match self.links.front() {
            Some((from, _)) if *from <= self.clock.0.get() => Ok(self.links.pop_front().unwrap().1),
            _ => Err("no such device".into()),
        }
    }
}

/// A link to a virtual vehicle run in the fake clock's time.
pub struct SimLink {
    pub v: VirtualVehicle,
    pub clock: FakeClock,
    pub pending: Vec<u8>,
    /// Every byte the vehicle sent.
    pub sent_by_vehicle: Rc<RefCell<Vec<u8>>>,
}

impl Read for SimLink {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        if self.pending.is_empty() {
            let now = self.clock.0.get();
            self.v.advance(now).unwrap();
            self.pending = self.v.take_output();
            self.sent_by_vehicle
                .borrow_mut()
                .extend_from_slice(&self.pending);
        }
        if self.pending.is_empty() {
            let now = self.clock.0.get();
            self.clock
                .advance((self.v.next_due() - now).clamp(1e-6, 0.05));
            return Err(std::io::Error::new(ErrorKind::TimedOut, "timeout"));
        }
        let n = self.pending.len().min(buf.len());
        buf[..n].copy_from_slice(&self.pending[..n]);
        self.pending.drain(..n);
        Ok(n)
    }
}

impl Write for SimLink {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        let now = self.clock.0.get();
        self.v.receive(now, b).unwrap();
        Ok(b.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// Never reopens.
pub struct Never<L>(pub std::marker::PhantomData<L>);
impl<L: Read + Write> Connector for Never<L> {
    type Link = L;
    fn open(&mut self) -> Result<L, String> {
        Err("cannot reopen".into())
    }
}

/// An in-memory file the test can look into while the writer owns it; it also remembers its
/// length at every flush of the writer above it.
#[derive(Clone, Default)]
pub struct SharedFile(pub Rc<RefCell<Cursor<Vec<u8>>>>);

impl Write for SharedFile {
    fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
        self.0.borrow_mut().write(b)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl Seek for SharedFile {
    fn seek(&mut self, p: SeekFrom) -> std::io::Result<u64> {
        self.0.borrow_mut().seek(p)
    }
}

impl SharedFile {
    pub fn bytes(&self) -> Vec<u8> {
        self.0.borrow().get_ref().clone()
    }
}

/// The repository's root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap()
        .to_path_buf()
}

/// The test venv's Python: `VBS_PYTHON`, else `<repo>/.venv/bin/python`; panics with a clear
/// message if neither exists (these tests must not be skipped silently).
pub fn python() -> PathBuf {
    if let Ok(p) = std::env::var("VBS_PYTHON") {
        let p = PathBuf::from(p);
        assert!(p.exists(), "VBS_PYTHON={} does not exist", p.display());
        return p;
    }
    let p = repo().join(".venv/bin/python");
    assert!(
        p.exists(),
        "no Python for the bridge tests: set VBS_PYTHON or run ./scripts/python-env.sh (it makes {})",
        p.display()
    );
    p
}

/// socat, or a clear failure.
pub fn socat() -> PathBuf {
    for d in ["/usr/bin/socat", "/usr/local/bin/socat", "/bin/socat"] {
        if std::path::Path::new(d).exists() {
            return PathBuf::from(d);
        }
    }
    panic!(
        "socat is not installed: run ./scripts/python-env.sh (it installs it) or apt-get install socat"
    );
}

/// The bridge binary.
pub fn bridge() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_vbs-bridge"))
}

/// A fresh temporary directory.
pub fn tempdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "vbs-bridge-test-{name}-{}-{}",
        std::process::id(),
        std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .as_nanos()
    ));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The log time of the in-memory sessions' start [ns since the Unix epoch].
pub const EPOCH: u64 = 1_765_000_000_000_000_000;

/// The demo platform's link (its output map and what a pulse width means).
pub fn model() -> LinkModel {
    LinkModel::from_params(&Params::demo_platform().unwrap(), None)
}

/// The file metadata of an in-memory recording.
pub fn meta() -> FileMetadata {
    FileMetadata {
        version: "test".into(),
        port: "memory".into(),
        baud: "0".into(),
        output_map: model().map.to_json(),
        params: "demo".into(),
        ..FileMetadata::default()
    }
}

/// The "pool vehicle" the virtual prototype and the SITL physics run in the identification
/// tests: data/virtual_pool_vehicle.sets, the demo platform's keys and the values that
/// replace the file's (5 to 20 % off).
pub fn truth_sets() -> Vec<(String, f64)> {
    include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/virtual_pool_vehicle.sets"
    ))
    .lines()
    .map(str::trim)
    .filter(|l| !l.is_empty() && !l.starts_with('#'))
    .map(|l| {
        let (k, v) = l.split_once('=').unwrap();
        (k.trim().to_string(), v.trim().parse().unwrap())
    })
    .collect()
}
