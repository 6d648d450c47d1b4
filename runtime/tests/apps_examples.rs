//! The thesis' applications end to end (#19): `examples/utilitaire` taught
//! with its jog script writes a program RESTIT that `lm run` compiles and
//! that replays the taught poses to 1e-3 mm; `examples/demo_palettisation`
//! fills its pallet, `examples/soudure` follows its seam by vision and
//! `examples/insertion_force` finds its holes by force, on seeds 1 to 20.

use lm::math::{trsf, Iso3, Vec3};
use std::path::{Path, PathBuf};
use std::process::Command;

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples")
        .join(name)
}

/// `lm run PROGRAM --cell CELL --seed SEED --trace TRACE [--files DIR]`;
/// the trace's text.
fn run(program: &Path, cell: &Path, seed: u32, files: Option<&Path>, trace: &Path) -> String {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_lm"));
    cmd.arg("run").arg(program).arg("--cell").arg(cell);
    cmd.arg("--seed").arg(seed.to_string());
    cmd.arg("--trace").arg(trace);
    if let Some(dir) = files {
        cmd.arg("--files").arg(dir);
    }
    let out = cmd.output().expect("run lm");
    assert!(
        out.status.success(),
        "{}: {}",
        program.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read_to_string(trace).expect("the trace")
}

/// `lm run DIR/main.lm --cell DIR/cell.toml --seed SEED --report REPORT`,
/// which must succeed: its standard output and its report.
fn run_with_report(dir: &Path, seed: u32, report: &Path) -> (String, serde_json::Value) {
    let out = Command::new(env!("CARGO_BIN_EXE_lm"))
        .arg("run")
        .arg(dir.join("main.lm"))
        .arg("--cell")
        .arg(dir.join("cell.toml"))
        .arg("--seed")
        .arg(seed.to_string())
        .arg("--report")
        .arg(report)
        .output()
        .expect("run lm");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "seed {seed}: {stderr}");
    let text = std::fs::read_to_string(report).expect("the report");
    let json = serde_json::from_str(&text).expect("JSON");
    (String::from_utf8_lossy(&out.stdout).into_owned(), json)
}

/// One trace row: its line, its segment and the pose of ROBOT(1) in STATION.
struct Row {
    line: u32,
    segment: u32,
    pose: Iso3,
}

fn rows(trace: &str) -> Vec<Row> {
    let mut lines = trace.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).expect("a trace column");
    let (line, segment, x) = (col("line"), col("segment"), col("x"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let v: Vec<f64> = f[x..x + 6].iter().map(|s| s.parse().unwrap()).collect();
            Row {
                line: f[line].parse().unwrap(),
                segment: f[segment].parse().unwrap(),
                pose: trsf(v[0], v[1], v[2], v[3], v[4], v[5]),
            }
        })
        .collect()
}

/// The last row of each run of rows with the same key, in order.
fn ends<K: PartialEq>(rows: &[Row], key: impl Fn(&Row) -> K) -> Vec<&Row> {
    let mut out: Vec<&Row> = Vec::new();
    for (i, r) in rows.iter().enumerate() {
        if rows.get(i + 1).is_none_or(|n| key(n) != key(r)) {
            out.push(r);
        }
    }
    out
}

/// The largest distance [mm] between the images of the origin and of the
/// points 100 mm along each axis under `a` and `b`: position and
/// orientation at a tool's scale, whatever the angles' representation.
fn pose_gap(a: &Iso3, b: &Iso3) -> f64 {
    [[0., 0., 0.], [100., 0., 0.], [0., 100., 0.], [0., 0., 100.]]
        .iter()
        .map(|p| {
            let p = Vec3::new(p[0], p[1], p[2]);
            let image = |t: &Iso3| t.rotation * p + t.translation.vector;
            (image(a) - image(b)).norm()
        })
        .fold(0.0, f64::max)
}

#[test]
fn utilitaire_writes_a_restit_that_replays_the_taught_poses_on_seeds_1_to_20() {
    for seed in 1..=20 {
        utilitaire(seed);
    }
}

