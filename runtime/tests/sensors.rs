//! Force sensing, uncertainty, vision and the simulator's commands (issue
//! #19, cell.md): the wrench of a hand-computed contact (the flat tool of
//! `fixtures/sensors/press.toml` pressing half its face on a plate), a
//! force-guarded motion stopping where its force is reached, the force
//! bounded by max_penetration, the statistics of the drawn offsets and of
//! the noise against the cell's figures, VISION within its camera's noise,
//! the SIMUL commands, and the same seed giving the same bytes.

#[path = "support/run.rs"]
mod run;
use run::{root, run_bytes, run_file, Run};

use lm::cell::{Cell, CellOptions};
use lm::executive::Executive;
use lm::math::{trsf, Real};
use std::path::PathBuf;

fn fixture(name: &str) -> PathBuf {
    root().join("runtime/tests/fixtures/sensors").join(name)
}

/// `src` run as `main.lm` in a fresh folder on the cell `cell` of the
/// fixtures, with `extra` arguments.
fn run_on(cell: &str, src: &str, extra: &[&str]) -> Run {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let main = dir.path().join("main.lm");
    std::fs::write(&main, src).unwrap();
    let c = fixture(cell);
    let mut args = vec!["--cell", c.to_str().unwrap()];
    args.extend_from_slice(extra);
    run_file(&main, &args)
}

/// The numbers after `key=` on each line that has it.
fn values(r: &Run, key: &str) -> Vec<Real> {
    let tag = format!("{key}=");
    r.stdout
        .lines()
        .flat_map(|l| l.split(' '))
        .filter_map(|w| w.strip_prefix(&tag))
        .map(|x| match x {
            "VRAI" => 1.0,
            "FAUX" => 0.0,
            _ => x.parse().unwrap_or_else(|_| panic!("{key}={x}")),
        })
        .collect()
}

fn one(r: &Run, key: &str) -> Real {
    let v = values(r, key);
    assert_eq!(v.len(), 1, "{key} in {}", r.stdout);
    v[0]
}

/// The tool goes down to `q` (its face at 300 − q mm; the plate's top is
/// at 20 mm) under a condition that reads FZ and never holds (so the
/// contact is expected), then prints the wrench.
fn press_to(q: Real) -> String {
    format!(
        "PROGRAMME PRESSE;\nDEBUT\n\
         DEPLACER AXE 1 A {q:.6} JUSQUA FZ(1) > 1.E6;\n\
         ECRIRE \"fx=\", FX(1), \" fy=\", FY(1), \" fz=\", FZ(1);\n\
         ECRIRE \"mx=\", MX(1), \" my=\", MY(1), \" mz=\", MZ(1);\n\
         ECRIRE \"c=\", CONTACT(1), \" p=\", PRESSION(1);\n\
         ECRIRE \"sz=\", FORCE(1, VZ, STATION), \" rz=\", FORCE(1, VECT(0, 0, 3.), ROBOT(1));\n\
         ECRIRE \"sx=\", FORCE(1, VX, TRSF(0, 0, 0, 0, 1.5707963267948966, 0));\nFIN;\n"
    )
}

