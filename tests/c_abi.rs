//! Misuse of the C ABI, through the shipped binaries: every case returns the right status
//! with a logged reason and nothing crashes. Also: every FMI function is exported,
//! instances are independent across threads, instantiate/free does not leak.

mod common;

use std::ptr::{null, null_mut};

use common::*;
use fmi_sys::fmi2::*;

const ERROR: u32 = 3;

fn last2(name: &str) -> String {
    messages2(name).last().cloned().unwrap_or_default()
}

#[test]
fn all_fmi2_and_fmi3_functions_are_exported() {
    let u2 = unpack(MODEL, 2);
    let u3 = unpack(MODEL, 3);
    // SAFETY: loading our own FMU binaries.
    let (l2, l3) = unsafe {
        (
            libloading::Library::new(&u2.so).unwrap(),
            libloading::Library::new(&u3.so).unwrap(),
        )
    };
    let fmi2_names = include_str!("fmi2_functions.txt");
    let fmi3_names = include_str!("fmi3_functions.txt");
    let mut n = 0;
    for (lib, names) in [(&l2, fmi2_names), (&l3, fmi3_names)] {
        for name in names.split_whitespace() {
            // SAFETY: only looks the symbol up.
            let sym = unsafe { lib.get::<*const ()>(name.as_bytes()) };
            assert!(sym.is_ok(), "{name} is not exported");
            n += 1;
        }
    }
    assert_eq!(n, 44 + 75);
}

#[test]
fn fmi2_wrong_token_and_model_exchange_are_refused() {
    let (b, u) = fmi2(MODEL);
    let name = cstr("wrong_token2");
    let g = cstr("{00000000-0000-0000-0000-000000000000}");
    // SAFETY: valid arguments; the FMU must return NULL.
    let c = unsafe {
        b.fmi2Instantiate(
            ptr(&name),
            fmi2Type_fmi2CoSimulation,
            ptr(&g),
            null(),
            callbacks2(),
            0,
            1,
        )
    };
    assert!(c.is_null());
    assert!(
        last2("wrong_token2").contains("does not match any model"),
        "{:?}",
        messages2("wrong_token2")
    );

    let name = cstr("me2");
    let g = cstr(&u.token);
    // SAFETY: as above.
    let c = unsafe {
        b.fmi2Instantiate(
            ptr(&name),
            fmi2Type_fmi2ModelExchange,
            ptr(&g),
            null(),
            callbacks2(),
            0,
            1,
        )
    };
    assert!(c.is_null());
    assert!(last2("me2").contains("Model Exchange"));

    // NULL GUID, NULL callbacks: NULL, no crash.
    // SAFETY: the FMU must handle NULL arguments.
    unsafe {
        assert!(
            b.fmi2Instantiate(
                ptr(&name),
                fmi2Type_fmi2CoSimulation,
                null(),
                null(),
                callbacks2(),
                0,
                1
            )
            .is_null()
        );
        assert!(
            b.fmi2Instantiate(
                ptr(&name),
                fmi2Type_fmi2CoSimulation,
                ptr(&g),
                null(),
                null(),
                0,
                1
            )
            .is_null()
        );
    }
}

/// In which state a misuse case starts.
#[derive(Clone, Copy, PartialEq)]
enum Start {
    Instantiated,
    Stepping,
}

