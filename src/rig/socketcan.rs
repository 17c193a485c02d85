//! The rig's frames on a SocketCAN interface (`canInterface`, e.g. `can0`, or `vcan0` for
//! tests where the kernel has the vcan module), through the `socketcan` crate's raw CAN
//! socket. The conversion to and from the crate's frame type is plain code, tested
//! without an interface.

use std::io;
use std::time::{Duration, Instant};

use socketcan::{CanSocket, EmbeddedFrame, ExtendedId, Frame, Socket, StandardId};

use super::{CAN_EFF_FLAG, CAN_ERR_FLAG, CAN_RTR_FLAG, CanFrame, Link, Received};

/// Our frame as the crate's frame (None for an id that fits neither format).
pub fn to_socketcan(f: &CanFrame) -> Option<socketcan::CanFrame> {
    let data = f.payload();
    if f.id & CAN_EFF_FLAG != 0 {
        let id = ExtendedId::new(f.id & 0x1FFF_FFFF)?;
        if f.id & CAN_RTR_FLAG != 0 {
            return socketcan::CanFrame::new_remote(id, usize::from(f.len));
        }
        socketcan::CanFrame::new(id, data)
    } else {
        let id = StandardId::new(u16::try_from(f.id & 0x1FFF_FFFF).ok()?)?;
        if f.id & CAN_RTR_FLAG != 0 {
            return socketcan::CanFrame::new_remote(id, usize::from(f.len));
        }
        socketcan::CanFrame::new(id, data)
    }
}

/// The crate's frame as ours, flags as in `<linux/can.h>`.
pub fn from_socketcan(f: &socketcan::CanFrame) -> CanFrame {
    let mut id = f.raw_id();
    if f.is_extended() {
        id |= CAN_EFF_FLAG;
    }
    if f.is_remote_frame() {
        id |= CAN_RTR_FLAG;
    }
    if f.is_error_frame() {
        id |= CAN_ERR_FLAG;
    }
    let mut out = CanFrame::new(id, f.data());
    out.len = f.dlc() as u8;
    out
}

pub struct SocketCanLink {
    socket: CanSocket,
    label: String,
}

impl SocketCanLink {
    pub fn open(interface: &str) -> Result<SocketCanLink, String> {
        if interface.is_empty() || interface.len() > 15 {
            return Err(format!(
                "canInterface = '{interface}': an interface name has 1 to 15 characters"
            ));
        }
        let socket = CanSocket::open(interface).map_err(|e| {
            format!("canInterface = '{interface}': cannot open a raw CAN socket: {e}")
        })?;
        Ok(SocketCanLink {
            socket,
            label: format!("socketcan {interface}"),
        })
    }
}

impl Link for SocketCanLink {
    fn send(&mut self, frame: &CanFrame) -> io::Result<()> {
        let f = to_socketcan(frame).ok_or_else(|| {
            io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("CAN id {:#x} fits no frame format", frame.id),
            )
        })?;
        super::retry_interrupted(|| self.socket.write_frame(&f))
    }

    fn receive(&mut self, deadline: Instant, sink: &mut dyn FnMut(Received)) -> io::Result<bool> {
        loop {
            let now = Instant::now();
            if now >= deadline {
                return Ok(false);
            }
            let wait = (deadline - now).max(Duration::from_micros(1));
            match self.socket.read_frame_timeout(wait) {
                Ok(f) => {
                    sink(Received::Frame(from_socketcan(&f)));
                    return Ok(true);
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        io::ErrorKind::WouldBlock
                            | io::ErrorKind::TimedOut
                            | io::ErrorKind::Interrupted
                    ) =>
                {
                    continue;
                }
                Err(e) => return Err(e),
            }
        }
    }

    fn describe(&self) -> &str {
        &self.label
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_convert_both_ways() {
        for f in [
            CanFrame::new(0x100, &[0x2e, 0xfb, 0xf4, 0x01, 0x01, 0x00, 0x08, 0xb4]),
            CanFrame::new(0x7FF, &[1]),
            CanFrame::new(0x1234_5678 | CAN_EFF_FLAG, &[1, 2, 3]),
            CanFrame::new(0x005 | CAN_EFF_FLAG, &[]),
        ] {
            let s = to_socketcan(&f).unwrap();
            assert_eq!(s.data(), f.payload());
            assert_eq!(s.is_extended(), f.id & CAN_EFF_FLAG != 0);
            assert_eq!(from_socketcan(&s), f);
        }
        // a remote frame keeps its flag and length, and carries no data
        let mut r = CanFrame::new(0x201 | CAN_RTR_FLAG, &[]);
        r.len = 8;
        let s = to_socketcan(&r).unwrap();
        assert!(s.is_remote_frame());
        let back = from_socketcan(&s);
        assert_eq!(back.id, 0x201 | CAN_RTR_FLAG);
        assert_eq!(back.len, 8);
        // an 11-bit id too large for the standard format
        assert!(to_socketcan(&CanFrame::new(0x800, &[])).is_none());
    }
}
