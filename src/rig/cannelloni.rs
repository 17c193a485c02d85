//! The cannelloni UDP format, version 2 (SocketCAN over Ethernet): a 5-byte header
//! (version = 2, op code DATA = 0, sequence number, frame count as big-endian u16), then
//! each frame as can_id (u32, big-endian, flags as in `<linux/can.h>`), length (u8) and
//! that many data bytes. Only classic CAN frames (length ≤ 8, no CAN FD flag) are
//! accepted. Pure functions: the socket is in `udp.rs`.

use super::{CAN_RTR_FLAG, CanFrame, Reject};

pub const VERSION: u8 = 2;
pub const OP_DATA: u8 = 0;
pub const HEADER: usize = 5;
/// Bytes of one classic frame with 8 data bytes.
pub const MAX_FRAME: usize = 4 + 1 + 8;
/// The largest datagram the adapter sends or accepts: a header and 64 frames.
pub const MAX_DATAGRAM: usize = HEADER + 64 * MAX_FRAME;

/// Writes one datagram carrying `frames` into `out`; returns its length.
pub fn encode(seq: u8, frames: &[CanFrame], out: &mut [u8]) -> usize {
    out[0] = VERSION;
    out[1] = OP_DATA;
    out[2] = seq;
    out[3..5].copy_from_slice(&(frames.len() as u16).to_be_bytes());
    let mut n = HEADER;
    for f in frames {
        out[n..n + 4].copy_from_slice(&f.id.to_be_bytes());
        out[n + 4] = f.len;
        n += 5;
        // a remote frame carries no data bytes
        if f.id & CAN_RTR_FLAG == 0 {
            let len = usize::from(f.len.min(8));
            out[n..n + len].copy_from_slice(&f.data[..len]);
            n += len;
        }
    }
    n
}

/// Splits a datagram into frames; the whole datagram is refused when any part is wrong,
/// so no frame of a damaged datagram is used. `frames` receives at most its length.
pub fn decode(bytes: &[u8], frames: &mut [CanFrame]) -> Result<usize, Reject> {
    if bytes.len() < HEADER {
        return Err(Reject::Truncated);
    }
    if bytes[0] != VERSION {
        return Err(Reject::WrongVersion);
    }
    if bytes[1] != OP_DATA {
        return Err(Reject::WrongOpCode);
    }
    let count = usize::from(u16::from_be_bytes([bytes[3], bytes[4]]));
    if count > frames.len() {
        return Err(Reject::Oversized);
    }
    let mut n = HEADER;
    for slot in frames.iter_mut().take(count) {
        if bytes.len() < n + 5 {
            // the header promised more frames than the datagram holds
            return Err(if n == bytes.len() {
                Reject::CountMismatch
            } else {
                Reject::Truncated
            });
        }
        let id = u32::from_be_bytes([bytes[n], bytes[n + 1], bytes[n + 2], bytes[n + 3]]);
        let len = bytes[n + 4];
        n += 5;
        if len > 8 {
            // CAN FD (flag 0x80) or a classic frame longer than 8 bytes
            return Err(Reject::Oversized);
        }
        let data_len = if id & CAN_RTR_FLAG != 0 {
            0
        } else {
            usize::from(len)
        };
        if bytes.len() < n + data_len {
            return Err(Reject::Truncated);
        }
        *slot = CanFrame::new(id, &bytes[n..n + data_len]);
        slot.len = len;
        n += data_len;
    }
    if n != bytes.len() {
        // more bytes than the declared frames: either more frames than counted, or junk
        return Err(if bytes.len() - n >= 5 {
            Reject::CountMismatch
        } else {
            Reject::Oversized
        });
    }
    Ok(count)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_by_hand() {
        let f = CanFrame::new(0x100, &[1, 2, 3, 4, 5, 6, 7, 8]);
        let g = CanFrame::new(0x201, &[9]);
        let mut buf = [0u8; MAX_DATAGRAM];
        let n = encode(7, &[f, g], &mut buf);
        assert_eq!(
            &buf[..n],
            &[
                2, 0, 7, 0, 2, // header
                0, 0, 1, 0, 8, 1, 2, 3, 4, 5, 6, 7, 8, // 0x100, 8 bytes
                0, 0, 2, 1, 1, 9, // 0x201, 1 byte
            ]
        );
        let mut out = [CanFrame::default(); 4];
        assert_eq!(decode(&buf[..n], &mut out), Ok(2));
        assert_eq!(out[0], f);
        assert_eq!(out[1], g);
    }

    #[test]
    fn damaged_datagrams_are_refused_whole() {
        let f = CanFrame::new(0x200, &[0; 8]);
        let mut buf = [0u8; MAX_DATAGRAM];
        let n = encode(0, &[f, f], &mut buf);
        let mut out = [CanFrame::default(); 4];
        assert_eq!(decode(&buf[..3], &mut out), Err(Reject::Truncated));
        assert_eq!(decode(&buf[..n - 1], &mut out), Err(Reject::Truncated));
        let mut b = buf;
        b[0] = 1;
        assert_eq!(decode(&b[..n], &mut out), Err(Reject::WrongVersion));
        let mut b = buf;
        b[1] = 1;
        assert_eq!(decode(&b[..n], &mut out), Err(Reject::WrongOpCode));
        let mut b = buf;
        b[4] = 3; // says 3 frames, carries 2
        assert_eq!(decode(&b[..n], &mut out), Err(Reject::CountMismatch));
        let mut b = buf;
        b[4] = 1; // says 1 frame, carries 2
        assert_eq!(decode(&b[..n], &mut out), Err(Reject::CountMismatch));
        let mut b = buf;
        b[n] = 0xAA; // one stray byte after the frames
        assert_eq!(decode(&b[..n + 1], &mut out), Err(Reject::Oversized));
        let mut b = buf;
        b[9] = 0x80 | 8; // CAN FD flag
        assert_eq!(decode(&b[..n], &mut out), Err(Reject::Oversized));
        let mut b = buf;
        b[3] = 0xFF; // 65280 frames: more than the adapter accepts
        assert_eq!(decode(&b[..n], &mut out), Err(Reject::Oversized));
    }
}
