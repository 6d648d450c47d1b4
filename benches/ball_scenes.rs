//! The joint-space scenes EN EVITANT's planner is compared with OMPL on
//! (benches/peers/ompl_peer.py): a gantry of three prismatic axes carrying
//! a ball among boxes. Both sides check them identically: a state is valid
//! when the ball's centre is at least radius + margin from every box (the
//! exact distance of a point to a box; parry's ball–hull distance here), and
//! the joints are the ball's centre in mm, so a path's joint-space length
//! is its length in mm on both sides. `plan_cpu --scenes` prints them as
//! JSON for the Python side.

use lm::collision::World;
use lm::math::{Iso3, Real, Vec3};
use lm::robot::{parse_urdf, TriMesh, UrdfOptions};

/// One scene [mm].
pub struct BallScene {
    pub name: &'static str,
    /// the boxes, each by its lowest and highest corner
    pub boxes: &'static [([Real; 3], [Real; 3])],
    /// the joints' limits (the ball's centre)
    pub lo: [Real; 3],
    pub hi: [Real; 3],
    pub radius: Real,
    pub margin: Real,
    pub start: [Real; 3],
    pub goal: [Real; 3],
}

/// Two tables and a wall between them (tests/plan.rs's scene), then the
/// same wall up to the top of the stroke with a window in it.
pub const BALL_SCENES: [BallScene; 2] = [
    BallScene {
        name: "wall",
        boxes: &[
            ([-450.0, -150.0, 0.0], [-150.0, 150.0, 50.0]),
            ([150.0, -150.0, 0.0], [450.0, 150.0, 50.0]),
            ([-20.0, -600.0, 0.0], [20.0, 600.0, 400.0]),
        ],
        lo: [-500.0, -500.0, 0.0],
        hi: [500.0, 500.0, 800.0],
        radius: 20.0,
        margin: 10.0,
        start: [-300.0, 0.0, 100.0],
        goal: [300.0, 0.0, 100.0],
    },
    BallScene {
        name: "window",
        boxes: &[
            ([-450.0, -150.0, 0.0], [-150.0, 150.0, 50.0]),
            ([150.0, -150.0, 0.0], [450.0, 150.0, 50.0]),
            // the wall around a window 120 × 120 at y ∈ [140, 260],
            // z ∈ [490, 610]: for the ball's centre (30 mm from everything)
            // a square tube 60 mm wide and 40 mm long
            ([-20.0, -600.0, -100.0], [20.0, 600.0, 490.0]),
            ([-20.0, -600.0, 610.0], [20.0, 600.0, 900.0]),
            ([-20.0, -600.0, 490.0], [20.0, 140.0, 610.0]),
            ([-20.0, 260.0, 490.0], [20.0, 600.0, 610.0]),
        ],
        lo: [-500.0, -500.0, 0.0],
        hi: [500.0, 500.0, 800.0],
        radius: 20.0,
        margin: 10.0,
        start: [-300.0, 0.0, 100.0],
        goal: [300.0, 0.0, 100.0],
    },
];

fn box_mesh(lo: [Real; 3], hi: [Real; 3]) -> TriMesh {
    let vertices = (0..8)
        .map(|k| {
            Vec3::new(
                if k & 1 == 0 { lo[0] } else { hi[0] },
                if k & 2 == 0 { lo[1] } else { hi[1] },
                if k & 4 == 0 { lo[2] } else { hi[2] },
            )
        })
        .collect();
    let triangles = vec![
        [0, 2, 1],
        [1, 2, 3],
        [4, 5, 6],
        [5, 7, 6],
        [0, 1, 4],
        [1, 5, 4],
        [2, 6, 3],
        [3, 6, 7],
        [0, 4, 2],
        [2, 4, 6],
        [1, 3, 5],
        [3, 7, 5],
    ];
    TriMesh {
        vertices,
        triangles,
    }
}

/// The scene's world and the ball robot's index.
pub fn ball_world(s: &BallScene) -> (World, usize) {
    let joint = |name: &str, parent: &str, child: &str, axis: &str, k: usize| {
        format!(
            r#"<joint name="{name}" type="prismatic">
    <parent link="{parent}"/><child link="{child}"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="{axis}"/>
    <limit lower="{}" upper="{}" effort="1" velocity="1"/>
  </joint>"#,
            s.lo[k] / 1000.0,
            s.hi[k] / 1000.0
        )
    };
    let urdf = format!(
        r#"<robot name="ball">
  <link name="frame"/>
  {}
  <link name="carriage"/>
  {}
  <link name="beam"/>
  {}
  <link name="ball"><collision><geometry><sphere radius="{}"/></geometry></collision></link>
</robot>"#,
        joint("x", "frame", "carriage", "1 0 0", 0),
        joint("y", "carriage", "beam", "0 1 0", 1),
        joint("z", "beam", "ball", "0 0 1", 2),
        s.radius / 1000.0
    );
    let chain = parse_urdf(
        &urdf,
        std::path::Path::new("ball.urdf"),
        &UrdfOptions::default(),
    )
    .expect("the ball gantry")
    .chain;
    let mut w = World::new();
    for (k, (lo, hi)) in s.boxes.iter().enumerate() {
        w.add_object(&format!("box{k}"), &box_mesh(*lo, *hi), Iso3::identity())
            .expect("a box");
    }
    let r = w
        .add_robot("ball", &chain, Iso3::identity(), None, &s.start)
        .expect("the robot");
    (w, r)
}

/// The scene as JSON (for the Python peer).
pub fn scene_json(s: &BallScene) -> String {
    let v = |a: &[Real; 3]| format!("[{}, {}, {}]", a[0], a[1], a[2]);
    let boxes: Vec<String> = s
        .boxes
        .iter()
        .map(|(lo, hi)| format!("[{}, {}]", v(lo), v(hi)))
        .collect();
    format!(
        r#"{{"name": "{}", "boxes": [{}], "lo": {}, "hi": {}, "radius": {}, "margin": {}, "start": {}, "goal": {}}}"#,
        s.name,
        boxes.join(", "),
        v(&s.lo),
        v(&s.hi),
        s.radius,
        s.margin,
        v(&s.start),
        v(&s.goal)
    )
}

/// A joint path's length [mm].
pub fn path_length(waypoints: &[Vec<Real>]) -> Real {
    waypoints
        .windows(2)
        .map(|w| {
            w[0].iter()
                .zip(&w[1])
                .map(|(a, b)| (a - b) * (a - b))
                .sum::<Real>()
                .sqrt()
        })
        .sum()
}
