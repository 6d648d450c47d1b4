//! An executable made ready to run: every unit's 16-bit words decoded once
//! into [`Op`]s with their operands resolved (absolute global slots, callee
//! units, branch targets as op indices), then common instruction sequences
//! fused into single ops. Each op remembers its first LM-E word so that
//! errors find their source line and the cost model counts LM-E words.

use crate::lme::object::{area, ArrayDecl, Executable, FileDecl, GlobalDef, LineEntry, MotionDesc};
use crate::lme::object::{Const, ParamMode, Type};
use crate::lme::opcode::Sensor;
use crate::lme::{decode, LoadError, Opcode};

/// Binary integer operators of the fused forms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IntOp {
    Add,
    Sub,
    Mul,
    Div,
}

/// Where a fused op takes an operand.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Src {
    /// a global ENTIER slot
    G(u32),
    /// a local ENTIER (relative to the base register)
    L(u32),
    /// a constant (small enough to keep the op compact)
    K(i32),
}

/// The internal form of one instruction (or a fused run of them). A fused
/// op costs as many LM-E words as it replaces ([`Op::words`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(u8)]
pub enum Op {
    PushK(u64),
    LdLI(u32),
    LdLR(u32),
    LdLB(u32),
    LdLV(u32),
    LdLT(u32),
    LdLF(u32),
    LdGI(u32),
    LdGR(u32),
    LdGB(u32),
    LdGV(u32),
    LdGT(u32),
    LdGF(u32),
    /// push the frame of a global REPERE (its slot; the world adds the
    /// offset of the global frames)
    AdGF(u32),
    LdA(Type, u32),
    LdE(Type, u32),
    LdInd(Type),
    /// push base[area] + n
    AdL(u8, u32),
    /// push an absolute slot
    AdG(u32),
    AdA(u32),
    AdE(u32),
    AdX(u8),
    AdRobot,
    AdStation,
    AdState(Sensor),
    AdToState,
    StLI(u32),
    StLR(u32),
    StLB(u32),
    StLV(u32),
    StLT(u32),
    StGI(u32),
    StGR(u32),
    StGB(u32),
    StGV(u32),
    StGT(u32),
    StInd(Type),
    Plain(Opcode),
    Br(u32),
    Brf(u32),
    Brt(u32),
    Call(u32),
    CycEnd(u32),
    Physical(u32),
    WrS(u32),
    /// ESVOIE: the value's / variable's type code
    WrChan(u32),
    RdChan(u32),
    Lier(bool),
    Delier(bool),
    Sensor(Sensor),
    // fused forms
    /// pop y, pop x, push `x op y` (the ENTIER operators, dispatched once)
    IntBin(IntOp),
    /// push `a op1 (b op2 c)`
    PushTri(IntOp, Src, IntOp, Src, Src),
    /// push `a op b`
    PushBin(IntOp, Src, Src),
    /// pop x, push `x op b`
    TopBin(IntOp, Src),
    /// pop y, pop x, store `x op y` in a global
    BinStG(IntOp, u32),
    /// pop x, store `x op b` … as `StGI` after `TopBin`
    TopBinStG(IntOp, Src, u32),
    /// `global := a op b`
    SetG(IntOp, Src, Src, u32),
    /// `local := a op b`
    SetL(IntOp, Src, Src, u32),
    /// POUR test on ENTIER locals/globals: continue (fall through) or jump
    ForI {
        var: Src,
        limit: Src,
        step: Src,
        exit: u32,
    },
    /// POUR increment and jump back: `var := var + step; goto top`
    NextI {
        var: Src,
        step: Src,
        top: u32,
    },
    /// the end of a POUR body: `var := var + step`, then back to `body` while
    /// the POUR test holds (the loop's test at its top runs only once)
    ForNext {
        var: Src,
        limit: Src,
        step: Src,
        body: u32,
    },
    /// `if !(a cmp b) goto target` on ENTIER operands
    CmpBrf(Opcode, Src, Src, u32),
}

impl Op {
    /// How many LM-E words this op stands for (the cost model counts words).
    pub fn words(&self) -> u64 {
        match self {
            Op::PushBin(..) => 3,
            Op::PushTri(..) => 5,
            Op::TopBin(..) => 2,
            Op::BinStG(..) => 2,
            Op::TopBinStG(..) => 3,
            Op::SetG(..) | Op::SetL(..) | Op::CmpBrf(..) => 4,
            Op::ForI { .. } | Op::NextI { .. } => 5,
            Op::ForNext { .. } => 10,
            _ => 1,
        }
    }
}

