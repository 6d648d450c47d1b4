//! The LU factorisation of a six-axis arm's square Jacobian, written out
//! for 6×6 on the stack: bit for bit `nalgebra::LU` (the same pivots, the
//! same operations in the same order), without its generic views.
//!
//! A path sample factorises its Jacobian once, for the singularity bound's
//! determinant and for the joint speeds; nalgebra's generic LU cost about
//! 1,300 instructions there, the written-out one a third of that. Being the
//! same arithmetic, it changes no answer (`tests` below compare every bit).

use nalgebra as na;

use crate::math::Real;

/// `P A = L U` of a 6×6 matrix with partial pivoting, L unit lower
/// triangular (below the diagonal of `lu`), U upper (on and above it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lu6 {
    /// column major, as nalgebra's: `lu[c][r]`
    lu: [[Real; 6]; 6],
    /// the row swaps in order, `(i, swaps[i])` for the i with a swap
    swaps: [u8; 6],
    /// how many rows were swapped (the permutation's parity)
    count: u8,
}

// index loops, written as nalgebra's (the order of the operations is the
// point of this file)
#[allow(clippy::needless_range_loop)]
impl Lu6 {
    /// Factorise `a` as `nalgebra::LU::new` does: at column i the pivot is
    /// the first row (from i) of largest |a_ri|; a column of zeros is
    /// skipped; the multipliers are the column times 1 / pivot; every
    /// entry below and right is `a_rk − a_ik · l_ri`.
    #[inline]
    pub fn new(a: &na::Matrix6<Real>) -> Lu6 {
        let mut m = [[0.0; 6]; 6];
        for (c, col) in m.iter_mut().enumerate() {
            for (r, x) in col.iter_mut().enumerate() {
                *x = a[(r, c)];
            }
        }
        let mut swaps = [0u8; 6];
        let mut count = 0u8;
        for i in 0..6 {
            let mut piv = i;
            let mut max = m[i][i].abs();
            for r in i + 1..6 {
                let v = m[i][r].abs();
                if v > max {
                    max = v;
                    piv = r;
                }
            }
            let diag = m[i][piv];
            if diag == 0.0 {
                continue;
            }
            if piv != i {
                swaps[count as usize] = ((i as u8) << 4) | piv as u8;
                count += 1;
                for col in m.iter_mut() {
                    col.swap(i, piv);
                }
            }
            let inv = 1.0 / diag;
            for r in i + 1..6 {
                m[i][r] *= inv;
            }
            let (left, right) = m.split_at_mut(i + 1);
            let l = &left[i];
            for col in right.iter_mut() {
                let p = col[i];
                for r in i + 1..6 {
                    col[r] += -p * l[r];
                }
            }
        }
        Lu6 {
            lu: m,
            swaps,
            count,
        }
    }

    /// The determinant: the product of U's diagonal in order, times the
    /// permutation's sign (as `nalgebra::LU::determinant`).
    #[inline]
    pub fn determinant(&self) -> Real {
        let mut d = 1.0;
        for i in 0..6 {
            d *= self.lu[i][i];
        }
        // nalgebra multiplies by −1: the same bits as the negation
        if self.count.is_multiple_of(2) {
            d
        } else {
            -d
        }
    }

    /// `x` with `A x = b`; `None` where U has a zero on its diagonal (as
    /// `nalgebra::LU::solve`: the rows permuted, forward substitution with
    /// unit L, back substitution with U).
    #[inline]
    pub fn solve(&self, b: &na::Vector6<Real>) -> Option<na::Vector6<Real>> {
        let mut x = [b[0], b[1], b[2], b[3], b[4], b[5]];
        for s in &self.swaps[..self.count as usize] {
            x.swap((s >> 4) as usize, (s & 15) as usize);
        }
        for i in 0..5 {
            let coeff = x[i];
            for r in i + 1..6 {
                x[r] += -coeff * self.lu[i][r];
            }
        }
        for i in (0..6).rev() {
            let diag = self.lu[i][i];
            if diag == 0.0 {
                return None;
            }
            let coeff = x[i] / diag;
            x[i] = coeff;
            for r in 0..i {
                x[r] += -coeff * self.lu[i][r];
            }
        }
        Some(na::Vector6::from_column_slice(&x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (no dependency for a test).
    fn next(state: &mut u64) -> Real {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((*state >> 11) as Real / (1u64 << 53) as Real) * 2.0 - 1.0
    }

    fn same(a: Real, b: Real) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    #[test]
    fn bit_for_bit_nalgebra_on_random_and_degenerate_matrices() {
        let mut s = 7u64;
        for case in 0..4000 {
            let mut a = na::Matrix6::<Real>::zeros();
            for c in 0..6 {
                for r in 0..6 {
                    a[(r, c)] = next(&mut s) * 10f64.powi((case % 7) as i32 - 3);
                }
            }
            // degenerate ones too: a zero column, two equal rows, ties of
            // |pivot|, exact zeros (a Jacobian's wrist block)
            match case % 5 {
                1 => a.column_mut(case % 6).fill(0.0),
                2 => {
                    let row = a.row(0).into_owned();
                    a.row_mut(3).copy_from(&row);
                }
                3 => {
                    let col = a.column(1).into_owned();
                    a.column_mut(1).copy_from(&(-col));
                    a[(2, 1)] = -a[(0, 1)];
                }
                4 => {
                    for c in 3..6 {
                        for r in 0..3 {
                            a[(r, c)] = 0.0;
                        }
                    }
                }
                _ => {}
            }
            let b = na::Vector6::from_fn(|_, _| next(&mut s));
            let theirs = a.lu();
            let ours = Lu6::new(&a);
            for c in 0..6 {
                for r in 0..6 {
                    assert!(
                        same(ours.lu[c][r], theirs.lu_internal()[(r, c)]),
                        "case {case} ({r}, {c})"
                    );
                }
            }
            assert!(
                same(ours.determinant(), theirs.determinant()),
                "case {case}"
            );
            match (ours.solve(&b), theirs.solve(&b)) {
                (Some(x), Some(y)) => {
                    for i in 0..6 {
                        assert!(same(x[i], y[i]), "case {case} x[{i}]");
                    }
                }
                (None, None) => {}
                (x, y) => panic!("case {case}: {x:?} vs {y:?}"),
            }
        }
    }
}
