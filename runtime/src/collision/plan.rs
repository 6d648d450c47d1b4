//! A collision-free path for one robot in joint space, knowing nothing of
//! LM: RRT-Connect (two trees grown toward random joints and toward each
//! other) on the world's solids, every node at least the margin from every
//! solid not the robot's, every edge checked continuously (conservative
//! advancement against the margin, the world's sweep for self-collision);
//! then random shortcuts, then the fewest via points whose straight joint
//! segments stay free. Seeded and deterministic (a generator of our own:
//! the bytes must not change with a dependency), within a time budget.
//! See docs/decisions-collision.md.

// the joint loops index several fixed arrays (limits, weights, joints) at
// once
#![allow(clippy::needless_range_loop)]

use std::time::{Duration, Instant};

use thiserror::Error;

use super::world::{SolidId, World};
use super::CONTACT_TOLERANCE;
use crate::math::Real;
use crate::robot::MAX_JOINTS;

/// How the planner searches.
#[derive(Clone, Debug)]
pub struct PlanConfig {
    /// the clearance kept from every solid not the robot's [mm]
    pub margin: Real,
    /// the seed of the random joints
    pub seed: u64,
    /// the wall-clock time the search may take
    pub budget: Duration,
    /// the most nodes of the two trees together
    pub max_nodes: usize,
    /// the longest extension of a tree, as the bound of how far any point
    /// of the robot moves [mm]
    pub step: Real,
    /// random shortcut attempts after a path is found
    pub shortcuts: usize,
    /// the clearance beyond the margin a shortcut between two points of
    /// the path's segments must keep [mm]: a caller that rounds the corners
    /// (the executive's VIA blends cut a corner by up to the via radius)
    /// keeps that much room along the pulled segments
    pub pull_margin: Real,
    /// how much an edge may come closer than the margin between two of its
    /// checks [mm] (the advancement's least step)
    pub resolution: Real,
}

impl Default for PlanConfig {
    fn default() -> PlanConfig {
        PlanConfig {
            margin: 0.0,
            seed: 0,
            budget: Duration::from_secs(5),
            max_nodes: 20_000,
            step: 100.0,
            shortcuts: 200,
            pull_margin: 0.0,
            resolution: 0.01,
        }
    }
}

/// A path found.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// the joints of its corners, start first and goal last: each straight
    /// joint segment between two is collision-free
    pub waypoints: Vec<Vec<Real>>,
    /// the nodes the trees grew to
    pub nodes: usize,
}

/// Why no path came out. Every message says from where to where (the
/// joints, rad or mm) and what blocks.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    #[error("no path found from {} to {}: the {which} is outside joint {joint}'s limits", joints(.start), joints(.goal))]
    OutOfLimits {
        which: &'static str,
        start: Vec<Real>,
        goal: Vec<Real>,
        joint: usize,
    },
    #[error(
        "no path found from {} to {}: the {which} is blocked: {a} is {distance:.3} mm from {b}, closer than the margin of {margin} mm", joints(.start), joints(.goal)
    )]
    Blocked {
        which: &'static str,
        // boxed: the error stays small (clippy's large_err)
        start: Box<[Real]>,
        goal: Box<[Real]>,
        a: String,
        b: String,
        distance: Real,
        margin: Real,
    },
    #[error(
        "no path found from {} to {} ({nodes} nodes, {reason}); nearest block: {blocks}", joints(.start), joints(.goal)
    )]
    NoPath {
        start: Vec<Real>,
        goal: Vec<Real>,
        nodes: usize,
        reason: &'static str,
        /// the solids that stopped the last edge toward the goal
        blocks: String,
    },
}

/// Joints as people read them: `[0.6479, -0.2726, …]` (rad or mm, four
/// decimals).
fn joints(q: &[Real]) -> String {
    let parts: Vec<String> = q.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", parts.join(", "))
}

/// A node of a tree: its joints and its parent (itself for a root).
#[derive(Clone, Copy)]
struct Node {
    q: [Real; MAX_JOINTS],
    parent: u32,
}

