//! The world model (lm.md §7): frames with their positions relative to
//! STATION, the links between them, and solids, the connected components of
//! the link graph. A solid holds at most one state frame (`ROBOT(i)`) and
//! then moves only with that robot.

use crate::math::Iso3;

pub type FrameId = u32;

#[derive(Clone, Debug)]
pub struct Frame {
    /// `None` until the frame is first given a position
    pub pose: Option<Iso3>,
    pub links: Vec<FrameId>,
    /// the robot whose state frame this is (1-based)
    pub robot: Option<u32>,
}

/// Why a world operation was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum WorldError {
    /// the frame has no position yet
    Unassigned(FrameId),
    /// the frame's solid holds the state frame of this robot (0: STATION)
    StateSolid(u32),
    /// the two solids hold the state frames of these robots (0: STATION)
    TwoStateFrames(u32, u32),
}

#[derive(Clone, Debug)]
pub struct World {
    pub frames: Vec<Frame>,
}

/// STATION is frame 0; the state frames of robots 1..=n follow.
pub const STATION: FrameId = 0;

impl World {
    pub fn new(robots: &[Iso3]) -> World {
        let mut frames = vec![Frame {
            pose: Some(Iso3::identity()),
            links: Vec::new(),
            robot: None,
        }];
        for (i, p) in robots.iter().enumerate() {
            frames.push(Frame {
                pose: Some(*p),
                links: Vec::new(),
                robot: Some(i as u32 + 1),
            });
        }
        World { frames }
    }

    pub fn len(&self) -> u32 {
        self.frames.len() as u32
    }

    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Adds `n` frames with no position and no link.
    pub fn push_frames(&mut self, n: u32) {
        for _ in 0..n {
            self.frames.push(Frame {
                pose: None,
                links: Vec::new(),
                robot: None,
            });
        }
    }

    /// Removes the frames from `len` on, and every link to them (a local
    /// REPERE's links go when its procedure returns).
    pub fn truncate(&mut self, len: u32) {
        if len >= self.len() {
            return;
        }
        self.frames.truncate(len as usize);
        for f in self.frames.iter_mut() {
            f.links.retain(|&l| l < len);
        }
    }

    pub fn pose(&self, f: FrameId) -> Result<Iso3, WorldError> {
        self.frames[f as usize]
            .pose
            .ok_or(WorldError::Unassigned(f))
    }

    /// The frames of `f`'s solid, `f` first.
    pub fn solid(&self, f: FrameId) -> Vec<FrameId> {
        let mut seen = vec![f];
        let mut i = 0;
        while i < seen.len() {
            for &l in &self.frames[seen[i] as usize].links {
                if !seen.contains(&l) {
                    seen.push(l);
                }
            }
            i += 1;
        }
        seen
    }

    fn state_robot(&self, solid: &[FrameId]) -> Option<u32> {
        solid.iter().find_map(|&g| self.frames[g as usize].robot)
    }

    /// `R := pose`: moves R and every frame of its solid rigidly.
    pub fn assign(&mut self, f: FrameId, pose: Iso3) -> Result<(), WorldError> {
        let solid = self.solid(f);
        if solid.contains(&STATION) {
            return Err(WorldError::StateSolid(0));
        }
        if let Some(r) = self.state_robot(&solid) {
            return Err(WorldError::StateSolid(r));
        }
        match self.frames[f as usize].pose {
            None => self.frames[f as usize].pose = Some(pose),
            Some(old) => {
                let delta = pose * old.inverse();
                for g in solid {
                    if let Some(p) = self.frames[g as usize].pose {
                        self.frames[g as usize].pose = Some(delta * p);
                    }
                }
            }
        }
        Ok(())
    }

    /// `LIER r1 A r2 [PAR t]`.
    pub fn lier(&mut self, r1: FrameId, r2: FrameId, par: Option<Iso3>) -> Result<(), WorldError> {
        if let Some(t) = par {
            let target = self.pose(r2)? * t;
            self.assign(r1, target)?;
        }
        self.pose(r1)?;
        self.pose(r2)?;
        if r1 == r2 {
            return Ok(());
        }
        let s1 = self.solid(r1);
        if !s1.contains(&r2) {
            let s2 = self.solid(r2);
            // STATION anchors its solid like a state frame: it never moves.
            let anchor = |w: &World, s: &[FrameId]| {
                if s.contains(&STATION) {
                    Some(0)
                } else {
                    w.state_robot(s)
                }
            };
            if let (Some(a), Some(b)) = (anchor(self, &s1), anchor(self, &s2)) {
                return Err(WorldError::TwoStateFrames(a, b));
            }
        }
        if !self.frames[r1 as usize].links.contains(&r2) {
            self.frames[r1 as usize].links.push(r2);
            self.frames[r2 as usize].links.push(r1);
        }
        Ok(())
    }

    /// `DELIER r1 DE r2`, or with `None` `DELIER r1` (every link of r1).
    pub fn delier(&mut self, r1: FrameId, r2: Option<FrameId>) {
        let others: Vec<FrameId> = match r2 {
            Some(r2) => vec![r2],
            None => self.frames[r1 as usize].links.clone(),
        };
        for o in others {
            self.frames[r1 as usize].links.retain(|&l| l != o);
            self.frames[o as usize].links.retain(|&l| l != r1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{translat, trsf, Vec3};

    #[test]
    fn moving_a_frame_moves_its_solid() {
        let mut w = World::new(&[]);
        w.push_frames(3);
        w.assign(1, translat(&Vec3::new(10.0, 0.0, 0.0))).unwrap();
        w.assign(2, trsf(0.0, 5.0, 0.0, 0.3, 0.0, 0.0)).unwrap();
        w.lier(2, 1, None).unwrap();
        let rel = w.pose(1).unwrap().inverse() * w.pose(2).unwrap();
        w.assign(1, trsf(1.0, 2.0, 3.0, 1.0, 0.5, -0.2)).unwrap();
        let rel2 = w.pose(1).unwrap().inverse() * w.pose(2).unwrap();
        assert!((rel.translation.vector - rel2.translation.vector).norm() < 1e-9);
        w.delier(2, None);
        w.assign(1, Iso3::identity()).unwrap();
        assert!((w.pose(2).unwrap().translation.vector - rel2.translation.vector).norm() > 1.0);
        assert_eq!(w.pose(3), Err(WorldError::Unassigned(3)));
    }

    #[test]
    fn state_solids_refuse_assignment_and_a_second_robot() {
        let mut w = World::new(&[Iso3::identity(), Iso3::identity()]);
        w.push_frames(1);
        w.lier(3, 1, Some(Iso3::identity())).unwrap();
        assert_eq!(
            w.assign(3, Iso3::identity()),
            Err(WorldError::StateSolid(1))
        );
        assert_eq!(w.lier(3, 2, None), Err(WorldError::TwoStateFrames(1, 2)));
        w.truncate(3);
        assert!(w.frames[1].links.is_empty());
    }
}
