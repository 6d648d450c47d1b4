//! Planning and sampling synchronised free moves: the 20 six-axis cases of
//! runtime/tests/data/ruckig_free_moves.csv (the inputs Ruckig is timed on in
//! benches/peers/RESULTS.md), each call taking the next case as the peers do.
//!
//! Timed twice: on the wall clock (criterion's default) and on the thread's
//! own CPU time, because the build machine is shared by several builders and
//! wall time then counts the time this thread waits for a core.

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use lm::profile::{AxisMove, AxisState, Limits, State, SyncOptions, SyncProfile};

struct Case {
    moves: [AxisMove; 6],
    limits: [Limits; 6],
}

fn six_axis_cases() -> Vec<Case> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../runtime/tests/data/ruckig_free_moves.csv"
    );
    let text = std::fs::read_to_string(path).expect("reference data present");
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().expect("number")).collect())
        .filter(|f: &Vec<f64>| f[1] == 6.0)
        .collect();
    rows.chunks(6)
        .map(|axes| Case {
            moves: std::array::from_fn(|i| {
                let f = &axes[i];
                AxisMove::new(AxisState::new(f[3], f[4]), AxisState::new(f[5], f[6]))
            }),
            limits: std::array::from_fn(|i| Limits::new(axes[i][7], axes[i][8]).expect("valid")),
        })
        .collect()
}

/// CPU time of the calling thread [ns] (`lm_benches::thread_cpu_time`;
/// /proc/thread-self/schedstat was tried first: it only advances at
/// scheduler ticks, too coarse for a batch of a few µs.)
struct ThreadCpuTime;

impl Measurement for ThreadCpuTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        lm_benches::thread_cpu_time().as_nanos() as u64
    }
    fn end(&self, start: u64) -> u64 {
        (lm_benches::thread_cpu_time().as_nanos() as u64).saturating_sub(start)
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &NanosFormatter
    }
}

struct NanosFormatter;

impl ValueFormatter for NanosFormatter {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (div, unit) = if typical < 1e3 {
            (1.0, "ns (cpu)")
        } else if typical < 1e6 {
            (1e3, "µs (cpu)")
        } else {
            (1e6, "ms (cpu)")
        };
        values.iter_mut().for_each(|v| *v /= div);
        unit
    }
    fn scale_throughputs(&self, typical: f64, t: &Throughput, values: &mut [f64]) -> &'static str {
        let n = match t {
            Throughput::Elements(n) | Throughput::Bytes(n) | Throughput::BytesDecimal(n) => {
                *n as f64
            }
        };
        let _ = typical;
        values.iter_mut().for_each(|v| *v = n * 1e9 / *v);
        "elem/s (cpu)"
    }
    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

fn wall(c: &mut Criterion) {
    bench(c, "wall");
}

fn cpu(c: &mut Criterion<ThreadCpuTime>) {
    bench(c, "cpu");
}

fn bench<M: Measurement + 'static>(c: &mut Criterion<M>, clock: &str) {
    let cases = six_axis_cases();
    assert_eq!(cases.len(), 20);
    let options = SyncOptions::default();
    let mut k = 0;
    c.bench_function(&format!("profile/{clock}/plan 6-axis free move"), |b| {
        b.iter(|| {
            k = (k + 1) % cases.len();
            let case = &cases[k];
            black_box(SyncProfile::plan(
                black_box(&case.moves),
                &case.limits,
                &options,
            ))
        })
    });
    // into a reused value, as Ruckig's `calculate` is timed (it fills the
    // caller's trajectory)
    let mut sync = SyncProfile::default();
    c.bench_function(&format!("profile/{clock}/replan 6-axis free move"), |b| {
        b.iter(|| {
            k = (k + 1) % cases.len();
            let case = &cases[k];
            let planned = sync.replan(black_box(&case.moves), &case.limits, &options);
            black_box((planned, sync.duration()))
        })
    });
    let plans: Vec<SyncProfile> = cases
        .iter()
        .map(|c| SyncProfile::plan(&c.moves, &c.limits, &options).expect("feasible"))
        .collect();
    let mut out = [State::default(); 6];
    let mut i = 0u32;
    c.bench_function(&format!("profile/{clock}/sample 6-axis state"), |b| {
        b.iter(|| {
            i = i.wrapping_add(1);
            let plan = &plans[i as usize % plans.len()];
            // a time spread over the move by a golden-ratio sequence
            let t = plan.duration() * ((i as f64 * 0.618_033_988_75) % 1.0);
            plan.sample_into(black_box(t), &mut out);
            black_box(out[5].pos)
        })
    });
}

criterion_group!(wall_clock, wall);
criterion_group! {
    name = cpu_clock;
    config = Criterion::default().with_measurement(ThreadCpuTime);
    targets = cpu
}
criterion_main!(wall_clock, cpu_clock);
