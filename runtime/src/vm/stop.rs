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
//! It also counts its polls: the run's polls come in the same order in
//! every run of the same program, cell and inputs, so the poll that saw a
//! stop names the point where the run ended (`lm run --checkpoint`,
//! `executive::checkpoint`).
//!
//! [`ErrorKind::Stopped`]: super::ErrorKind::Stopped
//! [`Host::stop_requested`]: super::Host::stop_requested

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;

/// The longest run of LM-E words between two polls of the flag (a loop
/// without a host event in it still notices a stop within ~30 ms of wall
/// time on a slow machine).
pub const POLL_WORDS: u64 = 1 << 16;

/// The shared stop flag: 0 while the run may go on.
#[derive(Clone, Debug, Default)]
pub struct StopFlag(Arc<AtomicUsize>, Arc<Polls>);

/// How often the flag was polled, and at which poll (1-based) a stop was
/// first seen (0: none yet).
#[derive(Debug, Default)]
struct Polls {
    count: AtomicU64,
    first_seen: AtomicU64,
}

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

    /// The code of the stop request, if one was made (a poll: counted).
    pub fn raised(&self) -> Option<usize> {
        let n = self.1.count.fetch_add(1, Ordering::Relaxed) + 1;
        match self.0.load(Ordering::Relaxed) {
            0 => None,
            c => {
                let _ =
                    self.1
                        .first_seen
                        .compare_exchange(0, n, Ordering::Relaxed, Ordering::Relaxed);
                Some(c)
            }
        }
    }

    /// How many times [`raised`](Self::raised) was asked.
    pub fn polls(&self) -> u64 {
        self.1.count.load(Ordering::Relaxed)
    }

    /// The poll (1-based) that first saw a stop, if one did.
    pub fn first_seen(&self) -> Option<u64> {
        match self.1.first_seen.load(Ordering::Relaxed) {
            0 => None,
            n => Some(n),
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
        // three polls, the second the first to see the stop
        assert_eq!(f.polls(), 3);
        assert_eq!(g.first_seen(), Some(2));
    }
}