#[test]
fn a_flat_tool_pressing_half_its_face_on_a_plate_has_the_hand_computed_wrench() {
    // 1 mm deep: 50 N/mm × 1 mm along ROBOT(1)'s z (down, into the plate:
    // the force the tool exerts); the pressed half of the face, x from 0
    // to 50 mm and y ±30 mm, acts at x = 25 mm, so about ROBOT(1)'s origin
    // M = r × F = (25, 0, −0.5) × (0, 0, 50) = (0, −1250, 0) N·mm
    let r = run_on("press.toml", &press_to(281.0), &["--seed", "3"]);
    assert!(r.ok, "{}", r.stderr);
    let close = |k: &str, want: Real| {
        let v = one(&r, k);
        assert!(
            (v - want).abs() < 1e-6,
            "{k} = {v}, want {want}\n{}",
            r.stdout
        );
    };
    close("fx", 0.0);
    close("fy", 0.0);
    close("fz", 50.0);
    close("mx", 0.0);
    close("my", -1250.0);
    close("mz", 0.0);
    // CONTACT is true; the press has no gripper: no grip force
    assert_eq!(one(&r, "c"), 1.0);
    close("p", 0.0);
    // along STATION's z the tool pushes down; along ROBOT(1)'s z (any
    // length of v) it is FZ; along the x of a frame turned by π/2 about y
    // (that x is STATION's −z) it is FZ again
    close("sz", -50.0);
    close("rz", 50.0);
    close("sx", 50.0);
    // and the force is linear in the depth: 0.4 mm, 20 N
    let r = run_on("press.toml", &press_to(280.4), &[]);
    assert!(r.ok, "{}", r.stderr);
    assert!((one(&r, "fz") - 20.0).abs() < 1e-6, "{}", r.stdout);
    assert!((one(&r, "my") + 500.0).abs() < 1e-6, "{}", r.stdout);
    // apart, nothing
    let r = run_on("press.toml", &press_to(279.0), &[]);
    assert!(r.ok, "{}", r.stderr);
    assert_eq!(one(&r, "fz"), 0.0);
    assert_eq!(one(&r, "c"), 0.0);
}

#[test]
fn the_wrench_is_in_the_axes_of_robot_i_turned_on_its_flange() {
    // the same contact as above (half the face 1 mm into the plate) with
    // ROBOT(1) turned by π/2 about the flange's y (press_turned.toml): with
    // R = Ry(π/2), ROBOT(1)'s axes see Rᵀ·(0, 0, 50) = (−50, 0, 0) N (its
    // x is the flange's −z: the tool pushes along −x) and
    // Rᵀ·(0, −1250, 0) = (0, −1250, 0) N·mm (y is kept); along STATION's
    // z it is still −50 N, along ROBOT(1)'s z (the flange's x) nothing
    let r = run_on("press_turned.toml", &press_to(281.0), &[]);
    assert!(r.ok, "{}", r.stderr);
    let want = [
        ("fx", -50.0),
        ("fy", 0.0),
        ("fz", 0.0),
        ("mx", 0.0),
        ("my", -1250.0),
        ("mz", 0.0),
        ("sz", -50.0),
        ("rz", 0.0),
        ("sx", 50.0),
    ];
    for (k, w) in want {
        let v = one(&r, k);
        assert!((v - w).abs() < 1e-6, "{k} = {v}, want {w}\n{}", r.stdout);
    }
}

#[test]
fn a_force_guarded_motion_stops_where_its_force_is_reached() {
    // down at 5 % of 200 mm/s (10 mm/s, 0.2 mm per 20 ms sample) towards
    // 5 mm under the plate's top, JUSQUA FZ > 20 N (0.4 mm deep): the
    // monitor sees it at the first sample past 0.4 mm, the robot brakes
    // (10 mm/s at 1000 mm/s²: 0.05 mm more)
    let src = "PROGRAMME GUIDE;\nDEBUT\n\
               DEPLACER AXE 1 A 270.;\n\
               DEPLACER AXE 1 A 285. AVEC VITESSE = 0.05 JUSQUA FZ(1) > 20.;\n\
               ECRIRE \"fz=\", FZ(1), \" q=\", AXE(1);\n\
               DEPLACER AXE 1 A 250.;\nFIN;\n";
    let r = run_on("press.toml", src, &[]);
    assert!(r.ok, "{}", r.stderr);
    let fz = one(&r, "fz");
    assert!(
        fz > 20.0 && fz <= 20.0 + 50.0 * (0.2 + 0.05) + 1e-6,
        "{}",
        r.stdout
    );
    assert!((one(&r, "q") - (280.0 + fz / 50.0)).abs() < 1e-6);
    let m = r.motions();
    assert_eq!(m[1]["stopped_by"], 4, "{}", r.report);
    // the withdrawal from the expected contact is no collision
    assert_eq!(r.report["collisions"].as_array().unwrap().len(), 0);
    assert!(m[2]["stopped_by"].is_null());
}

