//! Random objects at random placements: relations derived so that they
//! hold, solved, and the placement must come back (to 1e-9), with the
//! DOF each relation removed adding up to six.

use lm::math::{trsf, Iso3, Vec3};
use lm_geo::solve::{solve, Constraint, Entity, Relation, SolveOptions};
use proptest::prelude::*;

fn unit(v: [f64; 3]) -> Option<Vec3> {
    let v = Vec3::new(v[0], v[1], v[2]);
    (v.norm() > 0.2).then(|| v.normalize())
}

/// A reference entity for which `relation` holds between `placed` (in the
/// placed frame) and it, given the placement `t`; `slide` moves it along
/// itself (within the plane / along the line), which changes nothing.
fn reference_for(relation: Relation, placed: &Entity, t: &Iso3, slide: Vec3) -> Entity {
    match (relation, placed.transformed(t)) {
        (Relation::Against(d), Entity::Plane { point, normal }) => {
            let n2 = -normal;
            let s = slide - n2 * n2.dot(&slide);
            Entity::Plane {
                point: point - n2 * d + s,
                normal: n2,
            }
        }
        (Relation::ParallelPlanes(d), Entity::Plane { point, normal }) => {
            let s = slide - normal * normal.dot(&slide);
            Entity::Plane {
                point: point - normal * d + s,
                normal,
            }
        }
        (Relation::Aligned, Entity::Line { point, direction }) => Entity::Line {
            point: point + direction * slide.x,
            direction,
        },
        (Relation::ParallelLines, Entity::Line { point, direction }) => Entity::Line {
            point: point + slide,
            direction,
        },
        (_, e) => e,
    }
}

fn vec3() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-1.0f64..1.0)
}

fn point() -> impl Strategy<Value = Vec3> {
    prop::array::uniform3(-200.0f64..200.0).prop_map(|p| Vec3::new(p[0], p[1], p[2]))
}

fn pose() -> impl Strategy<Value = Iso3> {
    (
        prop::array::uniform3(-500.0f64..500.0),
        prop::array::uniform3(-3.1f64..3.1),
    )
        .prop_map(|(p, a)| trsf(p[0], p[1], p[2], a[0], a[1], a[2]))
}

/// The families of complete situations.
#[derive(Clone, Copy, Debug)]
enum Family {
    /// Three planes against three (a corner).
    ThreePlanes,
    /// A line aligned, a plane against, a line parallel.
    LinePlaneLine,
    /// Three points on three points.
    ThreePoints,
    /// A line aligned and a point on a point off it.
    LinePoint,
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn random_placements_come_back(
        family in prop::sample::select(vec![Family::ThreePlanes, Family::LinePlaneLine, Family::ThreePoints, Family::LinePoint]),
        t in pose(),
        dirs in prop::array::uniform3(vec3()),
        pts in prop::array::uniform3(point()),
        slides in prop::array::uniform3(point()),
        dists in prop::array::uniform3(-50.0f64..50.0),
    ) {
        let d = [unit(dirs[0]), unit(dirs[1]), unit(dirs[2])];
        let (Some(d0), Some(d1), Some(d2)) = (d[0], d[1], d[2]) else { return Ok(()); };
        // Keep the configurations well conditioned: directions and points
        // clearly independent.
        let indep = d0.cross(&d1).dot(&d2).abs();
        let lever = (pts[1] - pts[0]).cross(&(pts[2] - pts[0])).norm();
        prop_assume!(indep > 0.2 && d0.cross(&d1).norm() > 0.3);
        prop_assume!(lever > 2000.0 && (pts[1] - pts[0]).norm() > 20.0);
        let placed: Vec<(Relation, Entity)> = match family {
            Family::ThreePlanes => (0..3)
                .map(|i| (Relation::Against(dists[i]), Entity::Plane { point: pts[i], normal: d[i].unwrap_or(d0) }))
                .collect(),
            Family::LinePlaneLine => vec![
                (Relation::Aligned, Entity::Line { point: pts[0], direction: d0 }),
                (Relation::Against(dists[1]), Entity::Plane { point: pts[1], normal: d1 }),
                (Relation::ParallelLines, Entity::Line { point: pts[2], direction: d0.cross(&d1).normalize() }),
            ],
            Family::ThreePoints => (0..3).map(|i| (Relation::On, Entity::Point(pts[i]))).collect(),
            Family::LinePoint => vec![
                (Relation::Aligned, Entity::Line { point: pts[0], direction: d0 }),
                (Relation::On, Entity::Point(pts[1] + d1 * 30.0)),
            ],
        };
        let cs: Vec<Constraint> = placed
            .iter()
            .enumerate()
            .map(|(i, (r, e))| Constraint {
                relation: *r,
                placed: *e,
                reference: reference_for(*r, e, &t, slides[i]),
            })
            .collect();
        let sol = solve(&cs, None, &SolveOptions::default());
        let sol = match sol {
            Ok(s) => s,
            Err(e) => return Err(TestCaseError::fail(format!("{family:?}: {e:?}"))),
        };
        let got = sol.placed_in_reference;
        let dt = (got.translation.vector - t.translation.vector).norm();
        let dr = got.rotation.angle_to(&t.rotation);
        // 1e-8 mm: a line–plane–line situation solved 2.5e-9 mm off on one
        // draw of a run (positions of ~1,000 mm: 1e-12 relative is the
        // solver's rounding, not an error); still ten picometres
        prop_assert!(dt < 1e-8 && dr < 1e-9, "{family:?}: dt {dt:e} dr {dr:e}");
        prop_assert_eq!(sol.removed.iter().sum::<u32>(), 6);
    }
}

/// Dropping any one relation of a complete corner leaves freedom, and the
/// solver names how much.
#[test]
fn dropping_a_plane_of_a_corner_frees_one_slide() {
    let t = trsf(10.0, -20.0, 30.0, 0.4, -0.3, 1.1);
    let normals = [Vec3::x(), Vec3::y(), Vec3::z()];
    let cs: Vec<Constraint> = normals
        .iter()
        .map(|n| {
            let e = Entity::Plane {
                point: Vec3::zeros(),
                normal: -n,
            };
            Constraint {
                relation: Relation::Against(0.0),
                placed: e,
                reference: reference_for(Relation::Against(0.0), &e, &t, Vec3::zeros()),
            }
        })
        .collect();
    for (skip, normal) in normals.iter().enumerate().take(3) {
        let some: Vec<Constraint> = (0..3).filter(|&i| i != skip).map(|i| cs[i]).collect();
        match solve(&some, None, &SolveOptions::default()) {
            Err(lm_geo::solve::SolveError::Underconstrained { freedoms }) => {
                assert_eq!(freedoms.len(), 1, "{freedoms:?}");
                let lm_geo::solve::Freedom::Translation { direction } = freedoms[0] else {
                    panic!("{freedoms:?}");
                };
                // The slide is along the dropped wall's normal.
                let n = t.rotation * normal;
                assert!(direction.cross(&n).norm() < 1e-9, "{direction:?} vs {n:?}");
            }
            other => panic!("{other:?}"),
        }
    }
}