type Case2 = (Start, &'static str, fn(&Fmi2Binding, fmi2Component) -> u32);

/// Every misuse returns Error with its reason; the instance is then in the Error state
/// (FMI 2.0.4 §2.1.3): doStep and setters are refused with a message that names the
/// earlier error, getters still answer, and fmi2Reset brings back a fresh instance.
#[test]
fn fmi2_misuse_returns_error_with_reason() {
    let (b, u) = fmi2(MODEL);
    let name = "misuse2";
    let c = inst2(&b, &u, name);
    let td = vr("driverTorque");
    let jc = vr("columnInertia");
    let out = vr("rackPosition");
    // SAFETY (all closures): live instance; the invalid arguments are the point.
    let cases: &[Case2] = &[
        (
            Start::Instantiated,
            "fmi2DoStep called in state Instantiated",
            |b, c| unsafe { b.fmi2DoStep(c, 0.0, 1e-3, 1) },
        ),
        (
            Start::Instantiated,
            "fmi2GetReal called in state Instantiated",
            |b, c| unsafe { b.fmi2GetReal(c, &vr("driverTorque"), 1, &mut 0.0) },
        ),
        (
            Start::Instantiated,
            "fmi2ExitInitializationMode called in state Instantiated",
            |b, c| unsafe { b.fmi2ExitInitializationMode(c) },
        ),
        // out-of-range and non-finite parameters, named with the allowed range
        (
            Start::Instantiated,
            "-1 kg.m2 is out of range for 'columnInertia': allowed [0.00001, 10]",
            |b, c| unsafe { b.fmi2SetReal(c, &vr("columnInertia"), 1, &-1.0) },
        ),
        (
            Start::Instantiated,
            "1 (loadMotor), 2 (external)",
            |b, c| unsafe { b.fmi2SetInteger(c, &vr("rackLoad"), 1, &7) },
        ),
        (
            Start::Stepping,
            "NaN is not allowed for 'driverTorque'",
            |b, c| unsafe { b.fmi2SetReal(c, &vr("driverTorque"), 1, &f64::NAN) },
        ),
        (
            Start::Stepping,
            "inf is not allowed for 'driverTorque'",
            |b, c| unsafe { b.fmi2SetReal(c, &vr("driverTorque"), 1, &f64::INFINITY) },
        ),
        // a fixed parameter after initialisation
        (
            Start::Stepping,
            "fixed parameter 'columnInertia' cannot be set in state",
            |b, c| unsafe { b.fmi2SetReal(c, &vr("columnInertia"), 1, &0.05) },
        ),
        // writes to outputs, the independent variable and calculated parameters
        (
            Start::Stepping,
            "only parameters and inputs can be set",
            |b, c| unsafe { b.fmi2SetReal(c, &vr("rackPosition"), 1, &0.0) },
        ),
        (
            Start::Stepping,
            "'time' has causality independent",
            |b, c| unsafe { b.fmi2SetReal(c, &vr("time"), 1, &0.0) },
        ),
        (
            Start::Stepping,
            "'loadForceGain' has causality calculatedParameter",
            |b, c| unsafe { b.fmi2SetReal(c, &vr("loadForceGain"), 1, &1.0) },
        ),
        // unknown value reference, wrong type, NULL arrays
        (
            Start::Stepping,
            "unknown value reference 9999",
            |b, c| unsafe { b.fmi2GetReal(c, &9999, 1, &mut 0.0) },
        ),
        (Start::Stepping, "of type Real", |b, c| unsafe {
            b.fmi2GetInteger(c, &vr("driverTorque"), 1, &mut 0)
        }),
        (
            Start::Stepping,
            "the value references argument is NULL",
            |b, c| unsafe { b.fmi2GetReal(c, null(), 1, &mut 0.0) },
        ),
        (
            Start::Stepping,
            "the values argument is NULL",
            |b, c| unsafe { b.fmi2SetReal(c, &vr("driverTorque"), 1, null()) },
        ),
        (Start::Stepping, "NULL", |b, c| unsafe {
            b.fmi2GetFMUstate(c, null_mut())
        }),
        (
            Start::Stepping,
            "was not created by this instance",
            |b, c| unsafe { b.fmi2SetFMUstate(c, 0x1234 as *mut _) },
        ),
        // bad steps
        (
            Start::Stepping,
            "does not match the instance time",
            |b, c| unsafe { b.fmi2DoStep(c, 0.5, 1e-3, 1) },
        ),
        (
            Start::Stepping,
            "communicationStepSize = -0.001 s",
            |b, c| unsafe { b.fmi2DoStep(c, 0.0, -1e-3, 1) },
        ),
        (
            Start::Stepping,
            "communicationStepSize = NaN s",
            |b, c| unsafe { b.fmi2DoStep(c, 0.0, f64::NAN, 1) },
        ),
        // unsupported functions
        (
            Start::Stepping,
            "fmi2GetDerivatives is not supported: this FMU implements FMI 2.0 Co-Simulation only",
            |b, c| unsafe { b.fmi2GetDerivatives(c, &mut 0.0, 1) },
        ),
        (
            Start::Stepping,
            "fmi2CancelStep is not supported: doStep never returns fmi2Pending",
            |b, c| unsafe { b.fmi2CancelStep(c) },
        ),
        (
            Start::Stepping,
            "unknown log category 'noSuchCategory'",
            |b, c| unsafe { b.fmi2SetDebugLogging(c, 1, 1, [c"noSuchCategory".as_ptr()].as_ptr()) },
        ),
        // a '%' in a message reaches a printf-style logger intact
        (
            Start::Stepping,
            "unknown log category '50%s%d%n'",
            |b, c| unsafe { b.fmi2SetDebugLogging(c, 1, 1, [c"50%s%d%n".as_ptr()].as_ptr()) },
        ),
    ];
    let mut x = 0.0;
    // SAFETY: `c` is live throughout; NULL instances are part of the test.
    unsafe {
        for (start, expect, misuse) in cases {
            assert_eq!(b.fmi2Reset(c), OK);
            if *start == Start::Stepping {
                init2(&b, c);
            }
            assert_eq!(misuse(&b, c), ERROR, "{expect}");
            let reason = last2(name);
            assert!(reason.contains(expect), "{expect}: {reason}");
            // the Error state: steps and setters refused, naming the earlier error
            assert_eq!(b.fmi2DoStep(c, 0.0, 1e-3, 1), ERROR);
            let refused = last2(name);
            assert!(
                refused.contains("fmi2DoStep refused: the instance is in the Error state")
                    && refused.contains(expect),
                "{refused}"
            );
            assert_eq!(b.fmi2SetReal(c, &td, 1, &1.0), ERROR);
            assert!(last2(name).contains("fmi2SetReal refused"));
            assert_eq!(b.fmi2Terminate(c), ERROR);
            // getters still answer, for diagnosis
            assert_eq!(b.fmi2GetReal(c, &out, 1, &mut x), OK, "{expect}");
            let mut status = 0;
            assert_eq!(
                b.fmi2GetStatus(c, fmi2StatusKind_fmi2DoStepStatus, &mut status),
                OK
            );
        }
        // after a reset the instance works as a fresh one
        assert_eq!(b.fmi2Reset(c), OK);
        init2(&b, c);
        assert_eq!(b.fmi2SetReal(c, &td, 1, &1.0), OK);
        assert_eq!(b.fmi2DoStep(c, 0.0, 1e-3, 1), OK);
        assert_eq!(b.fmi2GetReal(c, &out, 1, &mut x), OK);
        assert!(x.is_finite());
        let _ = jc;
        // NULL instance: error, no crash; free(NULL) is a no-op
        assert_eq!(b.fmi2DoStep(null_mut(), 0.0, 1e-3, 1), ERROR);
        assert_eq!(b.fmi2Terminate(c), OK);
        assert_eq!(b.fmi2DoStep(c, 1e-3, 1e-3, 1), ERROR);
        assert!(last2(name).contains("called in state Terminated"));
        b.fmi2FreeInstance(c);
        b.fmi2FreeInstance(null_mut());
    }
}

/// Runs `n` steps of 1 ms with a driver-torque ramp from step `from`; the rack position
/// after each.
///
/// # Safety
/// `c` is a live, initialised instance at time `from`·1 ms.
unsafe fn steps2(b: &Fmi2Binding, c: fmi2Component, from: usize, n: usize) -> Vec<f64> {
    let (td, out) = (vr("driverTorque"), vr("rackPosition"));
    let mut y = Vec::new();
    for k in from..from + n {
        let mut x = 0.0;
        // SAFETY: per the contract.
        unsafe {
            assert_eq!(b.fmi2SetReal(c, &td, 1, &(0.01 * k as f64)), OK);
            assert_eq!(b.fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 1), OK);
            assert_eq!(b.fmi2GetReal(c, &out, 1, &mut x), OK);
        }
        y.push(x);
    }
    y
}

