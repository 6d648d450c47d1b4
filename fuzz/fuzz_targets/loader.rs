//! Fuzz target for the LM-E loader: any bytes given as an object file, a
//! library or an executable must be refused with a `LoadError` or loaded;
//! a loaded executable then runs for a few simulated milliseconds. Nothing
//! may panic, hang or allocate without bound.
//!
//! `cargo +nightly fuzz run loader` (from this folder's parent).

#![no_main]

use libfuzzer_sys::fuzz_target;
use lm::lme::codec;
use lm::vm::{self, FilePolicy, Program, RunConfig};

fuzz_target!(|data: &[u8]| {
    let _ = codec::read_object(data);
    let _ = codec::read_library(data);
    if let Ok(x) = codec::read_executable(data) {
        if let Ok(p) = Program::load(&x) {
            let config = RunConfig {
                max_time: 0.005,
                files: FilePolicy {
                    program_dir: std::env::temp_dir().join("lm-fuzz-files"),
                    ..FilePolicy::default()
                },
                ..RunConfig::default()
            };
            let mut out = Vec::new();
            let _ = vm::run(&p, &config, &mut std::io::empty(), &mut out);
        }
    }
});
