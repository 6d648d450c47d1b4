//! One path sample: the cost of one 20 ms trajectory sample of a cartesian
//! line on the default cell's PUMA 560, everything it goes through —
//! planning (the path point, the inverse changer n°2: IK in the robot's
//! configuration, the Jacobian, the joint speeds; the cartesian, joint and
//! RNEA-torque checks) and playing (the axis level, the collision world,
//! the direct changer). Measured as whole in-process `lm run`s of
//! `lm_benches::PATH_LINE` (two long lines, ~930 samples; the program is
//! compiled outside the timing) divided by their samples, so that the
//! figure is per sample: criterion's "time" is one sample's.
//! `path_sample/cycle` is the same for `lm_benches::CARTESIAN_CYCLE` (the
//! Motion II cycle: lines, a circle, a VIA chain; 245.976 s simulated in
//! 12,340 samples): its real-time factor is 0.02 s over the time a sample
//! takes (the ≥ 10,000× budget is ≤ 2 µs a sample).
//!
//! mimalloc, as `lm` itself (bin/lm) and `path_cpu`.
//!
//! `LM_BENCH_CLOCK=thread-cpu` measures the thread's CPU time instead of
//! the wall clock (a shared machine).

use criterion::measurement::Measurement;
use criterion::Criterion;
use std::time::Duration;

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn bench_with<M: Measurement<Value = Duration> + 'static>(
    c: &mut Criterion<M>,
    clock: fn() -> Duration,
) {
    let cell = lm_benches::default_cell();
    for (name, source) in [
        ("path_sample/line", lm_benches::PATH_LINE),
        ("path_sample/cycle", lm_benches::CARTESIAN_CYCLE),
    ] {
        let program = lm_benches::motion_program(source);
        let (_, samples) = lm_benches::run_motion(&program, &cell);
        c.bench_function(name, |b| {
            b.iter_custom(|iters| {
                // whole runs, enough to cover `iters` samples, scaled to them
                let runs = iters.div_ceil(samples as u64).max(1);
                let start = clock();
                for _ in 0..runs {
                    std::hint::black_box(lm_benches::run_motion(&program, &cell));
                }
                let spent = clock() - start;
                spent.mul_f64(iters as f64 / (runs * samples as u64) as f64)
            })
        });
    }
}

fn wall() -> Duration {
    use std::sync::OnceLock;
    static START: OnceLock<std::time::Instant> = OnceLock::new();
    START.get_or_init(std::time::Instant::now).elapsed()
}

fn bench(c: &mut Criterion) {
    bench_with(c, wall);
}

fn bench_cpu(c: &mut Criterion<lm_benches::ThreadCpuTime>) {
    bench_with(c, lm_benches::thread_cpu_time);
}

fn main() {
    if std::env::var("LM_BENCH_CLOCK").as_deref() == Ok("thread-cpu") {
        let mut c = Criterion::default()
            .with_measurement(lm_benches::ThreadCpuTime)
            .configure_from_args();
        bench_cpu(&mut c);
        c.final_summary();
    } else {
        let mut c = Criterion::default().configure_from_args();
        bench(&mut c);
        c.final_summary();
    }
}
