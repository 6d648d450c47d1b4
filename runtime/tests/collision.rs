//! The collision world on cases with analytic answers: a probe meeting a
//! box at the time and distance geometry gives, a thin probe crossing a thin
//! plate in one 5 mm step caught (and the same plate 5 mm aside not), a
//! folded arm's self-collision caught while its adjacent links, which
//! overlap at every joint, are never reported, and clearances equal to the
//! distances between boxes.

#[path = "support/robot_common.rs"]
mod robot_common;

use std::path::Path;

use lm::collision::{World, CONTACT_TOLERANCE};
use lm::math::{Iso3, Real, Vec3};
use lm::robot::{parse_urdf, Chain, TriMesh, UrdfOptions};

/// A box mesh [mm] centred on `c` with half extents `h`.
fn box_mesh(c: Vec3, h: Vec3) -> TriMesh {
    robot_common::box_mesh(c - h, c + h)
}

/// One prismatic joint along x carrying `geometry` (URDF, metres).
fn probe(geometry: &str) -> Chain {
    let urdf = format!(
        r#"<robot name="probe">
  <link name="rail"/>
  <joint name="slide" type="prismatic">
    <parent link="rail"/><child link="tip"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-10" upper="10" effort="1" velocity="10"/>
  </joint>
  <link name="tip"><collision><geometry>{geometry}</geometry></collision></link>
</robot>"#
    );
    parse_urdf(&urdf, Path::new("probe.urdf"), &UrdfOptions::default())
        .unwrap()
        .chain
}

