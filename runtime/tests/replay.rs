//! `lm run --replay` (cli.md, issue #20). The scene data: each link's pose
//! at a frame is the executive's forward kinematics of that sample's
//! joints, the TCP path is the trace's ROBOT(1), a held cube moves with the
//! flange and stays where it is let go, a collision is marked; the page is
//! one file that reaches no network. Then the page in headless Chromium:
//! it draws, and two times of the slider (`#t=`) give two images; where
//! /usr/bin/chromium is absent that test prints a skip message and passes.

#[path = "support/browser.rs"]
mod browser;

use lm::cell::{Cell, CellOptions};
use lm::check::CheckOptions;
use lm::executive::{Executive, TraceRow};
use lm::frontend::{compile_paths, Depth};
use lm::math::Iso3;
use lm::replay::scene::BodyKind;
use lm::replay::{Scene, SceneOptions, Start};
use lm::vm::{self, Program, RunConfig};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn default_cell() -> Cell {
    Cell::load(
        &root().join("models/cells/default.toml"),
        &CellOptions::default(),
    )
    .unwrap()
}

/// `src` run in-process on the default cell: the executive after the run,
/// its whole trace, and the scene made of them.
fn run_scene(src: &str, options: &SceneOptions) -> (Executive, Vec<TraceRow>, Scene) {
    let dir = tempfile::tempdir().unwrap();
    let main = dir.path().join("main.lm");
    std::fs::write(&main, src).unwrap();
    let c = compile_paths(&[main], Depth::Check, &CheckOptions::default());
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    let objects = c
        .checked()
        .and_then(|checked| lm::codegen::compile_all(checked, &c.sources, &c.root_files()))
        .unwrap();
    let program = Program::load(&lm::link::link(&objects, &[]).unwrap()).unwrap();
    let cell = default_cell();
    let mut exec = Executive::for_cell(&cell);
    let start = Start::of(&exec.contacts.world);
    let config = RunConfig {
        controller_ips: cell.executive.controller_ips,
        robots: exec.robot_poses(),
        ..RunConfig::default()
    };
    let mut input: &[u8] = &[];
    let mut output = Vec::new();
    let _ = vm::run_with(&program, &config, &mut input, &mut output, &mut exec);
    let rows = exec.trace.clone();
    let scene = lm::replay::scene(&cell, &exec, &start, &rows, options);
    (exec, rows, scene)
}

/// The pick of the default cell's cube (tests/tools.rs), carried 80 mm up
/// and to another place, let go there, and the robot away.
const PICK_AND_PLACE: &str = "PROGRAMME P;\nREPERE PINCE_1;\nTRSF PRISE;\nDEBUT\n\
    LIER PINCE_1 A ROBOT PAR TRSF(0, 0, -15., 0, 0, 0);\n\
    PRISE := TRSF(500., 250., 25., PI, 0, PI);\n\
    DEPLACER AXE 5 A -0.7854;\n\
    DEPLACER PINCE_1 A TRANSLAT(VECT(0, 0, 100.)) * PRISE;\n\
    DEPLACER PINCE_1 A PRISE EN CARTESIEN;\n\
    FERMER PINCE;\n\
    DEPLACER PINCE_1 DE TRSF(0, 0, -80., 0, 0, 0) EN CARTESIEN;\n\
    DEPLACER PINCE_1 A TRSF(450., 150., 125., PI/4, 0, PI);\n\
    OUVRIR PINCE;\n\
    DEPLACER PINCE_1 DE TRSF(0, 0, -100., 0, 0, 0) EN CARTESIEN;\n\
    FIN;\n";

fn close(a: &Iso3, b: &Iso3, mm: f64, rad: f64) -> bool {
    (a.translation.vector - b.translation.vector).norm() <= mm
        && a.rotation.angle_to(&b.rotation) <= rad
}

