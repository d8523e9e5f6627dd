//! The virtual vehicle driven in real time (or `speed` times faster) over a port.

use super::{SimVehicleError, VirtualVehicle};
use std::io::{ErrorKind, Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};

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
    let start = std::time::Instant::now();
    let mut buf = vec![0u8; 4096];
    let vt = |s: &std::time::Instant| s.elapsed().as_secs_f64() * speed;
    while !stop.load(Ordering::Relaxed) {
        let t = vt(&start);
        v.skip_lagging(t, 1.0);
        v.advance(t)?;
        let out = v.take_output();
        let mut failed = false;
        if !out.is_empty() {
            match port.write_all(&out) {
                Ok(()) => {}
                Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::WouldBlock) => {
                    // Nobody reads: drop what waits in the pty so a later reader gets fresh data.
                    on_full(&mut port);
                }
                Err(_) => failed = true,
            }
        }
        let wait = ((v.next_due() - vt(&start)) / speed).clamp(0.001, 0.02);
        set_timeout(&mut port, std::time::Duration::from_secs_f64(wait));
        match port.read(&mut buf) {
            Ok(0) => failed = true,
            Ok(n) => {
                let t = vt(&start);
                v.receive(t, &buf[..n])?;
            }
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
                ) => {}
            Err(_) => failed = true,
        }
        if failed {
            loop {
                if stop.load(Ordering::Relaxed) {
                    return Ok(());
                }
                std::thread::sleep(std::time::Duration::from_millis(200));
                v.advance(vt(&start))?;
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
