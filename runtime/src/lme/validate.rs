//! The loader's checks of a decoded unit and executable: every operand of
//! every instruction names an existing table entry of the right kind, and
//! the executable's maps and memory sizes agree with its units, so that a
//! loaded file can be run without re-checking its code.

use super::codec::{LoadError, MAX_CELLS};
use super::object::*;
use super::opcode::Sensor;
use super::{decode, ArgKind, Opcode};

fn corrupt(detail: impl Into<String>) -> LoadError {
    LoadError::Corrupt {
        detail: detail.into(),
    }
}

/// Every operand of every instruction names an existing table entry of the
/// right kind, so the machine never indexes out of a table.
pub fn validate_unit(u: &Unit) -> Result<(), LoadError> {
    let code = decode(&u.code, &u.wide).map_err(|source| LoadError::Code {
        unit: u.name.clone(),
        source,
    })?;
    let bad = |i: usize, what: String| corrupt(format!("unit {}: word {i}: {what}", u.name));
    for (i, ins) in code.iter().enumerate() {
        let a = ins.arg as usize;
        match ins.op.arg_kind() {
            ArgKind::Const => {
                let ok = match (ins.op, u.consts.get(a)) {
                    (Opcode::WrS, Some(Const::Str(_))) => true,
                    (Opcode::PushK, Some(c)) => !matches!(c, Const::Str(_)),
                    _ => false,
                };
                if !ok {
                    return Err(bad(
                        i,
                        format!("constant {a} is missing or of the wrong kind"),
                    ));
                }
            }
            ArgKind::Branch if a >= u.branches.len() => {
                return Err(bad(i, format!("branch {a} is not in the branch table")))
            }
            ArgKind::Global if a >= u.globals.len() => {
                return Err(bad(i, format!("global {a} is not in the global table")))
            }
            ArgKind::Call if a >= u.calls.len() => {
                return Err(bad(i, format!("call {a} is not in the call table")))
            }
            ArgKind::Desc if a >= u.motions.len() => {
                return Err(bad(i, format!("descriptor {a} is missing")))
            }
            ArgKind::Sensor if Sensor::from_code(ins.arg).is_none() => {
                return Err(bad(i, format!("sensor {a} does not exist")))
            }
            ArgKind::Local => {
                let ar = local_area(ins.op);
                if a >= u.locals[ar] as usize {
                    return Err(bad(
                        i,
                        format!(
                            "{} local {a} beyond the unit's {}",
                            area::NAMES[ar],
                            u.locals[ar]
                        ),
                    ));
                }
            }
            ArgKind::Count if ins.op == Opcode::AdX && !(1..=3).contains(&a) => {
                return Err(bad(i, format!("{a} array indices")))
            }
            ArgKind::Count
                if matches!(
                    ins.op,
                    Opcode::LdInd | Opcode::StInd | Opcode::WrChan | Opcode::RdChan
                ) && (a > 255 || Type::from_code(a as u8).is_none()) =>
            {
                return Err(bad(i, format!("type code {a}")))
            }
            _ => {}
        }
    }
    for (k, &b) in u.branches.iter().enumerate() {
        if b as usize > code.len() {
            return Err(corrupt(format!(
                "unit {}: branch {k} goes to word {b}, past the code ({} words)",
                u.name,
                code.len()
            )));
        }
    }
    for m in &u.motions {
        if let Some(b) = m.blocks.iter().find(|&&b| b as usize >= u.branches.len()) {
            return Err(corrupt(format!(
                "unit {}: block branch {b} is missing",
                u.name
            )));
        }
        if let Some(k) = m.block_indices().find(|&k| k as usize >= m.blocks.len()) {
            return Err(corrupt(format!(
                "unit {}: condition {k} of {m} is not among its {} blocks",
                u.name,
                m.blocks.len()
            )));
        }
        if let Some(s) = m.slots().into_iter().find(|&s| s >= m.pops[0]) {
            return Err(corrupt(format!(
                "unit {}: operand slot {s} of {m} is past its {} scalars",
                u.name, m.pops[0]
            )));
        }
    }
    let arrays_needed = u.params.iter().filter(|p| p.array).count() + u.arrays.len();
    if u.locals[area::ARRAY] as usize != arrays_needed {
        return Err(corrupt(format!(
            "unit {}: {} array slots for {arrays_needed} arrays",
            u.name,
            u.locals[area::ARRAY]
        )));
    }
    if (u.locals[area::FILE] as usize) < u.files.len() {
        return Err(corrupt(format!("unit {}: file slots", u.name)));
    }
    let slots: u64 = u.locals.iter().map(|&n| n as u64).sum();
    let elems: u64 = u
        .arrays
        .iter()
        .map(|a| a.dims.iter().map(|&d| d as u64).product::<u64>())
        .sum();
    if slots + elems > MAX_CELLS {
        return Err(corrupt(format!("unit {}: {slots} local slots", u.name)));
    }
    Ok(())
}

