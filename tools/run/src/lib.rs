//! The compiled co-simulation master of the rigs: `eps-run` (the command, [`cli`]), the
//! server of the Python layer ([`serve`]), and the benchmarks' master (benches/rig.rs).
//!
//! Layers, each importing only from below it: [`fmu`] (the FMUs through their C API, the
//! only `unsafe` code), [`rig`] (a description bound to its FMUs), [`plan`] (the
//! schedules), [`master`] (a run), [`request`] (what a run is asked for, resolved), then
//! [`output`], [`serve`] and [`cli`].

#![deny(unsafe_code)]
#![deny(clippy::undocumented_unsafe_blocks)]

pub mod cli;
#[allow(unsafe_code)]
pub mod fmu;
pub mod master;
pub mod output;
pub mod plan;
pub mod request;
pub mod rig;
pub mod serve;
