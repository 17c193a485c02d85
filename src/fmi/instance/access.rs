//! Variable access: value references resolved and checked, every value validated before
//! any is applied.

use std::ffi::CString;

use crate::models::ModelType;
use crate::variables::{Causality, Var, VarType, Variability};

use super::super::phase::{CONFIGURABLE, Phase, READABLE, SETTABLE, mask};
use super::super::status::Status;
use super::Instance;

/// How a getter/setter addresses variables (FMI 2 reads enumerations as Integer, FMI 3
/// as Int64).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    Real,
    Integer,
    /// FMI 2 Integer functions: Integer or Enumeration variables.
    IntegerOrEnum,
    Enumeration,
    Boolean,
    String,
    /// A type no variable of these models has (FMI 3 Float32, Int8, ..., Binary, Clock).
    Unused,
}

impl Access {
    fn accepts(self, ty: &VarType) -> bool {
        matches!(
            (self, ty),
            (Access::Real, VarType::Real)
                | (Access::Integer, VarType::Integer)
                | (Access::IntegerOrEnum, VarType::Integer)
                | (Access::IntegerOrEnum, VarType::Enumeration(_))
                | (Access::Enumeration, VarType::Enumeration(_))
                | (Access::Boolean, VarType::Boolean)
                | (Access::String, VarType::String)
        )
    }
}

const ACCESSES: [Access; 6] = [
    Access::Real,
    Access::Integer,
    Access::IntegerOrEnum,
    Access::Enumeration,
    Access::Boolean,
    Access::String,
];

const READABLE_MASK: u8 = mask(READABLE);

/// Whether `var` may be set in `phase`; None for variables that can never be set.
fn settable_in(var: &Var, phase: Phase) -> Option<bool> {
    match (var.causality, var.variability) {
        (Causality::Input, _) | (Causality::Parameter, Variability::Tunable) => {
            Some(SETTABLE.contains(&phase))
        }
        (Causality::Parameter, Variability::Fixed) => Some(CONFIGURABLE.contains(&phase)),
        _ => None,
    }
}

/// What the hot path needs to know of one variable, resolved once per instance: the same
/// rules as [`Instance::resolve`] and [`Instance::check_set`], as bit masks and a range.
/// A value that passes these checks passes those; one that fails is handed to them for
/// the error message.
#[derive(Clone, Copy, Debug)]
pub(super) struct Fast {
    /// Bit `8·access + phase` set: a set with this access in this phase needs no check
    /// beyond the range (the variable is of a plain type and settable then).
    set_ok: u64,
    /// Bit `access` set: access `access` reaches the variable (for gets).
    access: u8,
    /// The allowed range, made finite ([−MAX, MAX] where none is declared), so that one
    /// pair of comparisons also refuses NaN and ±inf.
    lo: f64,
    hi: f64,
}

impl Fast {
    #[inline(always)]
    fn settable(&self, shift: u32, x: f64) -> bool {
        (self.set_ok >> shift) & 1 != 0 && x >= self.lo && x <= self.hi
    }
}

pub(super) fn fast_table(m: &ModelType) -> Vec<Fast> {
    m.variables
        .iter()
        .map(|v| {
            let access = ACCESSES
                .iter()
                .filter(|a| a.accepts(&v.ty))
                .fold(0u8, |m, a| m | (1 << (*a as u8)));
            let plain = matches!(v.ty, VarType::Real | VarType::Boolean | VarType::String);
            let mut set_ok = 0u64;
            for a in ACCESSES {
                for &p in SETTABLE {
                    if plain && a.accepts(&v.ty) && settable_in(v, p) == Some(true) {
                        set_ok |= 1 << (8 * a as u32 + p as u32);
                    }
                }
            }
            let (lo, hi) = v.bounds();
            Fast {
                set_ok,
                access,
                lo: lo.max(-f64::MAX),
                hi: hi.min(f64::MAX),
            }
        })
        .collect()
}

impl Instance {
    fn variable_label(&self, vr: u32) -> String {
        match self.model_type.variables.get(vr as usize) {
            Some(v) => format!("'{}' (value reference {vr})", v.name),
            None => format!("value reference {vr}"),
        }
    }

