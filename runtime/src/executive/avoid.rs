//! `DEPLACER r (A | DE) e EN EVITANT [AVEC MARGE = d]` (lm.md §8): the goal's
//! joints by the inverse kinematics, a collision-free path planned in the
//! world as it is now (objects, held objects, other robots where they
//! stand: [`crate::collision::plan`]), run as a VIA chain of LIBRE segments
//! to the planned joints. The chain's blends leave the planned corners, so
//! the timed chain itself is checked against the margin, every sample and
//! between samples; a chain that comes closer is planned again with the
//! margin raised by what the blends took, and reported if it still does
//! (never run into a collision). See docs/decisions-collision.md.

use super::joint_path::JointPath;
use super::via::Segment;
use super::*;
use crate::collision::{check_path, plan, PlanConfig};

/// What `lm plan` learns of a run: each EN EVITANT as it was planned, and
/// when the program first read something from outside (a sensor, FORCE, a
/// channel), since a statement after that may depend on it.
#[derive(Clone, Debug, Default)]
pub struct AvoidLog {
    pub records: Vec<AvoidRecord>,
    /// the executive time of the first sensor or channel read [s]
    pub first_input: Option<Real>,
    /// the planner's seed in place of the run's (so that two runs drawing
    /// different noise plan alike where their worlds are alike)
    pub seed: Option<u64>,
}

/// One EN EVITANT as it ran.
#[derive(Clone, Debug, PartialEq)]
pub struct AvoidRecord {
    /// the statement's source line
    pub line: u32,
    /// the robot moved (0-based)
    pub robot: usize,
    /// its joints at the start, and at the goal
    pub start: Vec<Real>,
    pub goal_q: Vec<Real>,
    /// the moved frame's goal in STATION
    pub goal: Iso3,
    /// the moved frame's pose in STATION at each corner after the start
    /// (the last is the goal's), and the speed coefficient of each
    /// segment to it (`None`: the robot's)
    pub corners: Vec<Iso3>,
    pub speeds: Vec<Option<Real>>,
    /// the speed coefficient the statement asked (AVEC VITESSE)
    pub asked_speed: Option<Real>,
    /// the margin kept [mm]
    pub margin: Real,
    /// whether the program had read a sensor or channel before
    pub after_input: bool,
}

/// The margin of an EN EVITANT without AVEC MARGE [mm].
pub(super) const DEFAULT_MARGIN: Real = 10.0;

/// How many times a chain whose blends break the margin is planned again.
const REPLANS: usize = 3;

/// How many times a chain that breaks a joint limit is slowed as a whole.
const SLOW_DOWNS: usize = 5;

impl Executive {
    /// Notes, for `lm plan`, that the program read something from outside.
    pub(super) fn note_input(&mut self, now: Real) {
        if let Some(log) = &mut self.avoid_log {
            log.first_input.get_or_insert(now);
        }
    }

    /// The checked joint path of an EN EVITANT motion, from where the robot
    /// is at rest (kept in `avoid_log` when asked).
    pub(super) fn avoid_move(&mut self, r: &PhysicalRequest) -> Result<JointPath, MotionError> {
        let (path, record) = self.plan_avoiding(r)?;
        if let Some(log) = &mut self.avoid_log {
            log.records.push(AvoidRecord {
                after_input: log.first_input.is_some(),
                ..record
            });
        }
        Ok(path)
    }

