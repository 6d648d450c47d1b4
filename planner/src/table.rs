//! The table text (lmtraj.md §2), as `lm::traj::TrajTable::write` writes it
//! but with the rows' numbers formatted by zmij: shortest round-trip digits
//! like `Display`, about five times faster, which matters when the text of
//! a 1,000-row table is a fifth of a whole lmtraj run. Numbers may come out
//! in exponent form (`1.5e-7`); the reader takes both. Reading the text
//! back gives the same f64s bit for bit (tests/table_text.rs). DUREE is
//! written in full where 9 decimals would not read back.

use lm::traj::{short, TrajTable, VERSION};
use std::fmt::Write;

/// DUREE with at most 9 decimals where that reads back within a tenth of
/// the reader's tolerance (1e-9 relative), else in full: with an odd PERIODE
/// (`10*MS/3`) a short table's POINTS × PERIODE would otherwise be refused.
fn duration_text(table: &TrajTable) -> String {
    let d = table.duration();
    let s = short(d);
    let close = s
        .parse::<f64>()
        .is_ok_and(|x| (x - d).abs() <= 1e-10 * d.max(table.period));
    if close {
        s
    } else {
        format!("{d}")
    }
}

/// The whole `.traj` text of `table`.
pub fn write(table: &TrajTable) -> String {
    let mut out = String::with_capacity(160 + table.rows.len() * 12 * 24);
    let _ = writeln!(out, "LMTRAJ {VERSION}");
    let _ = writeln!(out, "NOM {}", table.name);
    let _ = writeln!(out, "PERIODE {}", table.period);
    let _ = writeln!(out, "POINTS {}", table.rows.len());
    let _ = writeln!(out, "DUREE {}", duration_text(table));
    out.push_str("# dx dy dz rx ry rz vx vy vz wx wy wz\n");
    let mut buf = zmij::Buffer::new();
    for r in &table.rows {
        let fields = [
            r.translation,
            r.rotation,
            r.linear_velocity,
            r.angular_velocity,
        ];
        for (k, c) in fields.iter().flat_map(|v| v.iter()).enumerate() {
            if k > 0 {
                out.push(' ');
            }
            // Most fields of many tables are zeros (and −0 is written 0).
            if *c == 0.0 {
                out.push('0');
            } else {
                out.push_str(buf.format(*c));
            }
        }
        out.push('\n');
    }
    out
}
