//! The `lm run --resume` checkpoint reader on arbitrary bytes: no panic;
//! an accepted checkpoint writes back to a text that reads as the same
//! checkpoint, and a syntax error names a line of the text.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lm::executive::checkpoint::{Checkpoint, CheckpointError};

fuzz_target!(|data: &[u8]| {
    match Checkpoint::read(data) {
        Ok(c) => assert_eq!(Checkpoint::read(c.to_text().as_bytes()).unwrap(), c),
        Err(e @ CheckpointError::Syntax { .. }) => {
            let (line, _) = e.position();
            assert!(line >= 1 && line <= data.split(|&b| b == b'\n').count().max(1));
        }
        Err(_) => {}
    }
});