#[test]
fn link_poses_are_the_executives_kinematics_of_each_sample() {
    let (exec, rows, scene) = run_scene(PICK_AND_PLACE, &SceneOptions::default());
    assert!(rows.len() > 100, "{}", rows.len());
    assert!(scene.times.len() <= 2000);
    let world = &exec.contacts.world;
    let arm = &exec.robots[0].arm;
    let mut checked = 0;
    for (k, &t) in scene.times.iter().enumerate() {
        let Some(row) = rows.iter().rev().find(|r| r.t <= t) else {
            continue;
        };
        for (j, b) in scene.bodies.iter().enumerate() {
            if let BodyKind::Link { robot, link, .. } = &b.kind {
                let rg = &world.robots[*robot];
                let fk = rg.base_in_station * rg.chain.link_in_base(&row.q, link).unwrap();
                assert!(
                    close(&scene.poses[k][j], &fk, 1e-9, 1e-9),
                    "{} at t = {t}",
                    b.name
                );
                checked += 1;
            }
        }
        let tcp = scene.tcp[0][k];
        let robot = arm.robot_in_station(&row.q).translation.vector;
        assert!((tcp - robot).norm() < 1e-6, "t = {t}: {tcp} vs {robot}");
    }
    assert!(checked > 100 * 7, "{checked}");
    // every link of the PUMA has a mesh, a link without geometry a box
    let links = scene
        .bodies
        .iter()
        .filter(|b| matches!(b.kind, BodyKind::Link { .. }))
        .count();
    assert_eq!(links, world.robots[0].chain.link_names().count());
    assert!(scene.bodies.iter().all(|b| !b.mesh.triangles.is_empty()));
}

#[test]
fn the_fingers_are_drawn_where_the_world_has_them_and_close_on_the_cube() {
    let (exec, rows, scene) = run_scene(PICK_AND_PLACE, &SceneOptions::default());
    let world = &exec.contacts.world;
    let (_, ids) = world.robots[0].gripper.as_ref().unwrap();
    let fingers: Vec<usize> = ["puma/finger1", "puma/finger2"]
        .iter()
        .map(|n| {
            scene
                .bodies
                .iter()
                .position(|b| &b.name == n)
                .unwrap_or_else(|| panic!("no body {n}"))
        })
        .collect();
    // the finger meshes are the cell's, the second mirrored in x
    let cell = default_cell();
    let g = cell.robots[0].gripper.as_ref().unwrap();
    let (m1, m2) = (
        &scene.bodies[fingers[0]].mesh,
        &scene.bodies[fingers[1]].mesh,
    );
    assert_eq!(m1.vertices, g.finger.vertices);
    assert!(m1
        .vertices
        .iter()
        .zip(&m2.vertices)
        .all(|(a, b)| a.x == -b.x && a.y == b.y && a.z == b.z));
    // at the end the world's finger solids are where the last frame draws them
    let last = scene.poses.last().unwrap();
    for (k, &j) in fingers.iter().enumerate() {
        assert!(
            close(&last[j], &world.pose(ids[k]), 1e-6, 1e-9),
            "finger {k}: {} vs {}",
            last[j],
            world.pose(ids[k])
        );
    }
    // the distance of the two finger frames is the trace's opening: the
    // largest at the start, the cube's 40 mm while it is held
    let gap = |k: usize| {
        (scene.poses[k][fingers[0]].translation.vector
            - scene.poses[k][fingers[1]].translation.vector)
            .norm()
    };
    assert!((gap(0) - g.max_opening).abs() < 1e-9, "{}", gap(0));
    let held = rows
        .iter()
        .find(|r| (r.opening - 40.0).abs() < 1e-9)
        .expect("a row with the fingers on the cube");
    let k = scene.times.iter().position(|&t| t >= held.t).unwrap();
    assert!(
        (gap(k) - 40.0).abs() < 1e-6,
        "t = {}: {}",
        scene.times[k],
        gap(k)
    );
}

