//! The rig's frames as the DBC file describes them (`resources/rig/eps_rig.dbc`): signal
//! layouts read with `can-dbc` at initialisation, packing and unpacking of physical
//! values, and the CRC-8/SAE-J1850 checksum. A rig with other ids, positions, scalings or
//! counters needs an edited DBC file, not other code; the adapter checks that every signal
//! it needs is there and fits its message.

use std::path::Path;

use can_dbc::{ByteOrder, Dbc, MessageId, NumericValue, ValueType};

use super::{CAN_EFF_FLAG, CAN_ERR_FLAG, CAN_RTR_FLAG, CanFrame, Reject};

/// The CRC register after shifting each byte value through the polynomial 0x1D.
const CRC_TABLE: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut i = 0;
    while i < 256 {
        let mut crc = i as u8;
        let mut k = 0;
        while k < 8 {
            crc = if crc & 0x80 != 0 {
                (crc << 1) ^ 0x1D
            } else {
                crc << 1
            };
            k += 1;
        }
        t[i] = crc;
        i += 1;
    }
    t
};

/// CRC-8/SAE-J1850: polynomial 0x1D, initial value 0xFF, no reflection, final XOR 0xFF.
pub fn crc8_j1850(bytes: &[u8]) -> u8 {
    let mut crc = 0xFFu8;
    for &b in bytes {
        crc = CRC_TABLE[usize::from(crc ^ b)];
    }
    crc ^ 0xFF
}

/// `f64::round` (halves away from zero) for |x| < 2^62, without the libm call that
/// baseline x86-64 needs for it: x − trunc(x) is exact.
fn round_half_away(x: f64) -> i64 {
    let t = x as i64;
    let frac = x - t as f64;
    if frac >= 0.5 {
        t + 1
    } else if frac <= -0.5 {
        t - 1
    } else {
        t
    }
}

/// Where one signal sits in its frame and how its raw value scales.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Signal {
    pub name: &'static str,
    /// DBC start bit: the least significant bit (Intel) or the most significant (Motorola).
    pub start: u16,
    pub size: u8,
    pub little_endian: bool,
    pub signed: bool,
    pub factor: f64,
    pub offset: f64,
    /// Physical range from the DBC; not enforced when min = max (the DBC's "no range").
    pub min: f64,
    pub max: f64,
    /// The raw range (from size and sign) and the values of (physical − offset)/factor
    /// below and above which a raw value is limited to it: computed once by
    /// [`Signal::with_limits`], not in every encode.
    raw: (i64, i64),
    limits: (f64, f64),
}

impl Signal {
    /// The signal with its raw range and rounding limits filled in.
    pub fn with_limits(mut self) -> Signal {
        let (lo, hi) = self.raw_range();
        self.raw = (lo, hi);
        self.limits = (lo as f64 - 0.5, hi as f64 + 0.5);
        self
    }

    /// Bit positions from the least significant bit up, as frame bit numbers (byte·8 + bit).
    #[inline]
    fn bit(&self, i: u8) -> u16 {
        if self.little_endian {
            self.start + u16::from(i)
        } else {
            // Motorola: from the MSB at `start`, walk towards the LSB in DBC sawtooth order
            let mut pos = self.start;
            for _ in 0..(self.size - 1 - i) {
                pos = if pos.is_multiple_of(8) {
                    pos + 15
                } else {
                    pos - 1
                };
            }
            pos
        }
    }

    #[inline]
    fn raw_range(&self) -> (i64, i64) {
        let n = u32::from(self.size);
        if self.signed {
            (-(1i64 << (n - 1)), (1i64 << (n - 1)) - 1)
        } else if n == 64 {
            (0, i64::MAX)
        } else {
            (0, (1i64 << n) - 1)
        }
    }

    #[inline(always)]
    fn mask(&self) -> u64 {
        if self.size == 64 {
            u64::MAX
        } else {
            (1u64 << self.size) - 1
        }
    }

    #[inline(always)]
    pub fn insert_raw(&self, data: &mut [u8; 8], raw: i64) {
        if self.little_endian {
            // Intel: the frame as one little-endian word, the signal at bits start..
            let m = self.mask() << self.start;
            let w = u64::from_le_bytes(*data);
            *data = ((w & !m) | (((raw as u64) << self.start) & m)).to_le_bytes();
            return;
        }
        for i in 0..self.size {
            let p = self.bit(i);
            let (byte, bit) = (usize::from(p / 8), p % 8);
            if (raw >> i) & 1 == 1 {
                data[byte] |= 1 << bit;
            } else {
                data[byte] &= !(1 << bit);
            }
        }
    }

