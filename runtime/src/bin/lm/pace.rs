//! `lm run --realtime [--speed K]`: the run paced to the wall clock, K
//! times faster than real time, and by the program's `DILATATION k` (a
//! SIMUL command: k simulated seconds per wall-clock second from where it
//! is written, times K). The simulation does not know: the pacer only
//! sleeps as each trace sample is made (and at the end of the run), so the
//! trace and the report are the bytes of an unpaced run.

use std::time::{Duration, Instant};

/// How far the wall clock may fall behind the paced time before the pacer
/// stops trying to catch up (an operator's wait, a slow stretch of
/// computing): the run then goes on at its pace from where it is, instead
/// of rushing through what it missed [s].
const MAX_LAG: f64 = 0.25;

/// The wall clock's pace of a run.
pub struct Pacer {
    /// the wall-clock instant of executive time `t0`
    start: Instant,
    t0: f64,
    /// `--speed K`
    speed: f64,
    /// executive seconds per wall second from `t0` on: K × the last
    /// DILATATION's k
    rate: f64,
}

impl Pacer {
    pub fn new(speed: f64) -> Pacer {
        Pacer {
            start: Instant::now(),
            t0: 0.0,
            speed,
            rate: speed,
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
        let due = (t - self.t0) / self.rate;
        let now = self.wall();
        if now > due + MAX_LAG {
            self.start = Instant::now();
            self.t0 = t;
        } else if due > now {
            std::thread::sleep(Duration::from_secs_f64(due - now));
        }
    }

    /// The wall clock [s] since `start`, negative while `start` is ahead
    /// (a DILATATION moves it to the instant its time was due).
    fn wall(&self) -> f64 {
        let now = Instant::now();
        match now.checked_duration_since(self.start) {
            Some(d) => d.as_secs_f64(),
            None => -(self.start - now).as_secs_f64(),
        }
    }

    /// `DILATATION k` at executive time `t` [s]: from `t` on, k × K
    /// executive seconds per wall second. The rows made so far are at or
    /// before `t` (the VM hands a command at its own time, which no motion
    /// task has passed), so the wall instant `t` was due at stays as it was
    /// and only the rate after it changes.
    pub fn dilate(&mut self, t: f64, k: f64) {
        let due = (t - self.t0) / self.rate;
        self.start += Duration::from_secs_f64(due.max(0.0));
        self.t0 = t;
        self.rate = self.speed * k;
    }
}
