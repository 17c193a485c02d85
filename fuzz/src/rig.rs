//! The rig's datagrams and frames, as the HardwareAdapter's session receives them over a
//! network (src/rig/): cannelloni datagrams of CAN frames, the DBC's messages with their
//! counters and CRC-8 checksums. The fuzzer's input is a run of periods, each a list of
//! datagrams built from frames (the rig's two answers, the adapter's command, any other
//! id), each frame optionally carrying the period's counter and sealed with its checksum,
//! then possibly damaged byte-wise; or raw bytes. The session must end each period with a
//! reply whose counters are the command's, or a watchdog failure: never a panic.

use std::fmt;
use std::io;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

use arbitrary::{Arbitrary, Unstructured};
use eps_testbed::log::{Log, Severity};
use eps_testbed::rig::cannelloni::{self, MAX_DATAGRAM};
use eps_testbed::rig::codec::{Command, Message, RIG_DBC, RigCodec, crc8_j1850};
use eps_testbed::rig::session::{Failure, Session};
use eps_testbed::rig::{CanFrame, Link, Received, Reject};

#[derive(Arbitrary, Debug)]
enum Id {
    Encoders,
    Analog,
    Command,
    Other(u32),
}

#[derive(Arbitrary, Debug)]
enum Counter {
    /// the period's own
    Current,
    /// an earlier or later one
    Off(u8),
    /// whatever the data bytes hold
    AsIs,
}

#[derive(Arbitrary, Debug)]
struct Frame {
    id: Id,
    /// None: the message's own length
    len: Option<u8>,
    data: [u8; 8],
    counter: Counter,
    seal: bool,
}

#[derive(Arbitrary, Debug)]
enum Datagram {
    Frames {
        seq: u8,
        frames: Vec<Frame>,
        /// (byte, xor) damage after encoding
        damage: Option<(u16, u8)>,
        /// cut to this length
        cut: Option<u16>,
    },
    Raw(Vec<u8>),
}

type Queue = Arc<Mutex<Vec<Vec<u8>>>>;

/// A transport that hands out the fuzzer's datagrams, decoded as the UDP link decodes them.
struct FuzzLink {
    queue: Queue,
    frames: [CanFrame; 64],
}

impl Link for FuzzLink {
    fn send(&mut self, _frame: &CanFrame) -> io::Result<()> {
        Ok(())
    }

    fn receive(&mut self, _deadline: Instant, sink: &mut dyn FnMut(Received)) -> io::Result<bool> {
        let Some(d) = self.queue.lock().expect("one thread").pop() else {
            return Ok(false);
        };
        if d.len() > MAX_DATAGRAM {
            sink(Received::Rejected(Reject::Oversized));
            return Ok(true);
        }
        match cannelloni::decode(&d, &mut self.frames) {
            Ok(n) => {
                for f in &self.frames[..n] {
                    sink(Received::Frame(*f));
                }
            }
            Err(r) => sink(Received::Rejected(r)),
        }
        Ok(true)
    }

    fn describe(&self) -> &str {
        "fuzz"
    }
}

/// Formats every message, as a logger would, and drops it.
struct Drop;

impl Log for Drop {
    fn log(&mut self, _severity: Severity, message: fmt::Arguments<'_>) {
        struct Nowhere;
        impl fmt::Write for Nowhere {
            fn write_str(&mut self, _s: &str) -> fmt::Result {
                Ok(())
            }
        }
        let _ = fmt::write(&mut Nowhere, message);
    }
}

/// The message's checksum over its bytes but the checksum's own (the DBC's README).
fn seal(m: &Message, data: &mut [u8; 8]) {
    let mut probe = [0u8; 8];
    m.checksum.insert_raw(&mut probe, 0xff);
    let at = probe
        .iter()
        .position(|&b| b != 0)
        .expect("the checksum has a byte");
    let covered: Vec<u8> = (0..usize::from(m.size))
        .filter(|&i| i != at)
        .map(|i| data[i])
        .collect();
    m.checksum.insert_raw(data, i64::from(crc8_j1850(&covered)));
}

