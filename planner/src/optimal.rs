//! The exact convex time-optimal problem on the knots (Verscheure et al.
//! 2009, "Time-optimal path tracking for robots: a convex optimization
//! approach"), solved with clarabel; `--optimal`, and the reference the
//! reachability pass is tested against.
//!
//! Variables b = ṡ² and c = √b at knots, a = s̈ and d ≥ 1/(c_i + c_{i+1})
//! on intervals; minimise Σ 2·Δs_i·d_i, which is the traversal time.
//! Everything is scaled per piece (s by the piece's length, b by its largest
//! cap) so the solver sees numbers near 1.

use crate::path::Path;
use crate::profile::{Cap, Profile};
use crate::spec::Limits;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OptimalError {
    #[error("the convex solver could not be set up: {reason}")]
    Setup { reason: String },
    #[error("the convex solver stopped with status {status}")]
    NotSolved { status: String },
}

/// Rows of the constraint matrix, cone by cone.
struct Rows {
    i: Vec<usize>,
    j: Vec<usize>,
    v: Vec<f64>,
    rhs: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

impl Rows {
    fn row(&mut self, entries: &[(usize, f64)], rhs: f64) {
        let r = self.rhs.len();
        for &(j, v) in entries {
            if v != 0.0 {
                self.i.push(r);
                self.j.push(j);
                self.v.push(v);
            }
        }
        self.rhs.push(rhs);
    }
}

/// Solve the discrete problem exactly.
pub fn solve(path: &Path, caps: &[Cap], lim: &Limits) -> Result<Profile, OptimalError> {
    let k = &path.knots;
    let n = k.len();
    // Scales per piece: a pure rotation (s in rad, b in (rad/s)²) and a
    // translation (mm, (mm/s)²) differ by orders of magnitude, and the
    // solver's tolerances are absolute. Pieces meet at Δs = 0.
    let npieces = path.pieces.len();
    let mut len_p = vec![0.0f64; npieces];
    let mut b_p = vec![0.0f64; npieces];
    for (i, kn) in k.iter().enumerate() {
        let p = kn.piece;
        len_p[p] = len_p[p].max(kn.s - path.pieces[p].s0);
        if caps[i].b.is_finite() {
            b_p[p] = b_p[p].max(caps[i].b);
        }
    }
    let len_of = |i: usize| len_p[k[i].piece].max(1e-12);
    let bs = |i: usize| b_p[k[i].piece].max(1e-12);
    let moving: Vec<usize> = (0..n - 1).filter(|&i| k[i + 1].s > k[i].s).collect();
    // Variable layout.
    let vb = |i: usize| i;
    let va = |i: usize| n + i;
    let vc = |i: usize| 2 * n - 1 + i;
    let vd = |m: usize| 3 * n - 1 + m;
    let nvar = 3 * n - 1 + moving.len();

    let mut rows = Rows {
        i: vec![],
        j: vec![],
        v: vec![],
        rhs: vec![],
        cones: vec![],
    };
    // Equalities: dynamics and rests.
    let mut zeros = 0;
    for i in 0..n - 1 {
        let ds = k[i + 1].s - k[i].s;
        if ds > 0.0 {
            // Same piece: b̃_{i+1} − b̃_i − 2·ã_i·Δs/L = 0.
            rows.row(
                &[
                    (vb(i + 1), 1.0),
                    (vb(i), -1.0),
                    (va(i), -2.0 * ds / len_of(i)),
                ],
                0.0,
            );
        } else {
            // A join: B_{i+1}·b̃_{i+1} = B_i·b̃_i (ã_i is then unused).
            let m = bs(i).max(bs(i + 1));
            rows.row(&[(vb(i + 1), bs(i + 1) / m), (vb(i), -bs(i) / m)], 0.0);
            rows.row(&[(va(i), 1.0)], 0.0);
            zeros += 1;
        }
        zeros += 1;
    }
    for (i, c) in caps.iter().enumerate() {
        if c.b <= 0.0 {
            rows.row(&[(vb(i), 1.0)], 0.0);
            zeros += 1;
        }
    }
    rows.cones.push(SupportedConeT::ZeroConeT(zeros));
    // Caps.
    let mut nonneg = 0;
    for (i, c) in caps.iter().enumerate() {
        if c.b > 0.0 && c.b.is_finite() {
            rows.row(&[(vb(i), 1.0)], c.b / bs(i));
            nonneg += 1;
        }
    }
    if nonneg > 0 {
        rows.cones.push(SupportedConeT::NonnegativeConeT(nonneg));
    }
    // Acceleration norms, each interval at both of its knots:
    // |q1·a + q2·b| ≤ lim  ⇔  |q1·ã + q2·L·b̃| ≤ lim·L/B (a = ã·B/L, b = b̃·B).
    let norm_cone =
        |rows: &mut Rows, i: usize, j: usize, q1: &lm::math::Vec3, q2: &lm::math::Vec3, l: f64| {
            if !l.is_finite() || q1.norm() + q2.norm() == 0.0 {
                return;
            }
            let (len, bscale) = (len_of(i), bs(i));
            rows.row(&[], l * len / bscale);
            for d in 0..3 {
                rows.row(&[(va(i), q1[d]), (vb(j), q2[d] * len)], 0.0);
            }
            rows.cones.push(SupportedConeT::SecondOrderConeT(4));
        };
    for &i in &moving {
        for j in [i, i + 1] {
            norm_cone(&mut rows, i, j, &k[j].p1, &k[j].p2, lim.acceleration);
            norm_cone(&mut rows, i, j, &k[j].w1, &k[j].w2, lim.rot_acceleration);
        }
    }
    // c² ≤ b:  ‖(b − 1, 2c)‖ ≤ b + 1.
    for i in 0..n {
        rows.row(&[(vb(i), -1.0)], 1.0);
        rows.row(&[(vb(i), -1.0)], -1.0);
        rows.row(&[(vc(i), -2.0)], 0.0);
        rows.cones.push(SupportedConeT::SecondOrderConeT(3));
    }
    // d·(c_i + c_{i+1}) ≥ 1:  ‖(2, σ − d)‖ ≤ σ + d.
    for (m, &i) in moving.iter().enumerate() {
        rows.row(&[(vc(i), -1.0), (vc(i + 1), -1.0), (vd(m), -1.0)], 0.0);
        rows.row(&[], 2.0);
        rows.row(&[(vc(i), -1.0), (vc(i + 1), -1.0), (vd(m), 1.0)], 0.0);
        rows.cones.push(SupportedConeT::SecondOrderConeT(3));
    }
    let mut q = vec![0.0; nvar];
    for (m, &i) in moving.iter().enumerate() {
        // dt = 2·Δs / (√B·(c̃_i + c̃_{i+1})).
        q[vd(m)] = 2.0 * (k[i + 1].s - k[i].s) / bs(i).sqrt();
    }
    let nrows = rows.rhs.len();
    let a = CscMatrix::new_from_triplets(nrows, nvar, rows.i, rows.j, rows.v);
    let p = CscMatrix::zeros((nvar, nvar));
    let settings = DefaultSettings {
        verbose: false,
        max_iter: 400,
        ..DefaultSettings::default()
    };
    let mut solver =
        DefaultSolver::new(&p, &q, &a, &rows.rhs, &rows.cones, settings).map_err(|e| {
            OptimalError::Setup {
                reason: format!("{e:?}"),
            }
        })?;
    solver.solve();
    let status = solver.solution.status;
    if !matches!(status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return Err(OptimalError::NotSolved {
            status: format!("{status:?}"),
        });
    }
    let x = &solver.solution.x;
    let b = (0..n)
        .map(|i| (x[vb(i)] * bs(i)).clamp(0.0, caps[i].b))
        .collect();
    Ok(Profile { b })
}