/// One teaching and its replay, both with `seed` (the cell's force noise
/// is drawn from it; the jogs and the replay must not depend on it).
fn utilitaire(seed: u32) {
    let dir = example("utilitaire");
    let cell = dir.join("cell.toml");
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let taught = rows(&run(
        &dir.join("main.lm"),
        &cell,
        seed,
        Some(tmp.path()),
        &tmp.path().join("teach.csv"),
    ));
    // The jog script's sessions: how many moves before each RENDRE. A
    // session's taught pose is where its last move ends; the last session
    // moves nothing and ends the teaching.
    let script = std::fs::read_to_string(dir.join("jog.txt")).expect("jog.txt");
    let mut sessions = vec![0usize];
    for l in script.lines().map(str::trim) {
        match l {
            "" => {}
            l if l.starts_with('#') => {}
            "RENDRE" => sessions.push(0),
            _ => *sessions.last_mut().unwrap() += 1,
        }
    }
    sessions.pop(); // after the last RENDRE
    assert_eq!(
        sessions.pop(),
        Some(0),
        "the script ends with an empty session"
    );
    let motions = ends(&taught, |r| r.segment);
    let mut done = 0;
    let want: Vec<&Iso3> = sessions
        .iter()
        .map(|n| {
            done += n;
            &motions[done - 1].pose
        })
        .collect();
    assert_eq!(done, motions.len(), "one trace segment per jog move");

    let restit = tmp.path().join("prog");
    let text = std::fs::read_to_string(&restit).expect("the file prog");
    assert!(text.starts_with("PROGRAMME RESTIT;\nDEBUT\n"), "{text}");
    assert!(text.trim_end().ends_with("FIN;"), "{text}");
    let replayed = rows(&run(
        &restit,
        &cell,
        seed,
        None,
        &tmp.path().join("replay.csv"),
    ));
    let got: Vec<&Row> = ends(&replayed, |r| r.line);
    assert_eq!(got.len(), want.len(), "one motion per taught pose:\n{text}");
    for (k, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(g.line, 3 + k as u32, "RESTIT's motion {k} at its line");
        let gap = pose_gap(&g.pose, w);
        assert!(
            gap <= 1e-3,
            "seed {seed}: taught pose {}: replayed {gap} mm away",
            k + 1
        );
    }
}