/// How a call fills one parameter of the callee.
#[derive(Clone, Copy, Debug)]
pub enum ParamPlan {
    /// a VAL scalar of this area, into local `slot`
    Val(usize, u32),
    /// a VAL REPERE: a new local frame at the argument's position
    ValFrame(u32),
    Ref(u32),
    Array(u32),
    State(u32),
}

#[derive(Clone, Debug)]
pub struct LoadedUnit {
    pub name: String,
    pub is_function: bool,
    pub english: bool,
    pub code: Vec<Op>,
    /// per op, the index of its first LM-E word
    pub origin: Vec<u32>,
    pub lines: Vec<LineEntry>,
    pub locals: [u32; area::COUNT],
    /// array elements per area, placed after the scalar locals
    pub elems: [u32; area::COUNT],
    pub arrays: Vec<ArrayDecl>,
    pub files: Vec<FileDecl>,
    pub params: Vec<ParamPlan>,
    pub names: Vec<crate::lme::object::LocalName>,
    pub strings: Vec<String>,
    pub motions: Vec<MotionDesc>,
    /// per motion descriptor, the op index of each of its condition blocks
    /// (JUSQUA, QUAND), in the order of `MotionDesc::blocks`
    pub blocks: Vec<Vec<u32>>,
    pub source: u32,
}

impl LoadedUnit {
    pub fn position(&self, op_index: usize) -> (u32, u32) {
        let word = self.origin.get(op_index).copied().unwrap_or(0);
        crate::lme::object::line_at(&self.lines, word).unwrap_or((0, 0))
    }

    pub fn local_name(&self, ar: usize, index: u32) -> Option<&str> {
        self.names
            .iter()
            .find(|n| n.area as usize == ar && n.index == index)
            .map(|n| n.name.as_str())
    }
}

/// A loaded executable.
#[derive(Clone, Debug)]
pub struct Program {
    pub units: Vec<LoadedUnit>,
    pub main: u32,
    pub globals: Vec<GlobalDef>,
    pub global_sizes: [u32; area::COUNT],
    pub sources: Vec<String>,
}

fn err(unit: &str, detail: String) -> LoadError {
    LoadError::Corrupt {
        detail: format!("unit {unit}: {detail}"),
    }
}

