//! Fusion of common LM-E sequences into single internal ops (integer
//! expressions on variables and constants, POUR tests and steps, compare
//! and branch), so the dispatch loop runs fewer, larger steps. A fused op
//! keeps the meaning, the errors and the cost in words of what it replaces;
//! no sequence that contains a branch target past its first op is fused.

use super::program::{IntOp, LoadedUnit, Op, Src};
use crate::lme::Opcode;

fn src(op: &Op) -> Option<Src> {
    match *op {
        Op::LdGI(s) => Some(Src::G(s)),
        Op::LdLI(n) => Some(Src::L(n)),
        Op::PushK(k) => i32::try_from(k as i64).ok().map(Src::K),
        _ => None,
    }
}

fn int_op(op: &Op) -> Option<IntOp> {
    match op {
        Op::Plain(Opcode::AddI) => Some(IntOp::Add),
        Op::Plain(Opcode::SubI) => Some(IntOp::Sub),
        Op::Plain(Opcode::MulI) => Some(IntOp::Mul),
        Op::Plain(Opcode::DivI) => Some(IntOp::Div),
        _ => None,
    }
}

fn int_cmp(op: &Op) -> Option<Opcode> {
    match op {
        Op::Plain(
            c @ (Opcode::EqI | Opcode::NeI | Opcode::LtI | Opcode::LeI | Opcode::GtI | Opcode::GeI),
        ) => Some(*c),
        _ => None,
    }
}

fn same_var(a: Src, store: &Op) -> bool {
    matches!((a, store), (Src::G(x), Op::StGI(y)) | (Src::L(x), Op::StLI(y)) if x == *y)
}

/// Tries the patterns at `c[0..]`; returns the fused op and its length.
fn pattern(c: &[Op]) -> Option<(Op, usize)> {
    let at = |i: usize| c.get(i);
    // POUR test: var, limit, step, FORTEST.I, BRF exit
    if let (Some(v), Some(l), Some(s), Some(Op::Plain(Opcode::ForTestI)), Some(Op::Brf(t))) = (
        at(0).and_then(src),
        at(1).and_then(src),
        at(2).and_then(src),
        at(3),
        at(4),
    ) {
        return Some((
            Op::ForI {
                var: v,
                limit: l,
                step: s,
                exit: *t,
            },
            5,
        ));
    }
    // POUR step: var, step, ADD.I, store var, BR top
    if let (Some(v), Some(s), Some(Op::Plain(Opcode::AddI)), Some(st), Some(Op::Br(t))) = (
        at(0).and_then(src),
        at(1).and_then(src),
        at(2),
        at(3),
        at(4),
    ) {
        if same_var(v, st) && !matches!(v, Src::K(_)) {
            return Some((
                Op::NextI {
                    var: v,
                    step: s,
                    top: *t,
                },
                5,
            ));
        }
    }
    if let (Some(a), Some(b), Some(c), Some(o2), Some(o1)) = (
        at(0).and_then(src),
        at(1).and_then(src),
        at(2).and_then(src),
        at(3).and_then(int_op),
        at(4).and_then(int_op),
    ) {
        return Some((Op::PushTri(o1, a, o2, b, c), 5));
    }
    if let (Some(a), Some(b)) = (at(0).and_then(src), at(1).and_then(src)) {
        if let Some(cmp) = at(2).and_then(int_cmp) {
            if let Some(Op::Brf(t)) = at(3) {
                return Some((Op::CmpBrf(cmp, a, b, *t), 4));
            }
        }
        if let Some(op) = at(2).and_then(int_op) {
            return Some(match at(3) {
                Some(Op::StGI(g)) => (Op::SetG(op, a, b, *g), 4),
                Some(Op::StLI(l)) => (Op::SetL(op, a, b, *l), 4),
                _ => (Op::PushBin(op, a, b), 3),
            });
        }
    }
    if let (Some(b), Some(op)) = (at(0).and_then(src), at(1).and_then(int_op)) {
        return Some(match at(2) {
            Some(Op::StGI(g)) => (Op::TopBinStG(op, b, *g), 3),
            _ => (Op::TopBin(op, b), 2),
        });
    }
    if let (Some(op), Some(Op::StGI(g))) = (at(0).and_then(int_op), at(1)) {
        return Some((Op::BinStG(op, *g), 2));
    }
    at(0).and_then(int_op).map(|o| (Op::IntBin(o), 1))
}

fn target(op: &Op) -> Option<u32> {
    match *op {
        Op::Br(t) | Op::Brf(t) | Op::Brt(t) | Op::CycEnd(t) => Some(t),
        Op::ForI { exit, .. } => Some(exit),
        Op::NextI { top, .. } => Some(top),
        Op::ForNext { body, .. } => Some(body),
        Op::CmpBrf(_, _, _, t) => Some(t),
        _ => None,
    }
}

fn retarget(op: &mut Op, map: &[u32]) {
    let m = |t: &mut u32| *t = map[(*t as usize).min(map.len() - 1)];
    match op {
        Op::Br(t) | Op::Brf(t) | Op::Brt(t) | Op::CycEnd(t) => m(t),
        Op::ForI { exit, .. } => m(exit),
        Op::NextI { top, .. } => m(top),
        Op::ForNext { body, .. } => m(body),
        Op::CmpBrf(_, _, _, t) => m(t),
        _ => {}
    }
}

pub fn fuse(u: &mut LoadedUnit) {
    let n = u.code.len();
    let mut is_target = vec![false; n + 1];
    let block_starts = u.blocks.iter().flatten().copied();
    for t in u.code.iter().filter_map(target).chain(block_starts) {
        if (t as usize) <= n {
            is_target[t as usize] = true;
        }
    }
    let mut code = Vec::with_capacity(n);
    let mut origin = Vec::with_capacity(n);
    let mut map = vec![0u32; n + 1];
    let mut i = 0;
    while i < n {
        let fused =
            pattern(&u.code[i..]).filter(|&(_, len)| (i + 1..i + len).all(|j| !is_target[j]));
        let (op, len) = fused.unwrap_or((u.code[i], 1));
        for m in map.iter_mut().skip(i).take(len) {
            *m = code.len() as u32;
        }
        code.push(op);
        origin.push(u.origin[i]);
        i += len;
    }
    map[n] = code.len() as u32;
    for op in code.iter_mut() {
        retarget(op, &map);
    }
    for t in u.blocks.iter_mut().flatten() {
        *t = map[(*t as usize).min(n)];
    }
    // Loop inversion: a POUR step that jumps back to its own test does the
    // test itself and jumps straight into the body.
    for i in 0..code.len() {
        if let Op::NextI { var, step, top } = code[i] {
            if let Some(&Op::ForI {
                var: v2,
                limit,
                step: s2,
                exit,
            }) = code.get(top as usize)
            {
                if v2 == var && s2 == step && exit as usize == i + 1 {
                    code[i] = Op::ForNext {
                        var,
                        limit,
                        step,
                        body: top + 1,
                    };
                }
            }
        }
    }
    u.code = code;
    u.origin = origin;
}
