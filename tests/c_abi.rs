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

#[test]
fn fmi2_misuse_returns_error_with_reason() {
    let (b, u) = fmi2(MODEL);
    let name = "misuse2";
    let c = inst2(&b, &u, name);
    let td = vr("driverTorque");
    let mut x = 0.0;
    // SAFETY: every call gets a live instance; the invalid arguments are the point.
    unsafe {
        // wrong call order
        assert_eq!(b.fmi2DoStep(c, 0.0, 1e-3, 1), ERROR);
        assert!(
            last2(name).contains("fmi2DoStep called in state Instantiated"),
            "{}",
            last2(name)
        );
        assert_eq!(b.fmi2GetReal(c, &td, 1, &mut x), ERROR);
        assert!(last2(name).contains("fmi2GetReal called in state Instantiated"));
        assert_eq!(b.fmi2ExitInitializationMode(c), ERROR);
        // out-of-range and non-finite parameters, named with the allowed range
        let jc = vr("columnInertia");
        assert_eq!(b.fmi2SetReal(c, &jc, 1, &-1.0), ERROR);
        assert!(
            last2(name).contains("-1")
                && last2(name).contains("columnInertia")
                && last2(name).contains("allowed [0.00001, 10]"),
            "{}",
            last2(name)
        );
        let load = vr("rackLoad");
        assert_eq!(b.fmi2SetInteger(c, &load, 1, &7), ERROR);
        assert!(
            last2(name).contains("loadMotor") && last2(name).contains("external"),
            "{}",
            last2(name)
        );
        init2(&b, c);
        // NaN and infinite inputs
        assert_eq!(b.fmi2SetReal(c, &td, 1, &f64::NAN), ERROR);
        assert!(
            last2(name).contains("NaN is not allowed for 'driverTorque'"),
            "{}",
            last2(name)
        );
        assert_eq!(b.fmi2SetReal(c, &td, 1, &f64::INFINITY), ERROR);
        assert!(last2(name).contains("inf"));
        // a fixed parameter after initialisation
        assert_eq!(b.fmi2SetReal(c, &jc, 1, &0.05), ERROR);
        assert!(
            last2(name).contains("cannot be set in state"),
            "{}",
            last2(name)
        );
        // writes to outputs and to the independent variable
        let out = vr("rackPosition");
        assert_eq!(b.fmi2SetReal(c, &out, 1, &0.0), ERROR);
        assert!(last2(name).contains("only parameters and inputs can be set"));
        let t = vr("time");
        assert_eq!(b.fmi2SetReal(c, &t, 1, &0.0), ERROR);
        let gain = vr("loadForceGain");
        assert_eq!(b.fmi2SetReal(c, &gain, 1, &1.0), ERROR);
        assert!(
            last2(name).contains("'loadForceGain' has causality calculatedParameter"),
            "{}",
            last2(name)
        );
        // unknown value reference, wrong type
        let bad = 9999;
        assert_eq!(b.fmi2GetReal(c, &bad, 1, &mut x), ERROR);
        assert!(last2(name).contains("unknown value reference 9999"));
        let mut i = 0;
        assert_eq!(b.fmi2GetInteger(c, &td, 1, &mut i), ERROR);
        assert!(last2(name).contains("of type Real"));
        // NULL arrays
        assert_eq!(b.fmi2GetReal(c, null(), 1, &mut x), ERROR);
        assert!(last2(name).contains("the value references argument is NULL"));
        assert_eq!(b.fmi2SetReal(c, &td, 1, null()), ERROR);
        assert!(last2(name).contains("the values argument is NULL"));
        assert_eq!(b.fmi2GetFMUstate(c, null_mut()), ERROR);
        assert_eq!(b.fmi2SetFMUstate(c, 0x1234 as *mut _), ERROR);
        assert!(last2(name).contains("was not created by this instance"));
        // bad steps
        assert_eq!(b.fmi2DoStep(c, 0.5, 1e-3, 1), ERROR);
        assert!(last2(name).contains("does not match the instance time"));
        assert_eq!(b.fmi2DoStep(c, 0.0, -1e-3, 1), ERROR);
        assert_eq!(b.fmi2DoStep(c, 0.0, f64::NAN, 1), ERROR);
        // unsupported functions
        assert_eq!(b.fmi2GetDerivatives(c, &mut x, 1), ERROR);
        assert!(last2(name).contains("not supported"));
        assert_eq!(
            b.fmi2SetDebugLogging(c, 1, 1, [c"noSuchCategory".as_ptr()].as_ptr()),
            ERROR
        );
        assert!(last2(name).contains("unknown log category 'noSuchCategory'"));
        // a '%' in a message reaches a printf-style logger intact
        let s = cstr("50%s%d%n");
        assert_eq!(b.fmi2SetDebugLogging(c, 1, 1, [s.as_ptr()].as_ptr()), ERROR);
        assert!(
            last2(name).contains("unknown log category '50%s%d%n'"),
            "{}",
            last2(name)
        );
        // the instance still works after all that
        assert_eq!(b.fmi2SetReal(c, &td, 1, &1.0), OK);
        assert_eq!(b.fmi2DoStep(c, 0.0, 1e-3, 1), OK);
        assert_eq!(b.fmi2GetReal(c, &out, 1, &mut x), OK);
        assert!(x.is_finite());
        // NULL instance: error, no crash; free(NULL) is a no-op
        assert_eq!(b.fmi2DoStep(null_mut(), 0.0, 1e-3, 1), ERROR);
        assert_eq!(b.fmi2Terminate(c), OK);
        assert_eq!(b.fmi2DoStep(c, 1e-3, 1e-3, 1), ERROR);
        b.fmi2FreeInstance(c);
        b.fmi2FreeInstance(null_mut());
    }
}