    #[inline(always)]
    pub fn extract_raw(&self, data: &[u8; 8]) -> i64 {
        let mut raw: u64 = 0;
        if self.little_endian {
            raw = (u64::from_le_bytes(*data) >> self.start) & self.mask();
        } else {
            for i in 0..self.size {
                let p = self.bit(i);
                let (byte, bit) = (usize::from(p / 8), p % 8);
                raw |= u64::from((data[byte] >> bit) & 1) << i;
            }
        }
        if self.signed && self.size < 64 && raw >> (self.size - 1) & 1 == 1 {
            (raw | (u64::MAX << self.size)) as i64
        } else {
            raw as i64
        }
    }

    /// The raw value a frame carries for a physical value, rounded to the signal's
    /// resolution and limited to its range; and whether it had to be limited.
    #[inline(always)]
    fn raw_for(&self, value: f64) -> (i64, bool) {
        let mut v = value;
        let mut clipped = false;
        if self.min < self.max && (v < self.min || v > self.max) {
            v = v.clamp(self.min, self.max);
            clipped = true;
        }
        let ((lo, hi), (below, above)) = (self.raw, self.limits);
        let q = (v - self.offset) / self.factor;
        let raw = if q.is_nan() || q <= below {
            clipped = true; // below the range, or NaN
            lo
        } else if q >= above {
            clipped = true;
            hi
        } else {
            round_half_away(q)
        };
        (raw, clipped)
    }

    /// Writes a physical value, rounded to the signal's resolution and limited to its
    /// range; returns true when the value had to be limited.
    #[inline(always)]
    pub fn encode(&self, data: &mut [u8; 8], value: f64) -> bool {
        let (raw, clipped) = self.raw_for(value);
        self.insert_raw(data, raw);
        clipped
    }

    /// What a receiver decodes from a frame in which `value` was encoded: `encode` then
    /// `decode`, without packing the bits (packing is lossless within the raw range, which
    /// the tests check bit for bit).
    #[inline(always)]
    pub fn carried(&self, value: f64) -> f64 {
        self.raw_for(value).0 as f64 * self.factor + self.offset
    }

    #[inline(always)]
    pub fn decode(&self, data: &[u8; 8]) -> f64 {
        self.extract_raw(data) as f64 * self.factor + self.offset
    }

    /// Whether `value` lies outside what the signal can carry (it would be limited).
    pub fn clips(&self, value: f64) -> bool {
        self.raw_for(value).1
    }

    /// The physical value a frame carries for `value` (rounding and limits applied).
    #[cfg(test)]
    pub fn quantize(&self, value: f64) -> f64 {
        let mut d = [0u8; 8];
        self.encode(&mut d, value);
        self.decode(&d)
    }
}

/// A message of the DBC: its name, CAN id (with the extended flag as in `<linux/can.h>`)
/// and size in bytes.
#[derive(Clone, Debug, PartialEq)]
pub struct Message {
    pub name: &'static str,
    pub id: u32,
    pub size: u8,
    pub checksum: Signal,
    pub counter: Signal,
    crc: CrcTables,
}

/// The CRC of a fixed-length message is affine in its bytes over GF(2):
/// crc(m) = crc(0…0) ⊕ ⨁ᵢ Tᵢ[mᵢ] with Tᵢ[b] = crc(b at byte i, zeros elsewhere) ⊕ crc(0…0).
/// So the bytes are looked up independently instead of through the CRC's serial chain.
#[derive(Clone, Debug, PartialEq)]
struct CrcTables {
    zero: u8,
    /// Byte positions covered, in order, and one table per position.
    positions: [u8; 8],
    n: usize,
    tables: Box<[[u8; 256]; 8]>,
}

impl CrcTables {
    fn new(size: usize, skip: usize) -> CrcTables {
        let positions_vec: Vec<usize> = (0..size).filter(|&i| i != skip).collect();
        let n = positions_vec.len();
        let zero = crc8_j1850(&vec![0u8; n]);
        let mut tables = Box::new([[0u8; 256]; 8]);
        let mut positions = [0u8; 8];
        for (j, &p) in positions_vec.iter().enumerate() {
            positions[j] = p as u8;
            for b in 0..256usize {
                let mut m = vec![0u8; n];
                m[j] = b as u8;
                tables[j][b] = crc8_j1850(&m) ^ zero;
            }
        }
        CrcTables {
            zero,
            positions,
            n,
            tables,
        }
    }

    #[inline(always)]
    fn crc(&self, data: &[u8; 8]) -> u8 {
        let mut c = self.zero;
        for j in 0..self.n {
            c ^= self.tables[j][usize::from(data[usize::from(self.positions[j])])];
        }
        c
    }
}

impl Message {
    #[inline]
    fn seal(&self, data: &mut [u8; 8]) {
        let crc = self.crc(data);
        self.checksum.insert_raw(data, i64::from(crc));
    }