/// A probe of radius 5 mm at x = 0 sliding along x, and a 100 mm cube
/// centred on x = 200.
fn sphere_and_cube() -> (World, usize) {
    let mut w = World::new();
    w.add_object(
        "cube",
        &box_mesh(Vec3::new(200.0, 0.0, 0.0), Vec3::repeat(50.0)),
        Iso3::identity(),
    )
    .unwrap();
    let r = w
        .add_robot(
            "probe",
            &probe(r#"<sphere radius="0.005"/>"#),
            Iso3::identity(),
            None,
            &[0.0],
        )
        .unwrap();
    (w, r)
}

#[test]
fn a_sphere_meets_a_box_where_geometry_says() {
    // a sphere of radius 5 mm from x = 0 towards a 100 mm cube centred on
    // x = 200: the surfaces meet when the centre is at x = 145
    let (mut w, r) = sphere_and_cube();
    // one step of 300 mm: the contact is found inside it
    let sweep = w.sweep(r, &[300.0], &|_, _| false);
    let hit = sweep.hit.expect("the probe reaches the cube");
    let x = hit.s * 300.0;
    assert!((x - 145.0).abs() < 0.01, "contact at x = {x}");
    assert!(
        hit.distance <= CONTACT_TOLERANCE,
        "distance {} at contact",
        hit.distance
    );
    assert_eq!(w.solids[hit.a].name, "probe/tip");
    assert_eq!(w.solids[hit.b].name, "cube");
    // the robot is left where the contact begins
    assert!((w.robots[r].q[0] - x).abs() < 1e-12);
    // and the time along a step of 0.1 s from t = 1 s is the analytic one
    let t = 1.0 + hit.s * 0.1;
    assert!((t - (1.0 + 145.0 / 300.0 * 0.1)).abs() < 0.01 / 3000.0);
}

#[test]
fn a_contact_begins_at_the_analytic_time_in_any_number_of_steps() {
    // the same approach in steps of 7 mm: the step holding x = 145 finds it
    let (mut w, r) = sphere_and_cube();
    let mut x0 = 0.0;
    loop {
        let x1 = x0 + 7.0;
        if let Some(hit) = w.sweep(r, &[x1], &|_, _| false).hit {
            let x = x0 + hit.s * 7.0;
            assert!((x - 145.0).abs() < 0.01, "contact at x = {x}");
            break;
        }
        assert!(x1 < 200.0, "missed");
        x0 = x1;
    }
}

/// A 0.2 mm plate across the x axis at x = 2.5 mm, `aside` mm off in y.
fn plate_world(aside: Real) -> (World, usize) {
    let mut w = World::new();
    w.add_object(
        "plate",
        &box_mesh(Vec3::new(2.5, aside, 0.0), Vec3::new(0.1, 2.0, 2.0)),
        Iso3::identity(),
    )
    .unwrap();
    // a 0.2 mm probe (cube of 0.2 mm)
    let r = w
        .add_robot(
            "probe",
            &probe(r#"<box size="0.0002 0.0002 0.0002"/>"#),
            Iso3::identity(),
            None,
            &[0.0],
        )
        .unwrap();
    (w, r)
}

#[test]
fn a_thin_probe_at_5000_mm_per_s_cannot_jump_a_thin_plate() {
    // 5,000 mm/s for one 1 ms servo tick: 5 mm, from x = 0 to x = 5; both
    // ends are clear of the plate, which lies between them
    let (mut w, r) = plate_world(0.0);
    let hit = w.sweep(r, &[5.0], &|_, _| false).hit.expect("caught");
    // the probe's face (x + 0.1) meets the plate's (2.4)
    let x = hit.s * 5.0;
    assert!((x - 2.3).abs() < 0.01, "contact at x = {x}");
    // the same plate 5 mm aside is not touched
    let (mut w, r) = plate_world(5.0);
    let sweep = w.sweep(r, &[5.0], &|_, _| false);
    assert!(sweep.hit.is_none());
    assert_eq!(w.robots[r].q[0], 5.0);
}

/// A planar three-link arm about z (URDF, metres): links of 400 mm, 300 mm
/// and 300 mm as 40 mm boxes along x from each joint, overlapping their
/// neighbours at the joints.
fn folding_arm() -> Chain {
    let link = |name: &str, len: f64| {
        format!(
            r#"<link name="{name}"><collision><origin xyz="{} 0 0"/><geometry><box size="{} 0.04 0.04"/></geometry></collision></link>"#,
            len / 2.0,
            len + 0.04
        )
    };
    let joint = |name: &str, parent: &str, child: &str, x: f64| {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><origin xyz="{x} 0 0"/><axis xyz="0 0 1"/><limit lower="-3.2" upper="3.2" effort="1" velocity="1"/></joint>"#
        )
    };
    let urdf = format!(
        r#"<robot name="arm"><link name="base"/>{}{}{}{}{}{}</robot>"#,
        joint("j1", "base", "l1", 0.0),
        link("l1", 0.4),
        joint("j2", "l1", "l2", 0.4),
        link("l2", 0.3),
        joint("j3", "l2", "l3", 0.3),
        link("l3", 0.3),
    );
    parse_urdf(&urdf, Path::new("arm.urdf"), &UrdfOptions::default())
        .unwrap()
        .chain
}

#[test]
fn a_folded_arm_hits_itself_and_adjacent_links_never_do() {
    let chain = folding_arm();
    let mut w = World::new();
    let r = w
        .add_robot("arm", &chain, Iso3::identity(), None, &[0.0, 0.0, 0.0])
        .unwrap();
    // stretched: l1–l2 and l2–l3 overlap at their joints, but they are
    // joined by a joint: no contact
    assert!(w.contacts(r).is_empty());
    assert!(w.distance(0, 1) == 0.0, "the adjacent boxes do overlap");
    // folding joint 3 back over l2 only brings l3 against l2 (adjacent):
    // never reported
    let sweep = w.sweep(r, &[0.0, 0.0, 3.1], &|_, _| false);
    assert!(sweep.hit.is_none(), "{:?}", sweep.hit);
    // folding joint 2 back lays l2 and l3 over l1: l3 (not adjacent to l1)
    // meets it
    let mut w = World::new();
    let r = w
        .add_robot("arm", &chain, Iso3::identity(), None, &[0.0, 0.0, 0.0])
        .unwrap();
    let hit = w
        .sweep(r, &[0.0, 3.1, 0.0], &|_, _| false)
        .hit
        .expect("self-collision");
    let names = [&w.solids[hit.a].name, &w.solids[hit.b].name];
    assert!(
        names.contains(&&"arm/l1".to_string()) && names.contains(&&"arm/l3".to_string()),
        "{names:?}"
    );
    // analytic: with q3 = 0, l2 and l3 are one bar from the elbow (400, 0)
    // at angle θ; l3's box spans 280..620 mm along it, ±20 mm across. Its
    // lowest corner (280 mm out, 20 mm across) is at y = 280 sin θ − 20 |cos θ|
    // and meets l1's top face y = 20 when, with θ = π − φ,
    // 280 sin φ − 20 cos φ = 20
    let (a, w) = (280.0f64, 20.0f64);
    let alpha = w.atan2(a);
    let phi = alpha + (w / a.hypot(w)).asin();
    let theta = std::f64::consts::PI - phi;
    let found = hit.s * 3.1;
    // 1 µm along a 280 mm lever: 4e-6 rad
    assert!((found - theta).abs() < 1e-5, "{found} vs {theta}");
}

#[test]
fn clearance_is_the_distance_between_boxes() {
    let mut w = World::new();
    // a 20 mm cube probe at the origin, two boxes at known distances
    w.add_object(
        "face",
        &box_mesh(Vec3::new(100.0, 0.0, 0.0), Vec3::new(10.0, 50.0, 50.0)),
        Iso3::identity(),
    )
    .unwrap();
    w.add_object(
        "corner",
        &box_mesh(Vec3::new(-60.0, -70.0, 0.0), Vec3::new(10.0, 10.0, 10.0)),
        Iso3::identity(),
    )
    .unwrap();
    let r = w
        .add_robot(
            "probe",
            &probe(r#"<box size="0.02 0.02 0.02"/>"#),
            Iso3::identity(),
            None,
            &[0.0],
        )
        .unwrap();
    let c = w.clearance(r, Real::INFINITY).unwrap();
    // face: 90 − 10 = 80; corner: edge to edge (−50 − (−10), −60 − (−10))
    // = (40, 50) → √(40² + 50²) = 64.03…
    let corner = (40.0f64.powi(2) + 50.0f64.powi(2)).sqrt();
    assert!((c.distance - corner).abs() < 1e-6, "{}", c.distance);
    assert_eq!(w.solids[c.b].name, "corner");
    // moved 30 mm along x: the face is 50 mm away, the corner farther
    w.place(r, &[30.0]);
    let c = w.clearance(r, Real::INFINITY).unwrap();
    assert!((c.distance - 50.0).abs() < 1e-6, "{}", c.distance);
    assert_eq!(w.solids[c.b].name, "face");
    // pairs whose boxes are farther than the bound are not measured
    assert!(w.clearance(r, 49.0).is_none());
}

/// The distances python-fcl (FCL 0.7, triangle-mesh BVHs) measures between
/// the models' meshes at the poses of `benches/peers/collision_fcl.py`.
#[test]
fn distances_match_python_fcl_on_the_same_meshes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let data: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("runtime/tests/data/collision_fcl.json")).unwrap(),
    )
    .unwrap();
    let pose = |v: &serde_json::Value| {
        let p: Vec<f64> = v
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        lm::math::trsf(p[0], p[1], p[2], p[3], p[4], p[5])
    };
    let cases = data["cases"].as_array().unwrap();
    assert!(cases.len() >= 6);
    for c in cases {
        let mesh =
            |k: &str| TriMesh::load(&root.join(c[k].as_str().unwrap()), Vec3::repeat(1.0)).unwrap();
        let mut w = World::new();
        let a = w.add_object("a", &mesh("a"), pose(&c["pose_a"])).unwrap();
        let b = w.add_object("b", &mesh("b"), pose(&c["pose_b"])).unwrap();
        let fcl = c["distance_mm"].as_f64().unwrap();
        let ours = w.distance(a, b);
        assert!(fcl > 1.0, "a case of separated meshes");
        assert!(
            (ours - fcl).abs() < 1e-6,
            "{} – {}: {ours} vs FCL {fcl}",
            c["a"],
            c["b"]
        );
    }
}

