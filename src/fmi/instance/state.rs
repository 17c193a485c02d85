//! FMU state: everything that determines future behaviour, serialized in a versioned,
//! length- and checksum-verified format.

use crate::models::{Config, Model, ModelType, StateReader};
use crate::variables::Causality;

use super::super::phase::Phase;
use super::super::status::Status;
use super::Instance;
use super::access::refused_value;

impl Instance {
    /// Serializes everything that determines future behaviour.
    pub fn save(&mut self) -> Vec<u8> {
        let mut w = Vec::with_capacity(64 + 8 * self.values.len());
        w.extend_from_slice(STATE_MAGIC);
        w.extend_from_slice(&STATE_FORMAT.to_le_bytes());
        w.extend_from_slice(&model_hash(self.model_type).to_le_bytes());
        w.push(self.phase as u8);
        for x in [
            self.time,
            self.start_time,
            self.stop_time.unwrap_or(f64::NAN),
        ] {
            w.extend_from_slice(&x.to_le_bytes());
        }
        w.extend_from_slice(&(self.values.len() as u32).to_le_bytes());
        for x in &self.values {
            w.extend_from_slice(&x.to_le_bytes());
        }
        w.extend_from_slice(&(self.strings.len() as u32).to_le_bytes());
        for s in &self.strings {
            w.extend_from_slice(&(s.len() as u32).to_le_bytes());
            w.extend_from_slice(s.as_bytes());
        }
        self.scratch.clear();
        if let Some(m) = &self.model {
            m.save_state(&mut self.scratch);
        }
        w.push(self.model.is_some() as u8);
        w.extend_from_slice(&(self.scratch.len() as u32).to_le_bytes());
        for x in &self.scratch {
            w.extend_from_slice(&x.to_le_bytes());
        }
        let sum = fnv1a(&w);
        w.extend_from_slice(&sum.to_le_bytes());
        w
    }

    /// Restores a state written by [`Instance::save`]; nothing changes on error.
    pub fn restore(&mut self, func: &str, bytes: &[u8]) -> Status {
        // before anything is built from the state: building a model can open a transport
        if let Some(why) = self.model.as_ref().and_then(|m| m.restore_refusal()) {
            return self.error(format_args!("{func}: {why}"));
        }
        match self.decode(bytes) {
            Ok(st) => {
                let model = if st.has_model {
                    let cfg = Config {
                        values: &st.values,
                        strings: &st.strings,
                        resources: self.resources.as_deref(),
                    };
                    let mut m = match (self.model_type.create)(&cfg) {
                        Ok(m) => m,
                        Err(e) => {
                            return self.error(format_args!(
                                "{func}: the saved parameters are invalid: {e}"
                            ));
                        }
                    };
                    let mut saved = StateReader::new(&st.model_state).at(st.time);
                    if let Err(e) = m.restore_state(&mut saved).and_then(|()| saved.finish()) {
                        return self.error(format_args!("{func}: {e}"));
                    }
                    Some(m)
                } else {
                    None
                };
                self.phase = st.phase;
                self.error_reason.clear();
                self.time = st.time;
                self.start_time = st.start_time;
                self.set_stop_time(st.stop_time);
                self.values = st.values;
                self.strings = st.strings;
                self.model = model;
                self.dirty = true;
                Status::Ok
            }
            Err(why) => self.error(format_args!("{func}: rejected FMU state: {why}")),
        }
    }

    fn decode(&self, b: &[u8]) -> Result<SavedState, String> {
        if b.len() < STATE_MAGIC.len() + 4 + 8 + 8 {
            return Err(format!("{} bytes is too short", b.len()));
        }
        let (body, sum) = b.split_at(b.len() - 8);
        if !body.starts_with(STATE_MAGIC) {
            return Err("not an FMU state of this library (bad magic)".into());
        }
        let mut r = Reader {
            b: body,
            pos: STATE_MAGIC.len(),
        };
        let format = r.u32()?;
        if format != STATE_FORMAT {
            return Err(format!(
                "format version {format}, this binary reads {STATE_FORMAT}"
            ));
        }
        if u64::from_le_bytes(sum.try_into().expect("8 bytes")) != fnv1a(body) {
            return Err("checksum mismatch (corrupted or truncated)".into());
        }
        if r.u64()? != model_hash(self.model_type) {
            return Err(format!(
                "the state belongs to another model or version, not {}",
                self.model_type.name
            ));
        }
        let phase = Phase::from_u8(r.u8()?).ok_or("invalid phase")?;
        let time = r.f64()?;
        let start_time = r.f64()?;
        let stop = r.f64()?;
        let n = r.u32()? as usize;
        if n != self.values.len() {
            return Err(format!("{n} values, expected {}", self.values.len()));
        }
        let values = (0..n).map(|_| r.f64()).collect::<Result<Vec<_>, _>>()?;
        // the parameters and inputs as a setter would take them: a model is built from them,
        // and one out of range can hang or break it (a column damping of 2e58 kept
        // EpsPlant's matrix exponential from ending; found by fuzz/, state target)
        for (var, &x) in self.model_type.variables.iter().zip(&values) {
            if matches!(var.causality, Causality::Parameter | Causality::Input)
                && let Some(why) = refused_value(var, x)
            {
                return Err(format!("a saved value is refused: {why}"));
            }
        }
        let ns = r.u32()? as usize;
        if ns != self.strings.len() {
            return Err(format!("{ns} strings, expected {}", self.strings.len()));
        }
        let mut strings = Vec::with_capacity(ns);
        for _ in 0..ns {
            let len = r.u32()? as usize;
            let s = std::str::from_utf8(r.take(len)?).map_err(|_| "string is not UTF-8")?;
            strings.push(s.to_string());
        }
        let has_model = r.u8()? != 0;
        let nm = r.u32()? as usize;
        let model_state = (0..nm).map(|_| r.f64()).collect::<Result<Vec<_>, _>>()?;
        if r.pos != body.len() {
            return Err(format!("{} trailing bytes", body.len() - r.pos));
        }
        Ok(SavedState {
            phase,
            time,
            start_time,
            stop_time: if stop.is_nan() { None } else { Some(stop) },
            values,
            strings,
            has_model,
            model_state,
        })
    }
}

