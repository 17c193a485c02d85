//! FMI status codes, shared by every part of the export layer.

/// Status codes; the numeric values are those of both fmi2Status and fmi3Status.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(u32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}
