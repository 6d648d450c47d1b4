//! `lm run --realtime [--speed K]`: the run paced to the wall clock, K
//! times faster than real time. The simulation does not know: the pacer
//! only sleeps as each trace sample is made (and at the end of the run), so
//! the trace and the report are the bytes of an unpaced run.

use std::time::{Duration, Instant};

/// How far the wall clock may fall behind the paced time before the pacer
/// stops trying to catch up (an operator's wait, a slow stretch of
/// computing): the run then goes on at K× from where it is, instead of
/// rushing through what it missed [s].
const MAX_LAG: f64 = 0.25;

/// The wall clock's pace of a run.
pub struct Pacer {
    /// the wall-clock instant of executive time `t0`
    start: Instant,
    t0: f64,
    /// executive seconds per wall second
    speed: f64,
}

impl Pacer {
    pub fn new(speed: f64) -> Pacer {
        Pacer {
            start: Instant::now(),
            t0: 0.0,
            speed,
        }
    }

    /// The wall clock starts again at executive time `t` [s] (a resumed
    /// run, before its resume point, is not paced).
    pub fn restart_at(&mut self, t: f64) {
        self.start = Instant::now();
        self.t0 = t;
    }

    /// The run has reached executive time `t` [s]: sleeps until the wall
    /// clock is there too.
    pub fn reach(&mut self, t: f64) {
        let due = (t - self.t0) / self.speed;
        let now = self.start.elapsed().as_secs_f64();
        if now > due + MAX_LAG {
            self.start = Instant::now();
            self.t0 = t;
        } else if due > now {
            std::thread::sleep(Duration::from_secs_f64(due - now));
        }
    }
}
