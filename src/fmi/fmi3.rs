//! FMI 3.0 C entry points (Co-Simulation; Model-Exchange and Scheduled-Execution
//! functions report that they are not supported).
#![allow(non_snake_case)]
#![allow(clippy::missing_safety_doc)]
#![allow(clippy::too_many_arguments)]

use std::ffi::c_char;

use super::fmi3_types::*;

use super::ffi::{self, arr_mut, get_num, null_arg, set_num};
use super::instance::{Access, Instance};
use super::logger::{Callback, Logger, opt_str};
use super::phase::{Phase, READABLE, Version};
use super::{Status, guard, model_for_token, with_instance};
use crate::variables::Causality;

type I = fmi3Instance;

fn st(s: Status) -> fmi3Status {
    s as fmi3Status
}

/// nValues differs from nValueReferences (all variables are scalars).
fn count_mismatch(c: I, func: &str, n_values: usize, nvr: usize) -> fmi3Status {
    // SAFETY: `c` comes from the importer (NULL or an instance of this library).
    st(unsafe {
        with_instance(c, func, |inst| {
            inst.error(format_args!(
                "{func}: nValues = {n_values} differs from nValueReferences = {nvr}"
            ))
        })
    })
}

fn unsupported(c: I, func: &str, why: &str) -> fmi3Status {
    // SAFETY: `c` comes from the importer (NULL or an instance of this library).
    st(unsafe { ffi::unsupported(c, func, why) })
}

const CS_ONLY: &str = "this FMU implements FMI 3.0 Co-Simulation only";
const NO_EVENT_MODE: &str = "hasEventMode is false and there are no clocks";

#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

