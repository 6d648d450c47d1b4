//! The `.traj` reader on arbitrary text: no panic; an accepted table writes
//! back to a text that reads as the same table, and errors name a line of
//! the text.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lm::traj::TrajTable;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match TrajTable::parse(text) {
        Ok(t) => assert_eq!(TrajTable::parse(&t.write()).unwrap(), t),
        Err(e) => assert!(e.line() >= 1 && e.line() <= text.lines().count().max(1)),
    }
});