impl Program {
    pub fn load(x: &Executable) -> Result<Program, LoadError> {
        crate::lme::codec::validate_executable(x)?;
        let mut units = Vec::with_capacity(x.units.len());
        for lu in &x.units {
            let u = &lu.unit;
            crate::lme::codec::validate_unit(u)?;
            let ins = decode(&u.code, &u.wide).map_err(|source| LoadError::Code {
                unit: u.name.clone(),
                source,
            })?;
            let mut strings = Vec::new();
            let mut code = Vec::with_capacity(ins.len());
            for i in &ins {
                let a = i.arg;
                let global =
                    |k: u32| -> &GlobalDef { &x.globals[lu.global_map[k as usize] as usize] };
                use Opcode as O;
                let op = match i.op {
                    O::PushK => match &u.consts[a as usize] {
                        Const::Int(v) => Op::PushK(*v as u64),
                        Const::Real(v) => Op::PushK(v.to_bits()),
                        Const::Bool(b) => Op::PushK(*b as u64),
                        Const::Str(_) => return Err(err(&u.name, "string pushed".into())),
                    },
                    O::WrS => match &u.consts[a as usize] {
                        Const::Str(s) => {
                            strings.push(s.clone());
                            Op::WrS(strings.len() as u32 - 1)
                        }
                        _ => return Err(err(&u.name, "WR.S of a non-string".into())),
                    },
                    O::LdLI => Op::LdLI(a),
                    O::LdLR => Op::LdLR(a),
                    O::LdLB => Op::LdLB(a),
                    O::LdLV => Op::LdLV(a),
                    O::LdLT => Op::LdLT(a),
                    O::LdLF => Op::LdLF(a),
                    O::LdGI
                    | O::LdGR
                    | O::LdGB
                    | O::LdGV
                    | O::LdGT
                    | O::LdGF
                    | O::StGI
                    | O::StGR
                    | O::StGB
                    | O::StGV
                    | O::StGT
                    | O::AdGI
                    | O::AdGR
                    | O::AdGB
                    | O::AdGV
                    | O::AdGT
                    | O::AdGF
                    | O::AdGFi
                    | O::AdGArr => {
                        let g = global(a);
                        let want = match i.op {
                            O::LdGI | O::StGI | O::AdGI => Some(Type::Int),
                            O::LdGR | O::StGR | O::AdGR => Some(Type::Real),
                            O::LdGB | O::StGB | O::AdGB => Some(Type::Bool),
                            O::LdGV | O::StGV | O::AdGV => Some(Type::Vec),
                            O::LdGT | O::StGT | O::AdGT => Some(Type::Trsf),
                            O::LdGF | O::AdGF => Some(Type::Frame),
                            O::AdGFi => Some(Type::File),
                            _ => None,
                        };
                        let is_array = i.op == O::AdGArr;
                        if (want.is_some() && want != Some(g.ty)) || is_array == g.dims.is_empty() {
                            return Err(err(
                                &u.name,
                                format!("global {} used with the wrong type", g.name),
                            ));
                        }
                        let s = g.slot;
                        match i.op {
                            O::LdGI => Op::LdGI(s),
                            O::LdGR => Op::LdGR(s),
                            O::LdGB => Op::LdGB(s),
                            O::LdGV => Op::LdGV(s),
                            O::LdGT => Op::LdGT(s),
                            O::LdGF => Op::LdGF(s),
                            O::StGI => Op::StGI(s),
                            O::StGR => Op::StGR(s),
                            O::StGB => Op::StGB(s),
                            O::StGV => Op::StGV(s),
                            O::StGT => Op::StGT(s),
                            O::AdGF => Op::AdGF(s),
                            _ => Op::AdG(s),
                        }
                    }
                    O::LdAI => Op::LdA(Type::Int, a),
                    O::LdAR => Op::LdA(Type::Real, a),
                    O::LdAB => Op::LdA(Type::Bool, a),
                    O::LdAV => Op::LdA(Type::Vec, a),
                    O::LdAT => Op::LdA(Type::Trsf, a),
                    O::LdAF => Op::LdA(Type::Frame, a),
                    O::LdEI => Op::LdE(Type::Int, a),
                    O::LdER => Op::LdE(Type::Real, a),
                    O::LdEB => Op::LdE(Type::Bool, a),
                    O::LdEV => Op::LdE(Type::Vec, a),
                    O::LdET => Op::LdE(Type::Trsf, a),
                    O::LdEF => Op::LdE(Type::Frame, a),
                    O::LdInd => Op::LdInd(Type::ALL[a as usize]),
                    O::StInd => Op::StInd(Type::ALL[a as usize]),
                    O::AdLI => Op::AdL(area::INT as u8, a),
                    O::AdLR => Op::AdL(area::REAL as u8, a),
                    O::AdLB => Op::AdL(area::BOOL as u8, a),
                    O::AdLV => Op::AdL(area::VEC as u8, a),
                    O::AdLT => Op::AdL(area::TRSF as u8, a),
                    O::AdLF => Op::AdL(area::FRAME as u8, a),
                    O::AdLFi => Op::AdL(area::FILE as u8, a),
                    O::AdLArr | O::AdAArr => Op::AdL(area::ARRAY as u8, a),
                    O::AdA | O::AdAFi => Op::AdA(a),
                    O::AdE => Op::AdE(a),
                    O::AdX => Op::AdX(a as u8),
                    O::AdRobot => Op::AdRobot,
                    O::AdStation => Op::AdStation,
                    O::AdState => Op::AdState(Sensor::ALL[a as usize]),
                    O::AdToState => Op::AdToState,
                    O::StLI => Op::StLI(a),
                    O::StLR => Op::StLR(a),
                    O::StLB => Op::StLB(a),
                    O::StLV => Op::StLV(a),
                    O::StLT => Op::StLT(a),
                    O::Br => Op::Br(u.branches[a as usize]),
                    O::Brf => Op::Brf(u.branches[a as usize]),
                    O::Brt => Op::Brt(u.branches[a as usize]),
                    O::CycEnd => Op::CycEnd(u.branches[a as usize]),
                    O::Call => Op::Call(lu.call_map[a as usize]),
                    O::Deplacer
                    | O::Fixer
                    | O::Pince
                    | O::Actionner
                    | O::Arreter
                    | O::Manuel
                    | O::Parallel => Op::Physical(a),
                    O::WrChan => Op::WrChan(a),
                    O::RdChan => Op::RdChan(a),
                    O::Lier => Op::Lier(a != 0),
                    O::Delier => Op::Delier(a != 0),
                    O::Sensor => Op::Sensor(Sensor::ALL[a as usize]),
                    other => Op::Plain(other),
                };
                code.push(op);
            }
            // Params: VAL scalars first in their areas, then references,
            // arrays and state parameters, each in declaration order.
            let mut next = [0u32; area::COUNT];
            let mut params = Vec::new();
            for p in &u.params {
                let plan = if p.array {
                    ParamPlan::Array(next[area::ARRAY])
                } else if p.ty == Type::File || p.mode == ParamMode::Adr {
                    ParamPlan::Ref(next[area::REF])
                } else if p.mode == ParamMode::Etat {
                    ParamPlan::State(next[area::STATE])
                } else if p.ty == Type::Frame {
                    ParamPlan::ValFrame(next[area::FRAME])
                } else {
                    ParamPlan::Val(area::of(p.ty), next[area::of(p.ty)])
                };
                let ar = match plan {
                    ParamPlan::Array(_) => area::ARRAY,
                    ParamPlan::Ref(_) => area::REF,
                    ParamPlan::State(_) => area::STATE,
                    ParamPlan::ValFrame(_) => area::FRAME,
                    ParamPlan::Val(a, _) => a,
                };
                next[ar] += 1;
                if next[ar] > u.locals[ar] {
                    return Err(err(&u.name, "parameters overflow the locals".into()));
                }
                params.push(plan);
            }
            let mut elems = [0u32; area::COUNT];
            for a in &u.arrays {
                let n: u64 = a.dims.iter().map(|&d| d as u64).product();
                let e = &mut elems[area::of(a.ty)];
                *e = u32::try_from(*e as u64 + n)
                    .map_err(|_| err(&u.name, "array too large".into()))?;
            }
            if u.files.len() != u.locals[area::FILE] as usize {
                return Err(err(&u.name, "file slots".into()));
            }
            let n = code.len();
            let mut blocks = Vec::with_capacity(u.motions.len());
            for m in &u.motions {
                let mut pcs = Vec::with_capacity(m.blocks.len());
                for &b in &m.blocks {
                    match u.branches.get(b as usize) {
                        Some(&pc) if (pc as usize) < n => pcs.push(pc),
                        _ => return Err(err(&u.name, format!("condition block {b}"))),
                    }
                }
                blocks.push(pcs);
            }
            let mut unit = LoadedUnit {
                name: u.name.clone(),
                is_function: matches!(u.kind, crate::lme::object::UnitKind::Function(_)),
                english: u.english,
                code,
                origin: (0..n as u32).collect(),
                lines: u.lines.clone(),
                locals: u.locals,
                elems,
                arrays: u.arrays.clone(),
                files: u.files.clone(),
                params,
                names: u.names.clone(),
                strings,
                motions: u.motions.clone(),
                blocks,
                source: lu.source,
            };
            // Every unit ends in a return or a halt, so execution cannot run
            // off its code even in a hand-made file.
            unit.code.push(Op::Plain(Opcode::NoReturn));
            unit.origin.push(n as u32);
            super::fuse::fuse(&mut unit);
            units.push(unit);
        }
        for u in &units {
            for op in &u.code {
                let t = match *op {
                    Op::Br(t) | Op::Brf(t) | Op::Brt(t) | Op::CycEnd(t) => t,
                    Op::ForI { exit, .. } => exit,
                    Op::NextI { top, .. } => top,
                    Op::ForNext { body, .. } => body,
                    Op::CmpBrf(_, _, _, t) => t,
                    _ => 0,
                };
                if t as usize >= u.code.len() {
                    return Err(err(&u.name, format!("branch to op {t}")));
                }
                if let Op::Physical(d) = op {
                    if *d as usize >= u.motions.len() {
                        return Err(err(&u.name, "descriptor".into()));
                    }
                }
            }
        }
        Ok(Program {
            units,
            main: x.main,
            globals: x.globals.clone(),
            global_sizes: x.global_sizes,
            sources: x.sources.clone(),
        })
    }
}
