//! The `.lmt` reader and the planner behind it on arbitrary text: no panic,
//! no hang, every diagnostic span inside the text, and every table written
//! reads back as itself.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lm::diagnostic::FileId;
use lm::traj::TrajTable;
use lm_planner::{plan, PlanConfig};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut cfg = PlanConfig::default();
    // Small budgets keep one input fast; the limits are what is tested.
    cfg.path.knots = 100;
    cfg.path.max_knots = 20_000;
    cfg.max_points = 20_000;
    match plan(text, FileId(0), &cfg) {
        Ok(p) => {
            let t = p.table();
            // What lmtraj writes (lm_planner::table) reads back as the table.
            assert_eq!(&TrajTable::parse(&p.table_text()).unwrap(), t);
        }
        Err(diags) => {
            assert!(!diags.is_empty());
            for d in &diags {
                assert!(d.span.start <= d.span.end && (d.span.end as usize) <= text.len());
            }
        }
    }
});
