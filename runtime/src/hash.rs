//! FNV-1a, the one non-cryptographic hash of the project: 64 bits for hash
//! tables of short names, 32 bits for the LM-E files' checksum.
//!
//! The keys hashed are the program's own names (or a file's bytes), so there
//! is no adversary to flood the tables; for such short keys SipHash's setup
//! costs more than the lookup.

use std::collections::HashMap;
use std::hash::BuildHasherDefault;

const OFFSET_64: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME_64: u64 = 0x0100_0000_01b3;
const OFFSET_32: u32 = 0x811c_9dc5;
const PRIME_32: u32 = 0x0100_0193;

/// FNV-1a, 64 bits, as a `Hasher` for tables of short names.
#[derive(Default, Clone, Copy)]
pub struct Fnv(u64);

impl std::hash::Hasher for Fnv {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        // `Default` is 0, not the offset basis, so that the hasher stays a
        // plain derive: the basis is taken on the first write.
        let mut h = if self.0 == 0 { OFFSET_64 } else { self.0 };
        for b in bytes {
            h ^= u64::from(*b);
            h = h.wrapping_mul(PRIME_64);
        }
        self.0 = h;
    }
}

/// A hash map with [`Fnv`] keys.
pub type FnvMap<K, V> = HashMap<K, V, BuildHasherDefault<Fnv>>;

/// FNV-1a, 64 bits, of `bytes` (a stable hash: the same on every machine
/// and every run, unlike std's).
pub fn fnv1a_64(bytes: &[u8]) -> u64 {
    let mut h = OFFSET_64;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(PRIME_64);
    }
    h
}

/// FNV-1a, 32 bits, of `bytes`.
pub fn fnv1a_32(bytes: &[u8]) -> u32 {
    let mut h = OFFSET_32;
    for &b in bytes {
        h ^= u32::from(b);
        h = h.wrapping_mul(PRIME_32);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::hash::Hasher;

    #[test]
    fn published_test_vectors() {
        // From the FNV reference (Fowler, Noll, Vo): "" and "a".
        assert_eq!(fnv1a_32(b""), 0x811c_9dc5);
        assert_eq!(fnv1a_32(b"a"), 0xe40c_292c);
        assert_eq!(fnv1a_64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a_64(b"a"), 0xaf63_dc4c_8601_ec8c);
        let mut h = Fnv::default();
        h.write(b"a");
        assert_eq!(h.finish(), 0xaf63_dc4c_8601_ec8c);
    }
}