    /// Resolves a value reference for the given access, with a clear error.
    fn resolve(&self, func: &str, vr: u32, access: Access) -> Result<usize, Status> {
        let vars = self.model_type.variables;
        let Some(var) = vars.get(vr as usize) else {
            return Err(self.error(format_args!(
                "{func}: unknown value reference {vr}; {} has value references 0 to {}",
                self.model_type.name,
                vars.len() - 1
            )));
        };
        if !access.accepts(&var.ty) {
            return Err(self.error(format_args!(
                "{func}: variable '{}' (value reference {vr}) is of type {}, not accessible with this function",
                var.name,
                var.ty.name()
            )));
        }
        Ok(vr as usize)
    }

    /// Reads numeric variables (reals, integers, enumerations, booleans as 0/1) into
    /// `out` (as long as `vrs`).
    ///
    /// Inlined into the getters: the common case (readable phase, every value reference
    /// reachable with this access) is a table look-up per variable; anything else goes to
    /// `get_numeric_checked`, which names what is wrong (`out` is then
    /// rewritten or, on an error, undefined, as the standard allows).
    #[inline(always)]
    pub fn get_numeric<T>(
        &mut self,
        func: &str,
        vrs: &[u32],
        access: Access,
        out: &mut [T],
        conv: impl Fn(f64) -> T,
    ) -> Status {
        let bit = 1u8 << (access as u8);
        // the Error state is readable but never refreshes (its outputs stay as they were)
        if (1 << self.phase as u8) & READABLE_MASK & !(1 << Phase::Error as u8) != 0 {
            if self.dirty
                && let Err(s) = self.refresh()
            {
                return s;
            }
            let (fast, values) = (&self.fast[..], &self.values[..]);
            let all = out.iter_mut().zip(vrs).all(|(o, &vr)| {
                match (fast.get(vr as usize), values.get(vr as usize)) {
                    (Some(f), Some(&x)) if f.access & bit != 0 => {
                        *o = conv(x);
                        true
                    }
                    _ => false,
                }
            });
            if all {
                return Status::Ok;
            }
        }
        self.get_numeric_checked(func, vrs, access, &mut |i, x| out[i] = conv(x))
    }

    #[cold]
    #[inline(never)]
    fn get_numeric_checked(
        &mut self,
        func: &str,
        vrs: &[u32],
        access: Access,
        out: &mut dyn FnMut(usize, f64),
    ) -> Status {
        if let Err(s) = self.require(func, READABLE) {
            return s;
        }
        for &vr in vrs {
            if let Err(s) = self.resolve(func, vr, access) {
                return s;
            }
        }
        if self.phase != Phase::Error
            && let Err(s) = self.refresh()
        {
            return s;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            out(i, self.values[vr as usize]);
        }
        Status::Ok
    }

    /// Checks that a variable may be set now and that the value is allowed.
    fn check_set(&self, func: &str, idx: usize, value: f64) -> Result<(), Status> {
        let var = &self.model_type.variables[idx];
        let settable = match settable_in(var, self.phase) {
            Some(s) => s,
            None => {
                return Err(self.error(format_args!(
                    "{func}: variable '{}' has causality {} and variability {}; only parameters and inputs can be set",
                    var.name,
                    var.causality.as_str(),
                    var.variability.as_str()
                )));
            }
        };
        if !settable {
            return Err(self.error(format_args!(
                "{func}: {} '{}' cannot be set in state {}",
                if var.causality == Causality::Input {
                    "input"
                } else {
                    "fixed parameter"
                },
                var.name,
                self.phase.name(self.version)
            )));
        }
        if !value.is_finite() {
            return Err(self.error(format_args!(
                "{func}: {value} is not allowed for '{}': values must be finite",
                var.name
            )));
        }
        let (lo, hi) = var.bounds();
        if value < lo || value > hi {
            let unit = var.unit.map(|u| u.name).unwrap_or("");
            // a space before the unit only when there is one
            let sp = if unit.is_empty() { "" } else { " " };
            return Err(self.error(format_args!(
                "{func}: {value}{sp}{unit} is out of range for '{}': allowed [{lo}, {hi}]{sp}{unit}",
                var.name
            )));
        }
        match var.ty {
            VarType::Enumeration(e) if e.item(value as i64).is_none() => {
                return Err(self.error(format_args!(
                    "{func}: {value} is not an item of enumeration {} for '{}'; allowed: {}",
                    e.name,
                    var.name,
                    e.allowed()
                )));
            }
            VarType::Integer | VarType::Enumeration(_) if value.fract() != 0.0 => {
                return Err(self.error(format_args!(
                    "{func}: {value} is not an integer ('{}')",
                    var.name
                )));
            }
            _ => {}
        }
        Ok(())
    }