#[test]
fn an_allowed_penetration_stops_at_its_depth_in_any_step() {
    // the sphere of radius 5 mm towards the cube again, the pair allowed
    // 2 mm: it touches at x = 145 and is stopped at x = 147 (2 mm deep),
    // whether in one 300 mm step or in steps of 0.7 mm
    for step in [300.0, 0.7] {
        let (mut w, r) = sphere_and_cube();
        let mut x0 = 0.0;
        let hit = loop {
            let x1 = x0 + step;
            if let Some(hit) = w.sweep_with(r, &[x1], &|_, _| Some(2.0)).hit {
                break (x0 + hit.s * step, hit);
            }
            assert!(x1 < 250.0, "missed");
            x0 = x1;
        };
        let (x, h) = hit;
        // at least the allowance deep, within the tolerance beyond it
        let slack = CONTACT_TOLERANCE + 1e-9;
        assert!(
            x >= 147.0 - 1e-9 && x <= 147.0 + slack,
            "step {step}: stopped at x = {x}"
        );
        assert!(h.depth >= 2.0 && h.depth <= 2.0 + slack, "{}", h.depth);
        // the ordinary rule stops at the touch
        w.place(r, &[0.0]);
        let hit = w.sweep_with(r, &[300.0], &|_, _| Some(0.0)).hit.unwrap();
        assert!((hit.s * 300.0 - 145.0).abs() < 0.01);
        assert_eq!(hit.depth, 0.0);
    }
}

