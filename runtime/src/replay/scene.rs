//! The replay's scene as data: each robot link's mesh in its link frame,
//! the cell's objects in theirs, and per frame of the replay the pose of
//! every body in STATION (forward kinematics here: the page does none),
//! the TCP path and the collisions. Written as compact JSON for the page.

use std::fmt::Write;

use crate::cell::Cell;
use crate::collision::{Carrier, SolidId, World};
use crate::executive::contacts::{CollisionEvent, HoldChange};
use crate::executive::{Executive, TraceRow};
use crate::math::{Iso3, Real, Vec3};
use crate::robot::{Geometry, Shape, MAX_JOINTS};

/// How the scene is sampled.
#[derive(Clone, Debug)]
pub struct SceneOptions {
    /// At most this many frames (more rows are thinned evenly; the last is
    /// always kept).
    pub max_frames: usize,
    /// Half the edge of the box drawn for a link with no geometry [mm].
    pub bare_link_half: Real,
}

impl Default for SceneOptions {
    fn default() -> SceneOptions {
        SceneOptions {
            max_frames: 2000,
            bare_link_half: 10.0,
        }
    }
}

/// The world as the run started (taken before it runs: the run moves the
/// robots and objects).
#[derive(Clone, Debug)]
pub struct Start {
    /// per robot, its joints [rad | mm]
    pub robot_q: Vec<Vec<Real>>,
    /// every solid's carrier and place in it at the start
    pub solids: Vec<(Carrier, Iso3)>,
    /// per robot, its gripper's opening [mm] (`None` without a gripper)
    pub opening: Vec<Option<Real>>,
}

impl Start {
    pub fn of(world: &World) -> Start {
        Start {
            robot_q: world.robots.iter().map(|r| r.q.clone()).collect(),
            solids: world
                .solids
                .iter()
                .map(|s| (s.carrier, s.shape_in_carrier))
                .collect(),
            opening: world
                .robots
                .iter()
                .map(|r| r.gripper.as_ref().map(|(f, _)| f.opening))
                .collect(),
        }
    }
}

/// Indexed triangles [mm] in their body's frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub vertices: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
}

/// What a drawn body is.
#[derive(Clone, Debug, PartialEq)]
pub enum BodyKind {
    /// link `link` of robot `robot` (from 0), in chain body `body`
    Link {
        robot: usize,
        body: usize,
        link: String,
    },
    /// a cell object, solid `solid` of the world
    Object { solid: SolidId },
    /// a finger of robot `robot`'s gripper (the second is the first's
    /// mirror in x), carried by the chain's last body
    Finger { robot: usize, mirror: bool },
}

/// One drawn body: its name (`robot/link` or the object's), what it is and
/// its mesh.
#[derive(Clone, Debug)]
pub struct Body {
    pub name: String,
    pub kind: BodyKind,
    pub mesh: Mesh,
}

/// The scene of one run.
#[derive(Clone, Debug)]
pub struct Scene {
    pub bodies: Vec<Body>,
    /// the frames' times [s], increasing
    pub times: Vec<Real>,
    /// `poses[frame][body]`: the body's frame in STATION
    pub poses: Vec<Vec<Iso3>>,
    /// `tcp[robot][frame]`: ROBOT(i)'s origin in STATION [mm]
    pub tcp: Vec<Vec<Vec3>>,
    pub collisions: Vec<CollisionEvent>,
    /// robot names, ROBOT(1) first
    pub robots: Vec<String>,
}

