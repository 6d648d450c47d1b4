//! Speed-position, travel time and displacement profile (thesis Fig. III.2,
//! ch. 3 §6–8): the synchronised trapezoidal move of every joint to its goal
//! under the joint limits scaled by C, or in an imposed duration.

use super::*;

impl Executive {
    /// Speed-position, travel time and displacement profile: the
    /// synchronised trapezoidal move to the goal.
    pub(super) fn plan(
        &self,
        robot: usize,
        goal: &JointVec,
        timing: Option<Timing>,
        statement: &str,
    ) -> Result<SyncProfile, MotionError> {
        let rs = &self.robots[robot];
        let from: Vec<AxisState> =
            rs.q.iter()
                .map(|&pos| AxisState { pos, vel: 0.0 })
                .collect();
        let timing = timing.unwrap_or(Timing::Fastest { speed: rs.speed });
        self.plan_from(robot, &from, goal, timing, statement)
    }

    /// The synchronised move from any state (a motion replaced or slowed
    /// down while it runs) to rest at `goal`.
    pub(super) fn plan_from(
        &self,
        robot: usize,
        from: &[AxisState],
        goal: &[Real],
        timing: Timing,
        statement: &str,
    ) -> Result<SyncProfile, MotionError> {
        let limits = self.robots[robot].limits.clone();
        self.plan_within(robot, from, goal, &limits, timing, statement)
    }

    /// [`plan_from`](Self::plan_from) under the given joint limits.
    pub(super) fn plan_within(
        &self,
        robot: usize,
        from: &[AxisState],
        goal: &[Real],
        limits: &[Limits],
        timing: Timing,
        statement: &str,
    ) -> Result<SyncProfile, MotionError> {
        let rs = &self.robots[robot];
        let (min, max): (Vec<Real>, Vec<Real>) = rs
            .arm
            .chain
            .joints
            .iter()
            .map(|j| (j.limits.min, j.limits.max))
            .unzip();
        for (k, &g) in goal.iter().enumerate() {
            if g < min[k] - LIMIT_SLACK || g > max[k] + LIMIT_SLACK {
                return Err(MotionError::JointLimit {
                    joint: rs.joint_ref(robot as u32 + 1, k),
                    value: g,
                    min: min[k],
                    max: max[k],
                });
            }
        }
        let moves: Vec<AxisMove> = from
            .iter()
            .zip(goal.iter())
            .map(|(&a, &b)| AxisMove {
                from: a,
                to: AxisState { pos: b, vel: 0.0 },
            })
            .collect();
        let options = SyncOptions {
            timing,
            period: None,
        };
        SyncProfile::plan(&moves, limits, &options).map_err(|e| sync_error(statement, e))
    }
}

/// A profile's error as the executive reports it (an imposed duration that
/// is too short keeps its own kind, with the shortest possible).
pub(super) fn sync_error(statement: &str, e: SyncError) -> MotionError {
    match e {
        SyncError::DurationTooShort {
            requested,
            shortest,
        } => MotionError::DurationTooShort {
            requested,
            shortest,
        },
        other => motion_err(statement, other.to_string()),
    }
}
