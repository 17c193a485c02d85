//! Variable access: value references resolved and checked, every value validated before
//! any is applied.

use std::ffi::CString;

use crate::variables::{Causality, Var, VarType};

use super::super::phase::{Phase, READABLE, SETTABLE};
use super::super::status::Status;
use super::Instance;
use super::rules::{Access, READABLE_MASK, settable_in};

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
        match refused_value(var, value) {
            Some(why) => Err(self.error(format_args!("{func}: {why}"))),
            None => Ok(()),
        }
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

/// Why `value` is not allowed for `var`, or None: it must be finite, within the variable's
/// range, and an integer (an item, for an enumeration) where the type says so. The setters
/// and a restored state's parameters and inputs are held to the same.
pub(super) fn refused_value(var: &Var, value: f64) -> Option<String> {
    if !value.is_finite() {
        return Some(format!(
            "{value} is not allowed for '{}': values must be finite",
            var.name
        ));
    }
    let (lo, hi) = var.bounds();
    if value < lo || value > hi {
        let unit = var.unit.map(|u| u.name).unwrap_or("");
        // a space before the unit only when there is one
        let sp = if unit.is_empty() { "" } else { " " };
        return Some(format!(
            "{value}{sp}{unit} is out of range for '{}': allowed [{lo}, {hi}]{sp}{unit}",
            var.name
        ));
    }
    match var.ty {
        VarType::Enumeration(e) if e.item(value as i64).is_none() => Some(format!(
            "{value} is not an item of enumeration {} for '{}'; allowed: {}",
            e.name,
            var.name,
            e.allowed()
        )),
        VarType::Integer | VarType::Enumeration(_) if value.fract() != 0.0 => {
            Some(format!("{value} is not an integer ('{}')", var.name))
        }
        _ => None,
    }
}
