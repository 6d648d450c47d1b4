//! The executive through the library API: the world model with robots'
//! state frames, the cost model, and the loader fed random and mutated
//! bytes (a property test standing beside the cargo-fuzz target in fuzz/).

use lm::check::CheckOptions;
use lm::frontend::{compile_sources, Depth, FsLoader};
use lm::lme::{codec, Executable};
use lm::math::{trsf, Iso3};
use lm::vm::{self, ErrorKind, Program, RunConfig, RuntimeError};
use proptest::prelude::*;

fn exe(src: &str) -> Executable {
    let c = compile_sources(
        &[("t.lm".to_string(), src.to_string())],
        Depth::Check,
        &CheckOptions::default(),
        &mut FsLoader,
    );
    assert!(!c.has_errors(), "{:?}", c.diagnostics);
    let objs = c
        .checked()
        .and_then(|checked| lm::codegen::compile_all(checked, &c.sources, &c.root_files()))
        .unwrap();
    lm::link::link(&objs, &[]).unwrap()
}

fn run(x: &Executable, config: &RunConfig) -> (String, Result<vm::RunSummary, RuntimeError>) {
    let p = Program::load(x).unwrap();
    let mut out = Vec::new();
    let r = vm::run(&p, config, &mut std::io::empty(), &mut out);
    (String::from_utf8(out).unwrap(), r)
}

fn with_robots(robots: Vec<Iso3>) -> RunConfig {
    RunConfig {
        robots,
        ..RunConfig::default()
    }
}

#[test]
fn a_state_frames_solid_is_not_moved_by_assignment() {
    let x = exe(
        "PROGRAMME P;\nREPERE PINCE, OBJET;\nDEBUT\nECRIRE ROBOT;\nLIER PINCE A ROBOT PAR TRANSLAT(VZ, 10.);\nECRIRE PINCE;\nLIER OBJET A PINCE PAR ID;\nOBJET := ID;\nFIN;\n",
    );
    let (out, r) = run(
        &x,
        &with_robots(vec![trsf(500.0, 0.0, 300.0, 0.0, 0.0, 0.0)]),
    );
    assert_eq!(
        out,
        "TRSF(500.,0.,300.,0.,0.,0.)\nTRSF(500.,0.,310.,0.,0.,0.)\n"
    );
    let e = r.unwrap_err();
    assert_eq!(
        e.kind,
        ErrorKind::MoveStateSolid {
            frame: "OBJET".into(),
            robot: 1
        }
    );
    assert_eq!((e.file.as_str(), e.line, e.col), ("t.lm", 8, 1));
    assert_eq!(
        e.to_string(),
        "t.lm:8:1: error: OBJET is in the solid of ROBOT(1): that solid moves only by DEPLACER"
    );
}

#[test]
fn lier_refuses_two_robots_in_one_solid() {
    let x = exe(
        "PROGRAMME P;\nREPERE B;\nDEBUT\nLIER B A ROBOT(1) PAR ID;\nLIER B A ROBOT(2);\nFIN;\n",
    );
    let (_, r) = run(
        &x,
        &with_robots(vec![Iso3::identity(), trsf(1.0, 0.0, 0.0, 0.0, 0.0, 0.0)]),
    );
    let e = r.unwrap_err();
    assert_eq!(
        e.kind,
        ErrorKind::TwoStateFrames {
            a: "ROBOT(1)".into(),
            b: "ROBOT(2)".into()
        }
    );
    assert_eq!(e.line, 5);
    let (_, r) = run(
        &exe("PROGRAMME P;\nDEBUT\nECRIRE ROBOT(3);\nFIN;\n"),
        &with_robots(vec![Iso3::identity()]),
    );
    assert_eq!(
        r.unwrap_err().kind,
        ErrorKind::NoRobot { index: 3, count: 1 }
    );
}

#[test]
fn local_frames_lose_their_links_when_their_procedure_returns() {
    let x = exe(
        "PROGRAMME P;\nREPERE A;\nPROCEDURE Q;\nREPERE L;\nDEBUT\nL := ID;\nLIER A A L;\nFIN;\nDEBUT\nA := TRSF(1,0,0,0,0,0);\nQ;\nA := TRSF(2,0,0,0,0,0);\nQ;\nECRIRE A;\nFIN;\n",
    );
    let (out, r) = run(&x, &RunConfig::default());
    r.unwrap();
    assert_eq!(out, "TRSF(2.,0.,0.,0.,0.,0.)\n");
}

#[test]
fn every_word_costs_executive_time() {
    let x = exe("PROGRAMME P;\nENTIER I;\nDEBUT\nPOUR I := 1 JUSQUA 1000 FAIRE FINFAIRE;\nFIN;\n");
    let (_, r) = run(&x, &RunConfig::default());
    let s = r.unwrap();
    // 6 words of set-up, 5 of test and 5 of step per turn, the last test, HALT
    assert_eq!(s.instructions, 6 + 1000 * 10 + 5 + 1);
    assert!((s.time_s - s.instructions as f64 / 2.0e6).abs() < 1e-12);
    let slow = RunConfig {
        controller_ips: 1000.0,
        max_time: 5.0,
        ..RunConfig::default()
    };
    let (_, r) = run(&x, &slow);
    assert_eq!(r.unwrap_err().kind, ErrorKind::MaxTime { seconds: 5.0 });
}