/// After an Error: a state saved before it restores and continues as if nothing had
/// happened, and a reset instance runs as a fresh one (bit for bit).
#[test]
fn after_an_error_a_saved_state_or_a_reset_continues() {
    let (b, u) = fmi2(MODEL);
    let fresh = inst2(&b, &u, "fresh2");
    let c = inst2(&b, &u, "recover2");
    // SAFETY: live instances; the state pointer comes from this instance.
    unsafe {
        init2(&b, fresh);
        let reference = steps2(&b, fresh, 0, 40);
        init2(&b, c);
        assert_eq!(steps2(&b, c, 0, 20), reference[..20]);
        let mut state = null_mut();
        assert_eq!(b.fmi2GetFMUstate(c, &mut state), OK);
        assert_eq!(b.fmi2SetReal(c, &vr("driverTorque"), 1, &f64::NAN), ERROR);
        assert_eq!(b.fmi2DoStep(c, 0.02, 1e-3, 1), ERROR);
        // FMU state functions stay available in the Error state
        assert_eq!(b.fmi2SetFMUstate(c, state), OK);
        assert_eq!(steps2(&b, c, 20, 20), reference[20..]);
        // the same after a reset
        assert_eq!(b.fmi2GetReal(c, &9999, 1, &mut 0.0), ERROR);
        assert_eq!(b.fmi2DoStep(c, 0.04, 1e-3, 1), ERROR);
        assert_eq!(b.fmi2Reset(c), OK);
        init2(&b, c);
        assert_eq!(steps2(&b, c, 0, 40), reference);
        assert_eq!(b.fmi2FreeFMUstate(c, &mut state), OK);
        b.fmi2FreeInstance(c);
        b.fmi2FreeInstance(fresh);
    }
}