#[test]
fn the_force_is_bounded_by_max_penetration() {
    // a condition that cannot hold: the tool is stopped 2 mm deep (100 N
    // at most) with the error of cell.md, however fast it comes down —
    // no step passes the limit (conservative advancement)
    for speed in ["0.05", "1."] {
        let src = format!(
            "PROGRAMME TROP;\nDEBUT\n\
             DEPLACER AXE 1 A 290. AVEC VITESSE = {speed} JUSQUA FZ(1) > 1.E6;\nFIN;\n"
        );
        let r = run_on("press.toml", &src, &[]);
        assert!(!r.ok);
        let first = r.stderr.lines().next().unwrap();
        // stopped between the limit and the limit + 1 µm (the contact
        // tolerance), printed to the µm
        let depth: Real = first
            .split("with plate is ")
            .nth(1)
            .and_then(|x| x.split(' ').next())
            .and_then(|x| x.parse().ok())
            .unwrap_or_else(|| panic!("{first}"));
        assert!((2.0..=2.001).contains(&depth), "{first}");
        assert!(
            first.contains("error: the tool's contact of press/tool with plate is ")
                && first.ends_with("beyond max_penetration = 2 mm"),
            "{first}"
        );
    }
}

#[test]
fn the_force_noise_has_the_cells_spread() {
    // vision.toml: noise 0.5 N; 400 reads at 1 mm deep (50 N)
    let src = "PROGRAMME BRUIT;\nENTIER K;\nDEBUT\n\
               DEPLACER AXE 1 A 281. JUSQUA FZ(1) > 1.E6;\n\
               POUR K := 1 JUSQUA 400 FAIRE ECRIRE \"fz=\", FZ(1); FINFAIRE;\nFIN;\n";
    let r = run_on("vision.toml", src, &[]);
    assert!(r.ok, "{}", r.stderr);
    let v = values(&r, "fz");
    let (mean, sd) = stats(&v);
    // standard errors: 0.5/√400 = 0.025 N, about 3.5 % of σ
    assert!((mean - 50.0).abs() < 0.1, "{mean}");
    assert!((sd - 0.5).abs() < 0.07, "{sd}");
}

fn stats(v: &[Real]) -> (Real, Real) {
    let n = v.len() as Real;
    let mean = v.iter().sum::<Real>() / n;
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<Real>() / (n - 1.0);
    (mean, var.sqrt())
}

#[test]
fn the_drawn_offsets_have_the_cells_mean_and_spread_over_seeds() {
    // vision.toml's part: uncertainty position 2 mm, angle 0.05 rad
    let mut cell = Cell::load(&fixture("vision.toml"), &CellOptions::default()).unwrap();
    let nominal = trsf(-200.0, 100.0, 0.0, 0.5, 0.0, 0.0);
    let n = 2000;
    let (mut d, mut w): (Vec<[Real; 3]>, Vec<[Real; 3]>) = (Vec::new(), Vec::new());
    for seed in 1..=n {
        cell.executive.seed = seed;
        let exec = Executive::for_cell(&cell);
        let world = &exec.contacts.world;
        let pose = world.pose(world.solid_named("part").unwrap());
        let t = pose.translation.vector - nominal.translation.vector;
        let r = (nominal.rotation.inverse() * pose.rotation).scaled_axis();
        d.push([t.x, t.y, t.z]);
        w.push([r.x, r.y, r.z]);
        // the plate has no uncertainty: it stays where the cell has it
        let plate = world.pose(world.solid_named("plate").unwrap());
        assert_eq!(plate, trsf(120.0, 0.0, 0.0, 0.0, 0.0, 0.0));
    }
    for k in 0..3 {
        let (m, s) = stats(&d.iter().map(|x| x[k]).collect::<Vec<_>>());
        // 4 standard errors: 4 · 2/√2000 = 0.18 mm; σ within 5 %
        assert!(m.abs() < 0.18, "axis {k}: mean {m}");
        assert!((s - 2.0).abs() < 0.1, "axis {k}: spread {s}");
        let (m, s) = stats(&w.iter().map(|x| x[k]).collect::<Vec<_>>());
        assert!(m.abs() < 0.0045, "angle {k}: mean {m}");
        assert!((s - 0.05).abs() < 0.0025, "angle {k}: spread {s}");
    }
    // the draws differ from seed to seed
    assert_ne!(d[0], d[1]);
}

