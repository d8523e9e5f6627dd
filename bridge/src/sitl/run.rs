//! The SITL physics over its sockets: the firmware's frames on UDP, the pump component's
//! MAVLink on TCP to a SITL serial port. Everything it decides is in [`SitlPhysics`] and
//! [`PumpComponent`]; this is the I/O around them.

use super::component::PumpComponent;
use super::physics::{PhysicsFault, SitlPhysics};
use std::io::{ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpStream, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Why the physics stopped.
#[derive(Debug, thiserror::Error)]
pub enum SitlError {
    /// The UDP socket.
    #[error("--listen {addr}: {source}")]
    Listen {
        /// The address.
        addr: SocketAddr,
        /// The error.
        source: std::io::Error,
    },
    /// The model failed.
    #[error("{0}")]
    Model(String),
}

/// What the loop reports as it goes (for the status on stderr and for the outputs' record).
pub trait Observer {
    /// A frame stepped the physics (or was answered again).
    fn frame(&mut self, _physics: &SitlPhysics, _frame_count: u32) {}
    /// Something worth a line on stderr.
    fn notice(&mut self, _text: &str) {}
}

/// The pump component's link: connected to `addr` when it can be, again after a loss.
pub struct ComponentLink {
    /// The SITL serial port (TCP) to connect to.
    pub addr: SocketAddr,
    /// The component.
    pub component: PumpComponent,
    stream: Option<TcpStream>,
    next_try: Instant,
    out: Vec<u8>,
}

impl ComponentLink {
    /// A link to `addr` for `component`, not connected yet.
    pub fn new(addr: SocketAddr, component: PumpComponent) -> Self {
        Self {
            addr,
            component,
            stream: None,
            next_try: Instant::now(),
            out: Vec::new(),
        }
    }

    /// Connected now.
    pub fn connected(&self) -> bool {
        self.stream.is_some()
    }

    fn drop_link(&mut self, obs: &mut dyn Observer, why: &str) {
        self.stream = None;
        self.component.reset();
        self.next_try = Instant::now() + Duration::from_secs(1);
        obs.notice(&format!("pump component: {} {why}", self.addr));
    }

    /// Read what came, send what is due, at physics time `t`.
    fn service(&mut self, physics: &SitlPhysics, obs: &mut dyn Observer) {
        if self.stream.is_none() {
            if Instant::now() < self.next_try {
                return;
            }
            self.next_try = Instant::now() + Duration::from_secs(1);
            match TcpStream::connect_timeout(&self.addr, Duration::from_millis(200)) {
                Ok(s) => {
                    let _ = s.set_nonblocking(true);
                    let _ = s.set_nodelay(true);
                    self.stream = Some(s);
                    self.component.reset();
                    obs.notice(&format!("pump component: connected to {}", self.addr));
                }
                Err(_) => return,
            }
        }
        let t = physics.time();
        let mut buf = [0u8; 4096];
        loop {
            let Some(s) = self.stream.as_mut() else {
                return;
            };
            match s.read(&mut buf) {
                Ok(0) => return self.drop_link(obs, "closed the link"),
                Ok(n) => self.component.receive(t, &buf[..n]),
                Err(e) if e.kind() == ErrorKind::WouldBlock => break,
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => return self.drop_link(obs, &format!("failed: {e}")),
            }
        }
        self.out.clear();
        self.component
            .poll(t, physics.pump_currents(), &mut self.out);
        if self.out.is_empty() {
            return;
        }
        let Some(s) = self.stream.as_mut() else {
            return;
        };
        // A few hundred bytes a second on loopback: a short write is a link gone bad.
        let _ = s.set_nonblocking(false);
        let _ = s.set_write_timeout(Some(Duration::from_millis(200)));
        let r = s.write_all(&self.out);
        let _ = s.set_nonblocking(true);
        if let Err(e) = r {
            self.drop_link(obs, &format!("failed: {e}"));
        }
    }
}

/// The physics' socket, bound to `listen` (with a read timeout, so that the loop sees `stop`
/// and services the component while the firmware is silent).
pub fn bind(listen: SocketAddr) -> Result<UdpSocket, SitlError> {
    let err = |source| SitlError::Listen {
        addr: listen,
        source,
    };
    let socket = UdpSocket::bind(listen).map_err(err)?;
    socket
        .set_read_timeout(Some(Duration::from_millis(50)))
        .map_err(err)?;
    Ok(socket)
}

/// Answer the firmware on `socket` (from [`bind`]) until `stop` (or the model fails): each
/// reply goes back to the address its frame came from.
pub fn run(
    physics: &mut SitlPhysics,
    socket: &UdpSocket,
    mut component: Option<&mut ComponentLink>,
    stop: &AtomicBool,
    obs: &mut dyn Observer,
) -> Result<(), SitlError> {
    let listen = socket
        .local_addr()
        .unwrap_or_else(|_| SocketAddr::from(([0, 0, 0, 0], 0)));
    // A frame is 40 or 72 bytes; anything up to a datagram's size is read whole, so an
    // oversized one is seen as such (and refused) rather than cut to a frame's length.
    let mut buf = vec![0u8; 65_536];
    let mut restarts = physics.stats.restarts;
    while !stop.load(Ordering::Relaxed) {
        match socket.recv_from(&mut buf) {
            Ok((n, from)) => {
                let count = (n >= 8).then(|| u32::from_le_bytes([buf[4], buf[5], buf[6], buf[7]]));
                match physics.on_datagram(&buf[..n]) {
                    Ok(reply) => {
                        // The firmware waits for this; a failed send is retried by its own
                        // resend of the frame.
                        let _ = socket.send_to(&reply.encode(), from);
                        obs.frame(physics, count.unwrap_or(0));
                    }
                    Err(PhysicsFault::Bad(e)) => {
                        if physics.stats.bad <= 3 || physics.stats.bad.is_power_of_two() {
                            obs.notice(&format!(
                                "ignored a datagram from {from} ({} so far): {e}",
                                physics.stats.bad
                            ));
                        }
                    }
                    Err(PhysicsFault::Model(e)) => return Err(SitlError::Model(e.to_string())),
                }
            }
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            // ICMP port unreachable from a firmware gone away: wait for it to come back.
            Err(e) if e.kind() == ErrorKind::ConnectionRefused => {}
            Err(source) => {
                return Err(SitlError::Listen {
                    addr: listen,
                    source,
                });
            }
        }
        if physics.stats.restarts != restarts {
            restarts = physics.stats.restarts;
            obs.notice("SITL restarted (frame_count went back): the vehicle starts again");
            if let Some(c) = component.as_deref_mut() {
                c.component.reset();
            }
        }
        if let Some(c) = component.as_deref_mut() {
            c.service(physics, obs);
        }
    }
    Ok(())
}
