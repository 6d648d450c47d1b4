//! Uncertainty and vision (cell.md): each cell object's true pose is its
//! cell pose moved by an offset drawn once per run from the seed (its
//! `uncertainty`; `INCERTITUDE` draws again), and the collision world has
//! it there. `VISION(n, k)` reads object n's true pose now with camera k's
//! noise; `VISION(k)` what camera k tracks — an object, or a point moving
//! along a trajectory table (`tracks_path`) with executive time. See
//! docs/decisions-sensors.md.

use std::path::PathBuf;

use super::random::{offset_pose, Rng, Stream};
use super::*;
use crate::cell::{Camera, Tracking, Uncertainty};
use crate::collision::SolidId;

/// A cell object as the uncertainty and the cameras know it.
#[derive(Clone, Debug)]
struct SceneObject {
    name: String,
    id: u32,
    /// its pose in the cell file
    nominal: Iso3,
    uncertainty: Uncertainty,
    /// its solid in the collision world
    solid: Option<SolidId>,
}

/// A path a camera follows, once read.
#[derive(Clone, Debug)]
struct TrackedPath {
    period: Real,
    /// sample poses relative to STATION
    poses: Vec<Iso3>,
}

/// The objects' draws and the cameras.
#[derive(Clone, Debug)]
pub struct Vision {
    objects: Vec<SceneObject>,
    cameras: Vec<Camera>,
    /// the tables of `tracks_path` cameras, read at their first use
    paths: Vec<Option<TrackedPath>>,
    uncertainty: Rng,
    noise: Rng,
    /// how many times the objects were drawn (1 after the start)
    pub draws: u32,
}

impl Vision {
    /// The cell's objects and cameras, the draws from `seed`; nothing
    /// drawn yet.
    pub(super) fn for_cell(cell: &Cell, world: &crate::collision::World, seed: u64) -> Vision {
        Vision {
            objects: cell
                .objects
                .iter()
                .map(|o| SceneObject {
                    name: o.name.clone(),
                    id: o.id,
                    nominal: o.pose_in_station,
                    uncertainty: o.uncertainty,
                    solid: world.solid_named(&o.name),
                })
                .collect(),
            paths: vec![None; cell.cameras.len()],
            cameras: cell.cameras.clone(),
            uncertainty: Rng::new(seed, Stream::Uncertainty),
            noise: Rng::new(seed, Stream::Camera),
            draws: 0,
        }
    }

    /// Draws every object's offset (in the cell's order) and puts the
    /// objects no robot holds at their cell pose moved by it; the solids it
    /// moved. An object without uncertainty draws nothing and stays where
    /// the cell has it.
    pub(super) fn draw(
        &mut self,
        world: &mut crate::collision::World,
    ) -> Vec<crate::collision::SolidId> {
        let mut moved = Vec::new();
        for o in &self.objects {
            let u = o.uncertainty;
            let off = self.uncertainty.offset(u.position, u.angle);
            let Some(id) = o.solid else {
                continue;
            };
            if world.is_fixed(id) {
                world.move_fixed(id, offset_pose(&o.nominal, &off));
                moved.push(id);
            }
        }
        self.draws += 1;
        moved
    }

    /// The true pose of object `id` now (its solid in the world).
    fn object_pose(
        &self,
        world: &crate::collision::World,
        o: &SceneObject,
    ) -> Result<Iso3, MotionError> {
        let id = o.solid.ok_or_else(|| {
            motion_err(
                "VISION",
                format!("object {} ({}) has no solid to locate", o.id, o.name),
            )
        })?;
        Ok(world.pose(id))
    }

    fn camera(&self, k: i64) -> Result<usize, MotionError> {
        self.cameras
            .iter()
            .position(|c| c.id as i64 == k)
            .ok_or_else(|| {
                let ids: Vec<String> = self.cameras.iter().map(|c| c.id.to_string()).collect();
                motion_err(
                    "VISION",
                    if ids.is_empty() {
                        format!("no camera {k}: the cell has no [[camera]]")
                    } else {
                        format!("no camera {k} in the cell (cameras: {})", ids.join(", "))
                    },
                )
            })
    }

    /// Camera `c`'s noise on `pose`.
    fn seen(&mut self, c: usize, pose: &Iso3) -> Iso3 {
        let n = self.cameras[c].noise;
        let off = self.noise.offset(n.position, n.angle);
        offset_pose(pose, &off)
    }

