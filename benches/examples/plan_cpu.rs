//! EN EVITANT's planner (`lm::collision::plan`: RRT-Connect, shortcuts,
//! fewest via points) on the ball scenes of `lm_benches::ball_scenes`, one
//! plan per seed, timed in wall and thread CPU time; run by
//! benches/peers/ompl_peer.py next to OMPL. Usage: `plan_cpu --scenes`
//! (the scenes as JSON, one a line) or `plan_cpu [SEEDS]`: one JSON object
//! per scene: medians [s] and the path lengths [mm].
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;
use lm::collision::{plan, PlanConfig};
use lm_benches::ball_scenes::{ball_world, path_length, scene_json, BALL_SCENES};
use std::time::Instant;

fn main() {
    let first = std::env::args().nth(1);
    if first.as_deref() == Some("--scenes") {
        for s in &BALL_SCENES {
            println!("{}", scene_json(s));
        }
        return;
    }
    let seeds: u64 = first.and_then(|s| s.parse().ok()).unwrap_or(50);
    for s in &BALL_SCENES {
        let (world, robot) = ball_world(s);
        let (mut wall, mut cpu, mut len, mut corners) = (vec![], vec![], vec![], vec![]);
        for seed in 0..seeds {
            let cfg = PlanConfig {
                margin: s.margin,
                seed,
                ..PlanConfig::default()
            };
            let (w0, c0) = (Instant::now(), lm_benches::thread_cpu_time());
            let p = plan(&world, robot, &s.start, &s.goal, &cfg).expect("a path");
            cpu.push((lm_benches::thread_cpu_time() - c0).as_secs_f64());
            wall.push(w0.elapsed().as_secs_f64());
            len.push(path_length(&p.waypoints));
            corners.push(p.waypoints.len() as f64);
        }
        let med = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let min = len.iter().copied().fold(f64::INFINITY, f64::min);
        println!(
            r#"{{"scene": "{}", "seeds": {seeds}, "wall_median_s": {}, "cpu_median_s": {}, "length_median_mm": {}, "length_min_mm": {min}, "waypoints_median": {}}}"#,
            s.name,
            med(&mut wall),
            med(&mut cpu),
            med(&mut len),
            med(&mut corners)
        );
    }
}
