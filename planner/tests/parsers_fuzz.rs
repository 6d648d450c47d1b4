//! Random bytes and random edits of valid files never make the `.lmt` or
//! `.traj` readers (nor the planner behind the `.lmt` one) panic: they
//! either accept or return diagnostics.

use lm::diagnostic::FileId;
use lm::traj::TrajTable;
use lm_planner::{plan, PlanConfig};
use proptest::prelude::*;

const LMT: &str = "TRAJECTOIRE t; PERIODE 10*MS; LIMITES VITESSE 300, ACCELERATION 2000;
SEGMENT C DE 0 A 1; X = 40*C; Y = 10*sin(C); Z = 0; V = 50; PSI = C; FINSEGMENT;
SEGMENT C DE 0 A 1 [RAYON 2]; X = 40; Y = 10*sin(1) + 20*C; Z = 0; V = 50; PSI = 1; FINSEGMENT; FIN;";

const TRAJ: &str = "LMTRAJ 1\nNOM t\nPERIODE 0.01\nPOINTS 2\nDUREE 0.02\n\
0.5 0 0 0 0 0 50 0 0 0 0 0\n0.5 0 0 0 0 0 0 0 0 0 0 0\n";

fn edit(base: &str, at: usize, cut: usize, insert: &str) -> String {
    let b = base.as_bytes();
    let at = at % (b.len() + 1);
    let end = (at + cut).min(b.len());
    let mut v = b[..at].to_vec();
    v.extend_from_slice(insert.as_bytes());
    v.extend_from_slice(&b[end..]);
    String::from_utf8_lossy(&v).into_owned()
}

fn small() -> PlanConfig {
    let mut cfg = PlanConfig::default();
    cfg.path.knots = 50;
    cfg.path.max_knots = 20_000;
    cfg.max_points = 20_000;
    cfg
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        let _ = plan(&text, FileId(0), &small());
        let _ = TrajTable::parse(&text);
    }

    #[test]
    fn edited_specification(at in 0usize..400, cut in 0usize..8,
                            insert in "[-+*/^(),;=\\[\\]0-9.eA-Z a-z]{0,6}") {
        let text = edit(LMT, at, cut, &insert);
        let _ = plan(&text, FileId(0), &small());
    }

    #[test]
    fn edited_table(at in 0usize..200, cut in 0usize..8, insert in "[-+0-9.e# A-Z\n]{0,6}") {
        let text = edit(TRAJ, at, cut, &insert);
        if let Ok(t) = TrajTable::parse(&text) {
            prop_assert_eq!(TrajTable::parse(&t.write()).unwrap(), t);
        }
    }
}
