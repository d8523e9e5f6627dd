//! The virtual vehicle driven in real time (or `speed` times faster) over a port.

use super::{SimVehicleError, VirtualVehicle};
use std::io::{ErrorKind, Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};

/// The vehicle's clock: the host's, `speed` times faster, paused while the host held this
/// process up. A loaded machine can stop every process for a few hundred milliseconds (a
/// CPU quota used up); at --speed 10 that is seconds of vehicle time in which nothing could
/// happen: the GCS failsafe would trip on the recorder's heartbeats that were held up too,
/// and the plan's commands would be applied seconds late. The vehicle's time stands still
/// for such a stall instead (a loop that has not run for [`STALL_S`] is held up).
pub struct PausingClock {
    start: std::time::Instant,
    speed: f64,
    paused_s: f64,
    last_tick_s: f64,
    /// The latest time handed out: the clock never runs back (a stall found at a tick is
    /// paused after times during it were read; the clock then stands until it catches up).
    latest: std::cell::Cell<f64>,
}

/// A loop iteration this long [s of host time] is a stall of the host (one normally takes at
/// most its 20 ms wait and a blocked write's 20 ms).
pub const STALL_S: f64 = 0.1;

impl PausingClock {
    /// Running from now.
    pub fn start(speed: f64) -> Self {
        Self {
            start: std::time::Instant::now(),
            speed,
            paused_s: 0.0,
            last_tick_s: 0.0,
            latest: std::cell::Cell::new(0.0),
        }
    }

    /// Once per loop: a stall since the last tick pauses the clock for all of it but a
    /// normal iteration.
    pub fn tick(&mut self) {
        let host = self.start.elapsed().as_secs_f64();
        let gap = host - self.last_tick_s;
        if gap > STALL_S {
            self.paused_s += gap - 0.02;
        }
        self.last_tick_s = host;
    }

    /// A wait of our own ends: it is no stall.
    pub fn resume(&mut self) {
        self.last_tick_s = self.start.elapsed().as_secs_f64();
    }

    /// Vehicle time [s], never less than a time it gave before.
    pub fn now(&self) -> f64 {
        let t = self.at_host(self.start.elapsed().as_secs_f64());
        self.latest.set(t);
        t
    }

    /// Vehicle time at host time `host_s` [s since the start]: the paused stretches taken
    /// out, and never before the latest time handed out.
    fn at_host(&self, host_s: f64) -> f64 {
        ((host_s - self.paused_s) * self.speed).max(self.latest.get())
    }
}

/// Drive `v` in real time (× `speed`) over `port` until `stop` is set; `reopen` gives a new
/// port when the old one fails (None: stop).
pub fn run<P: Read + Write>(
    v: &mut VirtualVehicle,
    mut port: P,
    speed: f64,
    stop: &AtomicBool,
    mut set_timeout: impl FnMut(&mut P, std::time::Duration),
    mut on_full: impl FnMut(&mut P),
    mut reopen: impl FnMut() -> Option<P>,
) -> Result<(), SimVehicleError> {
    let mut clock = PausingClock::start(speed);
    let mut buf = vec![0u8; 4096];
    // When the port was last seen empty [s of vehicle time]: what is found waiting in it came
    // after that. A loaded host can hold this process up for tens of milliseconds (at
    // --speed 10, tenths of a second of vehicle time); a command that waited meanwhile is
    // applied at the earliest time it can have come, before time runs on, not after.
    let mut empty_at = 0.0f64;
    while !stop.load(Ordering::Relaxed) {
        clock.tick();
        let mut failed = false;
        set_timeout(&mut port, std::time::Duration::ZERO);
        match port.read(&mut buf) {
            Ok(0) => failed = true,
            Ok(n) => {
                let at = empty_at.max(v.time());
                v.receive(at, &buf[..n])?;
            }
            Err(e) if nothing_waiting(&e) => empty_at = clock.now(),
            Err(_) => failed = true,
        }
        let t = clock.now();
        v.skip_lagging(t, 1.0);
        v.advance(t)?;
        let out = v.take_output();
        if !out.is_empty() {
            match port.write_all(&out) {
                Ok(()) => {}
                Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::WouldBlock) => {
                    // Nobody reads: what did not fit is lost, as a UART or a full TCP buffer
                    // loses it; what waits in the port stays there for a reader that opens
                    // late (a stale backlog, as an autopilot's link holds one).
                    on_full(&mut port);
                }
                Err(_) => failed = true,
            }
        }
        let wait = ((v.next_due() - clock.now()) / speed).clamp(0.001, 0.02);
        set_timeout(&mut port, std::time::Duration::from_secs_f64(wait));
        match port.read(&mut buf) {
            Ok(0) => failed = true,
            Ok(n) => {
                // Woken by their arrival; a stall while waiting is found before the clock is
                // read (else the stall would run the clock on, then be paused after the fact).
                clock.tick();
                let t = clock.now();
                v.receive(t, &buf[..n])?;
            }
            Err(e) if nothing_waiting(&e) => empty_at = clock.now(),
            Err(_) => failed = true,
        }
        if failed {
            loop {
                if stop.load(Ordering::Relaxed) {
                    return Ok(());
                }
                std::thread::sleep(std::time::Duration::from_millis(200));
                // Waiting for the port is no stall: time runs on.
                clock.resume();
                v.advance(clock.now())?;
                v.take_output();
                if let Some(p) = reopen() {
                    port = p;
                    break;
                }
            }
        }
    }
    Ok(())
}

/// A read that found the port empty (its timeout ran out, or a signal cut it short).
fn nothing_waiting(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
    )
}