/// `examples/demo_palettisation` fills its pallet on seeds 1 to 20: each
/// part of pallet 1, taken at LGN, COL, ends on pallet 2 at
/// `PALETTE_2 * TRANSLAT(-VX, 70 LGN) * TRANSLAT(VY, 70 COL)` (the taught
/// grasp frame's place: 20 mm under the grasp, the part's frame on its
/// bottom face), to 1 mm, upright to 0.01 rad, and nothing holds it.
#[test]
fn demo_palettisation_fills_its_pallet_on_seeds_1_to_20() {
    let dir = example("demo_palettisation");
    let tmp = tempfile::tempdir().expect("a temporary folder");
    for seed in 1..=20 {
        let report = tmp.path().join(format!("r{seed}.json"));
        let (stdout, json) = run_with_report(&dir, seed, &report);
        assert_eq!(stdout, "CYCLE TERMINE\n");
        let objects = json["objects"].as_array().expect("the objects");
        for col in 0..5 {
            for lgn in 0..4 {
                let name = format!("piece_{:02}", col * 4 + lgn + 1);
                let o = objects
                    .iter()
                    .find(|o| o["name"] == name.as_str())
                    .unwrap_or_else(|| panic!("{name} in the report"));
                assert!(o["held_by"].is_null(), "seed {seed}: {name} still held");
                let p: Vec<f64> = (0..6).map(|i| o["pose"][i].as_f64().unwrap()).collect();
                let place = [450.0 + 70.0 * lgn as f64, 20.0 + 70.0 * col as f64, 200.0];
                let gap = (0..3)
                    .map(|i| (p[i] - place[i]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                assert!(
                    gap <= 1.0,
                    "seed {seed}: {name} at {p:?}, {gap} mm from {place:?}"
                );
                assert!(
                    p[3..].iter().all(|a| a.abs() <= 0.01),
                    "seed {seed}: {name} tilted: {p:?}"
                );
            }
        }
    }
}

/// Distance [mm] of `p` from the polyline `points`.
fn off_polyline(p: &Vec3, points: &[Vec3]) -> f64 {
    points
        .windows(2)
        .map(|w| {
            let d = w[1] - w[0];
            let u = if d.norm_squared() > 0.0 {
                ((p - w[0]).dot(&d) / d.norm_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            (p - (w[0] + d * u)).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

/// `examples/soudure` follows its seam on seeds 1 to 20 (the camera's noise
/// drawn from the seed): a free move retargeted IMMEDIAT at every turn of
/// the loop (each a motion of the report, stopped by the next, at line 30),
/// each transition acceleration-limited on the trace (no joint's speed
/// changes between two rows by more than its acceleration allows), the
/// torch within 2 mm of the seam (the polyline of `seam.traj`'s points)
/// from its start to its stop, and stopped within 3.5 mm of the seam's end
/// BUT. Why 2 mm: the half-width of a 4 mm bead. What the torch does: it
/// steers toward a point 500 mm ahead along the tangent of the point the
/// sensor sees, which runs a few mm ahead of it (the torch's x axis is
/// limited to 39 mm/s, the seam point runs at 40 mm/s along a wave whose x
/// speed is 39.3 to 40), so where the seam bends (radius 260 mm) it cuts
/// inside, by 1.1 mm at most on these seeds. Why 3.5 mm: the program stops
/// the torch once within EPS2 = 2 mm of BUT (after the sensor loses the
/// seam), and the free stop from 39 mm/s at 500 mm/s² takes 1.5 mm more.
#[test]
fn soudure_follows_its_seam_on_seeds_1_to_20() {
    let dir = example("soudure");
    for seed in 1..=20 {
        soudure(&dir.join("main.lm"), seed);
    }
}

/// The same with the retargets `EN CARTESIEN` (lines, each the IMMEDIAT
/// transition of a line onto a line): the seam is followed as well (1.4 mm
/// at most). Before the transition's brake lasted the new line's ramp, each
/// retarget all but stopped the torch, which lost the seam (37 mm off it)
/// and ran on to its last goal, 500 mm past the seam's end.
#[test]
fn soudure_with_cartesian_retargets_follows_its_seam() {
    let dir = example("soudure");
    let text = std::fs::read_to_string(dir.join("main.lm")).unwrap();
    let cartesian = text.replace(
        "*TRANSLAT(VZ,500.) SANS ATTENTE;",
        "*TRANSLAT(VZ,500.) EN CARTESIEN SANS ATTENTE;",
    );
    assert_ne!(cartesian, text);
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let main = tmp.path().join("main.lm");
    std::fs::write(&main, cartesian).unwrap();
    soudure(&main, 1);
}

/// One run of `examples/soudure`'s program `main` in its cell, checked as
/// [`soudure_follows_its_seam_on_seeds_1_to_20`] says.
fn soudure(main: &Path, seed: u32) {
    let dir = example("soudure");
    let table = std::fs::read_to_string(dir.join("seam.traj")).expect("seam.traj");
    let table = lm::traj::TrajTable::parse(&table).expect("a table");
    // the seam's points: the table's samples the sensor sees (the identity
    // before and after the seam is no seam)
    let seam: Vec<Vec3> = table
        .poses()
        .iter()
        .map(|p| p.translation.vector)
        .filter(|v| v.norm() > 1.0)
        .collect();
    let end = Vec3::new(570.0, 300.0, 150.0);
    assert!(
        (seam.last().unwrap() - end).norm() < 1e-6,
        "the seam ends at BUT"
    );
    let cell = lm::cell::Cell::load(&dir.join("cell.toml"), &Default::default()).expect("the cell");
    let acc: Vec<f64> = cell.robots[0].joint_acceleration.iter().copied().collect();
    let tmp = tempfile::tempdir().expect("a temporary folder");
    {
        let (trace, report) = (tmp.path().join("t.csv"), tmp.path().join("r.json"));
        let out = Command::new(env!("CARGO_BIN_EXE_lm"))
            .arg("run")
            .arg(main)
            .arg("--cell")
            .arg(dir.join("cell.toml"))
            .arg("--seed")
            .arg(seed.to_string())
            .arg("--trace")
            .arg(&trace)
            .arg("--report")
            .arg(&report)
            .output()
            .expect("run lm");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "seed {seed}: {stderr}");
        assert_eq!(String::from_utf8_lossy(&out.stdout), "SOUDURE TERMINEE\n");
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
        let motions = json["motions"].as_array().expect("the motions");
        let retargets: Vec<&serde_json::Value> =
            motions.iter().filter(|m| m["line"] == 30).collect();
        assert!(
            retargets.len() >= 300,
            "seed {seed}: a retarget a turn, {} of them",
            retargets.len()
        );
        for m in &retargets[..retargets.len() - 1] {
            assert_eq!(m["stopped_by"], 30, "seed {seed}: {m}");
        }
        let first = retargets[0]["start_s"].as_f64().unwrap();
        let text = std::fs::read_to_string(&trace).expect("the trace");
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
        let (t, seg, x, qd) = (col("t"), col("segment"), col("x"), col("qd1"));
        let rows: Vec<Vec<f64>> = lines
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .filter(|r: &Vec<f64>| motions[r[seg] as usize - 1]["kind"] != "outil")
            .collect();
        for w in rows.windows(2) {
            let dt = w[1][t] - w[0][t];
            for (j, a) in acc.iter().enumerate() {
                let jump = (w[1][qd + j] - w[0][qd + j]).abs();
                assert!(
                    jump <= a * dt * (1.0 + 1e-6) + 1e-9,
                    "seed {seed}: joint {} speed jumps by {jump} in {dt} s at t = {}",
                    j + 1,
                    w[1][t]
                );
            }
        }
        let mut worst: f64 = 0.0;
        for r in rows.iter().filter(|r| r[t] >= first) {
            let p = Vec3::new(r[x], r[x + 1], r[x + 2]);
            worst = worst.max(off_polyline(&p, &seam));
        }
        assert!(
            worst <= 2.0,
            "seed {seed}: the torch {worst} mm off the seam"
        );
        let last = rows.last().unwrap();
        let stop = (Vec3::new(last[x], last[x + 1], last[x + 2]) - end).norm();
        assert!(
            stop <= 3.5,
            "seed {seed}: stopped {stop} mm from the seam's end"
        );
    }
}

/// `examples/insertion_force` finds every hole by force on seeds 1 to 20:
/// the 20 hole blocks are each drawn a few mm from their place (1.5 mm
/// along each axis), and at the end each peg_LC is free in block_LC's hole
/// (the report's poses, the peg's frame on its bottom face, the block's on
/// its own): its bottom on the hole's floor (z = 5 in the block's frame),
/// pressed into it by no more than max_penetration (2 mm) — a peg left on
/// the chamfer or the top would be 19 mm or more above it — and its axis
/// off the hole's by at most the play (hole apothem 10.75 mm, peg 10 mm
/// at its corners: 0.96 mm towards a corner of the hole) plus
/// max_penetration (what an expected contact may press into the wall),
/// upright to 0.01 rad; and nothing collided.
#[test]
fn insertion_force_finds_every_hole_on_seeds_1_to_20() {
    let dir = example("insertion_force");
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let want = std::fs::read_to_string(dir.join("expected.txt")).expect("expected.txt");
    // two runs at a time: each is some 5 s of CPU
    let seeds: Vec<u32> = (1..=20).collect();
    std::thread::scope(|scope| {
        let workers: Vec<_> = seeds
            .chunks(10)
            .map(|chunk| {
                let (dir, tmp, want) = (&dir, tmp.path(), &want);
                scope.spawn(move || {
                    for &seed in chunk {
                        check_insertion_seed(dir, tmp, want, seed);
                    }
                })
            })
            .collect();
        for w in workers {
            w.join().expect("a seed's run");
        }
    });
}

/// The hole's play [mm]: its apothem over cos(π/16) (the 16-gon's corner)
/// less the peg's radius at its corners.
const PLAY: f64 = 10.75 / 0.980_785_280_403_230_4 - 10.0;
/// The cell's `max_penetration` [mm].
const MAX_PENETRATION: f64 = 2.0;

fn check_insertion_seed(dir: &Path, tmp: &Path, want: &str, seed: u32) {
    let report = tmp.join(format!("insert{seed}.json"));
    let (stdout, json) = run_with_report(dir, seed, &report);
    assert_eq!(stdout, want, "seed {seed}");
    assert_eq!(json["collisions"].as_array().map(Vec::len), Some(0));
    let objects = json["objects"].as_array().expect("the objects");
    let pose = |name: &str| -> (Iso3, &serde_json::Value) {
        let o = objects
            .iter()
            .find(|o| o["name"] == name)
            .unwrap_or_else(|| panic!("seed {seed}: {name} in the report"));
        let p: Vec<f64> = (0..6).map(|i| o["pose"][i].as_f64().unwrap()).collect();
        (trsf(p[0], p[1], p[2], p[3], p[4], p[5]), o)
    };
    let mut moved: f64 = 0.0;
    for col in 0..5 {
        for lgn in 0..4 {
            let (block, _) = pose(&format!("block_{lgn}{col}"));
            let (peg, o) = pose(&format!("peg_{lgn}{col}"));
            assert!(o["held_by"].is_null(), "seed {seed}: peg_{lgn}{col} held");
            let nominal = Vec3::new(450.0 + 70.0 * lgn as f64, 20.0 + 70.0 * col as f64, 200.0);
            moved = moved.max((block.translation.vector - nominal).xy().norm());
            // the peg's bottom centre in the block's frame
            let at = block.inverse() * peg;
            let p = at.translation.vector;
            let (off, dz) = (p.xy().norm(), p.z - 5.0);
            assert!(
                off <= PLAY + MAX_PENETRATION && (-MAX_PENETRATION..=0.0).contains(&dz),
                "seed {seed}: peg_{lgn}{col} {off} mm off the hole's axis, {dz} mm above its floor"
            );
            let tilt = at.rotation.angle();
            assert!(
                tilt <= 0.01,
                "seed {seed}: peg_{lgn}{col} tilted by {tilt} rad"
            );
        }
    }
    // the holes were not where the program's frames say
    assert!(
        moved > 1.0,
        "seed {seed}: the blocks moved at most {moved} mm"
    );
}
