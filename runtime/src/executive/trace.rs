//! Where the run's trace rows go as they are made (cli.md `--trace`): a
//! [`TraceSink`] takes each row once, so that a long run never holds its
//! whole trace. [`TraceCsv`] writes the CSV (the one place a row's text
//! is made), [`Thinned`] keeps a bounded sample of rows for whatever draws
//! the run afterwards (`--plot`), and [`Tee`] hands each row to both.

use super::TraceRow;
use crate::math::Real;
use std::io::{self, Write};

/// Takes the trace rows of a run, one at a time, in the order they are
/// made (time order per robot).
pub trait TraceSink {
    fn row(&mut self, row: &TraceRow);

    /// From executive time `t` [s] on, a --realtime run is asked to run
    /// `k` simulated seconds per wall-clock second (`DILATATION k`, a
    /// SIMUL command): what paces the rows takes it; nothing else does.
    fn dilation(&mut self, _t: Real, _k: Real) {}
}

/// The trace kept in memory, whole (tests and library users that look at
/// every row).
impl TraceSink for Vec<TraceRow> {
    fn row(&mut self, row: &TraceRow) {
        self.push(row.clone());
    }
}

impl<T: TraceSink + ?Sized> TraceSink for &mut T {
    fn row(&mut self, row: &TraceRow) {
        (**self).row(row);
    }

    fn dilation(&mut self, t: Real, k: Real) {
        (**self).dilation(t, k);
    }
}

/// A sink shared with whoever reads it after the run (`lm run` keeps a
/// handle on its CSV writer and plot rows while the executive owns the
/// other).
impl<T: TraceSink> TraceSink for std::sync::Arc<std::sync::Mutex<T>> {
    fn row(&mut self, row: &TraceRow) {
        if let Ok(mut s) = self.lock() {
            s.row(row);
        }
    }

    fn dilation(&mut self, t: Real, k: Real) {
        if let Ok(mut s) = self.lock() {
            s.dilation(t, k);
        }
    }
}

/// The CSV header for robots of at most `joints` joints:
/// `t,robot,line,segment,q1..qn,qd1..qdn,x,y,z,psi,theta,phi`.
pub fn csv_header(joints: usize) -> String {
    let mut head = String::from("t,robot,line,segment");
    for p in ["q", "qd"] {
        for j in 1..=joints {
            head.push_str(&format!(",{p}{j}"));
        }
    }
    head.push_str(",x,y,z,psi,theta,phi,opening");
    head
}

/// One CSV row (without its newline) padded to `joints` joints: a robot
/// with fewer joints leaves the others' fields empty. Numbers are Rust's
/// shortest round-trip digits.
pub fn write_csv_row(out: &mut impl Write, r: &TraceRow, joints: usize) -> io::Result<()> {
    write!(out, "{},{},{},{}", r.t, r.robot, r.line, r.segment)?;
    for v in [&r.q, &r.qd] {
        for j in 0..joints {
            match v.get(j) {
                Some(x) => write!(out, ",{x}")?,
                None => write!(out, ",")?,
            }
        }
    }
    for x in r.pose {
        write!(out, ",{x}")?;
    }
    write!(out, ",{}", r.opening)?;
    Ok(())
}

/// The trace written to `out` as CSV while the run goes (buffered by the
/// caller's writer). The first write error is kept, later rows are
/// dropped, and [`TraceCsv::finish`] returns it: a full disk does not stop
/// the robots.
pub struct TraceCsv<W: Write> {
    out: W,
    joints: usize,
    rows: u64,
    error: Option<io::Error>,
}

impl<W: Write> TraceCsv<W> {
    /// Writes the header for robots of at most `joints` joints.
    pub fn new(mut out: W, joints: usize) -> io::Result<TraceCsv<W>> {
        writeln!(out, "{}", csv_header(joints))?;
        Ok(TraceCsv {
            out,
            joints,
            rows: 0,
            error: None,
        })
    }

    /// Rows written so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Flushes; the first error of the whole trace, if any.
    pub fn finish(mut self) -> io::Result<W> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        self.out.flush()?;
        Ok(self.out)
    }
}

impl<W: Write> TraceSink for TraceCsv<W> {
    fn row(&mut self, row: &TraceRow) {
        if self.error.is_some() {
            return;
        }
        let done = write_csv_row(&mut self.out, row, self.joints).and_then(|()| writeln!(self.out));
        match done {
            Ok(()) => self.rows += 1,
            Err(e) => self.error = Some(e),
        }
    }
}

/// Per robot, at most `2 × cap` rows of the trace, evenly spread: every
/// row until `2 × cap`, then every other one is dropped and the stride
/// doubles, and so on; the last row of each robot is always kept. A run
/// of fewer rows keeps them all, so a chart of it is the chart of the
/// whole trace.
#[derive(Clone, Debug)]
pub struct Thinned {
    cap: usize,
    robots: Vec<Kept>,
}

