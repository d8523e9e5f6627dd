//! Serial ports: opening (exclusively: `TIOCEXCL` and an exclusive `flock`, through the
//! `serialport` crate without its libudev feature), clear errors for the usual troubles
//! (missing, busy, no permission, not a serial port), reopening after a loss, and
//! pseudo-terminal pairs for the virtual vehicle and the tests (`TTYPort::pair`, which needs no
//! `unsafe` here).

use crate::record::Connector;
use serialport::{SerialPort, TTYPort};
use std::os::fd::AsRawFd;
use std::path::Path;
use std::time::Duration;

/// Read timeout of an open port: the recorder's loop never blocks longer than this.
pub const READ_TIMEOUT: Duration = Duration::from_millis(50);

/// Why a port cannot be opened.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PortError {
    /// No such file.
    #[error(
        "--port {path}: no such device (is the vehicle's USB cable plugged in? `ls /dev/serial/by-id/` lists the serial adapters)"
    )]
    NotFound {
        /// The path.
        path: String,
    },
    /// Another process holds it.
    #[error(
        "--port {path}: busy, held by another process{holders} (close it — QGroundControl, MAVProxy, a second vbs-bridge, ModemManager — and try again)"
    )]
    Busy {
        /// The path.
        path: String,
        /// Who holds it, as ` (PID 123 name, …)`, or empty when unknown.
        holders: String,
    },
    /// Not allowed to open it.
    #[error(
        "--port {path}: permission denied (add yourself to the port's group, e.g. `sudo usermod -aG dialout $USER`, then log in again)"
    )]
    Permission {
        /// The path.
        path: String,
    },
    /// Not a terminal device.
    #[error("--port {path}: not a serial port ({message})")]
    NotSerial {
        /// The path.
        path: String,
        /// What the system said.
        message: String,
    },
    /// Anything else.
    #[error("--port {path}: cannot open it: {message}")]
    Other {
        /// The path.
        path: String,
        /// What the system said.
        message: String,
    },
}

/// The processes (other than this one) that have `path` open, as ` (PID 123 name, …)`.
pub fn holders(path: &str) -> String {
    let Ok(target) = std::fs::canonicalize(path) else {
        return String::new();
    };
    let me = std::process::id().to_string();
    let mut found = Vec::new();
    if let Ok(procs) = std::fs::read_dir("/proc") {
        for p in procs.flatten() {
            let pid = p.file_name().to_string_lossy().to_string();
            if pid == me || !pid.bytes().all(|b| b.is_ascii_digit()) {
                continue;
            }
            let Ok(fds) = std::fs::read_dir(p.path().join("fd")) else {
                continue;
            };
            if fds
                .flatten()
                .any(|fd| std::fs::read_link(fd.path()).is_ok_and(|l| l == target))
            {
                let comm = std::fs::read_to_string(p.path().join("comm")).unwrap_or_default();
                found.push(format!("PID {pid} {}", comm.trim()));
            }
        }
    }
    if found.is_empty() {
        String::new()
    } else {
        format!(" ({})", found.join(", "))
    }
}

/// Discard what the port's input buffer holds (the recorder does it when it first opens the
/// port: a vehicle that sent while nobody read left its oldest telemetry there, not current;
/// after a reopen the bytes of the gap are kept).
pub fn discard_input(port: &TTYPort) {
    let _ = port.clear(serialport::ClearBuffer::Input);
}