fn last3(log: &Log3) -> String {
    log.lock().unwrap().last().cloned().unwrap_or_default()
}

#[test]
fn fmi3_misuse_returns_error_with_reason() {
    let (b, u) = fmi3(MODEL);
    let log = Log3::default();
    let c = inst3(&b, &u, "misuse3", &log);
    let td = vr("driverTorque");
    let mut x = 0.0;
    let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
    // SAFETY: every call gets a live instance; the invalid arguments are the point.
    unsafe {
        assert_eq!(
            b.fmi3DoStep(
                c, 0.0, 1e-3, true, &mut ev, &mut term, &mut early, &mut last
            ),
            ERROR
        );
        assert!(
            last3(&log).contains("fmi3DoStep called in state Instantiated"),
            "{}",
            last3(&log)
        );
        let jc = vr("columnInertia");
        assert_eq!(b.fmi3SetFloat64(c, &jc, 1, &1e9, 1), ERROR);
        assert!(last3(&log).contains("out of range for 'columnInertia'"));
        assert_eq!(b.fmi3SetFloat64(c, &jc, 1, &0.05, 2), ERROR);
        assert!(last3(&log).contains("nValues = 2"));
        let load = vr("rackLoad");
        assert_eq!(b.fmi3SetInt64(c, &load, 1, &0, 1), ERROR);
        assert!(last3(&log).contains("not an item of enumeration RackLoad"));
        assert_eq!(
            b.fmi3EnterInitializationMode(c, false, 0.0, 0.0, true, -1.0),
            ERROR
        );
        assert!(last3(&log).contains("stopTime"));
        assert_eq!(
            b.fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            OK
        );
        assert_eq!(b.fmi3ExitInitializationMode(c), OK);
        assert_eq!(b.fmi3SetFloat64(c, &td, 1, &f64::NAN, 1), ERROR);
        assert!(last3(&log).contains("NaN is not allowed for 'driverTorque'"));
        let out = vr("rackForce");
        assert_eq!(b.fmi3SetFloat64(c, &out, 1, &0.0, 1), ERROR);
        assert!(last3(&log).contains("only parameters and inputs can be set"));
        let bad = 12345;
        assert_eq!(b.fmi3GetFloat64(c, &bad, 1, &mut x, 1), ERROR);
        assert!(last3(&log).contains("unknown value reference 12345"));
        let mut f = 0.0f32;
        assert_eq!(b.fmi3GetFloat32(c, &td, 1, &mut f, 1), ERROR);
        assert!(last3(&log).contains("of type Real"));
        assert_eq!(b.fmi3GetFloat64(c, null(), 1, &mut x, 1), ERROR);
        assert!(last3(&log).contains("NULL"));
        assert_eq!(
            b.fmi3DoStep(
                c,
                0.0,
                1e-3,
                true,
                null_mut(),
                &mut term,
                &mut early,
                &mut last
            ),
            ERROR
        );
        assert_eq!(b.fmi3EnterEventMode(c), ERROR);
        assert!(last3(&log).contains("not supported"));
        assert_eq!(
            b.fmi3UpdateDiscreteStates(
                c,
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut()
            ),
            ERROR
        );
        // dependencies of rackForce: the three inputs it feeds through from
        let mut n = 0usize;
        assert_eq!(b.fmi3GetNumberOfVariableDependencies(c, out, &mut n), OK);
        assert_eq!(n, 3);
        // still usable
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
