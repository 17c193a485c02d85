//! The messages a model or the rig's session reports while stepping: a leaf that both
//! `models` and `rig` import, so that neither imports the other for it.

use std::fmt;

/// Severity of a message a model reports while stepping.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    Info,
    Warning,
    Error,
}

/// Where a model sends messages; implementations must not allocate, so that `step` can log.
pub trait Log {
    fn log(&mut self, severity: Severity, message: fmt::Arguments<'_>);
}
