//! 10,000 instantiate/free cycles do not grow memory. In a test binary of its own, so that
//! no other test allocates in the same process while RSS is measured.

mod common;

use std::ptr::null_mut;

use common::*;
use fmi_sys::fmi2::*;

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
        let c = inst2(&b2, &u2, "cycle2");
        init2(&b2, c);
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
        let c = inst3(&b3, &u3, "cycle3", &log);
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