/// The scene of a run of `exec` in `cell` from `start`, its trace rows
/// `rows` (any thinned sample of them, robot by robot in time order).
pub fn scene(
    cell: &Cell,
    exec: &Executive,
    start: &Start,
    rows: &[TraceRow],
    options: &SceneOptions,
) -> Scene {
    let world = &exec.contacts.world;
    let mut bodies = Vec::new();
    for (r, rg) in world.robots.iter().enumerate() {
        for (b, body) in rg.chain.bodies.iter().enumerate() {
            for link in &body.links {
                let geo = if link.visual.is_empty() {
                    &link.collision
                } else {
                    &link.visual
                };
                let mut mesh = Mesh::default();
                for g in geo {
                    add_geometry(&mut mesh, g);
                }
                if mesh.triangles.is_empty() {
                    let h = options.bare_link_half;
                    add_box(&mut mesh, &Iso3::identity(), &Vec3::new(h, h, h));
                }
                bodies.push(Body {
                    name: format!("{}/{}", rg.name, link.name),
                    kind: BodyKind::Link {
                        robot: r,
                        body: b,
                        link: link.name.clone(),
                    },
                    mesh,
                });
            }
        }
        if let Some((f, _)) = &rg.gripper {
            for (k, mirror) in [false, true].into_iter().enumerate() {
                bodies.push(Body {
                    name: format!("{}/finger{}", rg.name, k + 1),
                    kind: BodyKind::Finger { robot: r, mirror },
                    mesh: finger_mesh(&f.mesh, mirror),
                });
            }
        }
    }
    for o in &cell.objects {
        let Some(solid) = world.solid_named(&o.name) else {
            continue; // a flat mesh the world left out
        };
        let mesh = Mesh {
            vertices: o.mesh.vertices.clone(),
            triangles: o.mesh.triangles.clone(),
        };
        bodies.push(Body {
            name: o.name.clone(),
            kind: BodyKind::Object { solid },
            mesh,
        });
    }

    // per robot, its rows in time order
    let n_robots = world.robots.len();
    let mut by_robot: Vec<Vec<&TraceRow>> = vec![Vec::new(); n_robots];
    for row in rows {
        if let Some(v) = (row.robot as usize)
            .checked_sub(1)
            .and_then(|i| by_robot.get_mut(i))
        {
            v.push(row);
        }
    }
    let times = frame_times(&by_robot, options.max_frames);

    let mut poses = Vec::with_capacity(times.len());
    let mut tcp = vec![Vec::with_capacity(times.len()); n_robots];
    let mut cursor = vec![0usize; n_robots];
    let mut holds = Holds::new(start, &exec.contacts.holds);
    for &t in &times {
        // each robot at its last row not after t (its start before its first)
        let mut body_frames = Vec::with_capacity(n_robots);
        let mut openings = Vec::with_capacity(n_robots);
        for (r, rg) in world.robots.iter().enumerate() {
            let rs = &by_robot[r];
            while cursor[r] + 1 < rs.len() && rs[cursor[r] + 1].t <= t {
                cursor[r] += 1;
            }
            let row = rs.get(cursor[r]).filter(|row| row.t <= t);
            let q: &[Real] = match row {
                Some(row) => &row.q,
                None => start.robot_q.get(r).map_or(&[][..], |q| q.as_slice()),
            };
            let q = &q[..q.len().min(rg.chain.dof())];
            let frames: [Iso3; MAX_JOINTS + 1] = if q.len() == rg.chain.dof() {
                rg.chain.body_poses(q)
            } else {
                [Iso3::identity(); MAX_JOINTS + 1]
            };
            let frames = frames.map(|f| rg.base_in_station * f);
            let origin = match row {
                Some(row) => Vec3::new(row.pose[0], row.pose[1], row.pose[2]),
                None => exec.robots.get(r).map_or(Vec3::zeros(), |s| {
                    s.arm.robot_in_station(q).translation.vector
                }),
            };
            tcp[r].push(origin);
            body_frames.push(frames);
            // the rows carry the opening; before its first row a robot has
            // the opening it started with
            let start_opening = start.opening.get(r).copied().flatten();
            openings.push(match row {
                Some(row) => start_opening.map(|_| row.opening),
                None => start_opening,
            });
        }
        holds.advance(t);
        let frame: Vec<Iso3> = bodies
            .iter()
            .map(|b| match &b.kind {
                BodyKind::Link {
                    robot, body, link, ..
                } => {
                    let rg = &world.robots[*robot];
                    let in_body = rg.chain.bodies[*body]
                        .links
                        .iter()
                        .find(|l| &l.name == link)
                        .map_or(Iso3::identity(), |l| l.link_in_body);
                    body_frames[*robot][*body] * in_body
                }
                BodyKind::Finger { robot, mirror } => {
                    let rg = &world.robots[*robot];
                    let last = rg.chain.bodies.len() - 1;
                    match (&rg.gripper, openings[*robot]) {
                        (Some((f, _)), Some(opening)) => {
                            body_frames[*robot][last]
                                * f.finger_in_body(&rg.chain, opening, *mirror)
                        }
                        _ => body_frames[*robot][last],
                    }
                }
                BodyKind::Object { solid } => match holds.now[*solid] {
                    (Carrier::Fixed, p) => p,
                    (Carrier::Body { robot, body }, p) => body_frames
                        .get(robot)
                        .map_or(p, |f| f[body.min(MAX_JOINTS)] * p),
                },
            })
            .collect();
        poses.push(frame);
    }
    Scene {
        bodies,
        times,
        poses,
        tcp,
        collisions: exec.contacts.events.clone(),
        robots: world.robots.iter().map(|r| r.name.clone()).collect(),
    }
}