    /// CRC over every byte of the message but the checksum's own.
    fn crc(&self, data: &[u8; 8]) -> u8 {
        self.crc.crc(data)
    }

    /// Checks length and checksum of a received frame of this message.
    #[inline]
    fn check(&self, f: &CanFrame) -> Result<(), Reject> {
        if f.len != self.size {
            return Err(Reject::WrongLength);
        }
        if self.checksum.extract_raw(&f.data) != i64::from(self.crc(&f.data)) {
            return Err(Reject::WrongChecksum);
        }
        Ok(())
    }

    fn frame(&self, data: [u8; 8]) -> CanFrame {
        CanFrame {
            id: self.id,
            len: self.size,
            data,
        }
    }
}

/// `RigCommand`, adapter → rig.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Load-motor current reference [A].
    pub load_current: f64,
    /// Assist-motor current reference [A].
    pub assist_current: f64,
    pub enable: bool,
    pub counter: u8,
}

/// `RigEncoders`, rig → adapter: encoder counts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Encoders {
    pub column: f64,
    pub load_motor: f64,
    pub counter: u8,
    pub fault: bool,
}

/// `RigAnalog`, rig → adapter: torque sensor [N·m] and the drives' currents [A].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Analog {
    pub torque: f64,
    pub load_current: f64,
    pub assist_current: f64,
    pub counter: u8,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Answer {
    Encoders(Encoders),
    Analog(Analog),
}

/// The three frames of the rig with the signals the adapter uses.
#[derive(Clone, Debug, PartialEq)]
pub struct RigCodec {
    pub command: Message,
    pub load_command: Signal,
    pub assist_command: Signal,
    pub enable: Signal,
    pub encoders: Message,
    pub column_count: Signal,
    pub load_motor_count: Signal,
    pub fault: Signal,
    pub analog: Message,
    pub torque: Signal,
    pub load_measured: Signal,
    pub assist_measured: Signal,
}

const COMMAND: (&str, &[&str]) = (
    "RigCommand",
    &[
        "LoadCurrentCommand",
        "AssistCurrentCommand",
        "Enable",
        "Counter",
        "Checksum",
    ],
);
const ENCODERS: (&str, &[&str]) = (
    "RigEncoders",
    &[
        "ColumnEncoderCount",
        "LoadMotorEncoderCount",
        "Counter",
        "Fault",
        "Checksum",
    ],
);
const ANALOG: (&str, &[&str]) = (
    "RigAnalog",
    &[
        "TorqueSensor",
        "LoadCurrentMeasured",
        "AssistCurrentMeasured",
        "Counter",
        "Checksum",
    ],
);

fn number(v: &NumericValue) -> f64 {
    match *v {
        NumericValue::Uint(u) => u as f64,
        NumericValue::Int(i) => i as f64,
        NumericValue::Double(d) => d,
    }
}

struct Reader<'a> {
    file: &'a str,
    dbc: Dbc,
}

impl Reader<'_> {
    fn message(&self, (name, signals): (&'static str, &[&'static str])) -> Result<Message, String> {
        let m = self
            .dbc
            .messages
            .iter()
            .find(|m| m.name == name)
            .ok_or_else(|| {
                format!(
                    "DBC file {}: no message {name}; the adapter needs RigCommand, RigEncoders and RigAnalog",
                    self.file
                )
            })?;
        if m.size == 0 || m.size > 8 {
            return Err(format!(
                "DBC file {}: message {name} has {} bytes; a CAN 2.0 frame has 1 to 8",
                self.file, m.size
            ));
        }
        for s in signals {
            if !m.signals.iter().any(|x| x.name == *s) {
                return Err(format!(
                    "DBC file {}: message {name} has no signal {s}; the adapter needs {}",
                    self.file,
                    signals.join(", ")
                ));
            }
        }
        let id = match m.id {
            MessageId::Standard(id) => u32::from(id),
            MessageId::Extended(id) => id | CAN_EFF_FLAG,
        };
        let checksum = self.signal(name, "Checksum")?;
        if checksum.size != 8 || !checksum.little_endian || checksum.start % 8 != 0 {
            return Err(format!(
                "DBC file {}: {name}.Checksum must be one whole byte (8 bits, Intel, byte-aligned)",
                self.file
            ));
        }
        let counter = self.signal(name, "Counter")?;
        if counter.signed || counter.size > 8 || counter.factor != 1.0 || counter.offset != 0.0 {
            return Err(format!(
                "DBC file {}: {name}.Counter must be an unsigned integer of at most 8 bits with factor 1, offset 0",
                self.file
            ));
        }
        Ok(Message {
            name,
            id,
            size: m.size as u8,
            crc: CrcTables::new(m.size as usize, usize::from(checksum.start / 8)),
            checksum,
            counter,
        })
    }

    fn signal(&self, message: &'static str, name: &'static str) -> Result<Signal, String> {
        let m = self
            .dbc
            .messages
            .iter()
            .find(|m| m.name == message)
            .expect("message checked");
        let s = m
            .signals
            .iter()
            .find(|s| s.name == name)
            .expect("signal checked");
        let bad = |why: &str| format!("DBC file {}: signal {message}.{name}: {why}", self.file);
        if s.size == 0 || s.size > 64 {
            return Err(bad(&format!("size {} bits; allowed 1 to 64", s.size)));
        }
        if !(s.factor.is_finite() && s.factor != 0.0 && s.offset.is_finite()) {
            return Err(bad(&format!(
                "factor {} and offset {} must be finite, factor not 0",
                s.factor, s.offset
            )));
        }
        let sig = Signal {
            name,
            start: s.start_bit as u16,
            size: s.size as u8,
            little_endian: s.byte_order == ByteOrder::LittleEndian,
            signed: s.value_type == ValueType::Signed,
            factor: s.factor,
            offset: s.offset,
            min: number(&s.min),
            max: number(&s.max),
            raw: (0, 0),
            limits: (0.0, 0.0),
        }
        .with_limits();
        let bits = 8 * m.size as u16;
        if s.start_bit >= u64::from(bits) || (0..sig.size).any(|i| sig.bit(i) >= bits) {
            return Err(bad(&format!(
                "start bit {} and size {} do not fit the {}-byte message",
                s.start_bit, s.size, m.size
            )));
        }
        Ok(sig)
    }
}