/// The six parameters of a printed `TRSF(…)` after `key=`.
fn trsfs(r: &Run, key: &str) -> Vec<[Real; 6]> {
    let tag = format!("{key}=TRSF(");
    r.stdout
        .lines()
        .filter_map(|l| l.strip_prefix(&tag))
        .map(|rest| {
            let v: Vec<Real> = rest
                .trim_end_matches(')')
                .split(',')
                .map(|x| x.parse().unwrap())
                .collect();
            [v[0], v[1], v[2], v[3], v[4], v[5]]
        })
        .collect()
}

#[test]
fn vision_reads_the_drawn_pose_within_its_cameras_noise() {
    // camera 2 is exact and tracks the part: VISION(2) = VISION(7, 2) =
    // the drawn pose; camera 1's reads scatter about it by its noise
    // (0.2 mm, 0.002 rad)
    let src = "PROGRAMME VUE;\nENTIER K;\nDEBUT\n\
               ECRIRE \"exact=\", VISION(7, 2);\nECRIRE \"suivi=\", VISION(2);\n\
               POUR K := 1 JUSQUA 300 FAIRE ECRIRE \"vu=\", VISION(7, 1); FINFAIRE;\nFIN;\n";
    let r = run_on("vision.toml", src, &["--seed", "9"]);
    assert!(r.ok, "{}", r.stderr);
    let exact = trsfs(&r, "exact")[0];
    assert_eq!(trsfs(&r, "suivi")[0], exact);
    // the drawn pose is not the cell's (an offset of σ = 2 mm)
    let off = ((exact[0] + 200.0).powi(2) + (exact[1] - 100.0).powi(2)).sqrt();
    assert!(off > 1e-3 && off < 15.0, "{exact:?}");
    let seen = trsfs(&r, "vu");
    assert_eq!(seen.len(), 300);
    for k in 0..3 {
        let (m, s) = stats(&seen.iter().map(|p| p[k] - exact[k]).collect::<Vec<_>>());
        assert!(m.abs() < 0.05, "axis {k}: mean {m}");
        assert!((s - 0.2).abs() < 0.03, "axis {k}: spread {s}");
    }
    let (_, s) = stats(&seen.iter().map(|p| p[3] - exact[3]).collect::<Vec<_>>());
    assert!(s > 0.001 && s < 0.004, "psi spread {s}");
}

#[test]
fn a_tracking_sensor_follows_its_table_with_time() {
    // line.traj: 10 mm per 0.5 s sample along x, two samples
    let src = "PROGRAMME SUIT;\nDEBUT\n\
               PAUSE TEMPS > 0.25 -> ECRIRE \"a=\", VISION(3); FINPAUSE;\n\
               PAUSE TEMPS > 0.75 -> ECRIRE \"b=\", VISION(3); FINPAUSE;\n\
               PAUSE TEMPS > 2. -> ECRIRE \"c=\", VISION(3); FINPAUSE;\nFIN;\n";
    let r = run_on("vision.toml", src, &[]);
    assert!(r.ok, "{}", r.stderr);
    let x = |k: &str| trsfs(&r, k)[0][0];
    assert!((x("a") - 5.0).abs() < 0.01, "{}", r.stdout);
    assert!((x("b") - 15.0).abs() < 0.01, "{}", r.stdout);
    assert_eq!(x("c"), 20.0);
}

#[test]
fn an_object_or_camera_not_in_the_cell_is_a_runtime_error() {
    for (expr, msg) in [
        (
            "VISION(8, 1)",
            "VISION: no object 8 in the cell (objects: 1 plate, 7 part)",
        ),
        (
            "VISION(7, 4)",
            "VISION: no camera 4 in the cell (cameras: 1, 2, 3)",
        ),
        ("VISION(1)", "VISION: camera 1 tracks nothing"),
    ] {
        let src = format!("PROGRAMME E;\nDEBUT\nECRIRE {expr};\nFIN;\n");
        let r = run_on("vision.toml", &src, &[]);
        assert!(!r.ok);
        let first = r.stderr.lines().next().unwrap();
        assert!(first.contains(":3:") && first.contains(msg), "{first}");
    }
}

