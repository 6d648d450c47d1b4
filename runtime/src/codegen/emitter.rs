//! The code buffer of one unit: instruction words with their wide
//! operands, the constant and branch tables, and the line table.

use crate::lme::object::{Const, LineEntry, MotionDesc, Unit};
use crate::lme::{encode, Instr, Opcode};

pub struct Emitter {
    pub unit: Unit,
    /// instruction index (one per word)
    len: u32,
}

impl Emitter {
    pub fn new(unit: Unit) -> Emitter {
        Emitter { unit, len: 0 }
    }

    pub fn op(&mut self, op: Opcode, arg: u32) {
        encode(Instr { op, arg }, &mut self.unit.code, &mut self.unit.wide);
        self.len += 1;
    }

    /// A constant's table entry (equal constants share one).
    pub fn constant(&mut self, c: Const) -> u32 {
        let same = |a: &Const, b: &Const| match (a, b) {
            (Const::Real(x), Const::Real(y)) => x.to_bits() == y.to_bits(),
            _ => a == b,
        };
        if let Some(i) = self.unit.consts.iter().position(|k| same(k, &c)) {
            return i as u32;
        }
        self.unit.consts.push(c);
        self.unit.consts.len() as u32 - 1
    }

    pub fn push_const(&mut self, c: Const) {
        let k = self.constant(c);
        self.op(Opcode::PushK, k);
    }

    /// A new branch-table entry, its target not yet known.
    pub fn new_label(&mut self) -> u32 {
        self.unit.branches.push(u32::MAX);
        self.unit.branches.len() as u32 - 1
    }

    /// The branch entry `l` goes here.
    pub fn place(&mut self, l: u32) {
        self.unit.branches[l as usize] = self.len;
    }

    /// A branch entry for the current position.
    pub fn label_here(&mut self) -> u32 {
        let l = self.new_label();
        self.place(l);
        l
    }

    pub fn motion(&mut self, d: MotionDesc) -> u32 {
        self.unit.motions.push(d);
        self.unit.motions.len() as u32 - 1
    }

    pub fn mark(&mut self, line: u32, col: u32) {
        if let Some(last) = self.unit.lines.last_mut() {
            if last.code == self.len {
                last.line = line;
                last.col = col;
                return;
            }
        }
        self.unit.lines.push(LineEntry {
            code: self.len,
            line,
            col,
        });
    }

    pub fn finish(self) -> Unit {
        self.unit
    }
}
