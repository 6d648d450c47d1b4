//! Whole lmtraj runs (parse, plan, resample, check, write the table text) on
//! the 1,000-row cases of benches/benches/planner.rs, timed in wall and
//! thread CPU time; run by benches/peers/planner_peers.py --timings next to
//! TOPP-RA, and used under perf. Usage: planner_cpu [ROUNDS] [CASE...]
//! Prints one JSON object per case: median and minimum of ROUNDS runs [s].
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;
use lm::diagnostic::FileId;
use lm_planner::{plan, PlanConfig};
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1).peekable();
    let rounds: usize = args
        .peek()
        .and_then(|s| s.parse().ok())
        .inspect(|_| {
            args.next();
        })
        .unwrap_or(200);
    let wanted: Vec<String> = args.collect();
    let cfg = PlanConfig::default();
    for (name, text) in lm_benches::PLANNER_CASES {
        if !wanted.is_empty() && !wanted.iter().any(|w| w == name) {
            continue;
        }
        let run = || match plan(text, FileId(0), &cfg) {
            Ok(p) => (p.table().rows.len(), p.table_text().len()),
            Err(d) => panic!("{name}: {d:?}"),
        };
        let (rows, _) = run();
        let (mut wall, mut cpu) = (Vec::new(), Vec::new());
        for _ in 0..rounds {
            let (w0, c0) = (Instant::now(), lm_benches::thread_cpu_time());
            std::hint::black_box(run());
            cpu.push((lm_benches::thread_cpu_time() - c0).as_secs_f64());
            wall.push(w0.elapsed().as_secs_f64());
        }
        let med = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            (v[v.len() / 2], v[0])
        };
        let ((wm, wmin), (cm, cmin)) = (med(&mut wall), med(&mut cpu));
        println!(
            "{{\"name\": \"{name}\", \"rows\": {rows}, \"rounds\": {rounds}, \"wall_median_s\": {wm:e}, \"wall_min_s\": {wmin:e}, \"cpu_median_s\": {cm:e}, \"cpu_min_s\": {cmin:e}}}"
        );
    }
}