/// SplitMix64: a tiny seeded stream, ours so that its bytes never change.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> Real {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as Real * (1.0 / (1u64 << 53) as Real)
    }
}

/// The search state: a world of its own (placements move it), the robot,
/// its joint box and metric.
struct Planner<'c> {
    world: World,
    robot: usize,
    n: usize,
    lo: [Real; MAX_JOINTS],
    hi: [Real; MAX_JOINTS],
    /// per joint, the bound of how far the robot's points move per unit
    /// of it [mm/rad | mm/mm]: the metric is in mm of travel
    weight: [Real; MAX_JOINTS],
    cfg: &'c PlanConfig,
    /// the pair that stopped the last failed edge
    last_block: Option<(SolidId, SolidId)>,
    self_pairs: bool,
    /// the nodes of the two trees
    nodes: usize,
}

/// Plans a path of robot `robot` from joints `start` to `goal` in `world`
/// (other robots and objects where they stand; held solids move with it).
pub fn plan(
    world: &World,
    robot: usize,
    start: &[Real],
    goal: &[Real],
    cfg: &PlanConfig,
) -> Result<Plan, PlanError> {
    let t0 = Instant::now();
    let mut p = Planner::new(world, robot, cfg);
    let n = p.n;
    for (which, q) in [("start", start), ("goal", goal)] {
        if let Some(joint) = (0..n).find(|&j| !(p.lo[j] - 1e-9..=p.hi[j] + 1e-9).contains(&q[j])) {
            return Err(PlanError::OutOfLimits {
                which,
                start: start.to_vec(),
                goal: goal.to_vec(),
                joint: joint + 1,
            });
        }
        if let Some((a, b, distance)) = p.blocked(q) {
            return Err(PlanError::Blocked {
                which,
                start: start.into(),
                goal: goal.into(),
                a: p.world.solids[a].name.clone(),
                b: p.world.solids[b].name.clone(),
                distance,
                margin: cfg.margin,
            });
        }
    }
    let mut path = match p.edge_free(start, goal) {
        true => vec![start.to_vec(), goal.to_vec()],
        false => {
            let direct_block = p.last_block;
            match p.connect_trees(start, goal, t0) {
                Ok((path, _)) => path,
                Err((nodes, reason)) => {
                    let blocks = direct_block.map_or("none".to_string(), |(a, b)| {
                        format!("{} and {}", p.world.solids[a].name, p.world.solids[b].name)
                    });
                    return Err(PlanError::NoPath {
                        start: start.to_vec(),
                        goal: goal.to_vec(),
                        nodes,
                        reason,
                        blocks,
                    });
                }
            }
        }
    };
    let nodes = p.nodes;
    p.shortcut(&mut path);
    let waypoints = p.fewest(&path);
    Ok(Plan { waypoints, nodes })
}

/// Checks a joint path of robot `robot` (its samples, in order, each
/// straight joint segment between two checked continuously) against
/// `cfg.margin` within `cfg.resolution`: `None` when it keeps the margin,
/// else the index of the first segment that does not (from 0: samples 0 to
/// 1) and the names of the pair that comes too close.
pub fn check_path<'q>(
    world: &World,
    robot: usize,
    samples: impl IntoIterator<Item = &'q [Real]>,
    cfg: &PlanConfig,
) -> Option<(usize, String, String)> {
    let mut p = Planner::new(world, robot, cfg);
    let mut prev: Option<&[Real]> = None;
    for (i, q) in samples.into_iter().enumerate() {
        let free = match prev {
            None => {
                p.blocked(q).is_none() || {
                    p.last_block = p.blocked(q).map(|(a, b, _)| (a, b));
                    false
                }
            }
            Some(a) => p.edge_free(a, q),
        };
        if !free {
            let (a, b) = p.last_block.unwrap_or((0, 0));
            let name = |id: SolidId| p.world.solids[id].name.clone();
            return Some((i.saturating_sub(1), name(a), name(b)));
        }
        prev = Some(q);
    }
    None
}