    fn plan_avoiding(&self, r: &PhysicalRequest) -> Result<(JointPath, AvoidRecord), MotionError> {
        let Statement::Move(MotionKind::Frame {
            relative,
            mode: Mode::Avoiding { margin },
        }) = r.desc.kind
        else {
            return Err(not_implemented(r));
        };
        let statement = r.statement();
        let margin = match margin {
            Some(s) => operand(r, s)?,
            None => DEFAULT_MARGIN,
        };
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(motion_err(
                statement,
                format!("the margin must be a length ≥ 0 mm, not {margin}"),
            ));
        }
        let (speed, duration) = super::joint_path::segment_options(r)?;
        if duration.is_some() {
            // the planned path's length is known only once it is found
            return Err(MotionError::NotImplemented {
                what: "AVEC DUREE on DEPLACER … EN EVITANT".into(),
            });
        }
        let [target] = r.transforms else {
            return Err(motion_err(statement, "unexpected operands"));
        };
        let frame = self.moved_frame(r)?;
        let goal = if relative {
            frame.frame * target
        } else {
            *target
        };
        let rs = &self.robots[frame.robot];
        let start = rs.q;
        let goal_q = rs
            .arm
            .solve_robot(&(goal * frame.robot_in_frame), &start, &self.ik)
            .map_err(|e| motion_err(statement, format!("the goal is out of reach: {e}")))?;
        let world = &self.contacts.world;
        if frame.robot >= world.robots.len() {
            return Err(motion_err(
                statement,
                "the robot has no collision geometry to plan in",
            ));
        }
        let mut plan_margin = margin;
        let check = PlanConfig {
            margin,
            ..PlanConfig::default()
        };
        for _ in 0..=REPLANS {
            let cfg = PlanConfig {
                margin: plan_margin,
                seed: self
                    .avoid_log
                    .as_ref()
                    .and_then(|l| l.seed)
                    .unwrap_or(self.seed),
                // the blends cut the pulled corners by up to the radius
                pull_margin: self.paths_radius(frame.robot),
                ..PlanConfig::default()
            };
            let found = plan(
                world,
                frame.robot,
                start.as_slice(),
                goal_q.as_slice(),
                &cfg,
            )
            .map_err(|e| motion_err(statement, format!("EN EVITANT: {e}")))?;
            let corners = &found.waypoints[1..];
            let mut segments = Vec::with_capacity(corners.len());
            for q in corners {
                let joints = JointVec::from_slice(q)
                    .ok_or_else(|| motion_err(statement, "too many joints"))?;
                segments.push(Segment {
                    // the via neighbourhoods are measured on the moved frame
                    goal: rs.arm.robot_in_station(&joints) * frame.robot_in_frame.inverse(),
                    cartesian: false,
                    // the statement's options hold for the whole chain
                    speed,
                    duration: None,
                    joints: Some(joints),
                });
            }
            let mut path = self.slowed_chain(statement, &frame, &mut segments, speed)?;
            // the planner's corners are not the program's segments: an EN
            // EVITANT motion is one physical action for the step mode
            path.segment_starts.clear();
            let samples = std::iter::once(start.as_slice())
                .chain(path.samples.iter().map(|s| s.q.as_slice()));
            match check_path(world, frame.robot, samples, &check) {
                None => {
                    let record = AvoidRecord {
                        line: r.line,
                        robot: frame.robot,
                        start: start.as_slice().to_vec(),
                        goal_q: goal_q.as_slice().to_vec(),
                        goal,
                        corners: segments.iter().map(|s| s.goal).collect(),
                        speeds: segments.iter().map(|s| s.speed).collect(),
                        asked_speed: speed,
                        margin,
                        after_input: false,
                    };
                    return Ok((path, record));
                }
                Some((i, a, b)) => {
                    if plan_margin > margin + 4.0 * self.paths_radius(frame.robot) {
                        return Err(motion_err(
                            statement,
                            format!(
                                "EN EVITANT: the VIA blends of the planned path bring {a} closer than {margin} mm to {b} (sample {}), even planned with a margin of {plan_margin} mm",
                                i + 1
                            ),
                        ));
                    }
                    // the blends cut the corners by up to the via radius
                    plan_margin += self.paths_radius(frame.robot).max(1.0);
                }
            }
        }
        Err(motion_err(
            statement,
            format!("EN EVITANT: no planned path keeps {margin} mm once blended"),
        ))
    }

    /// The chain of LIBRE `segments`, slowed as a whole (C × 0.8, a few
    /// times) where a joint limit breaks outside the blends that the VIA
    /// module slows itself (the finite-difference accelerations of a
    /// blended joint chain can pass a limit by a few per cent).
    fn slowed_chain(
        &self,
        statement: &str,
        frame: &super::joint_path::MovedFrame,
        segments: &mut [Segment],
        speed: Option<Real>,
    ) -> Result<JointPath, MotionError> {
        let c = speed.unwrap_or(self.robots[frame.robot].speed);
        let mut f = 1.0;
        let mut tries = 0;
        loop {
            let out = self.run_chain(statement, frame, segments);
            match out {
                Err(e) if tries < SLOW_DOWNS && super::path_timing::slowable(&e).is_some() => {
                    f *= 0.8;
                    tries += 1;
                    for s in segments.iter_mut() {
                        s.speed = Some(c * f);
                    }
                }
                other => return other,
            }
        }
    }

    /// The VIA neighbourhood radius of robot `robot` [mm].
    fn paths_radius(&self, robot: usize) -> Real {
        self.path_settings(robot).map_or(0.0, |s| s.via.radius)
    }
}