fn frame(codec: &RigCodec, f: &Frame, counter: u8) -> CanFrame {
    let message = match f.id {
        Id::Encoders => Some(&codec.encoders),
        Id::Analog => Some(&codec.analog),
        Id::Command => Some(&codec.command),
        Id::Other(_) => None,
    };
    let mut data = f.data;
    let (id, size) = match (message, &f.id) {
        (Some(m), _) => (m.id, m.size),
        (None, Id::Other(id)) => (*id, 8),
        (None, _) => unreachable!("every message id is matched above"),
    };
    if let Some(m) = message {
        match f.counter {
            Counter::Current => m.counter.insert_raw(&mut data, i64::from(counter)),
            Counter::Off(k) => m
                .counter
                .insert_raw(&mut data, i64::from(counter.wrapping_add(k))),
            Counter::AsIs => {}
        }
        if f.seal {
            seal(m, &mut data);
        }
    }
    CanFrame {
        id,
        len: f.len.unwrap_or(size),
        data,
    }
}

fn datagram(codec: &RigCodec, d: &Datagram, counter: u8) -> Vec<u8> {
    match d {
        Datagram::Raw(b) => b.clone(),
        Datagram::Frames {
            seq,
            frames,
            damage,
            cut,
        } => {
            let frames: Vec<CanFrame> = frames
                .iter()
                .take(64)
                .map(|f| frame(codec, f, counter))
                .collect();
            // what the rig would see of these frames: the emulator's side of the codec
            for f in &frames {
                let _ = codec.decode_command(f);
            }
            let mut out = vec![0u8; MAX_DATAGRAM];
            let n = cannelloni::encode(*seq, &frames, &mut out);
            out.truncate(n);
            if let Some((at, x)) = damage
                && !out.is_empty()
            {
                let i = usize::from(*at) % out.len();
                out[i] ^= x;
            }
            if let Some(c) = cut {
                out.truncate(usize::from(*c));
            }
            out
        }
    }
}

/// Raw datagrams, one period each: records of a little-endian u16 length and the bytes
/// (the seeds' form: what rig-emulator sends, encoded by the codec).
fn records(mut data: &[u8]) -> Vec<Vec<Datagram>> {
    let mut out = Vec::new();
    while data.len() >= 2 {
        let n = usize::from(u16::from_le_bytes([data[0], data[1]])).min(data.len() - 2);
        out.push(vec![Datagram::Raw(data[2..2 + n].to_vec())]);
        data = &data[2 + n..];
    }
    out
}

/// The input: a first byte, even for raw datagrams (`records`), odd for the structured
/// form.
pub fn rig(data: &[u8]) {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let periods = if mode % 2 == 0 {
        records(rest)
    } else {
        match Vec::<Vec<Datagram>>::arbitrary(&mut Unstructured::new(rest)) {
            Ok(p) => p,
            Err(_) => return,
        }
    };
    // read once: the DBC's parse and the CRC tables cost more than a run of periods
    static CODEC: OnceLock<RigCodec> = OnceLock::new();
    let codec =
        CODEC.get_or_init(|| RigCodec::from_dbc("eps_rig.dbc", RIG_DBC).expect("the shipped DBC"));
    let queue: Queue = Arc::new(Mutex::new(Vec::new()));
    let link = FuzzLink {
        queue: queue.clone(),
        frames: [CanFrame::default(); 64],
    };
    let mut session = Session::new(Box::new(link), codec.clone(), 1e-3, 1e-3, false);
    let modulus = codec.counter_modulus();
    for (k, period) in periods.iter().take(32).enumerate() {
        let counter = (k as u64 % modulus) as u8;
        let mut pending: Vec<Vec<u8>> =
            period.iter().map(|d| datagram(codec, d, counter)).collect();
        pending.reverse();
        *queue.lock().expect("one thread") = pending;
        let (command, _) = codec.encode_command(&Command {
            load_current: 0.0,
            assist_current: 0.0,
            enable: true,
            counter,
        });
        match session.exchange(k as u64, &command, counter, &mut Drop) {
            Ok(reply) => {
                assert!(reply.fresh, "without pacing a reply is this period's");
                assert_eq!(reply.encoders.counter, counter);
                assert_eq!(reply.analog.counter, counter);
                let a = reply.analog;
                assert!(
                    a.torque.is_finite()
                        && a.load_current.is_finite()
                        && a.assist_current.is_finite()
                );
                assert!(reply.encoders.column.is_finite() && reply.encoders.load_motor.is_finite());
            }
            Err(Failure::Watchdog { .. }) => {}
            Err(Failure::Io(e)) => panic!("the fuzz link has no I/O error: {e}"),
        }
    }
}