#[derive(Clone, Debug, Default)]
struct Kept {
    rows: Vec<TraceRow>,
    /// rows of this robot seen so far
    seen: u64,
    /// one row in `stride` is kept
    stride: u64,
    /// the newest row when it was not kept
    last: Option<TraceRow>,
}

/// Rows per robot the plot keeps at least before thinning (a chart of
/// 1200 px shows no more).
pub const PLOT_ROWS: usize = 10_000;

impl Thinned {
    pub fn new(cap: usize) -> Thinned {
        Thinned {
            cap: cap.max(1),
            robots: Vec::new(),
        }
    }

    /// The kept rows, robot by robot, each robot's in time order.
    pub fn into_rows(self) -> Vec<TraceRow> {
        let mut all = Vec::new();
        for k in self.robots {
            all.extend(k.rows);
            all.extend(k.last);
        }
        all
    }
}

impl TraceSink for Thinned {
    fn row(&mut self, row: &TraceRow) {
        let i = (row.robot as usize).saturating_sub(1);
        if self.robots.len() <= i {
            self.robots.resize_with(i + 1, || Kept {
                stride: 1,
                ..Kept::default()
            });
        }
        let k = &mut self.robots[i];
        if k.seen.is_multiple_of(k.stride) {
            k.rows.push(row.clone());
            k.last = None;
            if k.rows.len() >= 2 * self.cap {
                // an even count: the row just pushed goes, and stays the last
                let mut n = 0;
                k.rows.retain(|_| {
                    n += 1;
                    n % 2 == 1
                });
                k.stride *= 2;
                k.last = Some(row.clone());
            }
        } else {
            k.last = Some(row.clone());
        }
        k.seen += 1;
    }
}

/// Each row to both sinks.
pub struct Tee<A, B>(pub A, pub B);

impl<A: TraceSink, B: TraceSink> TraceSink for Tee<A, B> {
    fn row(&mut self, row: &TraceRow) {
        self.0.row(row);
        self.1.row(row);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(robot: u32, k: usize) -> TraceRow {
        TraceRow {
            t: 0.02 * k as f64,
            robot,
            line: 3,
            segment: 1,
            q: vec![k as f64, 0.5],
            qd: vec![1.0],
            pose: [k as f64, 0.0, 300.0, 0.0, 0.0, 0.1],
            opening: 0.0,
        }
    }

    #[test]
    fn a_csv_row_pads_the_joints_a_robot_lacks() {
        let mut csv = TraceCsv::new(Vec::new(), 3).unwrap();
        csv.row(&row(1, 2));
        assert_eq!(csv.rows(), 1);
        let text = String::from_utf8(csv.finish().unwrap()).unwrap();
        assert_eq!(
            text,
            "t,robot,line,segment,q1,q2,q3,qd1,qd2,qd3,x,y,z,psi,theta,phi,opening\n\
             0.04,1,3,1,2,0.5,,1,,,2,0,300,0,0,0.1,0\n"
        );
    }

    #[test]
    fn a_short_trace_is_kept_whole_and_a_long_one_thinned_evenly() {
        let mut t = Thinned::new(10);
        for k in 0..15 {
            t.row(&row(1, k));
            t.row(&row(2, k));
        }
        let rows = t.into_rows();
        assert_eq!(rows.len(), 30);
        assert!(rows[..15].iter().all(|r| r.robot == 1));

        let mut t = Thinned::new(10);
        for k in 0..1001 {
            t.row(&row(1, k));
        }
        let rows = t.into_rows();
        let ks: Vec<usize> = rows.iter().map(|r| r.q[0] as usize).collect();
        assert!(ks.len() <= 2 * 10 + 1, "{}", ks.len());
        assert!(ks.len() >= 10, "{}", ks.len());
        assert_eq!(ks[0], 0);
        assert_eq!(*ks.last().unwrap(), 1000, "the last row is kept");
        // evenly spread: one stride between kept rows
        let gaps: Vec<usize> = ks.windows(2).map(|w| w[1] - w[0]).collect();
        assert!(
            gaps[..gaps.len() - 1].iter().all(|&g| g == gaps[0]),
            "{gaps:?}"
        );
    }

    struct Full;
    impl Write for Full {
        fn write(&mut self, _: &[u8]) -> io::Result<usize> {
            Err(io::Error::other("no space left"))
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_write_error_is_kept_for_the_end() {
        let mut csv = TraceCsv {
            out: Full,
            joints: 1,
            rows: 0,
            error: None,
        };
        csv.row(&row(1, 0));
        csv.row(&row(1, 1));
        assert_eq!(csv.rows(), 0);
        assert!(csv.finish().is_err());
    }
}