#[test]
fn a_held_cube_moves_with_the_robot_and_stays_where_it_is_let_go() {
    let (exec, _, scene) = run_scene(PICK_AND_PLACE, &SceneOptions::default());
    let world = &exec.contacts.world;
    let j = scene.bodies.iter().position(|b| b.name == "cube").unwrap();
    let id = world.solid_named("cube").unwrap();
    let first = scene.poses[0][j];
    let last = *scene.poses.last().unwrap().get(j).unwrap();
    // at the start where the cell put it, at the end where the world has it
    let cell = default_cell();
    let cube = cell.objects.iter().find(|o| o.name == "cube").unwrap();
    assert!(close(&first, &cube.pose_in_station, 1e-9, 1e-9));
    assert!(
        close(&last, &world.pose(id), 1e-6, 1e-9),
        "{last} vs {}",
        world.pose(id)
    );
    assert!((last.translation.vector - first.translation.vector).norm() > 50.0);
    // carried: a grasp and a release logged, and between them the cube
    // keeps its place relative to the last link
    assert_eq!(exec.contacts.holds.len(), 2);
    let (t0, t1) = (exec.contacts.holds[0].t, exec.contacts.holds[1].t);
    assert!(t0 < t1);
    let l6 = scene
        .bodies
        .iter()
        .position(|b| b.name == "puma/link6")
        .unwrap();
    let rel: Vec<Iso3> = scene
        .times
        .iter()
        .enumerate()
        .filter(|(_, &t)| t >= t0 && t < t1)
        .map(|(k, _)| scene.poses[k][l6].inverse() * scene.poses[k][j])
        .collect();
    assert!(rel.len() > 20, "{}", rel.len());
    assert!(rel.iter().all(|r| close(r, &rel[0], 1e-6, 1e-9)));
    // and it moved meanwhile
    let during: Vec<_> = scene
        .times
        .iter()
        .enumerate()
        .filter(|(_, &t)| t >= t0 && t < t1)
        .map(|(k, _)| scene.poses[k][j].translation.vector)
        .collect();
    assert!((during[0] - during[during.len() - 1]).norm() > 50.0);
}

#[test]
fn frames_are_thinned_to_the_limit_and_collisions_kept() {
    // the tool driven into the table (tests/collision_run.rs)
    let dive = "PROGRAMME PLONGE;\nDEBUT\nDEPLACER AXE 2 DE -0.7;\n\
        DEPLACER ROBOT(1) A TRSF(523.312066, -150.05, -20., 3.141593, 0.870793, 3.141593) EN CARTESIEN;\n\
        FIN;\n";
    let (_, rows, scene) = run_scene(
        dive,
        &SceneOptions {
            max_frames: 50,
            ..SceneOptions::default()
        },
    );
    assert!(rows.len() > 50);
    assert_eq!(scene.times.len(), 50);
    assert_eq!(*scene.times.last().unwrap(), rows.last().unwrap().t);
    assert_eq!(scene.collisions.len(), 1);
    assert_eq!(scene.collisions[0].b, "table");
    let json = scene.to_json();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(v["t"].as_array().unwrap().len(), 50);
    assert_eq!(v["collisions"][0]["line"], 4);
    // 6 numbers a body a frame, rounded: no more than 2 decimals in mm
    let p = v["p"][10].as_array().unwrap();
    assert_eq!(p.len(), 6 * scene.bodies.len());
    let x = p[0].to_string();
    assert!(x.split('.').nth(1).is_none_or(|d| d.len() <= 2), "{x}");
}

/// `lm run --replay` on `src` (default cell) in `dir`: the page's text.
fn replay_file(dir: &Path, src: &str, name: &str) -> (PathBuf, std::process::Output) {
    let main = dir.join("main.lm");
    std::fs::write(&main, src).unwrap();
    let page = dir.join(name);
    let out = Command::new(env!("CARGO_BIN_EXE_lm"))
        .arg("run")
        .arg(&main)
        .arg("--replay")
        .arg(&page)
        .output()
        .unwrap();
    (page, out)
}