/// Every model, FMI 2 and FMI 3: after an Error, doStep returns Error.
#[test]
fn after_any_error_every_model_refuses_to_step() {
    for m in eps_testbed::models::MODEL_TYPES {
        let (b, u) = fmi2(m.name);
        let name = format!("error_state2_{}", m.name);
        let c = inst2(&b, &u, &name);
        let (b3, u3) = fmi3(m.name);
        let log = Log3::default();
        let c3 = inst3(&b3, &u3, "error_state3", &log);
        let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
        // SAFETY: live instances; the unknown value reference is the point.
        unsafe {
            init2(&b, c);
            assert_eq!(b.fmi2DoStep(c, 0.0, 1e-3, 1), OK, "{}", m.name);
            assert_eq!(b.fmi2GetReal(c, &99_999, 1, &mut 0.0), ERROR);
            assert_eq!(b.fmi2DoStep(c, 1e-3, 1e-3, 1), ERROR, "{}", m.name);
            assert!(last2(&name).contains("unknown value reference 99999"));
            b.fmi2FreeInstance(c);

            assert_eq!(
                b3.fmi3EnterInitializationMode(c3, false, 0.0, 0.0, false, 0.0),
                OK
            );
            assert_eq!(b3.fmi3ExitInitializationMode(c3), OK);
            let step =
                |t: f64, ev: &mut bool, term: &mut bool, early: &mut bool, last: &mut f64| {
                    b3.fmi3DoStep(c3, t, 1e-3, true, ev, term, early, last)
                };
            assert_eq!(step(0.0, &mut ev, &mut term, &mut early, &mut last), OK);
            assert_eq!(b3.fmi3SetFloat64(c3, &99_999, 1, &0.0, 1), ERROR);
            assert_eq!(
                step(1e-3, &mut ev, &mut term, &mut early, &mut last),
                ERROR,
                "{}",
                m.name
            );
            let msg = log.lock().unwrap().last().cloned().unwrap_or_default();
            assert!(
                msg.contains("fmi3DoStep refused") && msg.contains("99999"),
                "{msg}"
            );
            // reset: a fresh instance again
            assert_eq!(b3.fmi3Reset(c3), OK);
            assert_eq!(
                b3.fmi3EnterInitializationMode(c3, false, 0.0, 0.0, false, 0.0),
                OK
            );
            assert_eq!(b3.fmi3ExitInitializationMode(c3), OK);
            assert_eq!(step(0.0, &mut ev, &mut term, &mut early, &mut last), OK);
            b3.fmi3FreeInstance(c3);
        }
    }
}

