//! FMI 2.0 C entry points (Co-Simulation; Model-Exchange functions report that they are
//! not supported). Each function checks its pointers, then delegates to [`Instance`].
#![allow(non_snake_case)]
#![allow(clippy::missing_safety_doc)]

use std::ffi::c_char;

use super::fmi2_types::*;

use super::ffi::{self, get_num, null_arg, set_num};
use super::instance::{Access, Instance};
use super::logger::{Callback, Logger, opt_str};
use super::phase::{Phase, READABLE, Version};
use super::{Status, guard, model_for_token, resource_dir_from_uri, with_instance};

type C = fmi2Component;

fn st(s: Status) -> fmi2Status {
    s as fmi2Status
}

fn unsupported(c: C, func: &str, why: &str) -> fmi2Status {
    // SAFETY: `c` comes from the importer (NULL or an instance of this library).
    st(unsafe { ffi::unsupported(c, func, why) })
}

const CS_ONLY: &str = "this FMU implements FMI 2.0 Co-Simulation only";

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    guard(std::ptr::null_mut(), || {
        // SAFETY: a non-null callback struct is provided by the importer and valid for the
        // lifetime of the instance (FMI 2.0 §2.1.5).
        let callback = match unsafe { functions.as_ref() } {
            Some(f) => Callback::Fmi2 {
                logger: f.logger,
                env: f.componentEnvironment,
            },
            None => Callback::None,
        };
        // SAFETY: FMI strings are NULL or NUL-terminated.
        let name = unsafe { opt_str(instanceName) };
        let cname = std::ffi::CString::new(name.unwrap_or("(null)")).unwrap_or_default();
        let logger = Logger::new(callback, cname, loggingOn != 0);
        let fail = |msg: std::fmt::Arguments<'_>| {
            logger.log(Status::Error, format_args!("fmi2Instantiate: {msg}"));
            std::ptr::null_mut()
        };
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        if name.is_none() {
            return fail(format_args!("instanceName is NULL or not UTF-8"));
        }
        if fmuType != fmi2Type_fmi2CoSimulation {
            return fail(format_args!(
                "fmuType = {fmuType} (Model Exchange) is not supported; {CS_ONLY}"
            ));
        }
        // SAFETY: as above.
        let Some(guid) = (unsafe { opt_str(fmuGUID) }) else {
            return fail(format_args!("fmuGUID is NULL"));
        };
        let Some(model) = model_for_token(Version::Fmi2, guid) else {
            return fail(format_args!(
                "fmuGUID '{guid}' does not match any model of this binary: the modelDescription.xml and the binary come from different builds"
            ));
        };
        // SAFETY: as above.
        let resources = match unsafe { opt_str(fmuResourceLocation) } {
            None | Some("") => None,
            Some(uri) => match resource_dir_from_uri(uri) {
                Ok(p) => Some(p),
                Err(e) => {
                    logger.log(
                        Status::Warning,
                        format_args!("fmi2Instantiate: {e}; resources are unavailable"),
                    );
                    None
                }
            },
        };
        let inst = Box::new(Instance::new(Version::Fmi2, model, logger, resources));
        Box::into_raw(inst) as fmi2Component
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    // SAFETY: `c` is NULL or an instance of this library, freed once (FMI contract).
    guard((), || unsafe { ffi::free_instance(c) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetDebugLogging";
    // SAFETY: see `with_instance`; the categories array has `nCategories` entries.
    st(unsafe {
        with_instance(c, F, |inst| {
            ffi::set_debug_logging(inst, F, loggingOn != 0, nCategories, categories)
        })
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetupExperiment";
    // SAFETY: see `with_instance`.
    st(unsafe {
        with_instance(c, F, |inst| {
            if let Err(s) = inst.require(F, &[Phase::Instantiated]) {
                return s;
            }
            inst.setup_experiment(startTime, (stopTimeDefined != 0).then_some(stopTime))
        })
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2EnterInitializationMode";
    // SAFETY: see `with_instance`.
    st(unsafe { with_instance(c, F, |inst| inst.enter_initialization(F)) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2ExitInitializationMode";
    // SAFETY: see `with_instance`.
    st(unsafe { with_instance(c, F, |inst| inst.exit_initialization(F)) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2Terminate";
    // SAFETY: see `with_instance`.
    st(unsafe { with_instance(c, F, |inst| inst.terminate(F)) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    const F: &str = "fmi2Reset";
    // SAFETY: see `with_instance`.
    st(unsafe { with_instance(c, F, |inst| inst.reset(F)) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded FMI arguments.
    st(unsafe { get_num(c, "fmi2GetReal", vr, nvr, value, None, Access::Real, |x| x) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    let conv = |x: f64| x as fmi2Integer;
    // SAFETY: forwarded FMI arguments.
    st(unsafe {
        get_num(
            c,
            "fmi2GetInteger",
            vr,
            nvr,
            value,
            None,
            Access::IntegerOrEnum,
            conv,
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    let conv = |x: f64| (x != 0.0) as fmi2Boolean;
    // SAFETY: forwarded FMI arguments.
    st(unsafe {
        get_num(
            c,
            "fmi2GetBoolean",
            vr,
            nvr,
            value,
            None,
            Access::Boolean,
            conv,
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetString";
    // SAFETY: see `with_instance`; arrays of `nvr` elements.
    st(unsafe { with_instance(c, F, |inst| ffi::get_strings(inst, F, vr, nvr, value)) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded FMI arguments.
    st(unsafe { set_num(c, "fmi2SetReal", vr, nvr, value, None, Access::Real, |x| x) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    let conv = f64::from;
    // SAFETY: forwarded FMI arguments.
    st(unsafe {
        set_num(
            c,
            "fmi2SetInteger",
            vr,
            nvr,
            value,
            None,
            Access::IntegerOrEnum,
            conv,
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    let conv = |b: fmi2Boolean| if b != 0 { 1.0 } else { 0.0 };
    // SAFETY: forwarded FMI arguments.
    st(unsafe {
        set_num(
            c,
            "fmi2SetBoolean",
            vr,
            nvr,
            value,
            None,
            Access::Boolean,
            conv,
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetString";
    // SAFETY: see `with_instance`; arrays of `nvr` NUL-terminated strings.
    st(unsafe { with_instance(c, F, |inst| ffi::set_strings(inst, F, vr, nvr, value)) })
}

// ---- FMU state -----------------------------------------------------------------------

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    // SAFETY: see `with_instance`; `FMUstate` is NULL or a writable slot.
    st(unsafe { with_instance(c, F, |inst| ffi::get_state(inst, F, FMUstate)) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2SetFMUstate";
    // SAFETY: see `with_instance`; the state is used only if this instance owns it.
    st(unsafe { with_instance(c, F, |inst| ffi::set_state(inst, F, FMUstate)) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2FreeFMUstate";
    // SAFETY: see `with_instance`; only states owned by this instance are freed.
    st(unsafe { with_instance(c, F, |inst| ffi::free_state(inst, F, FMUstate)) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    // SAFETY: see `with_instance`; `size` is NULL or writable.
    st(unsafe { with_instance(c, F, |inst| ffi::state_size(inst, F, FMUstate, size)) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializeFMUstate";
    let buf = serializedState as *mut u8;
    // SAFETY: see `with_instance`; the buffer has `size` writable bytes.
    st(unsafe {
        with_instance(c, F, |inst| {
            ffi::serialize_state(inst, F, FMUstate, buf, size)
        })
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    let buf = serializedState as *const u8;
    // SAFETY: see `with_instance`; the buffer has `size` readable bytes.
    st(unsafe {
        with_instance(c, F, |inst| {
            ffi::deserialize_state(inst, F, buf, size, FMUstate)
        })
    })
}

// ---- Co-Simulation ------------------------------------------------------------------

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2DoStep";
    // SAFETY: see `with_instance`.
    st(unsafe {
        with_instance(c, F, |inst| {
            inst.do_step(F, currentCommunicationPoint, communicationStepSize)
        })
    })
}

/// # Safety
/// `value` is NULL or writable.
unsafe fn status_query<T>(
    c: C,
    func: &str,
    kind: fmi2StatusKind,
    value: *mut T,
    get: impl Fn(&Instance, fmi2StatusKind) -> Option<T>,
) -> fmi2Status {
    // SAFETY: see `with_instance`; `value` is checked for NULL.
    st(unsafe {
        with_instance(c, func, |inst| {
            if let Err(s) = inst.require(func, READABLE) {
                return s;
            }
            let Some(out) = value.as_mut() else {
                return null_arg(inst, func, "value");
            };
            match get(inst, kind) {
                Some(v) => {
                    *out = v;
                    Status::Ok
                }
                None => {
                    inst.logger.log(
                        Status::Discard,
                        format_args!("{func}: status kind {kind} is not available for this FMU"),
                    );
                    Status::Discard
                }
            }
        })
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    // SAFETY: forwarded FMI arguments.
    unsafe {
        status_query(c, "fmi2GetStatus", s, value, |inst, k| {
            (k == fmi2StatusKind_fmi2DoStepStatus).then_some(if inst.phase == Phase::Error {
                fmi2Status_fmi2Error
            } else {
                fmi2Status_fmi2OK
            })
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: forwarded FMI arguments.
    unsafe {
        status_query(c, "fmi2GetRealStatus", s, value, |inst, k| {
            (k == fmi2StatusKind_fmi2LastSuccessfulTime).then_some(inst.time)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: forwarded FMI arguments.
    unsafe { status_query(c, "fmi2GetIntegerStatus", s, value, |_, _| None) }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded FMI arguments.
    unsafe {
        status_query(c, "fmi2GetBooleanStatus", s, value, |inst, k| {
            (k == fmi2StatusKind_fmi2Terminated)
                .then_some((inst.phase == Phase::Terminated) as fmi2Boolean)
        })
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: forwarded FMI arguments.
    unsafe { status_query(c, "fmi2GetStringStatus", s, value, |_, _| None) }
}

// The signatures above must match the standard's headers exactly: checked against
// fmi-sys's bindings of them, which the tests build with its fmi2 feature.
// ---- What this FMU does not support -------------------------------------------------
// One table: the reason each function logs (and returns Error with) and its C signature;
// `unsupported_functions!` (src/fmi/mod.rs) writes the entry points.

unsupported_functions! {
    fmi2Status;
    "providesDirectionalDerivative is false" => {
        fmi2GetDirectionalDerivative(
            c: fmi2Component,
            _vUnknown_ref: *const fmi2ValueReference,
            _nUnknown: usize,
            _vKnown_ref: *const fmi2ValueReference,
            _nKnown: usize,
            _dvKnown: *const fmi2Real,
            _dvUnknown: *mut fmi2Real,
        );
    }
    CS_ONLY => {
        fmi2EnterEventMode(c: fmi2Component);
        fmi2NewDiscreteStates(c: fmi2Component, _info: *mut fmi2EventInfo);
        fmi2EnterContinuousTimeMode(c: fmi2Component);
        fmi2CompletedIntegratorStep(
            c: fmi2Component,
            _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
            _enterEventMode: *mut fmi2Boolean,
            _terminateSimulation: *mut fmi2Boolean,
        );
        fmi2SetTime(c: fmi2Component, _time: fmi2Real);
        fmi2SetContinuousStates(c: fmi2Component, _x: *const fmi2Real, _nx: usize);
        fmi2GetDerivatives(c: fmi2Component, _dx: *mut fmi2Real, _nx: usize);
        fmi2GetEventIndicators(c: fmi2Component, _ind: *mut fmi2Real, _ni: usize);
        fmi2GetContinuousStates(c: fmi2Component, _x: *mut fmi2Real, _nx: usize);
        fmi2GetNominalsOfContinuousStates(c: fmi2Component, _x_nominal: *mut fmi2Real, _nx: usize);
    }
    "canInterpolateInputs is false" => {
        fmi2SetRealInputDerivatives(
            c: fmi2Component,
            _vr: *const fmi2ValueReference,
            _nvr: usize,
            _order: *const fmi2Integer,
            _value: *const fmi2Real,
        );
    }
    "maxOutputDerivativeOrder is 0" => {
        fmi2GetRealOutputDerivatives(
            c: fmi2Component,
            _vr: *const fmi2ValueReference,
            _nvr: usize,
            _order: *const fmi2Integer,
            _value: *mut fmi2Real,
        );
    }
    "doStep never returns fmi2Pending" => {
        fmi2CancelStep(c: fmi2Component);
    }
}

#[cfg(test)]
mod signatures {
    use super::*;
    use fmi_sys::fmi2 as h;
    use std::mem::{align_of, offset_of, size_of};

    const _: () = {
        let _: h::fmi2GetTypesPlatformTYPE = Some(fmi2GetTypesPlatform);
        let _: h::fmi2GetVersionTYPE = Some(fmi2GetVersion);
        let _: h::fmi2SetDebugLoggingTYPE = Some(fmi2SetDebugLogging);
        let _: h::fmi2FreeInstanceTYPE = Some(fmi2FreeInstance);
        let _: h::fmi2SetupExperimentTYPE = Some(fmi2SetupExperiment);
        let _: h::fmi2EnterInitializationModeTYPE = Some(fmi2EnterInitializationMode);
        let _: h::fmi2ExitInitializationModeTYPE = Some(fmi2ExitInitializationMode);
        let _: h::fmi2TerminateTYPE = Some(fmi2Terminate);
        let _: h::fmi2ResetTYPE = Some(fmi2Reset);
        let _: h::fmi2GetRealTYPE = Some(fmi2GetReal);
        let _: h::fmi2GetIntegerTYPE = Some(fmi2GetInteger);
        let _: h::fmi2GetBooleanTYPE = Some(fmi2GetBoolean);
        let _: h::fmi2GetStringTYPE = Some(fmi2GetString);
        let _: h::fmi2SetRealTYPE = Some(fmi2SetReal);
        let _: h::fmi2SetIntegerTYPE = Some(fmi2SetInteger);
        let _: h::fmi2SetBooleanTYPE = Some(fmi2SetBoolean);
        let _: h::fmi2SetStringTYPE = Some(fmi2SetString);
        let _: h::fmi2GetFMUstateTYPE = Some(fmi2GetFMUstate);
        let _: h::fmi2SetFMUstateTYPE = Some(fmi2SetFMUstate);
        let _: h::fmi2FreeFMUstateTYPE = Some(fmi2FreeFMUstate);
        let _: h::fmi2SerializedFMUstateSizeTYPE = Some(fmi2SerializedFMUstateSize);
        let _: h::fmi2SerializeFMUstateTYPE = Some(fmi2SerializeFMUstate);
        let _: h::fmi2DeSerializeFMUstateTYPE = Some(fmi2DeSerializeFMUstate);
        let _: h::fmi2GetDirectionalDerivativeTYPE = Some(fmi2GetDirectionalDerivative);
        let _: h::fmi2EnterEventModeTYPE = Some(fmi2EnterEventMode);
        let _: h::fmi2EnterContinuousTimeModeTYPE = Some(fmi2EnterContinuousTimeMode);
        let _: h::fmi2CompletedIntegratorStepTYPE = Some(fmi2CompletedIntegratorStep);
        let _: h::fmi2SetTimeTYPE = Some(fmi2SetTime);
        let _: h::fmi2SetContinuousStatesTYPE = Some(fmi2SetContinuousStates);
        let _: h::fmi2GetDerivativesTYPE = Some(fmi2GetDerivatives);
        let _: h::fmi2GetEventIndicatorsTYPE = Some(fmi2GetEventIndicators);
        let _: h::fmi2GetContinuousStatesTYPE = Some(fmi2GetContinuousStates);
        let _: h::fmi2GetNominalsOfContinuousStatesTYPE = Some(fmi2GetNominalsOfContinuousStates);
        let _: h::fmi2SetRealInputDerivativesTYPE = Some(fmi2SetRealInputDerivatives);
        let _: h::fmi2GetRealOutputDerivativesTYPE = Some(fmi2GetRealOutputDerivatives);
        let _: h::fmi2DoStepTYPE = Some(fmi2DoStep);
        let _: h::fmi2CancelStepTYPE = Some(fmi2CancelStep);
        let _: h::fmi2GetStatusTYPE = Some(fmi2GetStatus);
        let _: h::fmi2GetRealStatusTYPE = Some(fmi2GetRealStatus);
        let _: h::fmi2GetIntegerStatusTYPE = Some(fmi2GetIntegerStatus);
        let _: h::fmi2GetBooleanStatusTYPE = Some(fmi2GetBooleanStatus);
        let _: h::fmi2GetStringStatusTYPE = Some(fmi2GetStringStatus);
    };

    #[test]
    fn instantiate_and_the_types_match_the_headers() {
        // the same signature, but for the nominal type of the callback struct
        let _: unsafe extern "C" fn(
            h::fmi2String,
            h::fmi2Type,
            h::fmi2String,
            h::fmi2String,
            *const fmi2CallbackFunctions,
            h::fmi2Boolean,
            h::fmi2Boolean,
        ) -> h::fmi2Component = fmi2Instantiate;
        let _: unsafe extern "C" fn(h::fmi2Component, *mut fmi2EventInfo) -> h::fmi2Status =
            fmi2NewDiscreteStates;
        // the same size, alignment and field offsets as the headers' structs
        macro_rules! same_layout {
            ($t:ident: $($f:ident),+) => {
                assert_eq!(size_of::<$t>(), size_of::<h::$t>(), stringify!($t));
                assert_eq!(align_of::<$t>(), align_of::<h::$t>(), stringify!($t));
                $(assert_eq!(offset_of!($t, $f), offset_of!(h::$t, $f), stringify!($f));)+
            };
        }
        same_layout!(fmi2CallbackFunctions: logger, allocateMemory, freeMemory, stepFinished,
            componentEnvironment);
        same_layout!(fmi2EventInfo: newDiscreteStatesNeeded, terminateSimulation,
            nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged,
            nextEventTimeDefined, nextEventTime);
        // the logger's type is the headers' own (a compile-time check)
        let ours: fmi2CallbackLogger = None;
        let _: h::fmi2CallbackLogger = ours;
        for (ours, theirs) in [
            (fmi2Status_fmi2OK, h::fmi2Status_fmi2OK),
            (fmi2Status_fmi2Warning, h::fmi2Status_fmi2Warning),
            (fmi2Status_fmi2Discard, h::fmi2Status_fmi2Discard),
            (fmi2Status_fmi2Error, h::fmi2Status_fmi2Error),
            (fmi2Status_fmi2Fatal, h::fmi2Status_fmi2Fatal),
            (fmi2Status_fmi2Pending, h::fmi2Status_fmi2Pending),
            (fmi2Type_fmi2ModelExchange, h::fmi2Type_fmi2ModelExchange),
            (fmi2Type_fmi2CoSimulation, h::fmi2Type_fmi2CoSimulation),
            (
                fmi2StatusKind_fmi2DoStepStatus,
                h::fmi2StatusKind_fmi2DoStepStatus,
            ),
            (
                fmi2StatusKind_fmi2PendingStatus,
                h::fmi2StatusKind_fmi2PendingStatus,
            ),
            (
                fmi2StatusKind_fmi2LastSuccessfulTime,
                h::fmi2StatusKind_fmi2LastSuccessfulTime,
            ),
            (
                fmi2StatusKind_fmi2Terminated,
                h::fmi2StatusKind_fmi2Terminated,
            ),
        ] {
            assert_eq!(ours, theirs);
        }
    }
}
