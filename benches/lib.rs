//! Shared inputs for the criterion benchmarks of `benches/benches/`.

pub mod ball_scenes;

/// A generated LM program of about `lines` lines that checks clean: a
/// PROGRAMME with globals, many procedures and functions, loops, CAS,
/// frame algebra and motions — the mix of a large cell program.
pub fn generated_program(lines: usize) -> String {
    let mut s = String::with_capacity(lines * 40);
    s.push_str("PROGRAMME GRAND;\nENTIER I, J, K, N;\nREEL X, Y, Z;\nREPERE P, Q, BUT;\nTABLEAU(10) REEL T;\nBOOLEEN B;\n");
    let per_unit = 25;
    let units = lines.saturating_sub(40) / per_unit;
    for u in 0..units {
        if u % 2 == 0 {
            s.push_str(&format!(
                "PROCEDURE P{u}(ADR ENTIER A; REEL D, E);\nENTIER L; REEL R; REPERE F;\nDEBUT\n  L := A * 2 + {u};\n  R := D / (E + 1.5) - SQRT(ABS(D));\n  POUR L := 1 JUSQUA 10 FAIRE\n    T(L) := T(L) + REE(L) * R;\n  FINFAIRE;\n  SI R > 10. ET NON B ALORS\n    A := A + 1;\n  SINON\n    A := A - 1;\n  FINSI;\n  F := P * TRANSLAT(VZ, D) * ROT(VX, PI / 4.);\n  CAS\n    A = 1 -> X := X + 1.;\n    A = 2 -> Y := Y + 1.;\n    SINON -> Z := Z + 1.;\n  FINCAS;\n  TANTQUE L > 0 FAIRE L := L - 1; FINFAIRE;\n  DEPLACER ROBOT A F EN CARTESIEN AVEC VITESSE = 0.5;\n  ECRIRE \"P{u} \", A, \" \", R;\nFIN;\n"
            ));
        } else {
            s.push_str(&format!(
                "FONCTION F{u}(REEL A, B): REEL;\nREEL C; VECTEUR V;\nDEBUT\n  C := A * B + {u}.5;\n  V := VECT(A, B, C) + 2. * VX;\n  C := C + LONG(V) + PS(V, VY);\n  SI C > 100. ALORS\n    C := C / 2.;\n  FINSI;\n  POUR N := 1 JUSQUA 3 FAIRE\n    C := C + COS(REE(N) * DG);\n  FINFAIRE;\n  CAS\n    C < 0. -> C := -C;\n    C > 1000. -> C := 1000.;\n  FINCAS;\n  TANTQUE C > 10. FAIRE\n    C := C - 10.;\n  FINFAIRE;\n  C := MAX(C, 0.) + MIN(A, B);\n  RETOUR C + ATAN2(A, B);\nFIN;\n"
            ));
        }
    }
    s.push_str("DEBUT\nI := 0; X := 1.; B := FAUX; P := STATION; Q := P * TRANSLAT(VX, 10.);\n");
    let body = lines.saturating_sub(s.lines().count() + 1);
    for k in 0..body {
        match k % 4 {
            0 => s.push_str(&format!("I := I + {k};\n")),
            1 => s.push_str("X := X * 1.0001 + REE(I) / 3.;\n"),
            2 if units > 1 => s.push_str(&format!("P{}(I, X, 2.);\n", (k / 4 % (units / 2)) * 2)),
            _ => s.push_str("Q := Q * TRANSLAT(VY, 1.);\n"),
        }
    }
    s.push_str("FIN;\n");
    s
}

/// lmtraj's timed cases (benches/benches/planner.rs, examples/planner_cpu.rs):
/// the TOPP-RA twins of planner/tests/data/peers, with PERIODE set so that
/// each table has about 1,000 rows.
pub const PLANNER_CASES: &[(&str, &str)] = &[
    (
        "line_x",
        "TRAJECTORY line_x; PERIOD 1.8167*MS; LIMITS SPEED 300, ACCELERATION 2000;
         SEGMENT C FROM 0 TO 500; X = C; Y = 0; Z = 0; V = 1E6; ENDSEGMENT; END;",
    ),
    (
        "circle_r100",
        "TRAJECTORY circle_r100; PERIOD 2.2456*MS; LIMITS SPEED 300, ACCELERATION 2000;
         SEGMENT C FROM 0 TO 2*PI; X = 100*cos(C); Y = 100*sin(C); Z = 0; V = 1E6;
         ENDSEGMENT; END;",
    ),
];

/// CPU time of the calling thread, from POSIX
/// `clock_gettime(CLOCK_THREAD_CPUTIME_ID)` (Linux): on a shared machine it
/// leaves out the time spent waiting for a core. Declared directly rather
/// than through the libc crate: one call does not justify a dependency, and
/// std already links the C library.
pub fn thread_cpu_time() -> std::time::Duration {
    #[repr(C)]
    struct Timespec {
        tv_sec: i64,
        tv_nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, tp: *mut Timespec) -> i32;
    }
    /// Linux's value of CLOCK_THREAD_CPUTIME_ID.
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut ts = Timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid, writable timespec for the duration of the call.
    let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID) failed");
    std::time::Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