/// The storage area a `Local`-operand operation addresses.
pub fn local_area(op: Opcode) -> usize {
    use Opcode::*;
    match op {
        LdLI | AdLI | StLI => area::INT,
        LdLR | AdLR | StLR => area::REAL,
        LdLB | AdLB | StLB => area::BOOL,
        LdLV | AdLV | StLV => area::VEC,
        LdLT | AdLT | StLT => area::TRSF,
        LdLF | AdLF => area::FRAME,
        AdLFi => area::FILE,
        AdLArr | AdAArr => area::ARRAY,
        LdAI | LdAR | LdAB | LdAV | LdAT | LdAF | AdA | AdAFi => area::REF,
        LdEI | LdER | LdEB | LdEV | LdET | LdEF | AdE => area::STATE,
        _ => area::INT,
    }
}

/// Cross-table checks of a linked executable: maps, slots and signatures.
pub fn validate_executable(x: &Executable) -> Result<(), LoadError> {
    let main = x
        .units
        .get(x.main as usize)
        .ok_or_else(|| corrupt("the main unit is missing"))?;
    if main.unit.kind != UnitKind::Program || !main.unit.params.is_empty() {
        return Err(corrupt("the main unit is not a PROGRAMME"));
    }
    for g in &x.globals {
        let size = |a: usize| x.global_sizes[a] as u64;
        let elems: u64 = g.dims.iter().map(|&d| d as u64).product();
        let ok = if g.dims.is_empty() {
            (g.slot as u64) < size(area::of(g.ty))
        } else {
            (g.slot as u64) < size(area::ARRAY) && g.base as u64 + elems <= size(area::of(g.ty))
        };
        if !ok {
            return Err(corrupt(format!(
                "global {} lies outside global memory",
                g.name
            )));
        }
        if (g.ty == Type::File) != g.file.is_some() || (g.ty == Type::File && !g.dims.is_empty()) {
            return Err(corrupt(format!("global {}: file declaration", g.name)));
        }
    }
    if x.global_sizes.iter().map(|&n| n as u64).sum::<u64>() > MAX_CELLS {
        return Err(corrupt("global memory is too large"));
    }
    for lu in &x.units {
        let u = &lu.unit;
        if lu.source as usize >= x.sources.len() {
            return Err(corrupt(format!("unit {}: source index", u.name)));
        }
        if lu.global_map.len() != u.globals.len() || lu.call_map.len() != u.calls.len() {
            return Err(corrupt(format!("unit {}: reference maps", u.name)));
        }
        for (r, &g) in u.globals.iter().zip(&lu.global_map) {
            let d = x
                .globals
                .get(g as usize)
                .ok_or_else(|| corrupt(format!("unit {}: global {}", u.name, r.name)))?;
            if d.ty != r.ty || d.dims.is_empty() == r.array {
                return Err(corrupt(format!("unit {}: global {} type", u.name, r.name)));
            }
        }
        for (c, &t) in u.calls.iter().zip(&lu.call_map) {
            let callee = x
                .units
                .get(t as usize)
                .ok_or_else(|| corrupt(format!("unit {}: callee {}", u.name, c.name)))?;
            if callee.unit.kind != c.kind || callee.unit.params != c.params {
                return Err(corrupt(format!(
                    "unit {}: callee {} signature",
                    u.name, c.name
                )));
            }
        }
    }
    Ok(())
}