struct SavedState {
    phase: Phase,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    values: Vec<f64>,
    strings: Vec<String>,
    has_model: bool,
    model_state: Vec<f64>,
}

const STATE_MAGIC: &[u8; 8] = b"EPSFMUST";
const STATE_FORMAT: u32 = 1;

struct Reader<'a> {
    b: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.b.len());
        let Some(end) = end else {
            return Err(format!("truncated at byte {}", self.pos));
        };
        let s = &self.b[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4")))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8")))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
}

fn fnv1a(b: &[u8]) -> u64 {
    b.iter().fold(0xcbf2_9ce4_8422_2325, |h, &x| {
        (h ^ u64::from(x)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Identifies the model declaration a state belongs to.
fn model_hash(m: &ModelType) -> u64 {
    let mut s = String::from(m.name);
    for v in m.variables {
        s.push(';');
        s.push_str(v.name);
    }
    fnv1a(s.as_bytes())
}

impl Instance {
    /// Validates a serialized state without applying it.
    pub fn check_state(&self, bytes: &[u8]) -> Result<(), String> {
        self.decode(bytes).map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi::logger::{Callback, Logger};
    use crate::fmi::phase::Version;
    use crate::models::Exported;

    /// An instance of `model` after its initialisation, messages kept in its logger.
    fn initialised(model: &'static Exported) -> Instance {
        let mut inst = Instance::new(
            Version::Fmi2,
            model,
            Logger::new(Callback::None, c"p".into(), false),
            None,
        );
        assert_eq!(inst.enter_initialization("t"), Status::Ok);
        assert_eq!(inst.exit_initialization("t"), Status::Ok);
        inst
    }

    /// A saved EpsPlant state with `change` applied to its model values, checksummed again
    /// (as a state made by another build of the model would be).
    fn resealed(inst: &mut Instance, change: impl Fn(&mut Vec<f64>)) -> Vec<u8> {
        let bytes = inst.save();
        let body = &bytes[..bytes.len() - 8];
        let n = inst.scratch.len();
        let model_at = body.len() - 8 * n;
        let mut values: Vec<f64> = body[model_at..]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        change(&mut values);
        let mut out = body[..model_at - 4].to_vec();
        out.extend_from_slice(&(values.len() as u32).to_le_bytes());
        for x in &values {
            out.extend_from_slice(&x.to_le_bytes());
        }
        let sum = fnv1a(&out);
        out.extend_from_slice(&sum.to_le_bytes());
        out
    }

    /// A state whose parameter is out of its range (resealed, as a master could hand it
    /// back) is refused as the setter would refuse the value, before a model is built from
    /// it (a column damping of 2e58 kept EpsPlant's matrix exponential from ending).
    #[test]
    fn a_saved_parameter_out_of_its_range_is_refused() {
        let plant = crate::models::model_type("EpsPlant").unwrap();
        let mut inst = initialised(plant);
        let bytes = inst.save();
        let i = plant.var_index("columnDamping").unwrap();
        // magic, format, hash, phase, three times, the count
        let at = 8 + 4 + 8 + 1 + 24 + 4 + 8 * i;
        for (x, why) in [
            (
                2500.0,
                "2500 N.m.s/rad is out of range for 'columnDamping': allowed [0, 100] N.m.s/rad",
            ),
            (
                f64::NAN,
                "NaN is not allowed for 'columnDamping': values must be finite",
            ),
        ] {
            let mut body = bytes[..bytes.len() - 8].to_vec();
            body[at..at + 8].copy_from_slice(&x.to_le_bytes());
            let sum = fnv1a(&body);
            body.extend_from_slice(&sum.to_le_bytes());
            assert_eq!(inst.restore("t", &body), Status::Error);
            let got = inst.logger.last_error.borrow().clone();
            assert!(
                got.ends_with(&format!(
                    "t: rejected FMU state: a saved value is refused: {why}"
                )),
                "{got}"
            );
        }
    }

    #[test]
    fn a_saved_model_state_of_another_length_is_refused_with_both_counts() {
        let logger = Logger::new(Callback::None, c"p".into(), false);
        let plant = crate::models::model_type("EpsPlant").unwrap();
        let mut inst = Instance::new(Version::Fmi2, plant, logger, None);
        assert_eq!(inst.enter_initialization("t"), Status::Ok);
        assert_eq!(inst.exit_initialization("t"), Status::Ok);
        let same = resealed(&mut inst, |_| {});
        assert_eq!(inst.restore("t", &same), Status::Ok);

        let short = resealed(&mut inst, |v| {
            v.pop();
        });
        assert_eq!(inst.restore("t", &short), Status::Error);
        let why = inst.logger.last_error.borrow().clone();
        assert!(
            why.contains("the saved model state ends after 4 values; the model reads more"),
            "{why}"
        );

        let mut inst = initialised(plant);
        let long = resealed(&mut inst, |v| v.push(0.0));
        assert_eq!(inst.restore("t", &long), Status::Error);
        let why = inst.logger.last_error.borrow().clone();
        assert!(
            why.contains("the saved model state has 6 values; the model reads 5"),
            "{why}"
        );
    }
}
