//! 10,000 instantiate/free cycles do not grow memory. In a test binary of its own, so that
//! no other test allocates in the same process while RSS is measured.

mod common;

use std::ptr::null_mut;

use common::*;
use fmi_sys::fmi2::*;

const OK: u32 = 0;

fn inst2(b: &Fmi2Binding, u: &Unpacked) -> fmi2Component {
    let n = cstr("cycle2");
    let g = cstr(&u.token);
    // SAFETY: valid NUL-terminated strings and a static callback struct.
    let c = unsafe {
        b.fmi2Instantiate(
            ptr(&n),
            fmi2Type_fmi2CoSimulation,
            ptr(&g),
            std::ptr::null(),
            callbacks2(),
            0,
            1,
        )
    };
    assert!(!c.is_null());
    c
}

fn inst3(b: &fmi_sys::fmi3::Fmi3Binding, u: &Unpacked, log: &Log3) -> fmi_sys::fmi3::fmi3Instance {
    let n = cstr("cycle3");
    let t = cstr(&u.token);
    // SAFETY: valid strings; `log` outlives the instance.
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
            env3(log),
            Some(log3),
            None,
        )
    };
    assert!(!c.is_null());
    c
}

fn rss_kib() -> u64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = s.lines().find(|l| l.starts_with("VmRSS:")).unwrap();
    line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

#[test]
fn instantiate_free_cycles_do_not_grow_memory() {
    let (b2, u2) = fmi2(MODEL);
    let (b3, u3) = fmi3(MODEL);
    let log = Log3::default();
    let cycle = |k: usize| {
        let c = inst2(&b2, &u2);
        // SAFETY: live instance.
        unsafe {
            assert_eq!(b2.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!(b2.fmi2EnterInitializationMode(c), OK);
            assert_eq!(b2.fmi2ExitInitializationMode(c), OK);
        }
        let mut st: fmi2FMUstate = null_mut();
        // SAFETY: live instances; states freed with their instance.
        unsafe {
            assert_eq!(b2.fmi2DoStep(c, 0.0, 1e-3, 1), OK);
            assert_eq!(b2.fmi2GetFMUstate(c, &mut st), OK);
            if k.is_multiple_of(2) {
                assert_eq!(b2.fmi2FreeFMUstate(c, &mut st), OK);
            }
            b2.fmi2FreeInstance(c);
        }
        let c = inst3(&b3, &u3, &log);
        // SAFETY: live instance.
        unsafe {
            assert_eq!(
                b3.fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
                OK
            );
            assert_eq!(b3.fmi3ExitInitializationMode(c), OK);
            b3.fmi3FreeInstance(c);
        }
    };
    for k in 0..1000 {
        cycle(k);
    }
    let before = rss_kib();
    for k in 0..10_000 {
        cycle(k);
    }
    let after = rss_kib();
    println!("RSS before {before} KiB, after 10000 cycles {after} KiB");
    assert!(
        after <= before + 1024,
        "RSS grew from {before} to {after} KiB"
    );
}