impl RigCodec {
    /// Reads the DBC text; `file` names it in messages.
    pub fn from_dbc(file: &str, text: &str) -> Result<RigCodec, String> {
        let dbc = Dbc::try_from(text).map_err(|e| format!("DBC file {file}: {e}"))?;
        let r = Reader { file, dbc };
        let command = r.message(COMMAND)?;
        let encoders = r.message(ENCODERS)?;
        let analog = r.message(ANALOG)?;
        let codec = RigCodec {
            load_command: r.signal("RigCommand", "LoadCurrentCommand")?,
            assist_command: r.signal("RigCommand", "AssistCurrentCommand")?,
            enable: r.signal("RigCommand", "Enable")?,
            column_count: r.signal("RigEncoders", "ColumnEncoderCount")?,
            load_motor_count: r.signal("RigEncoders", "LoadMotorEncoderCount")?,
            fault: r.signal("RigEncoders", "Fault")?,
            torque: r.signal("RigAnalog", "TorqueSensor")?,
            load_measured: r.signal("RigAnalog", "LoadCurrentMeasured")?,
            assist_measured: r.signal("RigAnalog", "AssistCurrentMeasured")?,
            command,
            encoders,
            analog,
        };
        let ids = [codec.command.id, codec.encoders.id, codec.analog.id];
        if ids[0] == ids[1] || ids[0] == ids[2] || ids[1] == ids[2] {
            return Err(format!(
                "DBC file {file}: RigCommand, RigEncoders and RigAnalog need distinct ids, found {ids:#x?}"
            ));
        }
        if codec.command.counter.size != codec.encoders.counter.size
            || codec.command.counter.size != codec.analog.counter.size
        {
            return Err(format!(
                "DBC file {file}: the Counter signals of the three messages must have the same size"
            ));
        }
        Ok(codec)
    }

    /// Reads and checks a DBC file.
    pub fn load(path: &Path) -> Result<RigCodec, String> {
        let name = path.display().to_string();
        let bytes =
            std::fs::read(path).map_err(|e| format!("DBC file {name}: cannot read: {e}"))?;
        // DBC files are often Windows-1252; the rig's is ASCII. Refuse anything else.
        let text = std::str::from_utf8(&bytes)
            .map_err(|e| format!("DBC file {name}: not UTF-8/ASCII text: {e}"))?;
        RigCodec::from_dbc(&name, text)
    }

    /// Counters run modulo this (16 for the rig's 4-bit counters).
    pub fn counter_modulus(&self) -> u64 {
        1u64 << self.command.counter.size
    }

    /// Packs a command; returns true when a current had to be limited to the frame's range.
    #[inline]
    pub fn encode_command(&self, c: &Command) -> (CanFrame, bool) {
        let mut d = [0u8; 8];
        let a = self.load_command.encode(&mut d, c.load_current);
        let b = self.assist_command.encode(&mut d, c.assist_current);
        self.enable.insert_raw(&mut d, i64::from(c.enable));
        self.command
            .counter
            .insert_raw(&mut d, i64::from(c.counter));
        self.command.seal(&mut d);
        (self.command.frame(d), a || b)
    }