/// The PUMA 560 among boxes, on random joint-line motions in small steps
/// (issue #15): the world that keeps its distance bounds between steps,
/// places its solids only when a check needs them and tracks clearance
/// with its odometers finds, step for step, the same hits (where, which
/// pair, distance, depth), leaves the robot at the same joints with every
/// solid at the same pose, and reports the same clearance minima (value,
/// pair, step) as a brute-force world that forgets everything before each
/// step and measures every pair for the clearance — bit for bit.
#[test]
fn bounds_and_lazy_placement_change_nothing_against_brute_force() {
    use lm::collision::ClearanceTracker;
    let chain = robot_common::load("puma560/puma560.urdf");
    let scene = |w: &mut World| {
        // a table under the arm, two pillars and a shelf within its reach
        for (name, c, h) in [
            (
                "table",
                Vec3::new(0.0, 0.0, -300.0),
                Vec3::new(900.0, 900.0, 20.0),
            ),
            (
                "pillar1",
                Vec3::new(450.0, 250.0, 0.0),
                Vec3::new(40.0, 40.0, 400.0),
            ),
            (
                "pillar2",
                Vec3::new(-300.0, -450.0, 100.0),
                Vec3::new(60.0, 30.0, 500.0),
            ),
            (
                "shelf",
                Vec3::new(0.0, 550.0, 500.0),
                Vec3::new(300.0, 80.0, 10.0),
            ),
        ] {
            w.add_object(name, &box_mesh(c, h), Iso3::identity())
                .unwrap();
        }
    };
    for seed in 1..=4u64 {
        let mut rng = robot_common::Rng(seed);
        let q_start = robot_common::random_q(&chain, &mut rng, 0.2);
        let mut worlds: Vec<World> = (0..2).map(|_| World::new()).collect();
        for w in &mut worlds {
            scene(w);
            w.add_robot("puma", &chain, Iso3::identity(), None, q_start.as_slice())
                .unwrap();
        }
        let r = 0;
        let mut tracker = ClearanceTracker::default();
        // the running minima (distance, pair, step) of both worlds
        let mut best: [Option<(Real, usize, usize, usize)>; 2] = [None, None];
        let mut touching: Vec<(usize, usize)> = Vec::new();
        let mut q = q_start.as_slice().to_vec();
        let (mut hits, mut queries) = (0, 0);
        let mut step = 0;
        for _motion in 0..12 {
            let target = robot_common::random_q(&chain, &mut rng, 0.1);
            let from = q.clone();
            let n = 40;
            for i in 1..=n {
                let s = i as Real / n as Real;
                let q_next: Vec<Real> = from
                    .iter()
                    .zip(target.as_slice())
                    .map(|(a, b)| a + s * (b - a))
                    .collect();
                let skip = |a: usize, b: usize| touching.contains(&(a, b));
                let fast = worlds[0].sweep(r, &q_next, &skip);
                // brute force: placed again, so that nothing of the last
                // step is kept
                let brute = &mut worlds[1];
                brute.place(r, &q);
                let slow = brute.sweep(r, &q_next, &skip);
                assert_eq!(fast.hit, slow.hit, "seed {seed} step {step}");
                queries += fast.queries;
                let (a, b) = (&worlds[0], &worlds[1]);
                assert_eq!(a.robots[r].q, b.robots[r].q, "seed {seed} step {step}");
                for id in 0..a.solids.len() {
                    assert_eq!(a.pose(id), b.pose(id), "seed {seed} step {step} solid {id}");
                    assert_eq!(a.aabb(id), b.aabb(id), "seed {seed} step {step} solid {id}");
                }
                if let Some(h) = fast.hit {
                    hits += 1;
                    touching.push((h.a, h.b));
                }
                touching.retain(|&(x, y)| a.distance(x, y) <= CONTACT_TOLERANCE);
                q = a.robots[r].q.clone();
                // the clearance: tracked below the minimum so far, and
                // every pair not the robot's measured
                let below = best[0].map_or(Real::INFINITY, |c| c.0);
                if let Some(c) = a.clearance_tracked(r, &mut tracker, below) {
                    best[0] = Some((c.distance, c.a, c.b, step));
                }
                let own = &b.robots[r].solids;
                for &(x, y) in b.pairs_of(r) {
                    if own.contains(&y) {
                        continue;
                    }
                    let d = b.distance(x, y);
                    if best[1].is_none_or(|c| d < c.0) {
                        best[1] = Some((d, x, y, step));
                    }
                }
                assert_eq!(
                    best[0].map(|c| (c.0, c.3)),
                    best[1].map(|c| (c.0, c.3)),
                    "seed {seed} step {step}"
                );
                // the pair found is at that distance (the pair itself may
                // differ only where two pairs tie to the bit)
                if let Some((d, x, y, at)) = best[0] {
                    if at == step {
                        assert_eq!(a.distance(x, y), d, "seed {seed} step {step}");
                    }
                }
                step += 1;
            }
            q = worlds[0].robots[r].q.clone();
        }
        // the scene is close enough for the bounds to matter: contacts and
        // queries happen, and most steps still make none
        assert!(queries > 0, "seed {seed}: no query at all");
        eprintln!("seed {seed}: {step} steps, {hits} hits, {queries} queries");
    }
}