#[test]
fn the_simulator_commands() {
    // INCERTITUDE draws the part again; TOUCHER switches the part's touch
    // sensor (it counts for the robot touching it); LIER makes the part
    // the press's (it moves with it); DELIER leaves it where it is
    let src = "PROGRAMME SIMULE;\nTRSF A, B;\nDEBUT\n\
               A := VISION(7, 2);\n\
               ECRIRE \"INCERTITUDE\" DANS SIMUL;\n\
               B := VISION(7, 2);\n\
               ECRIRE \"moved=\", DISTANCE(A, B) > 1.E-6;\n\
               ECRIRE \"TOUCHER press NON\" DANS SIMUL;\n\
               DEPLACER AXE 1 A 281. JUSQUA FZ(1) > 1.E6;\n\
               ECRIRE \"off=\", CONTACT(1);\n\
               ECRIRE \"toucher plate oui\" DANS SIMUL;\n\
               ECRIRE \"plate=\", CONTACT(1);\n\
               ECRIRE \"TOUCHER press/tool OUI\" DANS SIMUL;\n\
               ECRIRE \"TOUCHER plate NON\" DANS SIMUL;\n\
               ECRIRE \"link=\", CONTACT(1);\n\
               DEPLACER AXE 1 A 250.;\n\
               ECRIRE \"LIER part press\" DANS SIMUL;\n\
               A := VISION(7, 2);\n\
               DEPLACER AXE 1 A 240.;\n\
               B := VISION(7, 2);\n\
               ECRIRE \"carried=\", COMPZ(VECT_TRSL(B) - VECT_TRSL(A));\n\
               ECRIRE \"DELIER part press\" DANS SIMUL;\n\
               DEPLACER AXE 1 A 250.;\n\
               ECRIRE \"left=\", DISTANCE(B, VISION(7, 2));\n\
               ECRIRE \"DILATATION 2.5\" DANS SIMUL;\nFIN;\n";
    let r = run_on("vision.toml", src, &[]);
    assert!(r.ok, "{}\n{}", r.stdout, r.stderr);
    assert_eq!(one(&r, "moved"), 1.0);
    assert_eq!(one(&r, "off"), 0.0);
    assert_eq!(one(&r, "plate"), 1.0);
    assert_eq!(one(&r, "link"), 1.0);
    assert!((one(&r, "carried") - 10.0).abs() < 1e-6, "{}", r.stdout);
    assert!(one(&r, "left") < 1e-9, "{}", r.stdout);

    for (cmd, msg) in [
        ("FROB", "unknown simulator command `FROB`"),
        ("TOUCHER rien OUI", "no body `rien` in the cell"),
        ("TOUCHER plate PEUT-ETRE", "`PEUT-ETRE` is not OUI or NON"),
        ("DILATATION -1", "`-1` is not a number > 0"),
        (
            "LIER press/tool plate",
            "`press/tool` is not an object of the cell",
        ),
        ("", "an empty command"),
    ] {
        let src = format!("PROGRAMME E;\nDEBUT\nECRIRE \"{cmd}\" DANS SIMUL;\nFIN;\n");
        let r = run_on("vision.toml", &src, &[]);
        assert!(!r.ok, "{cmd}");
        let first = r.stderr.lines().next().unwrap();
        assert!(
            first.contains(":3:1: error: ECRIRE DANS SIMUL: ") && first.contains(msg),
            "{first}"
        );
    }
}

