//! Which access reaches which variable, and when a variable may be set: the rules as
//! data, resolved once per model (the fast path's table) for the getters and setters of
//! `access.rs`. Nothing here knows an instance.

use crate::models::ModelType;
use crate::variables::{Causality, Var, VarType, Variability};

use super::super::phase::{CONFIGURABLE, Phase, READABLE, SETTABLE, mask};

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
    pub(super) fn accepts(self, ty: &VarType) -> bool {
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

pub(super) const ACCESSES: [Access; 6] = [
    Access::Real,
    Access::Integer,
    Access::IntegerOrEnum,
    Access::Enumeration,
    Access::Boolean,
    Access::String,
];

pub(super) const READABLE_MASK: u8 = mask(READABLE);

/// Whether `var` may be set in `phase`; None for variables that can never be set.
pub(super) fn settable_in(var: &Var, phase: Phase) -> Option<bool> {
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
    pub(super) set_ok: u64,
    /// Bit `access` set: access `access` reaches the variable (for gets).
    pub(super) access: u8,
    /// The allowed range, made finite ([−MAX, MAX] where none is declared), so that one
    /// pair of comparisons also refuses NaN and ±inf.
    pub(super) lo: f64,
    pub(super) hi: f64,
}

impl Fast {
    #[inline(always)]
    pub(super) fn settable(&self, shift: u32, x: f64) -> bool {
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
