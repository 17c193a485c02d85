//! CAN over UDP in the cannelloni format (`cannelloni.rs`): the adapter binds `udpLocal`,
//! sends each command as one datagram to `udpRemote`, and accepts datagrams from
//! `udpRemote` only (others are dropped and counted).

use std::io;
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use super::cannelloni::{self, MAX_DATAGRAM};
use super::{CanFrame, Link, Received, Reject};

pub struct UdpLink {
    socket: UdpSocket,
    remote: SocketAddr,
    seq: u8,
    rx: Box<[u8; MAX_DATAGRAM + 1]>,
    frames: [CanFrame; 64],
    label: String,
    nonblocking: bool,
}

/// Linux rounds a socket's receive timeout up to whole scheduler ticks (4 ms at 250 Hz:
/// a 20 ms watchdog fired after 24 ms, measured), so the last part of a wait polls.
const TICK_SLACK: Duration = Duration::from_millis(5);
const POLL: Duration = Duration::from_micros(20);

/// Parses "host:port" as a numeric socket address (no name lookup at run time).
pub fn parse_address(parameter: &str, value: &str) -> Result<SocketAddr, String> {
    value.trim().parse::<SocketAddr>().map_err(|e| {
        format!("{parameter} = '{value}' is not an address 'a.b.c.d:port' or '[v6]:port': {e}")
    })
}

impl UdpLink {
    pub fn open(local: SocketAddr, remote: SocketAddr) -> Result<UdpLink, String> {
        let socket = UdpSocket::bind(local)
            .map_err(|e| format!("udpLocal = {local}: cannot bind the adapter's socket: {e}"))?;
        Ok(UdpLink {
            socket,
            remote,
            seq: 0,
            rx: Box::new([0u8; MAX_DATAGRAM + 1]),
            frames: [CanFrame::default(); 64],
            label: format!("udp {local} -> {remote}"),
            nonblocking: false,
        })
    }

    pub fn local_addr(&self) -> io::Result<SocketAddr> {
        self.socket.local_addr()
    }
}

impl Link for UdpLink {
    fn send(&mut self, frame: &CanFrame) -> io::Result<()> {
        let mut buf = [0u8; cannelloni::HEADER + cannelloni::MAX_FRAME];
        let n = cannelloni::encode(self.seq, std::slice::from_ref(frame), &mut buf);
        self.seq = self.seq.wrapping_add(1);
        super::retry_interrupted(|| self.socket.send_to(&buf[..n], self.remote)).map(|_| ())
    }

    fn receive(&mut self, deadline: Instant, sink: &mut dyn FnMut(Received)) -> io::Result<bool> {
        loop {
            let now = Instant::now();
            if now >= deadline {
                return Ok(false);
            }
            let remaining = deadline - now;
            let blocking = remaining > TICK_SLACK;
            // the mode to switch to: blocking, unless it is the last moments of the wait
            if blocking == self.nonblocking {
                self.socket.set_nonblocking(!blocking)?;
                self.nonblocking = !blocking;
            }
            if blocking {
                // wakes at once when a datagram arrives; never sleeps past the deadline
                self.socket
                    .set_read_timeout(Some(remaining - TICK_SLACK + Duration::from_micros(1)))?;
            }
            match self.socket.recv_from(&mut self.rx[..]) {
                Ok((n, from)) => {
                    if from != self.remote {
                        sink(Received::Rejected(Reject::WrongSource));
                        return Ok(true);
                    }
                    if n > MAX_DATAGRAM {
                        sink(Received::Rejected(Reject::Oversized));
                        return Ok(true);
                    }
                    match cannelloni::decode(&self.rx[..n], &mut self.frames) {
                        Ok(count) => {
                            for f in &self.frames[..count] {
                                sink(Received::Frame(*f));
                            }
                        }
                        Err(r) => sink(Received::Rejected(r)),
                    }
                    return Ok(true);
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut
                    ) =>
                {
                    if !blocking {
                        std::thread::sleep(
                            POLL.min(deadline.saturating_duration_since(Instant::now())),
                        );
                    }
                    continue;
                }
                // an ICMP "port unreachable" from an earlier send: the rig is not there yet
                Err(e) if e.kind() == io::ErrorKind::ConnectionRefused => continue,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(e),
            }
        }
    }

    fn describe(&self) -> &str {
        &self.label
    }
}