/// The solids' carriers as the grasps and releases of the run went.
struct Holds<'a> {
    now: Vec<(Carrier, Iso3)>,
    log: &'a [HoldChange],
    next: usize,
}

impl<'a> Holds<'a> {
    fn new(start: &Start, log: &'a [HoldChange]) -> Holds<'a> {
        Holds {
            now: start.solids.clone(),
            log,
            next: 0,
        }
    }

    /// Applies every change made at or before `t` [s].
    fn advance(&mut self, t: Real) {
        while let Some(h) = self.log.get(self.next).filter(|h| h.t <= t) {
            if let Some(s) = self.now.get_mut(h.solid) {
                *s = (h.carrier, h.solid_in_carrier);
            }
            self.next += 1;
        }
    }
}

/// The frames' times: 0, then every row time of any robot, thinned evenly
/// to at most `max` (the first and the last kept).
fn frame_times(by_robot: &[Vec<&TraceRow>], max: usize) -> Vec<Real> {
    let mut all: Vec<Real> = std::iter::once(0.0)
        .chain(by_robot.iter().flatten().map(|r| r.t))
        .filter(|t| t.is_finite())
        .collect();
    all.sort_by(Real::total_cmp);
    all.dedup();
    let max = max.max(2);
    if all.len() <= max {
        return all;
    }
    let n = all.len();
    (0..max).map(|k| all[(k * (n - 1)) / (max - 1)]).collect()
}

/// A finger's mesh [mm] in its own frame; mirrored in x for the second
/// finger, its triangles turned so that they still face outwards.
fn finger_mesh(m: &crate::robot::TriMesh, mirror: bool) -> Mesh {
    if !mirror {
        return Mesh {
            vertices: m.vertices.clone(),
            triangles: m.triangles.clone(),
        };
    }
    Mesh {
        vertices: m
            .vertices
            .iter()
            .map(|v| Vec3::new(-v.x, v.y, v.z))
            .collect(),
        triangles: m.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect(),
    }
}

/// A shape's triangles, placed in the link frame.
fn add_geometry(mesh: &mut Mesh, g: &Geometry) {
    let p = &g.shape_in_link;
    match &g.shape {
        Shape::Box { half_extents } => add_box(mesh, p, half_extents),
        Shape::Cylinder {
            radius,
            half_length,
        } => add_cylinder(mesh, p, *radius, *half_length),
        Shape::Capsule {
            radius,
            half_length,
        } => {
            // a cylinder with a sphere at each end
            add_cylinder(mesh, p, *radius, *half_length);
            for z in [-half_length, *half_length] {
                let at = p * crate::math::translat(&Vec3::new(0.0, 0.0, z));
                add_sphere(mesh, &at, *radius);
            }
        }
        Shape::Sphere { radius } => add_sphere(mesh, p, *radius),
        Shape::Mesh(m) => {
            let base = mesh.vertices.len() as u32;
            mesh.vertices
                .extend(m.vertices.iter().map(|v| (p * na::Point3::from(*v)).coords));
            mesh.triangles
                .extend(m.triangles.iter().map(|t| t.map(|i| i + base)));
        }
    }
}

use nalgebra as na;

fn push(mesh: &mut Mesh, p: &Iso3, v: Vec3) -> u32 {
    mesh.vertices.push((p * na::Point3::from(v)).coords);
    mesh.vertices.len() as u32 - 1
}

fn add_box(mesh: &mut Mesh, p: &Iso3, h: &Vec3) {
    let mut ids = [0u32; 8];
    for (k, id) in ids.iter_mut().enumerate() {
        let s = |bit: usize, e: Real| if k & bit != 0 { e } else { -e };
        *id = push(mesh, p, Vec3::new(s(1, h.x), s(2, h.y), s(4, h.z)));
    }
    // outward faces, counter-clockwise seen from outside
    const FACES: [[usize; 4]; 6] = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    for f in FACES {
        mesh.triangles.push([ids[f[0]], ids[f[1]], ids[f[2]]]);
        mesh.triangles.push([ids[f[0]], ids[f[2]], ids[f[3]]]);
    }
}

/// Sides of a drawn round shape.
const ROUND: usize = 16;

fn add_cylinder(mesh: &mut Mesh, p: &Iso3, radius: Real, half: Real) {
    let base = mesh.vertices.len() as u32;
    for k in 0..ROUND {
        let a = std::f64::consts::TAU * k as Real / ROUND as Real;
        let (s, c) = a.sin_cos();
        push(mesh, p, Vec3::new(radius * c, radius * s, -half));
        push(mesh, p, Vec3::new(radius * c, radius * s, half));
    }
    let bottom = push(mesh, p, Vec3::new(0.0, 0.0, -half));
    let top = push(mesh, p, Vec3::new(0.0, 0.0, half));
    let n = ROUND as u32;
    for k in 0..n {
        let (a0, a1) = (base + 2 * k, base + 2 * k + 1);
        let (b0, b1) = (base + 2 * ((k + 1) % n), base + 2 * ((k + 1) % n) + 1);
        mesh.triangles.push([a0, b0, b1]);
        mesh.triangles.push([a0, b1, a1]);
        mesh.triangles.push([bottom, b0, a0]);
        mesh.triangles.push([top, a1, b1]);
    }
}

fn add_sphere(mesh: &mut Mesh, p: &Iso3, radius: Real) {
    let rings = ROUND / 2;
    let base = mesh.vertices.len() as u32;
    for i in 0..=rings {
        let polar = std::f64::consts::PI * i as Real / rings as Real;
        for k in 0..ROUND {
            let a = std::f64::consts::TAU * k as Real / ROUND as Real;
            let v = Vec3::new(polar.sin() * a.cos(), polar.sin() * a.sin(), polar.cos()) * radius;
            push(mesh, p, v);
        }
    }
    let n = ROUND as u32;
    for i in 0..rings as u32 {
        for k in 0..n {
            let a = base + i * n + k;
            let b = base + i * n + (k + 1) % n;
            let c = base + (i + 1) * n + k;
            let d = base + (i + 1) * n + (k + 1) % n;
            mesh.triangles.push([a, c, d]);
            mesh.triangles.push([a, d, b]);
        }
    }
}

/// A number rounded to `digits` decimals, without trailing zeros (`-0`
/// is `0`; a non-finite number is `0`: JSON has none).
fn num(out: &mut String, x: Real, digits: usize) {
    if !x.is_finite() {
        out.push('0');
        return;
    }
    let mut s = format!("{x:.digits$}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".into();
    }
    out.push_str(&s);
}

/// Lengths to 0.01 mm.
const MM: usize = 2;
/// Angles to 1e-5 rad, times to 1e-6 s.
const RAD: usize = 5;
const SEC: usize = 6;

fn vec3(out: &mut String, v: &Vec3, digits: usize) {
    num(out, v.x, digits);
    out.push(',');
    num(out, v.y, digits);
    out.push(',');
    num(out, v.z, digits);
}

fn string(out: &mut String, s: &str) {
    out.push_str(&serde_json::Value::String(s.to_string()).to_string());
}

impl Scene {
    /// The scene as compact JSON: `bodies` (name, robot or null, `v` the
    /// vertices flat [mm], `i` the triangles flat), `t` the frames' times
    /// [s], `p` per frame per body its pose flat (x, y, z [mm], then the
    /// rotation vector: axis × angle [rad]), `tcp` per robot its path flat
    /// [mm], `collisions` (t, line, a, b), `robots` their names.
    pub fn to_json(&self) -> String {
        let mut o = String::with_capacity(1 << 16);
        o.push_str("{\"robots\":[");
        for (k, r) in self.robots.iter().enumerate() {
            if k > 0 {
                o.push(',');
            }
            string(&mut o, r);
        }
        o.push_str("],\"bodies\":[");
        for (k, b) in self.bodies.iter().enumerate() {
            if k > 0 {
                o.push(',');
            }
            o.push_str("{\"name\":");
            string(&mut o, &b.name);
            match &b.kind {
                BodyKind::Link { robot, .. } | BodyKind::Finger { robot, .. } => {
                    let _ = write!(o, ",\"robot\":{robot}");
                }
                BodyKind::Object { .. } => o.push_str(",\"robot\":null"),
            }
            o.push_str(",\"v\":[");
            for (j, v) in b.mesh.vertices.iter().enumerate() {
                if j > 0 {
                    o.push(',');
                }
                vec3(&mut o, v, MM);
            }
            o.push_str("],\"i\":[");
            for (j, t) in b.mesh.triangles.iter().enumerate() {
                if j > 0 {
                    o.push(',');
                }
                let _ = write!(o, "{},{},{}", t[0], t[1], t[2]);
            }
            o.push_str("]}");
        }
        o.push_str("],\"t\":[");
        for (k, t) in self.times.iter().enumerate() {
            if k > 0 {
                o.push(',');
            }
            num(&mut o, *t, SEC);
        }
        o.push_str("],\"p\":[");
        for (k, frame) in self.poses.iter().enumerate() {
            if k > 0 {
                o.push(',');
            }
            o.push('[');
            for (j, p) in frame.iter().enumerate() {
                if j > 0 {
                    o.push(',');
                }
                vec3(&mut o, &p.translation.vector, MM);
                o.push(',');
                vec3(&mut o, &p.rotation.scaled_axis(), RAD);
            }
            o.push(']');
        }
        o.push_str("],\"tcp\":[");
        for (k, path) in self.tcp.iter().enumerate() {
            if k > 0 {
                o.push(',');
            }
            o.push('[');
            for (j, v) in path.iter().enumerate() {
                if j > 0 {
                    o.push(',');
                }
                vec3(&mut o, v, MM);
            }
            o.push(']');
        }
        o.push_str("],\"collisions\":[");
        for (k, c) in self.collisions.iter().enumerate() {
            if k > 0 {
                o.push(',');
            }
            o.push_str("{\"t\":");
            num(&mut o, c.t, SEC);
            let _ = write!(o, ",\"line\":{},\"a\":", c.line);
            string(&mut o, &c.a);
            o.push_str(",\"b\":");
            string(&mut o, &c.b);
            o.push('}');
        }
        o.push_str("]}");
        o
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_rounded_and_trimmed() {
        let mut s = String::new();
        for (x, d) in [
            (1.234567, 2),
            (2.0, 2),
            (-0.001, 2),
            (0.1, 5),
            (Real::NAN, 2),
        ] {
            num(&mut s, x, d);
            s.push(' ');
        }
        assert_eq!(s, "1.23 2 0 0.1 0 ");
    }

    #[test]
    fn frames_are_thinned_evenly_and_keep_both_ends() {
        let rows: Vec<TraceRow> = (0..5000)
            .map(|k| TraceRow {
                t: 0.004 * (k + 1) as Real,
                robot: 1,
                line: 1,
                segment: 1,
                q: vec![],
                qd: vec![],
                pose: [0.0; 6],
                opening: 0.0,
            })
            .collect();
        let refs = vec![rows.iter().collect::<Vec<_>>()];
        let t = frame_times(&refs, 100);
        assert_eq!(t.len(), 100);
        assert_eq!(t[0], 0.0);
        assert_eq!(*t.last().unwrap(), rows.last().unwrap().t);
        assert!(t.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn a_box_has_twelve_outward_triangles() {
        let mut m = Mesh::default();
        add_box(&mut m, &Iso3::identity(), &Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(m.triangles.len(), 12);
        for t in &m.triangles {
            let [a, b, c] = t.map(|i| m.vertices[i as usize]);
            let n = (b - a).cross(&(c - a));
            let centre = (a + b + c) / 3.0;
            assert!(n.dot(&centre) > 0.0, "inward face {t:?}");
        }
    }
}
