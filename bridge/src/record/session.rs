//! The session loop: the recorder driven over a link from a [`Connector`], reading, polling,
//! sending, and reopening a lost link with backoff; and the clocks it runs on.

use super::{RecordError, Recorder, Status};
use std::io::{ErrorKind, Read, Seek, Write};
use std::sync::atomic::{AtomicBool, Ordering};

/// A source of time: seconds since the start, monotonic.
pub trait Clock {
    /// Seconds since the start.
    fn now(&mut self) -> f64;
    /// Wait `s` seconds.
    fn sleep(&mut self, s: f64);
}

/// The host's monotonic clock.
#[derive(Debug, Clone, Copy)]
pub struct HostClock(std::time::Instant);

impl HostClock {
    /// A clock starting now.
    pub fn start() -> Self {
        Self(std::time::Instant::now())
    }
}

impl Clock for HostClock {
    fn now(&mut self) -> f64 {
        self.0.elapsed().as_secs_f64()
    }
    fn sleep(&mut self, s: f64) {
        if s > 0.0 {
            std::thread::sleep(std::time::Duration::from_secs_f64(s));
        }
    }
}

/// Opens the link (again).
pub trait Connector {
    /// The link.
    type Link: Read + Write;
    /// Open it; the error's text says why not.
    fn open(&mut self) -> Result<Self::Link, String>;
}

/// How [`run_session`] runs.
#[derive(Debug, Clone)]
pub struct SessionOptions {
    /// Stop after this many seconds.
    pub duration_s: Option<f64>,
    /// Status every this many seconds.
    pub status_interval_s: f64,
    /// After a read of fewer than `coalesce_below` bytes, wait this long before reading again
    /// (the bytes wait in the kernel's buffer: fewer wake-ups) [s].
    pub coalesce_s: f64,
    /// See `coalesce_s`.
    pub coalesce_below: usize,
    /// First wait before reopening a lost port [s]; doubled each attempt up to `backoff_max_s`.
    pub backoff_s: f64,
    /// Longest wait between reopen attempts [s].
    pub backoff_max_s: f64,
}

impl Default for SessionOptions {
    fn default() -> Self {
        Self {
            duration_s: None,
            status_interval_s: 1.0,
            coalesce_s: 0.01,
            coalesce_below: 512,
            backoff_s: 0.1,
            backoff_max_s: 2.0,
        }
    }
}

/// Record over `link` (already open) until `stop` is set or the duration is over, reopening
/// the link through `connector` whenever it is lost. `on_status` is called every status
/// interval. The recorder is left to be finished by the caller.
pub fn run_session<W: Write + Seek, C: Connector, K: Clock>(
    rec: &mut Recorder<W>,
    connector: &mut C,
    link: C::Link,
    clock: &mut K,
    opts: &SessionOptions,
    stop: &AtomicBool,
    mut on_status: impl FnMut(&Status),
) -> Result<(), RecordError> {
    let mut link = Some(link);
    let mut buf = vec![0u8; 16 * 1024];
    let mut next_status = opts.status_interval_s;
    let mut lost: Option<(f64, u32, f64)> = None; // (when, attempts, next try)
    let mut backoff = opts.backoff_s;
    loop {
        let t = clock.now();
        // Asked to end: by a signal (true) or the duration (false). A hold stops first and
        // ends once its safe state is answered; it may also end by itself (a safety stop).
        let asked = if stop.load(Ordering::Relaxed) {
            Some(true)
        } else if opts.duration_s.is_some_and(|d| t >= d) {
            Some(false)
        } else {
            None
        };
        if rec.should_end(t, asked) {
            return Ok(());
        }
        if t >= next_status {
            next_status = t + opts.status_interval_s;
            let s = rec.status(t);
            on_status(&s);
        }
        match link.as_mut() {
            Some(l) => {
                let mut gone: Option<String> = None;
                match l.read(&mut buf) {
                    Ok(0) => gone = Some("end of file (the other end closed)".into()),
                    Ok(n) => {
                        let t = clock.now();
                        rec.receive(t, &buf[..n])?;
                        if n < opts.coalesce_below && opts.coalesce_s > 0.0 {
                            // Not past the next plan command: it goes out on time.
                            let until_plan =
                                rec.next_plan_s().map_or(f64::INFINITY, |d| d - clock.now());
                            let pause = opts.coalesce_s.min(until_plan);
                            if pause > 0.0 {
                                clock.sleep(pause);
                            }
                        }
                    }
                    Err(e)
                        if matches!(
                            e.kind(),
                            ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
                        ) => {}
                    Err(e) => gone = Some(e.to_string()),
                }
                let t = clock.now();
                rec.poll(t)?;
                if gone.is_none()
                    && let Err(e) = rec.transmit(t, l)
                    && !matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::WouldBlock)
                {
                    gone = Some(format!("writing: {e}"));
                }
                if let Some(reason) = gone {
                    link = None;
                    rec.port_lost(t, &reason);
                    backoff = opts.backoff_s;
                    lost = Some((t, 0, t + backoff));
                }
            }
            None => {
                rec.discard_outgoing();
                rec.poll(t)?;
                rec.discard_outgoing();
                let Some((when, attempts, next_try)) = lost else {
                    return Ok(());
                };
                if t >= next_try {
                    match connector.open() {
                        Ok(l) => {
                            let t = clock.now();
                            rec.port_reopened(t, when, attempts + 1);
                            link = Some(l);
                            lost = None;
                        }
                        Err(_) => {
                            backoff = (backoff * 2.0).min(opts.backoff_max_s);
                            lost = Some((when, attempts + 1, t + backoff));
                        }
                    }
                } else {
                    clock.sleep((next_try - t).min(0.05));
                }
            }
        }
    }
}
