//! EPS test-bed simulator blocks (Nehaoua, Djemaï, Pudlo 2013) as FMI 2.0 / 3.0
//! co-simulation FMUs.
//!
//! * [`models`]: the blocks as plain safe Rust.
//! * [`fmi`]: the FMI export layer, written once for all models (the only `unsafe` code).
//! * [`rig`]: the physical rig's frames and transports, used by the `HardwareAdapter`.
//! * [`log`]: the messages both report while stepping (a leaf: `rig` does not use `models`).
#![deny(clippy::undocumented_unsafe_blocks)]

pub mod fmi;
pub mod log;
pub mod models;
pub mod rig;