fn log_only(
    env: fmi3InstanceEnvironment,
    cb: fmi3LogMessageCallback,
    name: fmi3String,
    msg: std::fmt::Arguments<'_>,
) {
    // SAFETY: FMI strings are NULL or NUL-terminated.
    let n = unsafe { opt_str(name) }.unwrap_or("(null)");
    let logger = Logger::new(
        Callback::Fmi3 { logger: cb, env },
        std::ffi::CString::new(n).unwrap_or_default(),
        true,
    );
    logger.log(Status::Error, msg);
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
) -> fmi3Instance {
    guard(std::ptr::null_mut(), || {
        log_only(
            instanceEnvironment,
            logMessage,
            instanceName,
            format_args!("fmi3InstantiateModelExchange is not supported: {CS_ONLY}"),
        );
        std::ptr::null_mut()
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _clockUpdate: fmi3ClockUpdateCallback,
    _lockPreemption: fmi3LockPreemptionCallback,
    _unlockPreemption: fmi3UnlockPreemptionCallback,
) -> fmi3Instance {
    guard(std::ptr::null_mut(), || {
        log_only(
            instanceEnvironment,
            logMessage,
            instanceName,
            format_args!("fmi3InstantiateScheduledExecution is not supported: {CS_ONLY}"),
        );
        std::ptr::null_mut()
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    _earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    _nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: fmi3LogMessageCallback,
    _intermediateUpdate: fmi3IntermediateUpdateCallback,
) -> fmi3Instance {
    guard(std::ptr::null_mut(), || {
        // SAFETY: FMI strings are NULL or NUL-terminated.
        let name = unsafe { opt_str(instanceName) };
        let cname = std::ffi::CString::new(name.unwrap_or("(null)")).unwrap_or_default();
        let callback = Callback::Fmi3 {
            logger: logMessage,
            env: instanceEnvironment,
        };
        let logger = Logger::new(callback, cname, loggingOn);
        let fail = |msg: std::fmt::Arguments<'_>| {
            logger.log(
                Status::Error,
                format_args!("fmi3InstantiateCoSimulation: {msg}"),
            );
            std::ptr::null_mut()
        };
        if name.is_none() {
            return fail(format_args!("instanceName is NULL or not UTF-8"));
        }
        if eventModeUsed {
            return fail(format_args!("eventModeUsed = true, but {NO_EVENT_MODE}"));
        }
        // SAFETY: as above.
        let Some(token) = (unsafe { opt_str(instantiationToken) }) else {
            return fail(format_args!("instantiationToken is NULL"));
        };
        let Some(model) = model_for_token(Version::Fmi3, token) else {
            return fail(format_args!(
                "instantiationToken '{token}' does not match any model of this binary: the modelDescription.xml and the binary come from different builds"
            ));
        };
        // FMI 3 resource paths are native paths, with or without a trailing separator.
        // SAFETY: as above.
        let resources = unsafe { opt_str(resourcePath) }
            .filter(|p| !p.is_empty())
            .map(std::path::PathBuf::from);
        // FMI 3.0 §2.3.1: an FMU that cannot work without its resources returns NULL
        if resources.is_none() && model.defaults_need_resources {
            let files: Vec<&str> = model.resources.iter().map(|(path, _)| *path).collect();
            return fail(format_args!(
                "resourcePath is NULL or empty, but {}'s default parameters name files of its resources folder ({}); give the FMU's resources folder",
                model.name,
                files.join(", ")
            ));
        }
        let inst = Box::new(Instance::new(Version::Fmi3, model, logger, resources));
        Box::into_raw(inst) as fmi3Instance
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    // SAFETY: `instance` is NULL or an instance of this library, freed once (FMI contract).
    guard((), || unsafe { ffi::free_instance(instance) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    const F: &str = "fmi3SetDebugLogging";
    // SAFETY: see `with_instance`; `categories` has `nCategories` entries.
    st(unsafe {
        with_instance(instance, F, |inst| {
            ffi::set_debug_logging(inst, F, loggingOn, nCategories, categories)
        })
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    _toleranceDefined: fmi3Boolean,
    _tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3EnterInitializationMode";
    // SAFETY: see `with_instance`.
    st(unsafe {
        with_instance(instance, F, |inst| {
            if let Err(s) = inst.require(F, &[Phase::Instantiated]) {
                return s;
            }
            let s = inst.setup_experiment(startTime, stopTimeDefined.then_some(stopTime));
            if s != Status::Ok {
                return s;
            }
            inst.enter_initialization(F)
        })
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3ExitInitializationMode";
    // SAFETY: see `with_instance`.
    st(unsafe { with_instance(instance, F, |inst| inst.exit_initialization(F)) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3Terminate";
    // SAFETY: see `with_instance`.
    st(unsafe { with_instance(instance, F, |inst| inst.terminate(F)) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    const F: &str = "fmi3Reset";
    // SAFETY: see `with_instance`.
    st(unsafe { with_instance(instance, F, |inst| inst.reset(F)) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded FMI arguments.
    st(unsafe {
        get_num(
            instance,
            "fmi3GetFloat64",
            valueReferences,
            nValueReferences,
            values,
            Some(nValues),
            Access::Real,
            |x| x,
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Float64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded FMI arguments.
    st(unsafe {
        set_num(
            instance,
            "fmi3SetFloat64",
            valueReferences,
            nValueReferences,
            values,
            Some(nValues),
            Access::Real,
            |x| x,
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded FMI arguments.
    st(unsafe {
        get_num(
            instance,
            "fmi3GetInt32",
            valueReferences,
            nValueReferences,
            values,
            Some(nValues),
            Access::Integer,
            |x| x as i32,
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt32(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int32,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded FMI arguments.
    st(unsafe {
        set_num(
            instance,
            "fmi3SetInt32",
            valueReferences,
            nValueReferences,
            values,
            Some(nValues),
            Access::Integer,
            f64::from,
        )
    })
}

/// Enumerations are read and written as Int64 in FMI 3.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded FMI arguments.
    st(unsafe {
        get_num(
            instance,
            "fmi3GetInt64",
            valueReferences,
            nValueReferences,
            values,
            Some(nValues),
            Access::Enumeration,
            |x| x as i64,
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetInt64(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Int64,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded FMI arguments.
    st(unsafe {
        set_num(
            instance,
            "fmi3SetInt64",
            valueReferences,
            nValueReferences,
            values,
            Some(nValues),
            Access::Enumeration,
            |x| x as f64,
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded FMI arguments.
    st(unsafe {
        get_num(
            instance,
            "fmi3GetBoolean",
            valueReferences,
            nValueReferences,
            values,
            Some(nValues),
            Access::Boolean,
            |x| x != 0.0,
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBoolean(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3Boolean,
    nValues: usize,
) -> fmi3Status {
    // A C caller may pass any byte as a bool: read bytes, not Rust bools.
    // SAFETY: forwarded FMI arguments; fmi3Boolean is one byte.
    st(unsafe {
        set_num(
            instance,
            "fmi3SetBoolean",
            valueReferences,
            nValueReferences,
            values as *const u8,
            Some(nValues),
            Access::Boolean,
            |b| {
                if b != 0 { 1.0 } else { 0.0 }
            },
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3String,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetString";
    if nValues != nValueReferences {
        return count_mismatch(instance, F, nValues, nValueReferences);
    }
    // SAFETY: see `with_instance`; arrays of `nValueReferences` elements.
    st(unsafe {
        with_instance(instance, F, |inst| {
            ffi::get_strings(inst, F, valueReferences, nValueReferences, values)
        })
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3String,
    nValues: usize,
) -> fmi3Status {
    const F: &str = "fmi3SetString";
    if nValues != nValueReferences {
        return count_mismatch(instance, F, nValues, nValueReferences);
    }
    // SAFETY: see `with_instance`; arrays of `nValueReferences` NUL-terminated strings.
    st(unsafe {
        with_instance(instance, F, |inst| {
            ffi::set_strings(inst, F, valueReferences, nValueReferences, values)
        })
    })
}

/// Getters and setters of types no variable of these models has: any value reference is
/// an error naming the variable's real type; an empty request succeeds.
macro_rules! unused_type_accessors {
    ($( $get:ident, $set:ident, $t:ty; )*) => {$(
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $get(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *mut $t,
            nValues: usize,
        ) -> fmi3Status {
            // SAFETY: forwarded FMI arguments.
            st(unsafe { get_num(instance, stringify!($get), valueReferences, nValueReferences, values, Some(nValues), Access::Unused, |_| Default::default()) })
        }

        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $set(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: *const $t,
            nValues: usize,
        ) -> fmi3Status {
            // SAFETY: forwarded FMI arguments.
            st(unsafe { set_num(instance, stringify!($set), valueReferences, nValueReferences, values, Some(nValues), Access::Unused, |_| 0.0) })
        }
    )*};
}

unused_type_accessors! {
    fmi3GetFloat32, fmi3SetFloat32, fmi3Float32;
    fmi3GetInt8, fmi3SetInt8, fmi3Int8;
    fmi3GetUInt8, fmi3SetUInt8, fmi3UInt8;
    fmi3GetInt16, fmi3SetInt16, fmi3Int16;
    fmi3GetUInt16, fmi3SetUInt16, fmi3UInt16;
    fmi3GetUInt32, fmi3SetUInt32, fmi3UInt32;
    fmi3GetUInt64, fmi3SetUInt64, fmi3UInt64;
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *mut usize,
    values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded FMI arguments; nothing is written (no Binary variables).
    st(unsafe {
        get_num(
            instance,
            "fmi3GetBinary",
            valueReferences,
            nValueReferences,
            values,
            Some(nValues),
            Access::Unused,
            |_| std::ptr::null(),
        )
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *const usize,
    values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded FMI arguments; no Binary variables exist, so nothing is read.
    st(unsafe {
        set_num(
            instance,
            "fmi3SetBinary",
            valueReferences,
            nValueReferences,
            values,
            Some(nValues),
            Access::Unused,
            |_| 0.0,
        )
    })
}

/// The declared direct dependencies of an output, as value references.
fn output_dependencies(
    inst: &Instance,
    func: &str,
    vr: fmi3ValueReference,
) -> Result<Vec<u32>, Status> {
    let m = inst.model_type;
    match m.variables.get(vr as usize) {
        Some(v) if v.causality == Causality::Output => Ok(v
            .depends_on
            .iter()
            .filter_map(|d| m.var_index(d))
            .map(|i| i as u32)
            .collect()),
        Some(v) => Err(inst.error(format_args!(
            "{func}: '{}' (value reference {vr}) is not an output; dependencies are declared for outputs only",
            v.name
        ))),
        None => Err(inst.error(format_args!("{func}: unknown value reference {vr}"))),
    }
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    valueReference: fmi3ValueReference,
    nDependencies: *mut usize,
) -> fmi3Status {
    const F: &str = "fmi3GetNumberOfVariableDependencies";
    // SAFETY: see `with_instance`; `nDependencies` is checked for NULL.
    st(unsafe {
        with_instance(instance, F, |inst| {
            if let Err(s) = inst.require(F, READABLE) {
                return s;
            }
            let Some(out) = nDependencies.as_mut() else {
                return null_arg(inst, F, "nDependencies");
            };
            match output_dependencies(inst, F, valueReference) {
                Ok(d) => {
                    *out = d.len();
                    Status::Ok
                }
                Err(s) => s,
            }
        })
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    dependent: fmi3ValueReference,
    elementIndicesOfDependent: *mut usize,
    independents: *mut fmi3ValueReference,
    elementIndicesOfIndependents: *mut usize,
    dependencyKinds: *mut fmi3DependencyKind,
    nDependencies: usize,
) -> fmi3Status {
    const F: &str = "fmi3GetVariableDependencies";
    // SAFETY: see `with_instance`; each array has `nDependencies` writable elements.
    st(unsafe {
        with_instance(instance, F, |inst| {
            if let Err(s) = inst.require(F, READABLE) {
                return s;
            }
            let deps = match output_dependencies(inst, F, dependent) {
                Ok(d) => d,
                Err(s) => return s,
            };
            if deps.len() != nDependencies {
                return inst.error(format_args!(
                    "{F}: nDependencies = {nDependencies}, but the variable has {}",
                    deps.len()
                ));
            }
            let (Some(e1), Some(ind), Some(e2), Some(kinds)) = (
                arr_mut(elementIndicesOfDependent, nDependencies),
                arr_mut(independents, nDependencies),
                arr_mut(elementIndicesOfIndependents, nDependencies),
                arr_mut(dependencyKinds, nDependencies),
            ) else {
                return null_arg(inst, F, "an output array");
            };
            for (i, d) in deps.iter().enumerate() {
                e1[i] = 0;
                ind[i] = *d;
                e2[i] = 0;
                kinds[i] = fmi3DependencyKind_fmi3Dependent;
            }
            Status::Ok
        })
    })
}

// ---- FMU state -----------------------------------------------------------------------

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3GetFMUState";
    // SAFETY: see `with_instance`; `FMUState` is NULL or a writable slot.
    st(unsafe { with_instance(instance, F, |inst| ffi::get_state(inst, F, FMUState)) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3SetFMUState";
    // SAFETY: see `with_instance`; the state is used only if this instance owns it.
    st(unsafe { with_instance(instance, F, |inst| ffi::set_state(inst, F, FMUState)) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3FreeFMUState";
    // SAFETY: see `with_instance`; only states owned by this instance are freed.
    st(unsafe { with_instance(instance, F, |inst| ffi::free_state(inst, F, FMUState)) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    const F: &str = "fmi3SerializedFMUStateSize";
    // SAFETY: see `with_instance`; `size` is NULL or writable.
    st(unsafe { with_instance(instance, F, |inst| ffi::state_size(inst, F, FMUState, size)) })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    const F: &str = "fmi3SerializeFMUState";
    // SAFETY: see `with_instance`; the buffer has `size` writable bytes.
    st(unsafe {
        with_instance(instance, F, |inst| {
            ffi::serialize_state(inst, F, FMUState, serializedState, size)
        })
    })
}

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    const F: &str = "fmi3DeserializeFMUState";
    // SAFETY: see `with_instance`; the buffer has `size` readable bytes.
    st(unsafe {
        with_instance(instance, F, |inst| {
            ffi::deserialize_state(inst, F, serializedState, size, FMUState)
        })
    })
}

// ---- Co-Simulation ------------------------------------------------------------------

#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    const F: &str = "fmi3DoStep";
    // SAFETY: see `with_instance`; the four output pointers are checked for NULL.
    st(unsafe {
        with_instance(instance, F, |inst| {
            if eventHandlingNeeded.is_null()
                || terminateSimulation.is_null()
                || earlyReturn.is_null()
                || lastSuccessfulTime.is_null()
            {
                return null_arg(
                    inst,
                    F,
                    "eventHandlingNeeded/terminateSimulation/earlyReturn/lastSuccessfulTime",
                );
            }
            let s = inst.do_step(F, currentCommunicationPoint, communicationStepSize);
            *eventHandlingNeeded = false;
            *terminateSimulation = false;
            *earlyReturn = false;
            *lastSuccessfulTime = inst.time;
            s
        })
    })
}

// The signatures above and the types of fmi3_types.rs must match the standard's headers
// exactly: checked against fmi-sys's bindings of them, which the tests build.
// ---- What this FMU does not support -------------------------------------------------
// One table: the reason each function logs (and returns Error with) and its C signature;
// `unsupported_functions!` (src/fmi/mod.rs) writes the entry points.

unsupported_functions! {
    fmi3Status;
    NO_EVENT_MODE => {
        fmi3EnterEventMode(instance: fmi3Instance);
        fmi3EvaluateDiscreteStates(instance: fmi3Instance);
        fmi3UpdateDiscreteStates(
            instance: fmi3Instance,
            _discreteStatesNeedUpdate: *mut fmi3Boolean,
            _terminateSimulation: *mut fmi3Boolean,
            _nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
            _valuesOfContinuousStatesChanged: *mut fmi3Boolean,
            _nextEventTimeDefined: *mut fmi3Boolean,
            _nextEventTime: *mut fmi3Float64,
        );
        fmi3EnterStepMode(instance: fmi3Instance);
    }
    "this FMU has no clocks" => {
        fmi3GetClock(
            instance: fmi3Instance,
            _valueReferences: *const fmi3ValueReference,
            _nValueReferences: usize,
            _values: *mut fmi3Clock,
        );
        fmi3SetClock(
            instance: fmi3Instance,
            _valueReferences: *const fmi3ValueReference,
            _nValueReferences: usize,
            _values: *const fmi3Clock,
        );
        fmi3GetIntervalDecimal(
            instance: fmi3Instance,
            _valueReferences: *const fmi3ValueReference,
            _nValueReferences: usize,
            _intervals: *mut fmi3Float64,
            _qualifiers: *mut fmi3IntervalQualifier,
        );
        fmi3GetIntervalFraction(
            instance: fmi3Instance,
            _valueReferences: *const fmi3ValueReference,
            _nValueReferences: usize,
            _counters: *mut fmi3UInt64,
            _resolutions: *mut fmi3UInt64,
            _qualifiers: *mut fmi3IntervalQualifier,
        );
        fmi3GetShiftDecimal(
            instance: fmi3Instance,
            _valueReferences: *const fmi3ValueReference,
            _nValueReferences: usize,
            _shifts: *mut fmi3Float64,
        );
        fmi3GetShiftFraction(
            instance: fmi3Instance,
            _valueReferences: *const fmi3ValueReference,
            _nValueReferences: usize,
            _counters: *mut fmi3UInt64,
            _resolutions: *mut fmi3UInt64,
        );
        fmi3SetIntervalDecimal(
            instance: fmi3Instance,
            _valueReferences: *const fmi3ValueReference,
            _nValueReferences: usize,
            _intervals: *const fmi3Float64,
        );
        fmi3SetIntervalFraction(
            instance: fmi3Instance,
            _valueReferences: *const fmi3ValueReference,
            _nValueReferences: usize,
            _counters: *const fmi3UInt64,
            _resolutions: *const fmi3UInt64,
        );
        fmi3SetShiftDecimal(
            instance: fmi3Instance,
            _valueReferences: *const fmi3ValueReference,
            _nValueReferences: usize,
            _shifts: *const fmi3Float64,
        );
        fmi3SetShiftFraction(
            instance: fmi3Instance,
            _valueReferences: *const fmi3ValueReference,
            _nValueReferences: usize,
            _counters: *const fmi3UInt64,
            _resolutions: *const fmi3UInt64,
        );
    }
    "providesDirectionalDerivatives is false" => {
        fmi3GetDirectionalDerivative(
            instance: fmi3Instance,
            _unknowns: *const fmi3ValueReference,
            _nUnknowns: usize,
            _knowns: *const fmi3ValueReference,
            _nKnowns: usize,
            _seed: *const fmi3Float64,
            _nSeed: usize,
            _sensitivity: *mut fmi3Float64,
            _nSensitivity: usize,
        );
    }
    "providesAdjointDerivatives is false" => {
        fmi3GetAdjointDerivative(
            instance: fmi3Instance,
            _unknowns: *const fmi3ValueReference,
            _nUnknowns: usize,
            _knowns: *const fmi3ValueReference,
            _nKnowns: usize,
            _seed: *const fmi3Float64,
            _nSeed: usize,
            _sensitivity: *mut fmi3Float64,
            _nSensitivity: usize,
        );
    }
    "this FMU has no structural parameters" => {
        fmi3EnterConfigurationMode(instance: fmi3Instance);
        fmi3ExitConfigurationMode(instance: fmi3Instance);
    }
    CS_ONLY => {
        fmi3EnterContinuousTimeMode(instance: fmi3Instance);
        fmi3CompletedIntegratorStep(
            instance: fmi3Instance,
            _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
            _enterEventMode: *mut fmi3Boolean,
            _terminateSimulation: *mut fmi3Boolean,
        );
        fmi3SetTime(instance: fmi3Instance, _time: fmi3Float64);
        fmi3SetContinuousStates(
            instance: fmi3Instance,
            _continuousStates: *const fmi3Float64,
            _nContinuousStates: usize,
        );
        fmi3GetContinuousStateDerivatives(
            instance: fmi3Instance,
            _derivatives: *mut fmi3Float64,
            _nContinuousStates: usize,
        );
        fmi3GetEventIndicators(
            instance: fmi3Instance,
            _eventIndicators: *mut fmi3Float64,
            _nEventIndicators: usize,
        );
        fmi3GetContinuousStates(
            instance: fmi3Instance,
            _continuousStates: *mut fmi3Float64,
            _nContinuousStates: usize,
        );
        fmi3GetNominalsOfContinuousStates(
            instance: fmi3Instance,
            _nominals: *mut fmi3Float64,
            _nContinuousStates: usize,
        );
        fmi3GetNumberOfEventIndicators(instance: fmi3Instance, _nEventIndicators: *mut usize);
        fmi3GetNumberOfContinuousStates(instance: fmi3Instance, _nContinuousStates: *mut usize);
        fmi3ActivateModelPartition(
            instance: fmi3Instance,
            _clockReference: fmi3ValueReference,
            _activationTime: fmi3Float64,
        );
    }
    "maxOutputDerivativeOrder is 0" => {
        fmi3GetOutputDerivatives(
            instance: fmi3Instance,
            _valueReferences: *const fmi3ValueReference,
            _nValueReferences: usize,
            _orders: *const fmi3Int32,
            _values: *mut fmi3Float64,
            _nValues: usize,
        );
    }
}

#[cfg(test)]
mod signatures {
    use super::*;
    use fmi_sys::fmi3 as h;
    use std::mem::{align_of, size_of};

    const _: () = {
        let _: h::fmi3GetVersionTYPE = Some(fmi3GetVersion);
        let _: h::fmi3SetDebugLoggingTYPE = Some(fmi3SetDebugLogging);
        let _: h::fmi3InstantiateModelExchangeTYPE = Some(fmi3InstantiateModelExchange);
        let _: h::fmi3InstantiateCoSimulationTYPE = Some(fmi3InstantiateCoSimulation);
        let _: h::fmi3InstantiateScheduledExecutionTYPE = Some(fmi3InstantiateScheduledExecution);
        let _: h::fmi3FreeInstanceTYPE = Some(fmi3FreeInstance);
        let _: h::fmi3EnterInitializationModeTYPE = Some(fmi3EnterInitializationMode);
        let _: h::fmi3ExitInitializationModeTYPE = Some(fmi3ExitInitializationMode);
        let _: h::fmi3EnterEventModeTYPE = Some(fmi3EnterEventMode);
        let _: h::fmi3TerminateTYPE = Some(fmi3Terminate);
        let _: h::fmi3ResetTYPE = Some(fmi3Reset);
        let _: h::fmi3GetFloat32TYPE = Some(fmi3GetFloat32);
        let _: h::fmi3GetFloat64TYPE = Some(fmi3GetFloat64);
        let _: h::fmi3GetInt8TYPE = Some(fmi3GetInt8);
        let _: h::fmi3GetUInt8TYPE = Some(fmi3GetUInt8);
        let _: h::fmi3GetInt16TYPE = Some(fmi3GetInt16);
        let _: h::fmi3GetUInt16TYPE = Some(fmi3GetUInt16);
        let _: h::fmi3GetInt32TYPE = Some(fmi3GetInt32);
        let _: h::fmi3GetUInt32TYPE = Some(fmi3GetUInt32);
        let _: h::fmi3GetInt64TYPE = Some(fmi3GetInt64);
        let _: h::fmi3GetUInt64TYPE = Some(fmi3GetUInt64);
        let _: h::fmi3GetBooleanTYPE = Some(fmi3GetBoolean);
        let _: h::fmi3GetStringTYPE = Some(fmi3GetString);
        let _: h::fmi3GetBinaryTYPE = Some(fmi3GetBinary);
        let _: h::fmi3GetClockTYPE = Some(fmi3GetClock);
        let _: h::fmi3SetFloat32TYPE = Some(fmi3SetFloat32);
        let _: h::fmi3SetFloat64TYPE = Some(fmi3SetFloat64);
        let _: h::fmi3SetInt8TYPE = Some(fmi3SetInt8);
        let _: h::fmi3SetUInt8TYPE = Some(fmi3SetUInt8);
        let _: h::fmi3SetInt16TYPE = Some(fmi3SetInt16);
        let _: h::fmi3SetUInt16TYPE = Some(fmi3SetUInt16);
        let _: h::fmi3SetInt32TYPE = Some(fmi3SetInt32);
        let _: h::fmi3SetUInt32TYPE = Some(fmi3SetUInt32);
        let _: h::fmi3SetInt64TYPE = Some(fmi3SetInt64);
        let _: h::fmi3SetUInt64TYPE = Some(fmi3SetUInt64);
        let _: h::fmi3SetBooleanTYPE = Some(fmi3SetBoolean);
        let _: h::fmi3SetStringTYPE = Some(fmi3SetString);
        let _: h::fmi3SetBinaryTYPE = Some(fmi3SetBinary);
        let _: h::fmi3SetClockTYPE = Some(fmi3SetClock);
        let _: h::fmi3GetNumberOfVariableDependenciesTYPE =
            Some(fmi3GetNumberOfVariableDependencies);
        let _: h::fmi3GetVariableDependenciesTYPE = Some(fmi3GetVariableDependencies);
        let _: h::fmi3GetFMUStateTYPE = Some(fmi3GetFMUState);
        let _: h::fmi3SetFMUStateTYPE = Some(fmi3SetFMUState);
        let _: h::fmi3FreeFMUStateTYPE = Some(fmi3FreeFMUState);
        let _: h::fmi3SerializedFMUStateSizeTYPE = Some(fmi3SerializedFMUStateSize);
        let _: h::fmi3SerializeFMUStateTYPE = Some(fmi3SerializeFMUState);
        let _: h::fmi3DeserializeFMUStateTYPE = Some(fmi3DeserializeFMUState);
        let _: h::fmi3GetDirectionalDerivativeTYPE = Some(fmi3GetDirectionalDerivative);
        let _: h::fmi3GetAdjointDerivativeTYPE = Some(fmi3GetAdjointDerivative);
        let _: h::fmi3EnterConfigurationModeTYPE = Some(fmi3EnterConfigurationMode);
        let _: h::fmi3ExitConfigurationModeTYPE = Some(fmi3ExitConfigurationMode);
        let _: h::fmi3GetIntervalDecimalTYPE = Some(fmi3GetIntervalDecimal);
        let _: h::fmi3GetIntervalFractionTYPE = Some(fmi3GetIntervalFraction);
        let _: h::fmi3GetShiftDecimalTYPE = Some(fmi3GetShiftDecimal);
        let _: h::fmi3GetShiftFractionTYPE = Some(fmi3GetShiftFraction);
        let _: h::fmi3SetIntervalDecimalTYPE = Some(fmi3SetIntervalDecimal);
        let _: h::fmi3SetIntervalFractionTYPE = Some(fmi3SetIntervalFraction);
        let _: h::fmi3SetShiftDecimalTYPE = Some(fmi3SetShiftDecimal);
        let _: h::fmi3SetShiftFractionTYPE = Some(fmi3SetShiftFraction);
        let _: h::fmi3EvaluateDiscreteStatesTYPE = Some(fmi3EvaluateDiscreteStates);
        let _: h::fmi3UpdateDiscreteStatesTYPE = Some(fmi3UpdateDiscreteStates);
        let _: h::fmi3EnterContinuousTimeModeTYPE = Some(fmi3EnterContinuousTimeMode);
        let _: h::fmi3CompletedIntegratorStepTYPE = Some(fmi3CompletedIntegratorStep);
        let _: h::fmi3SetTimeTYPE = Some(fmi3SetTime);
        let _: h::fmi3SetContinuousStatesTYPE = Some(fmi3SetContinuousStates);
        let _: h::fmi3GetContinuousStateDerivativesTYPE = Some(fmi3GetContinuousStateDerivatives);
        let _: h::fmi3GetEventIndicatorsTYPE = Some(fmi3GetEventIndicators);
        let _: h::fmi3GetContinuousStatesTYPE = Some(fmi3GetContinuousStates);
        let _: h::fmi3GetNominalsOfContinuousStatesTYPE = Some(fmi3GetNominalsOfContinuousStates);
        let _: h::fmi3GetNumberOfEventIndicatorsTYPE = Some(fmi3GetNumberOfEventIndicators);
        let _: h::fmi3GetNumberOfContinuousStatesTYPE = Some(fmi3GetNumberOfContinuousStates);
        let _: h::fmi3EnterStepModeTYPE = Some(fmi3EnterStepMode);
        let _: h::fmi3GetOutputDerivativesTYPE = Some(fmi3GetOutputDerivatives);
        let _: h::fmi3DoStepTYPE = Some(fmi3DoStep);
        let _: h::fmi3ActivateModelPartitionTYPE = Some(fmi3ActivateModelPartition);
    };

    /// Every type of fmi3_types.rs is the header's: the same type (a type mismatch does not
    /// compile), so also of the same size and alignment.
    #[test]
    fn the_types_are_the_headers() {
        let _: [h::fmi3Instance; 0] = [] as [fmi3Instance; 0];
        let _: [h::fmi3InstanceEnvironment; 0] = [] as [fmi3InstanceEnvironment; 0];
        let _: [h::fmi3FMUState; 0] = [] as [fmi3FMUState; 0];
        let _: [h::fmi3ValueReference; 0] = [] as [fmi3ValueReference; 0];
        let _: [h::fmi3Float32; 0] = [] as [fmi3Float32; 0];
        let _: [h::fmi3Float64; 0] = [] as [fmi3Float64; 0];
        let _: [h::fmi3Int8; 0] = [] as [fmi3Int8; 0];
        let _: [h::fmi3UInt8; 0] = [] as [fmi3UInt8; 0];
        let _: [h::fmi3Int16; 0] = [] as [fmi3Int16; 0];
        let _: [h::fmi3UInt16; 0] = [] as [fmi3UInt16; 0];
        let _: [h::fmi3Int32; 0] = [] as [fmi3Int32; 0];
        let _: [h::fmi3UInt32; 0] = [] as [fmi3UInt32; 0];
        let _: [h::fmi3Int64; 0] = [] as [fmi3Int64; 0];
        let _: [h::fmi3UInt64; 0] = [] as [fmi3UInt64; 0];
        let _: [h::fmi3Boolean; 0] = [] as [fmi3Boolean; 0];
        let _: [h::fmi3Char; 0] = [] as [fmi3Char; 0];
        let _: [h::fmi3String; 0] = [] as [fmi3String; 0];
        let _: [h::fmi3Byte; 0] = [] as [fmi3Byte; 0];
        let _: [h::fmi3Binary; 0] = [] as [fmi3Binary; 0];
        let _: [h::fmi3Clock; 0] = [] as [fmi3Clock; 0];
        let _: [h::fmi3Status; 0] = [] as [fmi3Status; 0];
        let _: [h::fmi3DependencyKind; 0] = [] as [fmi3DependencyKind; 0];
        let _: [h::fmi3IntervalQualifier; 0] = [] as [fmi3IntervalQualifier; 0];
        let _: [h::fmi3LogMessageCallback; 0] = [] as [fmi3LogMessageCallback; 0];
        let _: [h::fmi3ClockUpdateCallback; 0] = [] as [fmi3ClockUpdateCallback; 0];
        let _: [h::fmi3IntermediateUpdateCallback; 0] = [] as [fmi3IntermediateUpdateCallback; 0];
        let _: [h::fmi3LockPreemptionCallback; 0] = [] as [fmi3LockPreemptionCallback; 0];
        let _: [h::fmi3UnlockPreemptionCallback; 0] = [] as [fmi3UnlockPreemptionCallback; 0];
        assert_eq!(
            fmi3DependencyKind_fmi3Dependent,
            h::fmi3DependencyKind_fmi3Dependent
        );
        assert_eq!(size_of::<fmi3Boolean>(), size_of::<h::fmi3Boolean>());
        assert_eq!(align_of::<fmi3Float64>(), align_of::<h::fmi3Float64>());
    }
}