#[test]
fn the_page_is_one_file_that_reaches_no_network() {
    let dir = tempfile::tempdir().unwrap();
    let (page, out) = replay_file(dir.path(), PICK_AND_PLACE, "r.html");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert_eq!(html.matches(lm::replay::page::THREE_JS).count(), 1);
    // nothing loaded from elsewhere: no src/href, no fetch, no request
    // (three.js has loaders that fetch; the viewer calls none of them)
    let ours = html
        .replace(lm::replay::page::THREE_JS, "")
        .to_ascii_lowercase();
    for bad in [
        " src=",
        " href=",
        "<link",
        "fetch(",
        "xmlhttprequest",
        "@import",
    ] {
        assert!(!ours.contains(bad), "the page has {bad}");
    }
    let lower = html.to_ascii_lowercase();
    // the only URLs are two strings inside three.js: the XHTML namespace
    // and a link in a warning it prints; neither is loaded
    let mut at = 0;
    while let Some(i) = lower[at..].find("://") {
        let rest = &lower[at + i..];
        assert!(
            lower[..at + i].ends_with("http") && rest.starts_with("://www.w3.org/1999/xhtml")
                || lower[..at + i].ends_with("https")
                    && rest.starts_with("://discourse.threejs.org/"),
            "{}",
            &rest[..rest.len().min(80)]
        );
        at += i + 3;
    }
    assert!(html.contains("MIT"), "three.js's licence is carried");
    assert!(
        html.contains("id=\"play\"")
            && html.contains("id=\"speed\"")
            && html.contains("id=\"time\"")
    );
}

#[test]
fn a_run_stopped_by_a_collision_still_writes_its_replay_and_outputs_are_checked() {
    let dir = tempfile::tempdir().unwrap();
    let dive = "PROGRAMME PLONGE;\nDEBUT\nDEPLACER AXE 2 DE -0.7;\n\
        DEPLACER ROBOT(1) A TRSF(523.312066, -150.05, -20., 3.141593, 0.870793, 3.141593) EN CARTESIEN;\n\
        FIN;\n";
    let (page, out) = replay_file(dir.path(), dive, "r.html");
    assert!(!out.status.success());
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(
        html.contains("\"collisions\":[{\"t\":"),
        "the collision is in the page"
    );
    // the replay is an output like the trace: not through a link
    let link = dir.path().join("link.html");
    std::os::unix::fs::symlink(dir.path().join("elsewhere"), &link).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_lm"))
        .arg("run")
        .arg(dir.path().join("main.lm"))
        .arg("--replay")
        .arg(&link)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("cannot write the replay: it is a symbolic link"),
        "{err}"
    );
    assert!(!dir.path().join("elsewhere").exists());
}

/// Decoded pixels would need a PNG decoder: the test reads the PNG's
/// IDAT payload instead; a blank page compresses to a few hundred bytes,
/// a drawn scene to tens of kB, and two different images differ in it.
fn idat(png: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut i = 8;
    while i + 8 <= png.len() {
        let len = u32::from_be_bytes(png[i..i + 4].try_into().unwrap()) as usize;
        let kind = &png[i + 4..i + 8];
        if kind == b"IDAT" {
            out.extend_from_slice(&png[i + 8..i + 8 + len]);
        }
        i += 12 + len;
    }
    out
}

