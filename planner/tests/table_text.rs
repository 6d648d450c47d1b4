//! The table text lmtraj writes (`lm::traj::TrajTable::write`, zmij digits)
//! reads back as the same table, bit for bit: on random rows (tiny, huge,
//! negative, zero, −0) and on planned tables.

use lm::math::Vec3;
use lm::traj::{TrajRow, TrajTable};
use proptest::prelude::*;

fn same(a: &TrajTable, b: &TrajTable) {
    assert_eq!(a.name, b.name);
    assert_eq!(a.period.to_bits(), b.period.to_bits());
    assert_eq!(a.rows.len(), b.rows.len());
    for (k, (x, y)) in a.rows.iter().zip(&b.rows).enumerate() {
        let fx = [
            x.translation,
            x.rotation,
            x.linear_velocity,
            x.angular_velocity,
        ];
        let fy = [
            y.translation,
            y.rotation,
            y.linear_velocity,
            y.angular_velocity,
        ];
        for (u, v) in fx
            .iter()
            .flat_map(|v| v.iter())
            .zip(fy.iter().flat_map(|v| v.iter()))
        {
            // −0 is written 0.
            assert!(
                u.to_bits() == v.to_bits() || (*u == 0.0 && *v == 0.0),
                "row {}: {u} vs {v}",
                k + 1
            );
        }
    }
}

/// The header lines but DUREE (which `table` writes in full where 9
/// decimals would not read back; `lm::traj` writes those unreadable).
fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-0.0),
        -1e3..1e3f64,
        (-300i32..300).prop_map(|e| 1.2345678901234567 * 10f64.powi(e)),
        any::<f64>().prop_filter("finite", |x| x.is_finite()),
    ]
}

fn vec3() -> impl Strategy<Value = Vec3> {
    (number(), number(), number()).prop_map(|(a, b, c)| Vec3::new(a, b, c))
}

proptest! {
    #[test]
    fn random_rows_read_back_bit_for_bit(
        rows in proptest::collection::vec((vec3(), vec3(), vec3(), vec3()), 0..20),
        period in prop_oneof![
            (1u32..10_000).prop_map(|k| k as f64 * 1e-4),
            1e-4..1.0f64,
        ],
    ) {
        let t = TrajTable {
            name: "t".into(),
            period,
            rows: rows
                .into_iter()
                .map(|(a, b, c, d)| TrajRow {
                    translation: a,
                    rotation: b,
                    linear_velocity: c,
                    angular_velocity: d,
                })
                .collect(),
        };
        let back = TrajTable::parse(&t.write()).unwrap();
        same(&t, &back);
    }
}

#[test]
fn planned_tables_read_back_as_planned() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/cases");
    let mut n = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let text = std::fs::read_to_string(&p).unwrap();
        let plan = lm_planner::plan(&text, lm::diagnostic::FileId(0), &Default::default()).unwrap();
        let ours = plan.table_text();
        same(plan.table(), &TrajTable::parse(&ours).unwrap());
        n += 1;
    }
    assert!(n >= 5);
}

#[test]
fn an_odd_period_still_reads_back() {
    // POINTS × PERIODE = 0.15333… s: 9 decimals are 3e-10 off, more than
    // the reader's 1e-9 relative allows.
    let t = TrajTable {
        name: "p3".into(),
        period: 0.01 / 3.0,
        rows: vec![
            TrajRow {
                translation: Vec3::new(1.0, 0.0, 0.0),
                rotation: Vec3::zeros(),
                linear_velocity: Vec3::zeros(),
                angular_velocity: Vec3::zeros(),
            };
            46
        ],
    };
    let back = TrajTable::parse(&t.write()).unwrap();
    same(&t, &back);
}
