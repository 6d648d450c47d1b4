//! The path benches' runs (benches/benches/{motion2,path_sample}.rs) timed
//! in the thread's CPU time, for before/after comparisons on a shared
//! machine and for callgrind. Usage: path_cpu [ROUNDS] [cycle|line]...
//! Prints per case: simulated time, samples, median and minimum CPU time
//! per run, per sample, and simulated seconds per CPU second.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() {
    let mut args = std::env::args().skip(1).peekable();
    let rounds: usize = args
        .peek()
        .and_then(|s| s.parse().ok())
        .inspect(|_| {
            args.next();
        })
        .unwrap_or(20);
    let wanted: Vec<String> = args.collect();
    let cell = lm_benches::default_cell();
    for (name, source) in [
        ("cycle", lm_benches::CARTESIAN_CYCLE),
        ("line", lm_benches::PATH_LINE),
    ] {
        if !wanted.is_empty() && !wanted.iter().any(|w| w == name) {
            continue;
        }
        let program = lm_benches::motion_program(source);
        let (simulated, samples) = lm_benches::run_motion(&program, &cell);
        let mut cpu = Vec::with_capacity(rounds);
        for _ in 0..rounds {
            let c0 = lm_benches::thread_cpu_time();
            std::hint::black_box(lm_benches::run_motion(&program, &cell));
            cpu.push((lm_benches::thread_cpu_time() - c0).as_secs_f64());
        }
        cpu.sort_by(f64::total_cmp);
        let (med, min) = (cpu[cpu.len() / 2], cpu[0]);
        println!(
            "{name}: {simulated:.3} s simulated, {samples} samples; CPU per run median {:.3} ms, min {:.3} ms; per sample {:.3} µs (min {:.3}); {:.0}x real time (median)",
            med * 1e3,
            min * 1e3,
            med / samples as f64 * 1e6,
            min / samples as f64 * 1e6,
            simulated / med
        );
    }
}