    /// VISION(nobj, k).
    pub(super) fn locate(
        &mut self,
        world: &crate::collision::World,
        nobj: i64,
        k: i64,
    ) -> Result<Iso3, MotionError> {
        let o = self
            .objects
            .iter()
            .find(|o| o.id as i64 == nobj)
            .ok_or_else(|| {
                let ids: Vec<String> = self
                    .objects
                    .iter()
                    .map(|o| format!("{} {}", o.id, o.name))
                    .collect();
                motion_err(
                    "VISION",
                    if ids.is_empty() {
                        format!("no object {nobj}: the cell has no [[object]]")
                    } else {
                        format!("no object {nobj} in the cell (objects: {})", ids.join(", "))
                    },
                )
            })?;
        let c = self.camera(k)?;
        let pose = self.object_pose(world, o)?;
        Ok(self.seen(c, &pose))
    }

    /// VISION(k) at executive time `now` [s].
    pub(super) fn track(
        &mut self,
        world: &crate::collision::World,
        k: i64,
        now: Real,
    ) -> Result<Iso3, MotionError> {
        let c = self.camera(k)?;
        let pose = match self.cameras[c].tracks.clone() {
            Tracking::Nothing => {
                return Err(motion_err(
                    "VISION",
                    format!(
                        "camera {k} tracks nothing (give it `tracks` or `tracks_path` in the cell)"
                    ),
                ))
            }
            Tracking::Object(name) => {
                let o = self
                    .objects
                    .iter()
                    .find(|o| o.name == name)
                    .ok_or_else(|| motion_err("VISION", format!("no object {name}")))?;
                self.object_pose(world, o)?
            }
            Tracking::Path(p) => self.path_pose(c, &p, now)?,
        };
        Ok(self.seen(c, &pose))
    }

    /// The point of camera `c`'s table at `now`: the samples' poses from
    /// STATION, linear between samples, the last one after the end.
    fn path_pose(&mut self, c: usize, file: &PathBuf, now: Real) -> Result<Iso3, MotionError> {
        if self.paths[c].is_none() {
            let text = std::fs::read_to_string(file).map_err(|e| {
                motion_err("VISION", format!("cannot read {}: {e}", file.display()))
            })?;
            let table = crate::traj::TrajTable::parse(&text)
                .map_err(|e| motion_err("VISION", format!("{}: {e}", file.display())))?;
            self.paths[c] = Some(TrackedPath {
                period: table.period,
                poses: table.poses(),
            });
        }
        let p = self.paths[c].as_ref().expect("read above");
        match between_samples(p.poses.len(), p.period, now) {
            None => Ok(p.poses[p.poses.len() - 1]),
            // consecutive samples are never half a turn apart; if they were,
            // the earlier one stands
            Some((i, f)) => {
                let (a, b) = (&p.poses[i], &p.poses[i + 1]);
                Ok(a.try_lerp_slerp(b, f, 1e-12).unwrap_or(*a))
            }
        }
    }
}

/// Where `now` [s] falls in a table of `len` poses `period` [s] apart:
/// the earlier sample's index and the fraction to the next, or `None` at or
/// past the last pose. The index saturates for a tiny PERIODE (or a late
/// `now`), so it is compared with the last, never incremented.
fn between_samples(len: usize, period: Real, now: Real) -> Option<(usize, Real)> {
    let x = (now / period).max(0.0);
    let i = x.floor() as usize;
    (i < len.saturating_sub(1)).then_some((i, x - i as Real))
}

#[cfg(test)]
mod tests {
    use super::between_samples;

    #[test]
    fn a_time_between_two_samples_gives_the_earlier_and_the_fraction() {
        let (i, f) = between_samples(5, 0.1, 0.25).unwrap();
        assert_eq!(i, 2);
        assert!((f - 0.5).abs() < 1e-12);
        assert_eq!(between_samples(5, 0.1, -1.0), Some((0, 0.0)));
        assert_eq!(between_samples(5, 0.1, 0.4), None);
        assert_eq!(between_samples(5, 0.1, 7.0), None);
    }

    /// A tiny PERIODE saturates the index (`i + 1` overflowed into an
    /// out-of-bounds index before): past the end, whatever the sizes.
    #[test]
    fn a_tiny_period_or_a_single_pose_is_past_the_end() {
        assert_eq!(between_samples(5, 1e-300, 1.0), None);
        assert_eq!(between_samples(5, f64::MIN_POSITIVE, 1e300), None);
        assert_eq!(between_samples(1, 0.1, 0.0), None);
        assert_eq!(between_samples(0, 0.1, 0.0), None);
    }
}
