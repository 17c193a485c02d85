//! The checks a byte-level fuzzer cannot get past, computed the way the format's
//! definition gives them (not with the library's own code), so that a mutated input is
//! sealed again and reaches the reader behind the check.

/// FNV-1a, 64 bits: the FMU state's checksum (over everything before it).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// A state body (without its checksum) with its FNV-1a appended.
pub fn sealed_state(mut body: Vec<u8>) -> Vec<u8> {
    let sum = fnv1a(&body);
    body.extend_from_slice(&sum.to_le_bytes());
    body
}