#[test]
fn in_headless_chromium_the_replay_draws_and_the_slider_changes_it_or_skips_without_chromium() {
    if !browser::available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (page, out) = replay_file(dir.path(), PICK_AND_PLACE, "r.html");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let url = format!("file://{}", page.display());
    // the viewer got as far as its first frame (three.js loaded, WebGL
    // there): it marks the body ready and clears its status line
    let dom = browser::dump_dom(&url, &dir.path().join("pd"), 10_000);
    assert!(
        dom.contains("data-ready=\"1\""),
        "{}",
        &dom[..dom.len().min(2000)]
    );
    assert!(
        dom.contains("<div id=\"status\"></div>"),
        "{}",
        &dom[..dom.len().min(2000)]
    );
    let mut shots = Vec::new();
    for (k, t) in ["0", "2.5"].iter().enumerate() {
        let png = dir.path().join(format!("s{k}.png"));
        browser::screenshot(
            &format!("{url}#t={t}"),
            &png,
            &dir.path().join(format!("p{k}")),
            10_000,
        );
        shots.push(idat(&std::fs::read(&png).unwrap()));
    }
    // a blank page: one colour, a few hundred bytes of deflate
    let blank = dir.path().join("blank.html");
    std::fs::write(&blank, "<!DOCTYPE html><html><body></body></html>").unwrap();
    let png = dir.path().join("blank.png");
    browser::screenshot(
        &format!("file://{}", blank.display()),
        &png,
        &dir.path().join("pb"),
        10_000,
    );
    let empty = idat(&std::fs::read(&png).unwrap());
    eprintln!(
        "screenshots: {:?} bytes, blank {}",
        shots.iter().map(Vec::len).collect::<Vec<_>>(),
        empty.len()
    );
    for s in &shots {
        assert!(
            s.len() > 10 * empty.len().max(500),
            "{} vs blank {}",
            s.len(),
            empty.len()
        );
    }
    assert_ne!(
        shots[0], shots[1],
        "t = 0 and t = 2.5 s give the same image"
    );
}

/// `ECRIRE "INCERTITUDE" DANS SIMUL` moves the objects no robot holds to a
/// new draw: the replay shows them there from the command's time on (the
/// moves are logged with the grasps and releases).
#[test]
fn an_incertitude_moves_the_objects_in_the_replay() {
    let dir = tempfile::tempdir().unwrap();
    let main = dir.path().join("main.lm");
    std::fs::write(
        &main,
        "PROGRAMME P;\nDEBUT\nDEPLACER AXE 1 DE 5. AVEC DUREE = 0.2;\n\
         ECRIRE \"INCERTITUDE\" DANS SIMUL;\nDEPLACER AXE 1 DE 5. AVEC DUREE = 0.2;\nFIN;\n",
    )
    .unwrap();
    let c = compile_paths(&[main], Depth::Check, &CheckOptions::default());
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    let objects = c
        .checked()
        .and_then(|checked| lm::codegen::compile_all(checked, &c.sources, &c.root_files()))
        .unwrap();
    let program = Program::load(&lm::link::link(&objects, &[]).unwrap()).unwrap();
    let cell = Cell::load(
        &root().join("runtime/tests/fixtures/sensors/vision.toml"),
        &CellOptions::default(),
    )
    .unwrap();
    let mut exec = Executive::for_cell(&cell);
    let start = Start::of(&exec.contacts.world);
    let id = exec.contacts.world.solid_named("part").unwrap();
    let drawn = exec.contacts.world.pose(id);
    let config = RunConfig {
        controller_ips: cell.executive.controller_ips,
        robots: exec.robot_poses(),
        ..RunConfig::default()
    };
    let mut input: &[u8] = &[];
    let mut output = Vec::new();
    vm::run_with(&program, &config, &mut input, &mut output, &mut exec).unwrap();
    let redrawn = exec.contacts.world.pose(id);
    assert!((redrawn.translation.vector - drawn.translation.vector).norm() > 0.1);
    let rows = exec.trace.clone();
    let scene = lm::replay::scene(&cell, &exec, &start, &rows, &SceneOptions::default());
    let j = scene.bodies.iter().position(|b| b.name == "part").unwrap();
    assert!(close(&scene.poses[0][j], &drawn, 1e-9, 1e-9));
    let last = scene.poses.last().unwrap()[j];
    assert!(close(&last, &redrawn, 1e-9, 1e-9), "{last} vs {redrawn}");
}
