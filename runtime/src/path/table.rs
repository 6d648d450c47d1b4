//! Replay of a relative trajectory table (thesis ch. 3 §18, lmtraj.md §2):
//! sample 0 is the moved frame's pose when the motion starts, and row k
//! composes sample k onto sample k−1, so the table is played from anywhere.

use super::PathPoint;
use crate::math::{Iso3, Real, Vec3};
use crate::traj::TrajTable;

/// Why a table cannot be played.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TableError {
    #[error("PERIODE {period} s is not a whole number of servo periods ({servo} s)")]
    Period { period: Real, servo: Real },
}

/// A table mapped onto a start pose: one [`PathPoint`] per row.
#[derive(Clone, Debug)]
pub struct TableReplay {
    /// [s]
    pub period: Real,
    /// samples 1 … POINTS (the start is sample 0)
    pub points: Vec<PathPoint>,
}

impl TableReplay {
    /// `table` played from `start` (STATION), its period checked against the
    /// servo period `servo` [s]. Velocities come from the rows (each in its
    /// own sample's frame, turned into STATION axes); accelerations are the
    /// velocity changes over one period.
    pub fn new(table: &TrajTable, start: &Iso3, servo: Real) -> Result<TableReplay, TableError> {
        let ratio = table.period / servo;
        if !(ratio >= 1.0 - 1e-9 && (ratio - ratio.round()).abs() <= 1e-6 * ratio) {
            return Err(TableError::Period {
                period: table.period,
                servo,
            });
        }
        let mut pose = *start;
        let (mut v0, mut w0) = (Vec3::zeros(), Vec3::zeros());
        let points = table
            .rows
            .iter()
            .map(|row| {
                pose *= row.delta();
                let v = pose.rotation * row.linear_velocity;
                let w = pose.rotation * row.angular_velocity;
                let p = PathPoint {
                    pose,
                    v,
                    w,
                    a: (v - v0) / table.period,
                    alpha: (w - w0) / table.period,
                };
                (v0, w0) = (v, w);
                p
            })
            .collect();
        Ok(TableReplay {
            period: table.period,
            points,
        })
    }

    /// [s]
    pub fn duration(&self) -> Real {
        self.points.len() as Real * self.period
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::trsf;
    use crate::traj::TrajRow;

    #[test]
    fn a_table_is_played_from_the_start_pose() {
        let (a, b, c) = (
            trsf(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            trsf(1.0, 0.0, 0.0, 0.0, 0.0, 0.1),
            trsf(2.0, 1.0, 0.0, 0.0, 0.0, 0.2),
        );
        let table = TrajTable {
            name: "t".into(),
            period: 0.01,
            rows: vec![
                TrajRow::between(&a, &b, Vec3::new(100.0, 0.0, 0.0), Vec3::zeros()),
                TrajRow::between(&b, &c, Vec3::zeros(), Vec3::zeros()),
            ],
        };
        let start = trsf(500.0, -20.0, 300.0, 1.0, 0.2, -0.3);
        let r = TableReplay::new(&table, &start, 0.001).unwrap();
        assert_eq!(r.points.len(), 2);
        let want = start * c;
        let got = r.points[1].pose;
        assert!((got.translation.vector - want.translation.vector).norm() < 1e-12);
        assert!(got.rotation.angle_to(&want.rotation) < 1e-12);
        // the velocity of sample 1 is in its own frame: turned by start·b
        let v = (start * b).rotation * Vec3::new(100.0, 0.0, 0.0);
        assert!((r.points[0].v - v).norm() < 1e-12);
        assert!((r.duration() - 0.02).abs() < 1e-15);
        let bad = TableReplay::new(&table, &start, 0.003);
        assert!(matches!(bad, Err(TableError::Period { .. })));
    }
}