impl<'c> Planner<'c> {
    fn new(world: &World, robot: usize, cfg: &'c PlanConfig) -> Planner<'c> {
        let r = &world.robots[robot];
        let n = r.chain.dof().min(MAX_JOINTS);
        let (mut lo, mut hi, mut weight) =
            ([0.0; MAX_JOINTS], [0.0; MAX_JOINTS], [0.0; MAX_JOINTS]);
        for j in 0..n {
            let l = r.chain.joints[j].limits;
            let q = r.q.get(j).copied().unwrap_or(0.0);
            // a continuous joint: one turn either side of where it is
            lo[j] = if l.min.is_finite() {
                l.min
            } else {
                q - std::f64::consts::PI
            };
            hi[j] = if l.max.is_finite() {
                l.max
            } else {
                q + std::f64::consts::PI
            };
            weight[j] = r
                .rate
                .iter()
                .map(|row| row[j])
                .fold(0.0, Real::max)
                .max(1e-6);
        }
        let own = &r.solids;
        let self_pairs = world.pairs_of(robot).iter().any(|(_, b)| own.contains(b));
        Planner {
            world: world.clone(),
            robot,
            n,
            lo,
            hi,
            weight,
            cfg,
            last_block: None,
            self_pairs,
            nodes: 0,
        }
    }

    /// The distance of two joint vectors in mm of travel (each joint
    /// weighted by how far it can move the robot's points).
    fn dist(&self, a: &[Real], b: &[Real]) -> Real {
        (0..self.n)
            .map(|j| (self.weight[j] * (a[j] - b[j])).powi(2))
            .sum::<Real>()
            .sqrt()
    }

    /// The closest pair at `q` if closer than the margin (or a robot's own
    /// pair in contact).
    fn blocked(&mut self, q: &[Real]) -> Option<(SolidId, SolidId, Real)> {
        self.world.place(self.robot, &q[..self.n]);
        if let Some(c) = self
            .world
            .clearance(self.robot, self.cfg.margin.max(CONTACT_TOLERANCE))
        {
            return Some((c.a, c.b, c.distance));
        }
        if self.self_pairs {
            let own = &self.world.robots[self.robot].solids;
            for &(a, b) in self.world.pairs_of(self.robot) {
                if own.contains(&b) && self.world.contact(a, b).is_some() {
                    return Some((a, b, 0.0));
                }
            }
        }
        None
    }

    /// Whether the straight joint segment `a` → `b` keeps the margin: the
    /// clearance measured, the robot advanced by what the margin allows
    /// (the clearance beyond the margin over the bound of how fast its
    /// points move), at least by the resolution; then the robot's own
    /// pairs by the world's sweep.
    fn edge_free(&mut self, a: &[Real], b: &[Real]) -> bool {
        self.edge_free_with(a, b, self.cfg.margin)
    }

    /// [`Planner::edge_free`] against `margin`.
    fn edge_free_with(&mut self, a: &[Real], b: &[Real], margin: Real) -> bool {
        let n = self.n;
        let mut dq = [0.0; MAX_JOINTS];
        for j in 0..n {
            dq[j] = b[j] - a[j];
        }
        let rate = self.world.max_travel(self.robot, &dq[..n]);
        // a pair beyond this is not measured: the robot advances by it
        let horizon = margin + self.cfg.step.max(1.0);
        let least = if rate > 0.0 {
            self.cfg.resolution / rate
        } else {
            1.0
        };
        let mut s: Real = 0.0;
        let mut q = [0.0; MAX_JOINTS];
        loop {
            for j in 0..n {
                q[j] = a[j] + s * dq[j];
            }
            self.world.place(self.robot, &q[..n]);
            let d = match self.world.clearance(self.robot, horizon) {
                Some(c) if c.distance < margin.max(CONTACT_TOLERANCE) => {
                    self.last_block = Some((c.a, c.b));
                    return false;
                }
                Some(c) => c.distance,
                None => horizon,
            };
            if s >= 1.0 {
                break;
            }
            let ds = if rate > 0.0 {
                ((d - margin) / rate).max(least)
            } else {
                1.0
            };
            s = (s + ds).min(1.0);
        }
        if self.self_pairs {
            self.world.place(self.robot, &a[..n]);
            let own = self.world.robots[self.robot].solids.clone();
            let skip = |x: SolidId, y: SolidId| !(own.contains(&x) && own.contains(&y));
            if let Some(hit) = self.world.sweep(self.robot, &b[..n], &skip).hit {
                self.last_block = Some((hit.a, hit.b));
                return false;
            }
        }
        true
    }

    fn nearest(&self, tree: &[Node], q: &[Real]) -> usize {
        let mut best = (0, Real::INFINITY);
        for (i, node) in tree.iter().enumerate() {
            let d = self.dist(&node.q, q);
            if d < best.1 {
                best = (i, d);
            }
        }
        best.0
    }

    /// One step from `from` toward `to`, at most the step long.
    fn steer(&self, from: &[Real], to: &[Real]) -> ([Real; MAX_JOINTS], bool) {
        let d = self.dist(from, to);
        let mut q = [0.0; MAX_JOINTS];
        let (f, reached) = if d <= self.cfg.step {
            (1.0, true)
        } else {
            (self.cfg.step / d, false)
        };
        for j in 0..self.n {
            q[j] = from[j] + f * (to[j] - from[j]);
        }
        (q, reached)
    }

    /// Extends `tree` one step toward `q`: the new node's index, and
    /// whether it is `q`.
    fn extend(&mut self, tree: &mut Vec<Node>, q: &[Real]) -> Option<(usize, bool)> {
        let near = self.nearest(tree, q);
        let from = tree[near].q;
        let (new, reached) = self.steer(&from, q);
        if self.blocked(&new).is_some() || !self.edge_free(&from, &new) {
            return None;
        }
        tree.push(Node {
            q: new,
            parent: near as u32,
        });
        Some((tree.len() - 1, reached))
    }

    /// RRT-Connect: the path from `start` to `goal` through the trees, or
    /// the node count and why it stopped.
    #[allow(clippy::type_complexity)]
    fn connect_trees(
        &mut self,
        start: &[Real],
        goal: &[Real],
        t0: Instant,
    ) -> Result<(Vec<Vec<Real>>, usize), (usize, &'static str)> {
        let root = |q: &[Real]| {
            let mut a = [0.0; MAX_JOINTS];
            a[..self.n].copy_from_slice(&q[..self.n]);
            Node { q: a, parent: 0 }
        };
        let mut a = vec![root(start)];
        let mut b = vec![root(goal)];
        // whether `a` is the start's tree
        let mut a_is_start = true;
        let mut rng = Rng(self.cfg.seed ^ 0x05EE_D0FE_517A);
        let mut sample = [0.0; MAX_JOINTS];
        loop {
            let total = a.len() + b.len();
            self.nodes = total;
            if total >= self.cfg.max_nodes {
                return Err((total, "the node limit reached"));
            }
            if t0.elapsed() > self.cfg.budget {
                return Err((total, "the time budget spent"));
            }
            for j in 0..self.n {
                sample[j] = self.lo[j] + rng.next() * (self.hi[j] - self.lo[j]);
            }
            if let Some((new, _)) = self.extend(&mut a, &sample.clone()) {
                let target = a[new].q;
                // the other tree toward the new node until blocked
                loop {
                    match self.extend(&mut b, &target) {
                        Some((other, true)) => {
                            let (s_tree, s_end, g_tree, g_end) = match a_is_start {
                                true => (&a, new, &b, other),
                                false => (&b, other, &a, new),
                            };
                            let mut path = branch(s_tree, s_end, self.n);
                            path.reverse();
                            // the meeting node is in both branches
                            let mut back = branch(g_tree, g_end, self.n);
                            back.remove(0);
                            path.extend(back);
                            return Ok((path, a.len() + b.len()));
                        }
                        Some((_, false)) => continue,
                        None => break,
                    }
                }
            }
            std::mem::swap(&mut a, &mut b);
            a_is_start = !a_is_start;
        }
    }

    /// Random shortcuts: two points anywhere on the path (drawn by arc
    /// length, so on two different segments) joined straight when free,
    /// the corners between them dropped. Shortcuts between points of the
    /// segments, not only between corners, pull the path toward the
    /// shortest (the corners they add, the fewest-corners pass removes).
    /// The attempts stop early once `STALE` in a row have not shortened
    /// the path by a millimetre of travel.
    fn shortcut(&mut self, path: &mut Vec<Vec<Real>>) {
        const STALE: usize = 40;
        let mut rng = Rng(self.cfg.seed ^ 0x0000_5110_7C07);
        let mut stale = 0;
        for _ in 0..self.cfg.shortcuts {
            if path.len() < 3 || stale >= STALE {
                return;
            }
            let lengths: Vec<Real> = path.windows(2).map(|w| self.dist(&w[0], &w[1])).collect();
            let total: Real = lengths.iter().sum();
            let (a, b) = (rng.next() * total, rng.next() * total);
            let (a, b) = (a.min(b), a.max(b));
            let (i, fa) = locate(&lengths, a);
            let (j, fb) = locate(&lengths, b);
            stale += 1;
            if j <= i {
                continue;
            }
            let at = |k: usize, f: Real| -> Vec<Real> {
                (0..path[k].len())
                    .map(|d| path[k][d] + f * (path[k + 1][d] - path[k][d]))
                    .collect()
            };
            let (qa, qb) = (at(i, fa), at(j, fb));
            let before =
                lengths[i] * (1.0 - fa) + lengths[i + 1..j].iter().sum::<Real>() + lengths[j] * fb;
            let after = self.dist(&qa, &qb);
            if before - after < 1.0 {
                continue;
            }
            if self.edge_free_with(&qa, &qb, self.cfg.margin + self.cfg.pull_margin) {
                let tail = path.split_off(j + 1);
                path.truncate(i + 1);
                path.push(qa);
                path.push(qb);
                path.extend(tail);
                // a point drawn at a corner repeats it
                path.dedup_by(|x, y| x == y);
                stale = 0;
            }
        }
    }

    /// The fewest corners: from each kept one, the farthest corner it
    /// reaches straight.
    fn fewest(&mut self, path: &[Vec<Real>]) -> Vec<Vec<Real>> {
        let mut out = vec![path[0].clone()];
        let mut i = 0;
        while i + 1 < path.len() {
            let mut j = path.len() - 1;
            while j > i + 1 {
                let (qa, qb) = (path[i].clone(), path[j].clone());
                if self.edge_free(&qa, &qb) {
                    break;
                }
                j -= 1;
            }
            out.push(path[j].clone());
            i = j;
        }
        out
    }
}

/// The segment holding arc length `s` of a path whose segments are
/// `lengths` long, and the fraction of it at `s`.
fn locate(lengths: &[Real], s: Real) -> (usize, Real) {
    let mut rest = s;
    for (k, &l) in lengths.iter().enumerate() {
        if rest <= l || k + 1 == lengths.len() {
            return (
                k,
                if l > 0.0 {
                    (rest / l).clamp(0.0, 1.0)
                } else {
                    0.0
                },
            );
        }
        rest -= l;
    }
    (0, 0.0)
}

/// The joints from node `end` back to its tree's root.
fn branch(tree: &[Node], end: usize, n: usize) -> Vec<Vec<Real>> {
    let mut out = Vec::new();
    let mut i = end;
    loop {
        out.push(tree[i].q[..n].to_vec());
        if i == 0 {
            return out;
        }
        i = tree[i].parent as usize;
    }
}