/// Open a serial port for MAVLink: raw, 8N1, no flow control, exclusive, reads time out after
/// [`READ_TIMEOUT`].
pub fn open_serial(path: &str, baud: u32) -> Result<TTYPort, PortError> {
    let p = path.to_string();
    if !Path::new(path).exists() {
        return Err(PortError::NotFound { path: p });
    }
    let r = serialport::new(path, baud)
        .timeout(READ_TIMEOUT)
        .flow_control(serialport::FlowControl::None)
        .open_native();
    r.map_err(|e| {
        use serialport::ErrorKind as K;
        match e.kind() {
            K::Io(std::io::ErrorKind::NotFound) => PortError::NotFound { path: p.clone() },
            K::Io(std::io::ErrorKind::PermissionDenied) => {
                PortError::Permission { path: p.clone() }
            }
            K::NoDevice => PortError::Busy {
                holders: holders(&p),
                path: p.clone(),
            },
            _ if e.description.contains("Inappropriate ioctl")
                || e.description.contains("Not a typewriter") =>
            {
                PortError::NotSerial {
                    path: p.clone(),
                    message: e.description.clone(),
                }
            }
            _ => PortError::Other {
                path: p.clone(),
                message: e.description.clone(),
            },
        }
    })
}

/// Opens a serial port by path, again and again.
#[derive(Debug, Clone)]
pub struct SerialConnector {
    /// The path.
    pub path: String,
    /// Baud rate.
    pub baud: u32,
}

impl Connector for SerialConnector {
    type Link = TTYPort;
    fn open(&mut self) -> Result<TTYPort, String> {
        open_serial(&self.path, self.baud).map_err(|e| e.to_string())
    }
}

/// A pseudo-terminal pair, both ends raw: `(master, slave)`; the slave's path is
/// [`slave_path`]. Whoever holds the slave keeps the pty alive: the virtual vehicle keeps it,
/// so that a recorder closing and reopening the slave does not hang the master up.
pub fn pty_pair() -> Result<(TTYPort, TTYPort), String> {
    let (mut master, mut slave) =
        TTYPort::pair().map_err(|e| format!("cannot create a pseudo-terminal: {e}"))?;
    // `pair` opens both ends without close-on-exec: a child process would inherit them and
    // keep the pty alive after we close it.
    for fd in [master.as_raw_fd(), slave.as_raw_fd()] {
        nix::fcntl::fcntl(
            fd,
            nix::fcntl::FcntlArg::F_SETFD(nix::fcntl::FdFlag::FD_CLOEXEC),
        )
        .map_err(|e| format!("cannot set close-on-exec on the pseudo-terminal: {e}"))?;
    }
    master
        .set_timeout(READ_TIMEOUT)
        .map_err(|e| e.to_string())?;
    slave.set_timeout(READ_TIMEOUT).map_err(|e| e.to_string())?;
    Ok((master, slave))
}

/// The path of a pty's slave end.
pub fn slave_path(slave: &TTYPort) -> Option<String> {
    slave.name()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::{Read, Write};

    #[test]
    fn a_pty_pair_carries_bytes_and_opening_errors_are_clear() {
        let (mut m, s) = pty_pair().unwrap();
        let path = slave_path(&s).unwrap();
        let mut a = open_serial(&path, 57600).unwrap();
        m.write_all(&[0xFD, 1, 2, 0x0A, 0x0D, 0x11, 0x13]).unwrap();
        let mut buf = [0u8; 16];
        let mut got = Vec::new();
        while got.len() < 7 {
            let n = a.read(&mut buf).unwrap();
            got.extend_from_slice(&buf[..n]);
        }
        assert_eq!(
            got,
            [0xFD, 1, 2, 0x0A, 0x0D, 0x11, 0x13],
            "raw: no CR/LF or XON/XOFF processing"
        );
        let busy = open_serial(&path, 57600).unwrap_err();
        assert!(matches!(busy, PortError::Busy { .. }), "{busy}");
        assert!(busy.to_string().contains("busy"));
        let e = open_serial("/dev/does-not-exist-vbs", 57600).unwrap_err();
        assert!(matches!(e, PortError::NotFound { .. }));
        let e = open_serial("/dev/null", 57600).unwrap_err();
        assert!(
            matches!(e, PortError::NotSerial { .. } | PortError::Other { .. }),
            "{e}"
        );
        drop(a);
        assert!(open_serial(&path, 57600).is_ok(), "free again once closed");
    }
}