    /// Sets numeric variables from `vals` (as long as `vrs`); all values are validated
    /// before any is applied.
    ///
    /// Inlined into the setters: the common case (settable phase, every variable of a
    /// plain type, settable now, the value within its range) is a table look-up per
    /// variable; anything else (including every Integer and Enumeration, whose values need
    /// more checks) goes to `set_numeric_checked`.
    #[inline(always)]
    pub fn set_numeric<T: Copy>(
        &mut self,
        func: &str,
        vrs: &[u32],
        access: Access,
        vals: &[T],
        conv: impl Fn(T) -> f64,
    ) -> Status {
        // set_ok has bits only for settable phases, so this also checks the phase
        let shift = 8 * access as u32 + self.phase as u32;
        let fast = &self.fast[..];
        let ok = !vrs.is_empty()
            && vrs.iter().zip(vals).all(|(&vr, &v)| {
                fast.get(vr as usize)
                    .is_some_and(|f| f.settable(shift, conv(v)))
            });
        if !ok {
            return self.set_numeric_checked(func, vrs, access, &|i| conv(vals[i]));
        }
        let values = &mut self.values[..];
        for (&vr, &v) in vrs.iter().zip(vals) {
            values[vr as usize] = conv(v);
        }
        self.dirty = true;
        Status::Ok
    }

    #[cold]
    #[inline(never)]
    fn set_numeric_checked(
        &mut self,
        func: &str,
        vrs: &[u32],
        access: Access,
        value: &dyn Fn(usize) -> f64,
    ) -> Status {
        if let Err(s) = self.require(func, SETTABLE) {
            return s;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let idx = match self.resolve(func, vr, access) {
                Ok(idx) => idx,
                Err(s) => return s,
            };
            if let Err(s) = self.check_set(func, idx, value(i)) {
                return s;
            }
        }
        for (i, &vr) in vrs.iter().enumerate() {
            self.values[vr as usize] = value(i);
        }
        if !vrs.is_empty() {
            self.dirty = true;
        }
        Status::Ok
    }

    pub fn get_strings(&mut self, func: &str, vrs: &[u32]) -> Result<&[CString], Status> {
        self.require(func, READABLE)?;
        self.string_out.clear();
        for &vr in vrs {
            let idx = self.resolve(func, vr, Access::String)?;
            let s = CString::new(self.strings[idx].as_str()).unwrap_or_default();
            self.string_out.push(s);
        }
        Ok(&self.string_out)
    }

    pub fn set_strings(&mut self, func: &str, vrs: &[u32], values: &[Option<&str>]) -> Status {
        if let Err(s) = self.require(func, SETTABLE) {
            return s;
        }
        for (&vr, v) in vrs.iter().zip(values) {
            let idx = match self.resolve(func, vr, Access::String) {
                Ok(i) => i,
                Err(s) => return s,
            };
            if v.is_none() {
                return self.error(format_args!(
                    "{func}: NULL or non-UTF-8 string for {}",
                    self.variable_label(vr)
                ));
            }
            if let Err(s) = self.check_set(func, idx, 0.0) {
                return s;
            }
        }
        for (&vr, v) in vrs.iter().zip(values) {
            self.strings[vr as usize] = v.unwrap_or_default().to_string();
        }
        self.dirty = true;
        Status::Ok
    }
}
