//! LM-E, the compiled code of LM (lm.md §10, thesis ch. 2 §2.2): 16-bit
//! instruction words for a postfix stack machine, and the object (`.lmo`),
//! executable (`.lmx`) and library (`.lml`) files that carry them.
//!
//! A word is `FFFF OOOOOO AAAAAA`: 4 bits of family, 6 bits of operation
//! within the family, 6 bits of operand. Operands 0..=62 are inline; 63 means
//! "the next entry of the unit's wide-operand table", so variable, constant,
//! branch and call numbers are unbounded while every instruction stays one
//! word. Branches name an entry of the branch table (one-pass compilation),
//! variables a number relative to the per-type base register of the unit.

pub mod codec;
pub mod dis;
pub mod motion;
pub mod object;
pub mod opcode;
pub mod validate;

pub use codec::LoadError;
pub use motion::MotionDesc;
pub use object::{
    area, ArrayDecl, CallRef, Const, Executable, FileDecl, FileDir, GlobalDef, GlobalRef, Library,
    LineEntry, LinkedUnit, LocalName, ObjectFile, ParamMode, ParamSig, Type, Unit, UnitKind,
};
pub use opcode::{ArgKind, Family, Opcode};

/// Inline operands are `0..=MAX_INLINE`; larger ones go to the wide table.
pub const MAX_INLINE: u32 = 62;
/// The operand value that sends the decoder to the wide-operand table.
pub const WIDE: u16 = 63;

/// One decoded instruction: its operation and its operand (already taken
/// from the wide table when the word pointed there).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Instr {
    pub op: Opcode,
    pub arg: u32,
}

/// Appends `instr` to `code`, spilling a large operand into `wide`.
pub fn encode(instr: Instr, code: &mut Vec<u16>, wide: &mut Vec<u32>) {
    let operand = if instr.arg <= MAX_INLINE {
        instr.arg as u16
    } else {
        wide.push(instr.arg);
        WIDE
    };
    code.push(((instr.op as u16) << 6) | operand);
}

/// Why a code stream could not be decoded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    #[error("word {index}: {word:#06x} is not an LM-E instruction")]
    BadOpcode { index: usize, word: u16 },
    #[error("word {index}: its wide operand is missing from the table")]
    MissingWide { index: usize },
    #[error("{extra} wide operands are not used by any instruction")]
    UnusedWide { extra: usize },
}

/// Decodes a whole unit's code, consuming the wide table in code order.
pub fn decode(code: &[u16], wide: &[u32]) -> Result<Vec<Instr>, DecodeError> {
    let mut out = Vec::with_capacity(code.len());
    let mut next_wide = 0usize;
    for (index, &word) in code.iter().enumerate() {
        let op = Opcode::from_code(word >> 6).ok_or(DecodeError::BadOpcode { index, word })?;
        let operand = word & 0x3f;
        let arg = if operand == WIDE {
            let a = *wide
                .get(next_wide)
                .ok_or(DecodeError::MissingWide { index })?;
            next_wide += 1;
            a
        } else {
            operand as u32
        };
        out.push(Instr { op, arg });
    }
    if next_wide != wide.len() {
        return Err(DecodeError::UnusedWide {
            extra: wide.len() - next_wide,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn encode_decode_round_trips(ops in proptest::collection::vec((0usize..Opcode::ALL.len(), 0u32..100_000), 0..200)) {
            let instrs: Vec<Instr> = ops.iter().map(|&(i, arg)| Instr { op: Opcode::ALL[i], arg }).collect();
            let (mut code, mut wide) = (Vec::new(), Vec::new());
            for &i in &instrs { encode(i, &mut code, &mut wide); }
            prop_assert_eq!(code.len(), instrs.len());
            prop_assert_eq!(decode(&code, &wide).unwrap(), instrs);
        }
    }

    #[test]
    fn family_is_the_top_four_bits() {
        let (mut code, mut wide) = (Vec::new(), Vec::new());
        encode(
            Instr {
                op: Opcode::Br,
                arg: 5,
            },
            &mut code,
            &mut wide,
        );
        assert_eq!(code[0] >> 12, Family::Control as u16);
        assert_eq!(code[0] & 0x3f, 5);
        assert!(wide.is_empty());
    }

    #[test]
    fn bad_words_are_refused() {
        assert!(matches!(
            decode(&[0xffff], &[]),
            Err(DecodeError::BadOpcode { .. })
        ));
        let w = ((Opcode::Br as u16) << 6) | WIDE;
        assert!(matches!(
            decode(&[w], &[]),
            Err(DecodeError::MissingWide { .. })
        ));
        assert!(matches!(
            decode(&[], &[1]),
            Err(DecodeError::UnusedWide { .. })
        ));
    }
}
