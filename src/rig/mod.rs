//! The outside world of the `HardwareAdapter`: the rig's CAN frames as the DBC file
//! describes them ([`codec`]), the transports that carry them ([`udp`]: cannelloni over
//! UDP, [`socketcan`]: a raw CAN socket), and the exchange of one adapter period with its
//! watchdog and wall-clock pacing ([`session`]).
//!
//! The adapter model (`models::hardware_adapter`) sees a transport only through the
//! [`Link`] trait, so the simulated backend, the real transports and the tests' in-memory
//! links share the same frame codec and validation.
#![forbid(unsafe_code)]

use std::io;
use std::time::Instant;

pub mod cannelloni;
pub mod codec;
pub mod session;
pub mod socketcan;
pub mod udp;

/// `io` once more while a signal interrupts it (EINTR: a profiler, a debugger, a stop and
/// continue of the process), which is no failure of the transport.
pub fn retry_interrupted<T>(mut io: impl FnMut() -> io::Result<T>) -> io::Result<T> {
    loop {
        match io() {
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            r => return r,
        }
    }
}

/// One classic CAN frame. `id` is as in `<linux/can.h>`: the 11- or 29-bit identifier, with
/// bit 31 set for an extended id (and bit 30 for a remote-transmission request).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct CanFrame {
    pub id: u32,
    pub len: u8,
    pub data: [u8; 8],
}

pub const CAN_EFF_FLAG: u32 = 0x8000_0000;
pub const CAN_RTR_FLAG: u32 = 0x4000_0000;
pub const CAN_ERR_FLAG: u32 = 0x2000_0000;

impl CanFrame {
    pub fn new(id: u32, data: &[u8]) -> CanFrame {
        let mut d = [0u8; 8];
        let n = data.len().min(8);
        d[..n].copy_from_slice(&data[..n]);
        CanFrame {
            id,
            len: n as u8,
            data: d,
        }
    }

    pub fn payload(&self) -> &[u8] {
        &self.data[..usize::from(self.len.min(8))]
    }
}

/// Why a received datagram or frame was not used. Each kind is counted and logged once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Reject {
    /// A datagram from an address other than the configured rig.
    WrongSource,
    /// A datagram that ends inside its header or inside a frame.
    Truncated,
    /// Bytes after the frames a datagram declares, or a frame longer than 8 bytes.
    Oversized,
    /// A cannelloni version other than 2.
    WrongVersion,
    /// A cannelloni operation other than DATA.
    WrongOpCode,
    /// A datagram whose frame count does not match the frames it carries.
    CountMismatch,
    /// A frame whose id is not one the rig sends (remote and error frames included).
    UnknownId,
    /// A frame whose length differs from the DBC message size.
    WrongLength,
    /// A frame whose checksum does not match its bytes.
    WrongChecksum,
    /// A frame answering another command than the current one.
    StaleCounter,
}

impl Reject {
    pub const ALL: [Reject; 10] = [
        Reject::WrongSource,
        Reject::Truncated,
        Reject::Oversized,
        Reject::WrongVersion,
        Reject::WrongOpCode,
        Reject::CountMismatch,
        Reject::UnknownId,
        Reject::WrongLength,
        Reject::WrongChecksum,
        Reject::StaleCounter,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Reject::WrongSource => "datagram from another source",
            Reject::Truncated => "truncated datagram",
            Reject::Oversized => "oversized datagram or frame",
            Reject::WrongVersion => "wrong cannelloni version",
            Reject::WrongOpCode => "wrong cannelloni operation",
            Reject::CountMismatch => "frame count does not match the datagram",
            Reject::UnknownId => "unknown CAN id",
            Reject::WrongLength => "wrong frame length",
            Reject::WrongChecksum => "wrong checksum",
            Reject::StaleCounter => "stale counter",
        }
    }
}

/// What a transport delivers: a frame, or a datagram/frame it refused before decoding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Received {
    Frame(CanFrame),
    Rejected(Reject),
}

/// A bidirectional CAN transport to the rig.
pub trait Link: Send {
    /// Sends one frame (the adapter's command, one per period).
    fn send(&mut self, frame: &CanFrame) -> io::Result<()>;

    /// Waits until `deadline` for the next datagram or frame and hands each frame (or the
    /// reason it was refused) to `sink`. Returns `Ok(false)` when the deadline passed with
    /// nothing received. Must not allocate.
    fn receive(&mut self, deadline: Instant, sink: &mut dyn FnMut(Received)) -> io::Result<bool>;

    /// A short description for messages ("udp 127.0.0.1:20001 -> 127.0.0.1:20000").
    fn describe(&self) -> &str;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_interrupted_call_is_made_again_and_other_errors_pass_through() {
        let mut calls = 0;
        let r = retry_interrupted(|| {
            calls += 1;
            if calls < 3 {
                Err(io::Error::from(io::ErrorKind::Interrupted))
            } else {
                Ok(calls)
            }
        });
        assert_eq!(r.unwrap(), 3);
        let mut calls = 0;
        let r: io::Result<()> = retry_interrupted(|| {
            calls += 1;
            Err(io::Error::from(io::ErrorKind::TimedOut))
        });
        assert_eq!(r.unwrap_err().kind(), io::ErrorKind::TimedOut);
        assert_eq!(calls, 1);
    }
}
