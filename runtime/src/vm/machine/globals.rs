//! The PROGRAMME's variables read where a run left them, in their printed
//! forms (lm.md §5, what ECRIRE writes): `lm repl`'s `:vars` and `:show`.

use super::{Machine, UNSET_B};
use crate::lme::object::Type;
use crate::vm::print;

/// A variable of the PROGRAMME after a run.
#[derive(Clone, Debug, PartialEq)]
pub struct GlobalValue {
    pub name: String,
    pub ty: Type,
    /// the dimensions of an array, empty for a scalar
    pub dims: Vec<u32>,
    /// the printed value of a scalar, or of each element of an array in
    /// order (first index slowest); `None` where unassigned
    pub values: Vec<Option<String>>,
}

/// Elements of an array shown at most (a `TABLEAU(100,100)` is not read
/// whole at a prompt).
pub const MAX_ELEMENTS: usize = 64;

impl Machine<'_> {
    /// Every variable of the PROGRAMME (files have no value: none).
    pub(super) fn globals(&self) -> Vec<GlobalValue> {
        let english = self
            .prog
            .units
            .get(self.prog.main as usize)
            .is_some_and(|u| u.english);
        self.prog
            .globals
            .iter()
            .filter(|g| g.ty != Type::File)
            .map(|g| {
                let (first, n) = if g.dims.is_empty() {
                    let at = if g.ty == Type::Frame {
                        self.g0 + g.slot
                    } else {
                        g.slot
                    };
                    (at, 1)
                } else {
                    let d = &self.arrays[g.slot as usize];
                    let n: u32 = g.dims.iter().product();
                    (d.base, (n as usize).min(MAX_ELEMENTS))
                };
                let values = (0..n as u32)
                    .map(|k| self.printed(g.ty, first + k, english))
                    .collect();
                GlobalValue {
                    name: g.name.clone(),
                    ty: g.ty,
                    dims: g.dims.clone(),
                    values,
                }
            })
            .collect()
    }

    /// The printed value of cell `at` of the area of `ty`.
    fn printed(&self, ty: Type, at: u32, english: bool) -> Option<String> {
        let i = at as usize;
        match ty {
            Type::Int => self.ints.get(i).copied().flatten().map(|v| v.to_string()),
            Type::Real => self
                .reals
                .get(i)
                .filter(|v| !v.is_nan())
                .map(|&v| print::real(v)),
            Type::Bool => self
                .bools
                .get(i)
                .filter(|&&b| b != UNSET_B)
                .map(|&b| print::boolean(b != 0, english).to_string()),
            Type::Vec => self.vecs.get(i).filter(|v| !v.x.is_nan()).map(print::vect),
            Type::Trsf => self
                .trsfs
                .get(i)
                .filter(|t| !t.translation.vector.x.is_nan())
                .map(print::trsf),
            Type::Frame => self.world.pose(at).ok().map(|p| print::trsf(&p)),
            Type::File => None,
        }
    }
}
