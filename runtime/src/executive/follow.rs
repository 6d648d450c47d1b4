//! The planned-trajectory module (thesis ch. 3 §18): `DEPLACER r SUIVANT
//! "table.traj"` maps sample 0 of the table onto r's pose, turns every row
//! into joints (inverse changer n°2) and checks them all before the robot
//! moves; the table is played at its own PERIODE.

use super::joint_path::{JointPath, TABLE_SLACK};
use super::*;
use crate::path::TableReplay;
use crate::traj::TrajTable;

impl Executive {
    /// `DEPLACER r SUIVANT (f | "path")`.
    pub(super) fn follow_table(&self, r: &PhysicalRequest) -> Result<JointPath, MotionError> {
        let (table, shown) = self.read_table(r)?;
        let frame = self.moved_frame(r)?;
        let replay = TableReplay::new(&table, &frame.frame, self.config.servo_period)
            .map_err(|e| motion_err(r.statement(), format!("{shown}: {e}")))?;
        let points: Vec<_> = replay
            .points
            .iter()
            .enumerate()
            .map(|(k, p)| ((k + 1) as Real * replay.period, *p))
            .collect();
        let mut path = self.joints_for(&frame, &points, "suivant", Some(TABLE_SLACK))?;
        if let Some((t, last)) = points.last() {
            self.check_table_end(frame.robot, points.len(), *t, last, replay.period)?;
        }
        path.period = replay.period;
        path.planned = replay.duration();
        Ok(path)
    }

    /// The table a `SUIVANT` names, read and parsed, and its name as shown
    /// in errors.
    pub(super) fn read_table(
        &self,
        r: &PhysicalRequest,
    ) -> Result<(TrajTable, String), MotionError> {
        for (given, w) in [(r.desc.speed, "VITESSE"), (r.desc.duration, "DUREE")] {
            if given.is_some() {
                return Err(motion_err(
                    r.statement(),
                    format!("a table is played at its own PERIODE: AVEC {w} does not apply"),
                ));
            }
        }
        let Some(file) = &r.table else {
            return Err(motion_err(r.statement(), "SUIVANT names no table file"));
        };
        let shown = file.display().to_string();
        let text = std::fs::read_to_string(file).map_err(|e| MotionError::FileIo {
            path: shown.clone(),
            reason: e.to_string(),
        })?;
        let table = TrajTable::parse(&text).map_err(|e| {
            let message = e.to_string();
            let prefix = format!("line {}: ", e.line());
            MotionError::Table {
                path: shown.clone(),
                line: e.line(),
                reason: message
                    .strip_prefix(&prefix)
                    .unwrap_or(&message)
                    .to_string(),
            }
        })?;
        Ok((table, shown))
    }

    /// The robot is at rest after a table: its last row (`sample`, at `t`
    /// [s]) must stop within the cartesian accelerations over one `period`.
    pub(super) fn check_table_end(
        &self,
        robot: usize,
        sample: usize,
        t: Real,
        last: &crate::path::PathPoint,
        period: Real,
    ) -> Result<(), MotionError> {
        let c = self.path_settings(robot)?.cartesian;
        let slack = 1.0 + TABLE_SLACK;
        for (what, value, limit, unit) in [
            (
                "deceleration to rest after the last row",
                last.v.norm() / period,
                c.acceleration,
                "mm/s²",
            ),
            (
                "rotation deceleration to rest after the last row",
                last.w.norm() / period,
                c.rot_acceleration,
                "rad/s²",
            ),
        ] {
            if value > limit * slack {
                return Err(MotionError::CartesianLimit {
                    at: SampleAt { sample, t },
                    robot: robot as u32 + 1,
                    what,
                    value,
                    limit,
                    unit,
                });
            }
        }
        Ok(())
    }
}