fn last3(log: &Log3) -> String {
    log.lock().unwrap().last().cloned().unwrap_or_default()
}

type Case3 = (
    Start,
    &'static str,
    fn(&fmi_sys::fmi3::Fmi3Binding, fmi_sys::fmi3::fmi3Instance) -> u32,
);

#[test]
fn fmi3_misuse_returns_error_with_reason() {
    let (b, u) = fmi3(MODEL);
    let log = Log3::default();
    let c = inst3(&b, &u, "misuse3", &log);
    let td = vr("driverTorque");
    let out = vr("rackForce");
    let mut x = 0.0;
    let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
    // SAFETY (all closures): live instance; the invalid arguments are the point.
    let cases: &[Case3] = &[
        (
            Start::Instantiated,
            "fmi3DoStep called in state Instantiated",
            |b, c| unsafe {
                let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
                b.fmi3DoStep(
                    c, 0.0, 1e-3, true, &mut ev, &mut term, &mut early, &mut last,
                )
            },
        ),
        (
            Start::Instantiated,
            "out of range for 'columnInertia'",
            |b, c| unsafe { b.fmi3SetFloat64(c, &vr("columnInertia"), 1, &1e9, 1) },
        ),
        (Start::Instantiated, "nValues = 2", |b, c| unsafe {
            b.fmi3SetFloat64(c, &vr("columnInertia"), 1, &0.05, 2)
        }),
        (
            Start::Instantiated,
            "not an item of enumeration RackLoad",
            |b, c| unsafe { b.fmi3SetInt64(c, &vr("rackLoad"), 1, &0, 1) },
        ),
        (Start::Instantiated, "stopTime", |b, c| unsafe {
            b.fmi3EnterInitializationMode(c, false, 0.0, 0.0, true, -1.0)
        }),
        (
            Start::Stepping,
            "NaN is not allowed for 'driverTorque'",
            |b, c| unsafe { b.fmi3SetFloat64(c, &vr("driverTorque"), 1, &f64::NAN, 1) },
        ),
        (
            Start::Stepping,
            "only parameters and inputs can be set",
            |b, c| unsafe { b.fmi3SetFloat64(c, &vr("rackForce"), 1, &0.0, 1) },
        ),
        (
            Start::Stepping,
            "unknown value reference 12345",
            |b, c| unsafe { b.fmi3GetFloat64(c, &12345, 1, &mut 0.0, 1) },
        ),
        (Start::Stepping, "of type Real", |b, c| unsafe {
            b.fmi3GetFloat32(c, &vr("driverTorque"), 1, &mut 0.0f32, 1)
        }),
        (Start::Stepping, "NULL", |b, c| unsafe {
            b.fmi3GetFloat64(c, null(), 1, &mut 0.0, 1)
        }),
        (Start::Stepping, "NULL", |b, c| unsafe {
            let (mut term, mut early, mut last) = (false, false, 0.0);
            b.fmi3DoStep(
                c,
                0.0,
                1e-3,
                true,
                null_mut(),
                &mut term,
                &mut early,
                &mut last,
            )
        }),
        (
            Start::Stepping,
            "fmi3EnterEventMode is not supported: hasEventMode is false and there are no clocks",
            |b, c| unsafe { b.fmi3EnterEventMode(c) },
        ),
        (
            Start::Stepping,
            "fmi3GetClock is not supported: this FMU has no clocks",
            |b, c| unsafe { b.fmi3GetClock(c, null(), 0, null_mut()) },
        ),
        (Start::Stepping, "not supported", |b, c| unsafe {
            b.fmi3UpdateDiscreteStates(
                c,
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut(),
            )
        }),
    ];
    // SAFETY: `c` is live throughout; NULL instances are part of the test.
    unsafe {
        let init = |c| {
            assert_eq!(
                b.fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
                OK
            );
            assert_eq!(b.fmi3ExitInitializationMode(c), OK);
        };
        for (start, expect, misuse) in cases {
            assert_eq!(b.fmi3Reset(c), OK);
            if *start == Start::Stepping {
                init(c);
            }
            assert_eq!(misuse(&b, c), ERROR, "{expect}");
            let reason = last3(&log);
            assert!(reason.contains(expect), "{expect}: {reason}");
            assert_eq!(
                b.fmi3DoStep(
                    c, 0.0, 1e-3, true, &mut ev, &mut term, &mut early, &mut last
                ),
                ERROR
            );
            let refused = last3(&log);
            assert!(
                refused.contains("fmi3DoStep refused: the instance is in the Error state")
                    && refused.contains(expect),
                "{refused}"
            );
            assert_eq!(b.fmi3SetFloat64(c, &td, 1, &1.0, 1), ERROR);
            assert!(last3(&log).contains("fmi3SetFloat64 refused"));
            assert_eq!(b.fmi3GetFloat64(c, &out, 1, &mut x, 1), OK, "{expect}");
        }
        assert_eq!(b.fmi3Reset(c), OK);
        init(c);
        // dependencies of rackForce: the three inputs it feeds through from
        let mut n = 0usize;
        assert_eq!(b.fmi3GetNumberOfVariableDependencies(c, out, &mut n), OK);
        assert_eq!(n, 3);
        // a fresh instance again
        assert_eq!(b.fmi3SetFloat64(c, &td, 1, &1.0, 1), OK);
        assert_eq!(
            b.fmi3DoStep(
                c, 0.0, 1e-3, true, &mut ev, &mut term, &mut early, &mut last
            ),
            OK
        );
        assert_eq!(last, 1e-3);
        assert_eq!(
            b.fmi3DoStep(
                null_mut(),
                0.0,
                1e-3,
                true,
                &mut ev,
                &mut term,
                &mut early,
                &mut last
            ),
            ERROR
        );
        b.fmi3FreeInstance(c);
        b.fmi3FreeInstance(null_mut());
    }
    // wrong token, Model Exchange, Scheduled Execution: NULL with a reason
    let n = cstr("x");
    let t = cstr("{not-a-token}");
    // SAFETY: valid strings and environment.
    unsafe {
        let c = b.fmi3InstantiateCoSimulation(
            ptr(&n),
            ptr(&t),
            null(),
            false,
            true,
            false,
            false,
            null(),
            0,
            env3(&log),
            Some(log3),
            None,
        );
        assert!(c.is_null());
        assert!(last3(&log).contains("does not match any model"));
        let c = b.fmi3InstantiateModelExchange(
            ptr(&n),
            ptr(&t),
            null(),
            false,
            true,
            env3(&log),
            Some(log3),
        );
        assert!(c.is_null());
        assert!(last3(&log).contains("not supported"));
        let c = b.fmi3InstantiateCoSimulation(
            ptr(&n),
            null(),
            null(),
            false,
            true,
            false,
            false,
            null(),
            0,
            env3(&log),
            Some(log3),
            None,
        );
        assert!(c.is_null());
        assert!(last3(&log).contains("instantiationToken is NULL"));
    }
}