/// Criterion's measurement of the calling thread's CPU time
/// ([`thread_cpu_time`]), for `LM_BENCH_CLOCK=thread-cpu` runs on a shared
/// machine; in nanoseconds, formatted as wall time is.
pub struct ThreadCpuTime;

static WALL: criterion::measurement::WallTime = criterion::measurement::WallTime;

impl criterion::measurement::Measurement for ThreadCpuTime {
    type Intermediate = std::time::Duration;
    type Value = std::time::Duration;
    fn start(&self) -> std::time::Duration {
        thread_cpu_time()
    }
    fn end(&self, start: std::time::Duration) -> std::time::Duration {
        thread_cpu_time().saturating_sub(start)
    }
    fn add(&self, a: &std::time::Duration, b: &std::time::Duration) -> std::time::Duration {
        *a + *b
    }
    fn zero(&self) -> std::time::Duration {
        std::time::Duration::ZERO
    }
    fn to_f64(&self, v: &std::time::Duration) -> f64 {
        v.as_nanos() as f64
    }
    fn formatter(&self) -> &dyn criterion::measurement::ValueFormatter {
        // Same unit (ns) as wall time, so the same formatting.
        WALL.formatter()
    }
}

/// The cartesian cycle of `benches/benches/motion2.rs` (Motion II on the
/// default cell's PUMA 560): 20 cycles of two cartesian lines, a TANGENT
/// quarter circle and a VIA chain of three cartesian segments.
pub const CARTESIAN_CYCLE: &str = "PROGRAMME BANC2;
ENTIER I;
TRSF D;
DEBUT
D := ROBOT(1);
FIXER VITESSE A 0.4;
POUR I := 1 JUSQUA 20 FAIRE
DEPLACER ROBOT(1) A D * TRSF(-40., 60., -80., 0.3, 0, 0) EN CARTESIEN;
DEPLACER ROBOT(1) A D EN CARTESIEN;
DEPLACER ROBOT(1) SUIVANT CERCLE TANGENT (PI/2)
  PAR [TRANSLAT(VECT(0, 60., -60.)) * D, TRANSLAT(VECT(0, 0, -120.)) * D];
DEPLACER ROBOT(1) A D EN CARTESIEN;
DEPLACER ROBOT(1) VIA D * TRANSLAT(VECT(0, 80., 0)) EN CARTESIEN,
  D * TRANSLAT(VECT(80., 80., 0)) EN CARTESIEN A D EN CARTESIEN;
FINFAIRE;
FIN;
";

/// One long cartesian line there and back on the default cell's PUMA 560
/// at C = 0.1 (300 mm and a turn of 0.6 rad each way): ~1,600 trajectory
/// samples in two motions, so that a run's time is its path samples' time.
pub const PATH_LINE: &str = "PROGRAMME LIGNE;
TRSF D;
DEBUT
D := ROBOT(1);
FIXER VITESSE A 0.1;
DEPLACER ROBOT(1) A D * TRSF(-100., 200., -200., 0.6, 0, 0) EN CARTESIEN;
DEPLACER ROBOT(1) A D EN CARTESIEN;
FIN;
";

/// `source` compiled, linked and loaded (panics on an error: bench inputs
/// are fixed).
pub fn motion_program(source: &str) -> lm::vm::Program {
    use lm::frontend::{compile_sources, Depth, FsLoader};
    let c = compile_sources(
        &[("bench.lm".into(), source.into())],
        Depth::Check,
        &lm::check::CheckOptions::default(),
        &mut FsLoader,
    );
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    let objects = c
        .checked()
        .and_then(|checked| lm::codegen::compile_all(checked, &c.sources, &c.root_files()))
        .expect("codegen");
    let exe = lm::link::link(&objects, &[]).expect("link");
    lm::vm::Program::load(&exe).expect("load")
}

/// The default cell (models/cells/default.toml).
pub fn default_cell() -> lm::cell::Cell {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/cells/default.toml");
    lm::cell::Cell::load(&path, &lm::cell::CellOptions::default()).expect("default cell")
}

/// One whole run of `program` on `cell` with no trace kept: (simulated
/// time [s], trajectory samples played).
pub fn run_motion(program: &lm::vm::Program, cell: &lm::cell::Cell) -> (f64, usize) {
    let mut exec = lm::executive::Executive::for_cell(cell);
    exec.record_trace = false;
    let config = lm::vm::RunConfig {
        controller_ips: cell.executive.controller_ips,
        robots: exec.robot_poses(),
        ..lm::vm::RunConfig::default()
    };
    let mut input: &[u8] = &[];
    let mut output = Vec::new();
    let time = lm::vm::run_with(program, &config, &mut input, &mut output, &mut exec)
        .expect("the program runs")
        .time_s;
    let period = exec.config.trajectory_period;
    let samples = exec
        .motions
        .iter()
        .map(|m| ((m.end_s - m.start_s) / period).ceil() as usize)
        .sum();
    (time, samples)
}