#[test]
fn the_same_seed_gives_the_same_bytes() {
    let src = "PROGRAMME MEME;\nENTIER K;\nDEBUT\n\
               DEPLACER AXE 1 A 285. AVEC VITESSE = 0.05 JUSQUA FZ(1) > 20.;\n\
               POUR K := 1 JUSQUA 5 FAIRE ECRIRE FZ(1), \" \", VISION(7, 1); FINFAIRE;\n\
               ECRIRE \"INCERTITUDE\" DANS SIMUL;\nECRIRE VISION(2);\nFIN;\n";
    let dir = tempfile::tempdir().unwrap();
    let main = dir.path().join("main.lm");
    std::fs::write(&main, src).unwrap();
    let cell = fixture("vision.toml");
    let c = cell.to_str().unwrap();
    let a = run_bytes(&main, &["--cell", c, "--seed", "17"]);
    let b = run_bytes(&main, &["--cell", c, "--seed", "17"]);
    assert_eq!(a, b);
    let other = run_bytes(&main, &["--cell", c, "--seed", "18"]);
    assert_ne!(a.0, other.0);
    // the cell's seed is the default: --seed 1 is the same run
    assert_eq!(
        run_bytes(&main, &["--cell", c]).0,
        run_bytes(&main, &["--cell", c, "--seed", "1"]).0
    );
}

#[test]
fn the_guarded_deplacer_examples_stop_on_their_conditions_on_every_seed() {
    let main = root().join("examples/deplacer_force/main.lm");
    let want =
        std::fs::read_to_string(root().join("examples/deplacer_force/expected.txt")).unwrap();
    for seed in 1..=20 {
        let s = seed.to_string();
        let r = run_file(&main, &["--seed", &s]);
        assert!(r.ok, "seed {seed}: {}", r.stderr);
        assert_eq!(r.stdout, want, "seed {seed}");
        assert_eq!(r.report["collisions"].as_array().unwrap().len(), 0);
        // examples 5, 6, 7 and 8, each stopped by its own condition
        let stopped: Vec<i64> = r
            .motions()
            .iter()
            .filter_map(|m| m["stopped_by"].as_i64())
            .collect();
        let lines: Vec<i64> = r
            .motions()
            .iter()
            .filter(|m| m["stopped_by"].as_i64().is_some())
            .map(|m| m["line"].as_i64().unwrap())
            .collect();
        assert_eq!(stopped.len(), 4, "seed {seed}: {}", r.report);
        assert_eq!(stopped, lines);
    }
}

#[test]
fn an_object_of_several_pieces_is_one_rigid_body_with_one_drawn_offset() {
    // examples/insertion_force's hole block: an OBJ of 17 groups (the floor
    // and 16 wall sectors), each a convex piece of one object
    let path = root().join("examples/insertion_force/cell.toml");
    let mut cell = Cell::load(&path, &CellOptions::default()).unwrap();
    let block = cell.objects.iter().find(|o| o.name == "block_00").unwrap();
    assert_eq!(block.pieces.len(), 17);
    let peg = cell.objects.iter().find(|o| o.name == "peg_00").unwrap();
    assert!(peg.pieces.is_empty(), "one group: the whole mesh's hull");
    let nominal = block.pose_in_station;
    for seed in 1..=5 {
        cell.executive.seed = seed;
        let exec = Executive::for_cell(&cell);
        let world = &exec.contacts.world;
        let first = world.solid_named("block_00").unwrap();
        let body = world.body_of(first);
        assert_eq!((body.start, body.len()), (first, 17));
        assert!(!world.is_later_piece(first) && world.is_later_piece(first + 1));
        // every piece where the first is: one offset for the block, drawn
        let pose = world.pose(first);
        assert!((pose.translation.vector - nominal.translation.vector).norm() > 1e-3);
        for k in body {
            assert_eq!(world.solids[k].name, "block_00");
            assert_eq!(world.pose(k), pose, "seed {seed}: piece {k}");
        }
    }
    // a flat group is refused, naming the mesh key
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("two.obj"),
        "g a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n\
         g flat\nv 0 0 5\nv 1 0 5\nv 0 1 5\nf 5 6 7\n",
    )
    .unwrap();
    let text = std::fs::read_to_string(fixture("press.toml"))
        .unwrap()
        .replace("press.urdf", &fixture("press.urdf").display().to_string())
        .replace("../../../../models/objects/pallet.obj", "two.obj");
    std::fs::write(dir.path().join("cell.toml"), text).unwrap();
    let e = Cell::load(&dir.path().join("cell.toml"), &CellOptions::default())
        .expect_err("a flat piece is an error")
        .to_string();
    assert!(e.contains("mesh") && e.contains("group 2 is flat"), "{e}");
}