fn reseal(bytes: &mut [u8]) {
    if bytes.len() >= 16 {
        let sum = codec::checksum(&bytes[16..]);
        bytes[12..16].copy_from_slice(&sum.to_le_bytes());
    }
}

fn sample_bytes() -> Vec<u8> {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/golden/run/procs.lm"
    ))
    .unwrap();
    codec::write_executable(&exe(&src))
}

/// Loads whatever the bytes hold and, when they load, runs them briefly:
/// no input may panic.
fn load_and_run(bytes: &[u8]) {
    let _ = codec::read_object(bytes);
    let _ = codec::read_library(bytes);
    if let Ok(x) = codec::read_executable(bytes) {
        if let Ok(p) = Program::load(&x) {
            let dir = std::env::temp_dir().join("lm-vm-fuzz");
            let _ = std::fs::create_dir_all(&dir);
            let config = RunConfig {
                max_time: 0.01,
                files: vm::FilePolicy {
                    program_dir: dir,
                    ..Default::default()
                },
                ..RunConfig::default()
            };
            let mut out = Vec::new();
            let _ = vm::run(&p, &config, &mut std::io::empty(), &mut out);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        load_and_run(&bytes);
        let mut framed = b"LM-X\x01\x00\x00\x00".to_vec();
        framed.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
        framed.extend_from_slice(&codec::checksum(&bytes).to_le_bytes());
        framed.extend_from_slice(&bytes);
        load_and_run(&framed);
    }

    #[test]
    fn mutated_executables_never_panic(edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..6)) {
        let mut bytes = sample_bytes();
        for (i, b) in edits {
            let k = i.index(bytes.len());
            bytes[k] = b;
        }
        // Past the checksum, so the validator sees the damage.
        reseal(&mut bytes);
        load_and_run(&bytes);
    }
}

#[test]
fn a_valid_executable_round_trips() {
    let bytes = sample_bytes();
    let x = codec::read_executable(&bytes).unwrap();
    assert_eq!(codec::write_executable(&x), bytes);
}

/// An integer expression over A, B, C and small constants.
#[derive(Clone, Debug)]
enum IExpr {
    Var(usize),
    Lit(i64),
    Bin(char, Box<IExpr>, Box<IExpr>),
}

fn iexpr() -> impl Strategy<Value = IExpr> {
    let leaf = prop_oneof![
        (0usize..3).prop_map(IExpr::Var),
        (-9i64..40).prop_map(IExpr::Lit)
    ];
    leaf.prop_recursive(4, 24, 2, |inner| {
        (
            prop_oneof![Just('+'), Just('-'), Just('*'), Just('/')],
            inner.clone(),
            inner,
        )
            .prop_map(|(o, l, r)| IExpr::Bin(o, Box::new(l), Box::new(r)))
    })
}

fn text(e: &IExpr) -> String {
    match e {
        IExpr::Var(i) => ["A", "B", "C"][*i].to_string(),
        IExpr::Lit(k) if *k < 0 => format!("({k})"),
        IExpr::Lit(k) => k.to_string(),
        IExpr::Bin(o, l, r) => format!("({} {o} {})", text(l), text(r)),
    }
}

/// The value the spec gives, or the error: integer division truncates
/// toward zero; division by zero and overflow are errors.
fn reference(e: &IExpr, vars: &[i64; 3]) -> Result<i64, ErrorKind> {
    match e {
        IExpr::Var(i) => Ok(vars[*i]),
        IExpr::Lit(k) => Ok(*k),
        IExpr::Bin(o, l, r) => {
            let a = reference(l, vars)?;
            let b = reference(r, vars)?;
            let (v, op) = match o {
                '+' => (a.checked_add(b), "+"),
                '-' => (a.checked_sub(b), "-"),
                '*' => (a.checked_mul(b), "*"),
                _ => {
                    if b == 0 {
                        return Err(ErrorKind::DivisionByZero);
                    }
                    (a.checked_div(b), "/")
                }
            };
            v.filter(|&v| v != i64::MIN)
                .ok_or(ErrorKind::Overflow { op })
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(150))]

    /// Fused integer code computes what the spec says, errors included,
    /// whether the expression is stored, written or compared.
    #[test]
    fn fused_integer_expressions_match_the_reference(
        e in iexpr(),
        vars in [(-1_000_000i64..1_000_000), (-50i64..50), (i64::MIN / 4..i64::MAX / 4)],
    ) {
        let t = text(&e);
        let src = format!(
            "PROGRAMME P;\nENTIER A, B, C, X;\nDEBUT\nA := {};\nB := {};\nC := {};\nX := {t};\nECRIRE X;\nECRIRE {t};\nSI {t} = X ALORS ECRIRE \"same\"; FINSI;\nFIN;\n",
            vars[0], vars[1], vars[2]
        );
        let (out, r) = run(&exe(&src), &RunConfig::default());
        match reference(&e, &vars) {
            Ok(v) => {
                prop_assert!(r.is_ok(), "{t}: {r:?}");
                prop_assert_eq!(out, format!("{v}\n{v}\nsame\n"));
            }
            Err(k) => {
                let err = r.unwrap_err();
                prop_assert_eq!(err.kind, k, "{}", t);
                prop_assert_eq!(err.line, 7);
                prop_assert_eq!(out, "");
            }
        }
    }
}