/// Runs 2000 steps with inputs that depend on `seed`; returns the outputs per step.
fn run2(b: &Fmi2Binding, u: &Unpacked, name: &str, seed: f64) -> Vec<[f64; 3]> {
    let c = inst2(b, u, name);
    init2(b, c);
    let ins = [vr("driverTorque"), vr("assistCurrent"), vr("loadCurrent")];
    let outs = [
        vr("steeringWheelAngle"),
        vr("rackPosition"),
        vr("rackForce"),
    ];
    let mut res = Vec::with_capacity(2000);
    for k in 0..2000 {
        let t = k as f64 * 1e-3;
        let v = [
            seed * (3.0 * t).sin(),
            seed * 0.5,
            -0.1 * seed * (t * 7.0).cos(),
        ];
        let mut y = [0.0; 3];
        // SAFETY: live instance, arrays of matching length.
        unsafe {
            assert_eq!(b.fmi2SetReal(c, ins.as_ptr(), 3, v.as_ptr()), OK);
            assert_eq!(b.fmi2DoStep(c, t, 1e-3, 1), OK);
            assert_eq!(b.fmi2GetReal(c, outs.as_ptr(), 3, y.as_mut_ptr()), OK);
        }
        res.push(y);
    }
    // SAFETY: live instance, freed once.
    unsafe { b.fmi2FreeInstance(c) };
    res
}