    /// What the rig decodes from `encode_command(c)` (for a simulated rig in the same
    /// process: the same numbers without the frame).
    #[inline]
    pub fn carried_command(&self, c: &Command) -> Command {
        Command {
            load_current: self.load_command.carried(c.load_current),
            assist_current: self.assist_command.carried(c.assist_current),
            ..*c
        }
    }

    /// What `decode_answer` gives for `encode_encoders(e)`, without the frame.
    #[inline]
    pub fn carried_encoders(&self, e: &Encoders) -> Encoders {
        Encoders {
            column: self.column_count.carried(e.column),
            load_motor: self.load_motor_count.carried(e.load_motor),
            ..*e
        }
    }

    /// What `decode_answer` gives for `encode_analog(a)`, without the frame.
    #[inline]
    pub fn carried_analog(&self, a: &Analog) -> Analog {
        Analog {
            torque: self.torque.carried(a.torque),
            load_current: self.load_measured.carried(a.load_current),
            assist_current: self.assist_measured.carried(a.assist_current),
            ..*a
        }
    }

    /// The rig's side: unpacks a command.
    #[inline]
    pub fn decode_command(&self, f: &CanFrame) -> Result<Command, Reject> {
        if f.id != self.command.id {
            return Err(Reject::UnknownId);
        }
        self.command.check(f)?;
        Ok(Command {
            load_current: self.load_command.decode(&f.data),
            assist_current: self.assist_command.decode(&f.data),
            enable: self.enable.extract_raw(&f.data) != 0,
            counter: self.command.counter.extract_raw(&f.data) as u8,
        })
    }

    #[inline]
    pub fn encode_encoders(&self, e: &Encoders) -> CanFrame {
        let mut d = [0u8; 8];
        self.column_count.encode(&mut d, e.column);
        self.load_motor_count.encode(&mut d, e.load_motor);
        self.fault.insert_raw(&mut d, i64::from(e.fault));
        self.encoders
            .counter
            .insert_raw(&mut d, i64::from(e.counter));
        self.encoders.seal(&mut d);
        self.encoders.frame(d)
    }

    #[inline]
    pub fn encode_analog(&self, a: &Analog) -> CanFrame {
        let mut d = [0u8; 8];
        self.torque.encode(&mut d, a.torque);
        self.load_measured.encode(&mut d, a.load_current);
        self.assist_measured.encode(&mut d, a.assist_current);
        self.analog.counter.insert_raw(&mut d, i64::from(a.counter));
        self.analog.seal(&mut d);
        self.analog.frame(d)
    }

    /// The adapter's side: unpacks an answer of the rig, checking id, length and checksum
    /// (the counter is the caller's to judge).
    #[inline]
    pub fn decode_answer(&self, f: &CanFrame) -> Result<Answer, Reject> {
        if f.id & (CAN_RTR_FLAG | CAN_ERR_FLAG) != 0 {
            return Err(Reject::UnknownId);
        }
        if f.id == self.encoders.id {
            self.encoders.check(f)?;
            Ok(Answer::Encoders(Encoders {
                column: self.column_count.decode(&f.data),
                load_motor: self.load_motor_count.decode(&f.data),
                counter: self.encoders.counter.extract_raw(&f.data) as u8,
                fault: self.fault.extract_raw(&f.data) != 0,
            }))
        } else if f.id == self.analog.id {
            self.analog.check(f)?;
            Ok(Answer::Analog(Analog {
                torque: self.torque.decode(&f.data),
                load_current: self.load_measured.decode(&f.data),
                assist_current: self.assist_measured.decode(&f.data),
                counter: self.analog.counter.extract_raw(&f.data) as u8,
            }))
        } else {
            Err(Reject::UnknownId)
        }
    }
}

/// The rig's DBC as shipped in the FMU's resources.
pub const RIG_DBC: &str = include_str!("../../resources/rig/eps_rig.dbc");

#[cfg(test)]
mod tests {
    use super::*;

    fn codec() -> RigCodec {
        RigCodec::from_dbc("eps_rig.dbc", RIG_DBC).unwrap()
    }

    fn hex(f: &CanFrame) -> String {
        f.payload()
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect::<Vec<_>>()
            .join(" ")
    }

    #[test]
    fn crc_check_value() {
        assert_eq!(crc8_j1850(b"123456789"), 0x4B);
        assert_eq!(crc8_j1850(&[]), 0x00);
    }

