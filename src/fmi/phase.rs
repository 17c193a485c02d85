//! The co-simulation state machine's phases and the FMI version of an instance: shared by
//! the instance and the C wrappers above it.

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    Fmi2,
    Fmi3,
}

/// Phases of the co-simulation state machine (FMI 2 "slaveInitialized" = `Step`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Phase {
    Instantiated = 0,
    Initialization = 1,
    Step = 2,
    Terminated = 3,
    Error = 4,
    Fatal = 5,
}

impl Phase {
    pub(crate) fn from_u8(b: u8) -> Option<Phase> {
        Some(match b {
            0 => Phase::Instantiated,
            1 => Phase::Initialization,
            2 => Phase::Step,
            3 => Phase::Terminated,
            _ => return None,
        })
    }

    pub fn name(self, version: Version) -> &'static str {
        match (self, version) {
            (Phase::Instantiated, _) => "Instantiated",
            (Phase::Initialization, _) => "Initialization Mode",
            (Phase::Step, Version::Fmi2) => "Slave Initialized (step complete)",
            (Phase::Step, Version::Fmi3) => "Step Mode",
            (Phase::Terminated, _) => "Terminated",
            (Phase::Error, _) => "Error",
            (Phase::Fatal, _) => "Fatal",
        }
    }
}

/// Phases in which variables may be read.
pub const READABLE: &[Phase] = &[
    Phase::Initialization,
    Phase::Step,
    Phase::Terminated,
    Phase::Error,
];
/// Phases in which the FMU state may be got/set/serialized.
pub const STATE_ACCESS: &[Phase] = &[
    Phase::Instantiated,
    Phase::Initialization,
    Phase::Step,
    Phase::Terminated,
    Phase::Error,
];

/// Phases in which inputs and tunable parameters may be set (and the setters called).
pub const SETTABLE: &[Phase] = &[Phase::Instantiated, Phase::Initialization, Phase::Step];
/// Phases in which fixed parameters may be set.
pub const CONFIGURABLE: &[Phase] = &[Phase::Instantiated, Phase::Initialization];

/// A set of phases as a bit mask (bit `p as u8`), for checks on the hot path.
pub const fn mask(phases: &[Phase]) -> u8 {
    let mut m = 0u8;
    let mut i = 0;
    while i < phases.len() {
        m |= 1 << (phases[i] as u8);
        i += 1;
    }
    m
}