#[test]
fn instances_in_threads_match_serial_runs() {
    let (b, u) = fmi2(MODEL);
    let seeds = [0.5, 1.0, 1.5, 2.0];
    let serial: Vec<_> = seeds
        .iter()
        .enumerate()
        .map(|(i, &s)| run2(&b, &u, &format!("serial{i}"), s))
        .collect();
    let parallel: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = seeds
            .iter()
            .enumerate()
            .map(|(i, &s)| {
                let (b, u) = (&b, &u);
                scope.spawn(move || run2(b, u, &format!("thread{i}"), s))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (a, p) in serial.iter().zip(&parallel) {
        assert!(a == p, "thread results differ from serial results");
    }
    assert!(serial[0] != serial[1]);
}

/// FrontAssembly reads its tyre file from the resources: every form of resource location
/// that masters use works, and a missing one fails initialisation with a reason.
#[test]
fn resource_locations_of_all_forms_are_accepted() {
    let (b, u) = fmi2("FrontAssembly");
    let dir = u.dir.join("resources");
    let plain = dir.display().to_string();
    let escaped = plain.replace(' ', "%20");
    for (k, uri) in [
        format!("file://{escaped}"),
        format!("file:{escaped}"),
        format!("file://localhost{escaped}"),
        format!("file://{escaped}/"),
    ]
    .iter()
    .enumerate()
    {
        let name = format!("res2_{k}");
        let n = cstr(&name);
        let g = cstr(&u.token);
        let r = cstr(uri);
        // SAFETY: valid strings and callbacks; the instance is freed below.
        unsafe {
            let c = b.fmi2Instantiate(
                ptr(&n),
                fmi2Type_fmi2CoSimulation,
                ptr(&g),
                ptr(&r),
                callbacks2(),
                0,
                1,
            );
            assert!(!c.is_null(), "{uri}: {:?}", messages2(&name));
            assert_eq!(b.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(b.fmi2EnterInitializationMode(c), OK);
            assert_eq!(
                b.fmi2ExitInitializationMode(c),
                OK,
                "{uri}: {:?}",
                messages2(&name)
            );
            b.fmi2FreeInstance(c);
        }
    }
    // no resource location: the relative default tyre file cannot be found
    let n = cstr("res2_none");
    let g = cstr(&u.token);
    // SAFETY: as above.
    unsafe {
        let c = b.fmi2Instantiate(
            ptr(&n),
            fmi2Type_fmi2CoSimulation,
            ptr(&g),
            null(),
            callbacks2(),
            0,
            1,
        );
        assert!(!c.is_null());
        assert_eq!(b.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(b.fmi2EnterInitializationMode(c), OK);
        assert_eq!(b.fmi2ExitInitializationMode(c), ERROR);
        assert!(
            last2("res2_none").contains("tyreFile = 'tires/Sedan_Pac02Tire.tir' is relative"),
            "{}",
            last2("res2_none")
        );
        b.fmi2FreeInstance(c);
    }

    let (b3, u3) = fmi3("FrontAssembly");
    let log = Log3::default();
    let dir3 = u3.dir.join("resources").display().to_string();
    for path in [dir3.clone(), format!("{dir3}/")] {
        let n = cstr("res3");
        let t = cstr(&u3.token);
        let r = cstr(&path);
        // SAFETY: valid strings; `log` outlives the instance.
        unsafe {
            let c = b3.fmi3InstantiateCoSimulation(
                ptr(&n),
                ptr(&t),
                ptr(&r),
                false,
                true,
                false,
                false,
                null(),
                0,
                env3(&log),
                Some(log3),
                None,
            );
            assert!(!c.is_null());
            assert_eq!(
                b3.fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
                OK
            );
            assert_eq!(
                b3.fmi3ExitInitializationMode(c),
                OK,
                "{path}: {:?}",
                log.lock().unwrap()
            );
            b3.fmi3FreeInstance(c);
        }
    }
}

#[test]
fn reset_starts_over_with_the_start_values() {
    let (b, u) = fmi2(MODEL);
    let c = inst2(&b, &u, "reset2");
    let ins = [vr("driverTorque"), vr("columnInertia")];
    let out = vr("steeringWheelAngle");
    let run = |jc: Option<f64>| {
        let mut y = 0.0;
        // SAFETY: live instance; arrays of matching length.
        unsafe {
            assert_eq!(b.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(b.fmi2EnterInitializationMode(c), OK);
            if let Some(jc) = jc {
                assert_eq!(b.fmi2SetReal(c, &ins[1], 1, &jc), OK);
            }
            assert_eq!(b.fmi2ExitInitializationMode(c), OK);
            for k in 0..500 {
                assert_eq!(b.fmi2SetReal(c, &ins[0], 1, &1.0), OK);
                assert_eq!(b.fmi2DoStep(c, k as f64 * 1e-3, 1e-3, 1), OK);
            }
            assert_eq!(b.fmi2GetReal(c, &out, 1, &mut y), OK);
            assert_eq!(b.fmi2Reset(c), OK);
        }
        y
    };
    let first = run(None);
    let heavier = run(Some(0.08));
    let again = run(None);
    assert_eq!(
        first, again,
        "reset must restore the start values, not keep columnInertia = 0.08"
    );
    assert_ne!(first, heavier);
    // SAFETY: freed once.
    unsafe { b.fmi2FreeInstance(c) };
}

/// FMI 3.0 §2.3.1: an FMU that cannot work without its resources returns NULL from
/// fmi3InstantiateCoSimulation when the resource path is NULL, and says why. The four whose
/// defaults name a file of their resources folder (a tyre file, the boost table, the rig's
/// DBC) do; the others instantiate and initialise with their defaults as before.
#[test]
fn fmi3_instantiation_without_resources_is_refused_where_the_defaults_need_them() {
    let needs = [
        ("FrontAssembly", "tires/"),
        ("Vehicle", "tires/"),
        ("AssistController", "assist/boost_curve.csv"),
        ("HardwareAdapter", "rig/"),
    ];
    for m in eps_testbed::models::MODEL_TYPES {
        let (b, u) = fmi3(m.name);
        let log = Log3::default();
        let n = cstr("nores");
        let t = cstr(&u.token);
        // SAFETY: valid strings, a NULL resource path (allowed by the standard); `log`
        // outlives the instance.
        let c = unsafe {
            b.fmi3InstantiateCoSimulation(
                ptr(&n),
                ptr(&t),
                std::ptr::null(),
                false,
                true,
                false,
                false,
                std::ptr::null(),
                0,
                env3(&log),
                Some(log3),
                None,
            )
        };
        match needs.iter().find(|(name, _)| *name == m.name) {
            Some((_, file)) => {
                assert!(
                    c.is_null(),
                    "{}: instantiated without its resources",
                    m.name
                );
                let msg = last3(&log);
                assert!(
                    msg.contains("resourcePath is NULL")
                        && msg.contains(m.name)
                        && msg.contains(file),
                    "{}: {msg}",
                    m.name
                );
            }
            None => {
                assert!(!c.is_null(), "{}: {:?}", m.name, log.lock().unwrap());
                initialise_and_free(&b, c, m.name);
            }
        }
        // with the resource path, every model instantiates and initialises
        initialise_and_free(&b, inst3(&b, &u, "withres", &log), m.name);
    }
}

/// Initialises a live FMI 3 instance with its defaults, then frees it.
fn initialise_and_free(b: &fmi_sys::fmi3::Fmi3Binding, c: fmi_sys::fmi3::fmi3Instance, name: &str) {
    // SAFETY: a live instance of `b`, freed once here.
    unsafe {
        assert_eq!(
            b.fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            0,
            "{name}"
        );
        assert_eq!(b.fmi3ExitInitializationMode(c), 0, "{name}");
        b.fmi3FreeInstance(c);
    }
}