    /// A bit-by-bit CRC written from the polynomial's definition, as an independent check
    /// of the table-free loop above: long division of (msg·x^8) with the init folded in.
    fn crc_by_division(bytes: &[u8]) -> u8 {
        let mut bits: Vec<u8> = Vec::new();
        for (i, &b) in bytes.iter().enumerate() {
            let b = if i == 0 { b ^ 0xFF } else { b };
            bits.extend((0..8).rev().map(|k| (b >> k) & 1));
        }
        bits.extend([0u8; 8]);
        let poly = [1u8, 0, 0, 0, 1, 1, 1, 0, 1]; // x^8 + x^4 + x^3 + x^2 + 1
        for i in 0..bits.len() - 8 {
            if bits[i] == 1 {
                for (j, p) in poly.iter().enumerate() {
                    bits[i + j] ^= p;
                }
            }
        }
        let r = bits[bits.len() - 8..]
            .iter()
            .fold(0u8, |acc, &b| (acc << 1) | b);
        r ^ 0xFF
    }

    #[test]
    fn rounding_matches_f64_round() {
        let mut x = 0x243F_6A88_85A3_08D3u64;
        for k in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let scale = [1.0, 1e3, 1e6, 1e-3][k % 4];
            let v = ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2e4 * scale;
            assert_eq!(round_half_away(v), v.round() as i64, "{v}");
        }
        for v in [
            0.5,
            -0.5,
            1.5,
            -2.5,
            0.49999999999999994,
            -0.49999999999999994,
            4503599627370497.0,
        ] {
            assert_eq!(round_half_away(v), v.round() as i64, "{v}");
        }
    }

    #[test]
    fn clips_says_what_encode_does() {
        let c = codec();
        for s in [c.load_command, c.torque, c.column_count] {
            for k in -2000..2000 {
                let v = k as f64 * 0.0173 * s.max.abs().max(1.0) / 30.0;
                for x in [v, s.max, s.min, s.max + 1e-9, s.min - 1e-9, f64::NAN] {
                    let mut d = [0u8; 8];
                    assert_eq!(s.clips(x), s.encode(&mut d, x), "{} {x}", s.name);
                }
            }
        }
    }

    #[test]
    fn message_crc_tables_equal_the_serial_crc() {
        let c = codec();
        let mut x = 0x9E37_79B9u32;
        for _ in 0..10_000 {
            let mut d = [0u8; 8];
            for b in &mut d {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                *b = x as u8;
            }
            for m in [&c.command, &c.encoders, &c.analog] {
                assert_eq!(m.crc(&d), crc8_j1850(&d[..7]));
            }
        }
    }

    #[test]
    fn crc_matches_polynomial_division() {
        let mut x = 0x9E37_79B9u32;
        for n in 1..20 {
            let bytes: Vec<u8> = (0..n)
                .map(|_| {
                    x ^= x << 13;
                    x ^= x >> 17;
                    x ^= x << 5;
                    x as u8
                })
                .collect();
            assert_eq!(crc8_j1850(&bytes), crc_by_division(&bytes), "{bytes:02x?}");
        }
    }

    #[test]
    fn shipped_dbc_parses_with_the_rig_layout() {
        let c = codec();
        assert_eq!(
            (c.command.id, c.encoders.id, c.analog.id),
            (0x100, 0x200, 0x201)
        );
        assert_eq!(c.counter_modulus(), 16);
        assert_eq!(c.load_command.factor, 0.001);
        assert!(c.column_count.signed && c.column_count.size == 24);
        assert_eq!(c.torque.factor, 0.01);
    }

    #[test]
    fn worked_examples_of_the_rig_readme() {
        let c = codec();
        let (f, clipped) = c.encode_command(&Command {
            load_current: -1.234,
            assist_current: 0.5,
            enable: true,
            counter: 8,
        });
        assert!(!clipped);
        assert_eq!(hex(&f), "2e fb f4 01 01 00 08 b4");
        assert_eq!(f.id, 0x100);
        let f = c.encode_encoders(&Encoders {
            column: -70000.0,
            load_motor: 196000.0,
            counter: 3,
            fault: false,
        });
        assert_eq!(hex(&f), "90 ee fe a0 fd 02 03 01");
        let f = c.encode_analog(&Analog {
            torque: -12.34,
            load_current: 2.5,
            assist_current: -0.001,
            counter: 3,
        });
        assert_eq!(hex(&f), "2e fb c4 09 ff ff 03 08");
    }

    /// `carried` (the simulated rig's shortcut) against real frames, bit for bit, over
    /// values in range, at and beyond the limits, at rounding ties, and NaN.
    #[test]
    fn carried_values_are_what_the_frames_carry() {
        let c = codec();
        let mut seed = 0x1234_5678_u64;
        let mut values = vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0];
        for _ in 0..20_000 {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let u = (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0;
            // spread over many magnitudes, and exact ties of the 1 mA / 0.01 N·m grids
            values.push(u * 10f64.powi((seed % 9) as i32 - 3));
            values.push((u * 40_000.0).round() / 1000.0 + 0.0005);
            values.push((u * 8e6).round() + 0.5);
        }
        for &v in &values {
            for sig in [
                &c.load_command,
                &c.assist_command,
                &c.column_count,
                &c.load_motor_count,
                &c.torque,
                &c.load_measured,
                &c.assist_measured,
            ] {
                assert_eq!(
                    sig.carried(v).to_bits(),
                    sig.quantize(v).to_bits(),
                    "{} {v}",
                    sig.name
                );
            }
            let cmd = Command {
                load_current: v,
                assist_current: -v,
                enable: true,
                counter: 5,
            };
            let (f, _) = c.encode_command(&cmd);
            let back = c.decode_command(&f).unwrap();
            let carried = c.carried_command(&cmd);
            assert_eq!(back.load_current.to_bits(), carried.load_current.to_bits());
            assert_eq!(
                back.assist_current.to_bits(),
                carried.assist_current.to_bits()
            );
            let e = Encoders {
                column: v * 1000.0,
                load_motor: -v * 3000.0,
                counter: 9,
                fault: false,
            };
            match c.decode_answer(&c.encode_encoders(&e)).unwrap() {
                Answer::Encoders(x) => {
                    let y = c.carried_encoders(&e);
                    assert_eq!(x.column.to_bits(), y.column.to_bits());
                    assert_eq!(x.load_motor.to_bits(), y.load_motor.to_bits());
                }
                other => panic!("{other:?}"),
            }
            let a = Analog {
                torque: v,
                load_current: v * 3.0,
                assist_current: -v,
                counter: 9,
            };
            match c.decode_answer(&c.encode_analog(&a)).unwrap() {
                Answer::Analog(x) => {
                    let y = c.carried_analog(&a);
                    assert_eq!(x.torque.to_bits(), y.torque.to_bits());
                    assert_eq!(x.load_current.to_bits(), y.load_current.to_bits());
                    assert_eq!(x.assist_current.to_bits(), y.assist_current.to_bits());
                }
                other => panic!("{other:?}"),
            }
        }
    }

    /// Every signal, packed by hand from the DBC: Intel order, two's complement.
    #[test]
    fn every_signal_against_hand_packing() {
        let c = codec();
        // RigCommand: load 30 A (max) = 30000 = 0x7530; assist -30 A = -30000 = 0x8AD0;
        // Enable 0; Counter 15 → byte 6 = 0x0F
        let (f, clipped) = c.encode_command(&Command {
            load_current: 30.0,
            assist_current: -30.0,
            enable: false,
            counter: 15,
        });
        assert!(!clipped);
        let mut want = [0x30, 0x75, 0xD0, 0x8A, 0x00, 0x00, 0x0F, 0];
        want[7] = crc8_j1850(&want[..7]);
        assert_eq!(f.data, want);
        assert_eq!(
            c.decode_command(&f).unwrap(),
            Command {
                load_current: 30.0,
                assist_current: -30.0,
                enable: false,
                counter: 15
            }
        );
        // beyond the DBC range: limited to ±30 A and reported
        let (f, clipped) = c.encode_command(&Command {
            load_current: -45.0,
            assist_current: 0.0,
            enable: true,
            counter: 0,
        });
        assert!(clipped);
        assert_eq!(c.decode_command(&f).unwrap().load_current, -30.0);
        // 1 mA resolution: 0.0014 A → 1 mA, 0.0016 A → 2 mA
        assert_eq!(c.load_command.quantize(0.0014), 0.001);
        assert_eq!(c.load_command.quantize(0.0016), 0.002);

        // RigEncoders: column -1 = 0xFFFFFF, load motor 8388607 = 0x7FFFFF (int24 max),
        // Counter 9, Fault 1 → byte 6 = 0x09 | 1 << 4 = 0x19
        let f = c.encode_encoders(&Encoders {
            column: -1.0,
            load_motor: 8_388_607.0,
            counter: 9,
            fault: true,
        });
        let mut want = [0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x7F, 0x19, 0];
        want[7] = crc8_j1850(&want[..7]);
        assert_eq!(f.data, want);
        match c.decode_answer(&f).unwrap() {
            Answer::Encoders(e) => {
                assert_eq!(
                    e,
                    Encoders {
                        column: -1.0,
                        load_motor: 8_388_607.0,
                        counter: 9,
                        fault: true
                    }
                )
            }
            a => panic!("{a:?}"),
        }
        // int24 minimum
        let f = c.encode_encoders(&Encoders {
            column: -8_388_608.0,
            load_motor: 0.0,
            counter: 0,
            fault: false,
        });
        assert_eq!(&f.data[..3], &[0x00, 0x00, 0x80]);

        // RigAnalog: torque 300 N·m = 30000 = 0x7530, load -0.5 A = -500 = 0xFE0C,
        // assist 1.234 A = 1234 = 0x04D2, Counter 1
        let f = c.encode_analog(&Analog {
            torque: 300.0,
            load_current: -0.5,
            assist_current: 1.234,
            counter: 1,
        });
        let mut want = [0x30, 0x75, 0x0C, 0xFE, 0xD2, 0x04, 0x01, 0];
        want[7] = crc8_j1850(&want[..7]);
        assert_eq!(f.data, want);
        match c.decode_answer(&f).unwrap() {
            Answer::Analog(a) => {
                assert_eq!(a.torque, 300.0);
                assert_eq!(a.load_current, -0.5);
                assert_eq!(a.assist_current, 1.234);
                assert_eq!(a.counter, 1);
            }
            a => panic!("{a:?}"),
        }
        // 0.01 N·m resolution
        assert_eq!(c.torque.quantize(-12.344), -12.34);
    }

    #[test]
    fn bad_frames_are_refused() {
        let c = codec();
        let good = c.encode_analog(&Analog {
            torque: 1.0,
            load_current: 0.0,
            assist_current: 0.0,
            counter: 2,
        });
        let mut f = good;
        f.data[0] ^= 1;
        assert_eq!(c.decode_answer(&f), Err(Reject::WrongChecksum));
        let mut f = good;
        f.len = 7;
        assert_eq!(c.decode_answer(&f), Err(Reject::WrongLength));
        let mut f = good;
        f.id = 0x202;
        assert_eq!(c.decode_answer(&f), Err(Reject::UnknownId));
        let mut f = good;
        f.id |= CAN_RTR_FLAG;
        assert_eq!(c.decode_answer(&f), Err(Reject::UnknownId));
        // a command is not an answer
        let (cmd, _) = c.encode_command(&Command {
            load_current: 0.0,
            assist_current: 0.0,
            enable: true,
            counter: 0,
        });
        assert_eq!(c.decode_answer(&cmd), Err(Reject::UnknownId));
    }

    #[test]
    fn motorola_signals_round_trip() {
        // a big-endian 12-bit signal with its MSB at bit 7 of byte 0: bytes 0 and 1
        let s = Signal {
            name: "x",
            start: 7,
            size: 12,
            little_endian: false,
            signed: true,
            factor: 1.0,
            offset: 0.0,
            min: 0.0,
            max: 0.0,
            raw: (0, 0),
            limits: (0.0, 0.0),
        }
        .with_limits();
        let mut d = [0u8; 8];
        s.insert_raw(&mut d, 0x9AB - 0x1000); // negative, raw bits 0x9AB
        assert_eq!(&d[..2], &[0x9A, 0xB0]);
        assert_eq!(s.extract_raw(&d), 0x9AB - 0x1000);
    }

    fn edited(from: &str, to: &str) -> String {
        assert!(RIG_DBC.contains(from));
        RIG_DBC.replace(from, to)
    }

    #[test]
    fn a_dbc_missing_a_signal_names_file_message_and_signal() {
        let text = edited(" SG_ Enable : 32|1@1+ (1,0) [0|1] \"\" Rig\n", "");
        let e = RigCodec::from_dbc("my_rig.dbc", &text).unwrap_err();
        assert!(
            e.contains("my_rig.dbc") && e.contains("RigCommand") && e.contains("no signal Enable"),
            "{e}"
        );
        let text = edited("BO_ 513 RigAnalog", "BO_ 513 RigAnalogue");
        let e = RigCodec::from_dbc("my_rig.dbc", &text).unwrap_err();
        assert!(e.contains("no message RigAnalog"), "{e}");
        let text = edited("SG_ TorqueSensor : 0|16", "SG_ TorqueSensor : 56|16");
        let e = RigCodec::from_dbc("my_rig.dbc", &text).unwrap_err();
        assert!(
            e.contains("RigAnalog.TorqueSensor") && e.contains("do not fit"),
            "{e}"
        );
        let e = RigCodec::from_dbc("my_rig.dbc", "BO_ x y").unwrap_err();
        assert!(e.starts_with("DBC file my_rig.dbc:"), "{e}");
    }

    #[test]
    fn an_edited_dbc_moves_the_signals() {
        // another rig: the assist command moved to bytes 4-5, Enable to bit 40
        let text = edited(
            "AssistCurrentCommand : 16|16@1-",
            "AssistCurrentCommand : 32|16@1-",
        )
        .replace("Enable : 32|1@1+", "Enable : 16|1@1+");
        let c = RigCodec::from_dbc("other.dbc", &text).unwrap();
        let (f, _) = c.encode_command(&Command {
            load_current: 0.0,
            assist_current: 0.5,
            enable: true,
            counter: 0,
        });
        assert_eq!(&f.data[2..6], &[0x01, 0x00, 0xF4, 0x01]);
    }
}
