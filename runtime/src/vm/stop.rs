//! A request from outside the run to end it early (cli.md: a run that is
//! stopped still writes its trace and report): a shared flag, held by the
//! host, that the VM polls at its time checkpoints (through
//! [`Host::stop_requested`], at backward jumps, every [`POLL_WORDS`] LM-E
//! words at most) and the executive before every motion sample, so the run
//! ends at the next instruction boundary with [`ErrorKind::Stopped`].
//!
//! The flag holds an opaque non-zero code (`lm run` stores the signal's
//! number); the VM knows nothing of signals.
//!
//! [`ErrorKind::Stopped`]: super::ErrorKind::Stopped
//! [`Host::stop_requested`]: super::Host::stop_requested

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// The longest run of LM-E words between two polls of the flag (a loop
/// without a host event in it still notices a stop within ~30 ms of wall
/// time on a slow machine).
pub const POLL_WORDS: u64 = 1 << 16;

/// The shared stop flag: 0 while the run may go on.
#[derive(Clone, Debug, Default)]
pub struct StopFlag(Arc<AtomicUsize>);

impl StopFlag {
    /// A flag nobody has raised.
    pub fn new() -> StopFlag {
        StopFlag::default()
    }

    /// The atomic itself, for whoever raises it from a signal handler
    /// (`signal_hook::flag::register_usize`).
    pub fn shared(&self) -> Arc<AtomicUsize> {
        Arc::clone(&self.0)
    }

    /// Asks the run to stop; `code` (non-zero) tells the caller why.
    pub fn raise(&self, code: usize) {
        self.0.store(code.max(1), Ordering::SeqCst);
    }

    /// The code of the stop request, if one was made.
    pub fn raised(&self) -> Option<usize> {
        match self.0.load(Ordering::Relaxed) {
            0 => None,
            c => Some(c),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_raised_flag_is_seen_by_every_clone() {
        let f = StopFlag::new();
        let g = f.clone();
        assert_eq!(g.raised(), None);
        f.raise(15);
        assert_eq!(g.raised(), Some(15));
        f.shared().store(0, Ordering::SeqCst);
        assert_eq!(g.raised(), None);
    }
}
