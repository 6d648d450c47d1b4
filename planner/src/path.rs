//! The geometric path: segments (and the blends that round their corners)
//! sampled into knots along a path coordinate `s`, with the derivatives the
//! time parameterisation needs.
//!
//! `s` is the arc length [mm] on segments that move the frame's origin, and
//! the rotation angle [rad] on pure-rotation segments. At each knot the
//! motion is `ṗ = p1·ṡ`, `p̈ = p1·s̈ + p2·ṡ²`, `ω = w1·ṡ`, `α = w1·s̈ + w2·ṡ²`
//! (world frame). Derivatives in the segment parameter come from 3-point
//! stencils (the expressions are only numbers to us); the knots are placed
//! by adaptive Simpson subdivision of the arc length, refined until the
//! length error, the tangent's turn and the step are each within bounds.

use crate::expr::Expr;
use crate::spec::{Coord, SegmentSpec, TrajSpec};
use lm::diagnostic::{Diagnostic, Span};
use lm::math::{angle_between, trsf, Iso3, Rot3, Vec3};
use nalgebra as na;

/// Sampling settings.
#[derive(Clone, Copy, Debug)]
pub struct PathConfig {
    /// Knots aimed at over the whole path (the adaptive criteria add more
    /// where the path turns).
    pub knots: usize,
    /// Largest turn of the tangent between two knots [rad].
    pub max_turn: f64,
    /// Relative arc-length error allowed per subdivision interval.
    pub length_tol: f64,
    /// Stencil step in the normalised segment parameter u ∈ [0, 1].
    pub stencil: f64,
    /// Joins: positions within this [mm] coincide.
    pub join_position_tol: f64,
    /// Joins: orientations within this [rad] coincide.
    pub join_rotation_tol: f64,
    /// Tangent (or rotation-axis rate) jumps above this [rad] make a corner.
    pub corner_tol: f64,
    /// Most knots one segment may need before the path is refused (a cusp
    /// or a wildly oscillating equation).
    pub max_knots: usize,
}

impl Default for PathConfig {
    fn default() -> PathConfig {
        PathConfig {
            knots: 1000,
            max_turn: 0.02,
            length_tol: 1e-8,
            stencil: 1e-3,
            join_position_tol: 1e-6,
            join_rotation_tol: 1e-6,
            corner_tol: 1e-6,
            max_knots: 200_000,
        }
    }
}

/// One segment's equations on u ∈ [0, 1] (c = from + u·(to − from)).
#[derive(Clone, Debug)]
struct SegFns {
    index: usize,
    param: String,
    from: f64,
    to: f64,
    exprs: [Option<Expr>; 7],
    spans: [Span; 7],
    seg_span: Span,
}

/// An expression undefined somewhere: which equation, at which c.
struct Undefined {
    coord: Coord,
    c: f64,
}

impl SegFns {
    fn new(seg: &SegmentSpec) -> SegFns {
        let mut exprs: [Option<Expr>; 7] = Default::default();
        let mut spans = [seg.span; 7];
        for c in Coord::ALL {
            if let Some(eq) = seg.equation(c) {
                exprs[c as usize] = Some(eq.expr.clone());
                spans[c as usize] = eq.span;
            }
        }
        SegFns {
            index: seg.index,
            param: seg.param.clone(),
            from: seg.from,
            to: seg.to,
            exprs,
            spans,
            seg_span: seg.span,
        }
    }

    fn c(&self, u: f64) -> f64 {
        self.from + u * (self.to - self.from)
    }

    fn eval(&self, coord: Coord, u: f64) -> Result<f64, Undefined> {
        let c = self.c(u);
        let v = match &self.exprs[coord as usize] {
            Some(e) => e.eval(c),
            None => 0.0,
        };
        if v.is_finite() {
            Ok(v)
        } else {
            Err(Undefined { coord, c })
        }
    }

    fn pos(&self, u: f64) -> Result<Vec3, Undefined> {
        Ok(Vec3::new(
            self.eval(Coord::X, u)?,
            self.eval(Coord::Y, u)?,
            self.eval(Coord::Z, u)?,
        ))
    }

    fn has_rotation(&self) -> bool {
        [Coord::Psi, Coord::Theta, Coord::Phi]
            .iter()
            .any(|c| self.exprs[*c as usize].is_some())
    }

    fn rot(&self, u: f64) -> Result<Rot3, Undefined> {
        if !self.has_rotation() {
            return Ok(Rot3::identity());
        }
        let t = trsf(
            0.0,
            0.0,
            0.0,
            self.eval(Coord::Psi, u)?,
            self.eval(Coord::Theta, u)?,
            self.eval(Coord::Phi, u)?,
        );
        Ok(t.rotation)
    }

    fn undefined(&self, e: Undefined) -> Diagnostic {
        Diagnostic::error(
            self.spans[e.coord as usize],
            format!(
                "segment {}: {} is undefined at {} = {}",
                self.index,
                e.coord.name(),
                self.param,
                e.c
            ),
        )
    }
}

/// A cubic Bézier that rounds a corner, with the orientation carried by a
/// cubic Hermite curve in rotation vectors (left of the start orientation),
/// so that position, tangent and angular rate all join continuously.
#[derive(Clone, Debug)]
pub struct Blend {
    ctrl: [Vec3; 4],
    rot_start: Rot3,
    /// h(1), h'(0), h'(1) of the rotation-vector curve.
    h1: Vec3,
    m0: Vec3,
    m1: Vec3,
    v_start: f64,
    v_end: f64,
    /// The corner point being rounded [mm].
    pub corner: Vec3,
    pub radius: f64,
}

impl Blend {
    fn pos(&self, u: f64) -> Vec3 {
        let w = 1.0 - u;
        self.ctrl[0] * (w * w * w)
            + self.ctrl[1] * (3.0 * w * w * u)
            + self.ctrl[2] * (3.0 * w * u * u)
            + self.ctrl[3] * (u * u * u)
    }

    fn rot(&self, u: f64) -> Rot3 {
        let (u2, u3) = (u * u, u * u * u);
        let h =
            self.m0 * (u3 - 2.0 * u2 + u) + self.h1 * (-2.0 * u3 + 3.0 * u2) + self.m1 * (u3 - u2);
        Rot3::from_scaled_axis(h) * self.rot_start
    }
}

/// Inverse of SO(3)'s left Jacobian at rotation vector `phi`.
fn left_jacobian_inv(phi: &Vec3) -> na::Matrix3<f64> {
    let th = phi.norm();
    let k = phi.cross_matrix();
    let c = if th < 1e-6 {
        1.0 / 12.0
    } else {
        1.0 / (th * th) - (1.0 + th.cos()) / (2.0 * th * th.sin())
    };
    na::Matrix3::identity() - k * 0.5 + k * k * c
}

#[derive(Clone, Debug)]
enum Geo {
    Segment(usize),
    Blend(Box<Blend>),
}

/// A stretch of the path with one parameterisation.
#[derive(Clone, Debug)]
pub struct Piece {
    geo: Geo,
    /// Range of u covered.
    pub u0: f64,
    pub u1: f64,
    /// `s` measures the rotation angle (pure rotation) rather than length.
    pub rotation: bool,
    /// The 1-based segment it belongs to (a blend belongs to the segment
    /// whose `RAYON` asked for it).
    pub segment: usize,
    /// Path coordinate at u0.
    pub s0: f64,
}

/// What happens where two segments meet.
#[derive(Clone, Debug, PartialEq)]
pub enum JoinKind {
    /// Tangent and rotation rate continuous.
    Smooth,
    /// A corner without RAYON (or one that cannot be rounded): stop there.
    Stop { angle: f64 },
    /// A corner rounded within `radius` [mm].
    Rounded { angle: f64, radius: f64 },
}

#[derive(Clone, Debug)]
pub struct Join {
    /// The segment before the join (1-based).
    pub after: usize,
    pub kind: JoinKind,
    /// Path coordinate of the stop or of the blend's middle.
    pub s: f64,
    pub corner: Vec3,
}

/// A sample of the path.
#[derive(Clone, Copy, Debug)]
pub struct Knot {
    pub s: f64,
    pub piece: usize,
    pub u: f64,
    /// ds/du.
    pub s_u: f64,
    pub p1: Vec3,
    pub p2: Vec3,
    pub w1: Vec3,
    pub w2: Vec3,
    /// The wanted speed V here (ds/dt units: mm/s, or rad/s on rotations).
    pub v_wanted: f64,
    /// The motion must be at rest here (a corner or the ends).
    pub stop: bool,
}

/// The sampled path.
#[derive(Clone, Debug)]
pub struct Path {
    segs: Vec<SegFns>,
    pub pieces: Vec<Piece>,
    pub knots: Vec<Knot>,
    pub joins: Vec<Join>,
    stencil: f64,
}

/// Derivatives at one u.
struct Derivs {
    p_u: Vec3,
    p_uu: Vec3,
    w_u: Vec3,
    w_uu: Vec3,
}

fn d1(f: &[Vec3; 3], h: f64) -> Vec3 {
    (f[2] - f[0]) / (2.0 * h)
}

fn d2(f: &[Vec3; 3], h: f64) -> Vec3 {
    (f[2] - f[1] * 2.0 + f[0]) / (h * h)
}

impl Path {
    fn geo_pos(&self, geo: &Geo, u: f64) -> Result<Vec3, Diagnostic> {
        match geo {
            Geo::Segment(i) => self.segs[*i].pos(u).map_err(|e| self.segs[*i].undefined(e)),
            Geo::Blend(b) => Ok(b.pos(u)),
        }
    }

    fn geo_rot(&self, geo: &Geo, u: f64) -> Result<Rot3, Diagnostic> {
        match geo {
            Geo::Segment(i) => self.segs[*i].rot(u).map_err(|e| self.segs[*i].undefined(e)),
            Geo::Blend(b) => Ok(b.rot(u)),
        }
    }

    /// Whether the orientation may change along `geo` (else ω ≡ 0).
    fn geo_turns(&self, geo: &Geo) -> bool {
        match geo {
            Geo::Segment(i) => self.segs[*i].has_rotation(),
            Geo::Blend(b) => {
                b.h1 != Vec3::zeros() || b.m0 != Vec3::zeros() || b.m1 != Vec3::zeros()
            }
        }
    }

    fn geo_v(&self, geo: &Geo, u: f64) -> Result<f64, Diagnostic> {
        match geo {
            Geo::Segment(i) => {
                let s = &self.segs[*i];
                let v = s.eval(Coord::V, u).map_err(|e| s.undefined(e))?;
                if v <= 0.0 {
                    return Err(Diagnostic::error(
                        s.spans[Coord::V as usize],
                        format!(
                            "segment {}: V must be positive, it is {v} at {} = {}",
                            s.index,
                            s.param,
                            s.c(u)
                        ),
                    ));
                }
                Ok(v)
            }
            Geo::Blend(b) => Ok(b.v_start + (b.v_end - b.v_start) * u),
        }
    }

    /// Stencil centre: segments are only defined on [0, 1].
    fn centre(&self, geo: &Geo, u: f64) -> f64 {
        let h = self.stencil;
        match geo {
            Geo::Segment(_) => u.clamp(h.min(0.5), 1.0 - h.min(0.5)),
            Geo::Blend(_) => u,
        }
    }

    fn derivs(&self, geo: &Geo, u: f64) -> Result<Derivs, Diagnostic> {
        let h = self.stencil;
        let c = self.centre(geo, u);
        let mut p = [Vec3::zeros(); 3];
        let mut r = [Vec3::zeros(); 3];
        let turns = self.geo_turns(geo);
        let r0_inv = if turns {
            self.geo_rot(geo, c)?.inverse()
        } else {
            Rot3::identity()
        };
        for (j, k) in (-1i32..=1).enumerate() {
            let uj = c + k as f64 * h;
            p[j] = self.geo_pos(geo, uj)?;
            if turns {
                r[j] = (self.geo_rot(geo, uj)? * r0_inv).scaled_axis();
            }
        }
        let (p_u, p_uu) = (d1(&p, h), d2(&p, h));
        let (w_u, w_uu) = (d1(&r, h), d2(&r, h));
        // Shifted stencil at the ends: first-order Taylor back to u.
        let du = u - c;
        Ok(Derivs {
            p_u: p_u + p_uu * du,
            p_uu,
            w_u: w_u + w_uu * du,
            w_uu,
        })
    }

    /// ds/du and the unit direction of motion (position or rotation) at u,
    /// by a central difference (a step 10⁻¹ of the stencil’s).
    fn rate(&self, geo: &Geo, u: f64, rotation: bool) -> Result<(f64, Vec3), Diagnostic> {
        let h = self.stencil * 1e-1;
        let (lo, hi) = match geo {
            Geo::Segment(_) => ((u - h).max(0.0), (u + h).min(1.0)),
            Geo::Blend(_) => (u - h, u + h),
        };
        let v = if rotation {
            (self.geo_rot(geo, hi)? * self.geo_rot(geo, lo)?.inverse()).scaled_axis() / (hi - lo)
        } else {
            (self.geo_pos(geo, hi)? - self.geo_pos(geo, lo)?) / (hi - lo)
        };
        let n = v.norm();
        Ok((n, if n > 0.0 { v / n } else { v }))
    }

    /// Knots (u, s − s(u0)) on [u0, u1] by adaptive Simpson subdivision.
    // the interval, its geometry and the sampling's three bounds: a struct
    // for one private call site would only rename them
    #[allow(clippy::too_many_arguments)]
    fn sample(
        &self,
        geo: &Geo,
        u0: f64,
        u1: f64,
        rotation: bool,
        h_max: f64,
        est_len: f64,
        cfg: &PathConfig,
    ) -> Result<Vec<(f64, f64)>, Diagnostic> {
        #[derive(Clone, Copy)]
        struct Pt {
            u: f64,
            f: f64,
            dir: Vec3,
        }
        let eval = |u: f64| -> Result<Pt, Diagnostic> {
            let (f, dir) = self.rate(geo, u, rotation)?;
            Ok(Pt { u, f, dir })
        };
        let mut out = vec![(u0, 0.0)];
        let mut s = 0.0;
        // Start from the step the length estimate asks for, so that most
        // intervals are accepted at once; each accepted interval gives two
        // knots (its Simpson midpoint and its end).
        let n0 = ((est_len / (2.0 * h_max)).ceil()).clamp(8.0, (cfg.max_knots / 2).max(8) as f64)
            as usize;
        let mut a = eval(u0)?;
        for k in 1..=n0 {
            let ub = u0 + (u1 - u0) * k as f64 / n0 as f64;
            let b = eval(ub)?;
            let m = eval(0.5 * (a.u + b.u))?;
            let whole = (b.u - a.u) / 6.0 * (a.f + 4.0 * m.f + b.f);
            // Explicit stack: (a, m, b, whole, depth), processed left to right.
            let mut stack = vec![(a, m, b, whole, 0u32)];
            while let Some((a, m, b, whole, depth)) = stack.pop() {
                let q1 = eval(0.5 * (a.u + m.u))?;
                let q3 = eval(0.5 * (m.u + b.u))?;
                let left = (m.u - a.u) / 6.0 * (a.f + 4.0 * q1.f + m.f);
                let right = (b.u - m.u) / 6.0 * (m.f + 4.0 * q3.f + b.f);
                let both = left + right;
                let err = (both - whole).abs();
                let turn = angle_between(&a.dir, &b.dir);
                let ok = (err <= cfg.length_tol * both.max(1e-9)
                    && turn <= cfg.max_turn
                    && both <= 2.1 * h_max)
                    || depth >= 24;
                if ok {
                    let corr = (both - whole) / 15.0;
                    out.push((m.u, s + left + 0.5 * corr));
                    s += both + corr;
                    out.push((b.u, s));
                    if out.len() > cfg.max_knots {
                        return Err(self.too_many_knots(geo, cfg.max_knots));
                    }
                } else {
                    stack.push((m, q3, b, right, depth + 1));
                    stack.push((a, q1, m, left, depth + 1));
                }
            }
            a = b;
        }
        Ok(out)
    }

    fn too_many_knots(&self, geo: &Geo, max: usize) -> Diagnostic {
        let (span, what) = match geo {
            Geo::Segment(i) => (
                self.segs[*i].seg_span,
                format!("segment {}", self.segs[*i].index),
            ),
            Geo::Blend(_) => (Span::default(), "a corner blend".to_string()),
        };
        Diagnostic::error(
            span,
            format!("{what} needs more than {max} knots to follow (a cusp, or an equation that oscillates too fast?)"),
        )
    }

    fn knot(&self, piece: usize, u: f64, s: f64) -> Result<Knot, Diagnostic> {
        let pc = &self.pieces[piece];
        let d = self.derivs(&pc.geo, u)?;
        let (q_u, q_uu) = if pc.rotation {
            (d.w_u, d.w_uu)
        } else {
            (d.p_u, d.p_uu)
        };
        let s_u = q_u.norm();
        let s_uu = if s_u > 0.0 { q_u.dot(&q_uu) / s_u } else { 0.0 };
        let conv = |x_u: Vec3, x_uu: Vec3| {
            if s_u > 0.0 {
                let x1 = x_u / s_u;
                (x1, (x_uu - x1 * s_uu) / (s_u * s_u))
            } else {
                (Vec3::zeros(), Vec3::zeros())
            }
        };
        let (p1, p2) = conv(d.p_u, d.p_uu);
        let (w1, w2) = conv(d.w_u, d.w_uu);
        Ok(Knot {
            s,
            piece,
            u,
            s_u,
            p1,
            p2,
            w1,
            w2,
            v_wanted: self.geo_v(&pc.geo, u)?,
            stop: s_u <= 0.0,
        })
    }

    /// Build and sample the path of a specification.
    pub fn build(spec: &TrajSpec, cfg: &PathConfig) -> Result<Path, Vec<Diagnostic>> {
        let mut path = Path {
            segs: spec.segments.iter().map(SegFns::new).collect(),
            pieces: Vec::new(),
            knots: Vec::new(),
            joins: Vec::new(),
            stencil: cfg.stencil,
        };
        path.build_inner(spec, cfg).map_err(|d| vec![d])?;
        Ok(path)
    }

    fn build_inner(&mut self, spec: &TrajSpec, cfg: &PathConfig) -> Result<(), Diagnostic> {
        let n = self.segs.len();
        // 1. What kind of motion each segment is, and its length.
        let mut rotation = Vec::with_capacity(n);
        let mut lengths = Vec::with_capacity(n);
        for i in 0..n {
            let g = Geo::Segment(i);
            let mut moves = 0.0f64;
            let mut turns = 0.0f64;
            let probes = 33;
            let mut len_p = 0.0;
            let mut len_r = 0.0;
            let mut prev_p = self.geo_pos(&g, 0.0)?;
            let mut prev_r = self.geo_rot(&g, 0.0)?;
            for k in 1..probes {
                let u = k as f64 / (probes - 1) as f64;
                let p = self.geo_pos(&g, u)?;
                let r = self.geo_rot(&g, u)?;
                len_p += (p - prev_p).norm();
                len_r += r.angle_to(&prev_r);
                moves = moves.max(self.rate(&g, u, false)?.0);
                turns = turns.max(self.rate(&g, u, true)?.0);
                prev_p = p;
                prev_r = r;
            }
            self.geo_v(&g, 0.0)?;
            let is_rot = moves <= 1e-9 && len_p <= 1e-9;
            if is_rot && turns <= 1e-12 && len_r <= 1e-12 {
                return Err(Diagnostic::error(
                    self.segs[i].seg_span,
                    format!("segment {} neither moves nor turns", self.segs[i].index),
                ));
            }
            // Finite coordinates can still add up past f64 (X = 1E308*C):
            // no knot, speed or time would be a number after that.
            let len = if is_rot { len_r } else { len_p };
            if !len.is_finite() || !moves.is_finite() || !turns.is_finite() {
                let unit = if is_rot { "rad" } else { "mm" };
                return Err(Diagnostic::error(
                    self.segs[i].seg_span,
                    format!(
                        "segment {} is too long to plan: its length is {len} {unit} (at most {:e})",
                        self.segs[i].index,
                        f64::MAX
                    ),
                ));
            }
            rotation.push(is_rot);
            lengths.push(len);
        }
        // 2. Joins: coincidence, then corner or not.
        let mut kinds = Vec::with_capacity(n.saturating_sub(1));
        for i in 0..n.saturating_sub(1) {
            let (a, b) = (Geo::Segment(i), Geo::Segment(i + 1));
            let (pa, pb) = (self.geo_pos(&a, 1.0)?, self.geo_pos(&b, 0.0)?);
            let (ra, rb) = (self.geo_rot(&a, 1.0)?, self.geo_rot(&b, 0.0)?);
            let gap = (pa - pb).norm();
            let rgap = ra.angle_to(&rb);
            if gap > cfg.join_position_tol || rgap > cfg.join_rotation_tol {
                let (sa, sb) = (&self.segs[i], &self.segs[i + 1]);
                return Err(Diagnostic::error(
                    sb.seg_span,
                    format!(
                        "segment {} does not start where segment {} ends: gap {gap:.6} mm, {rgap:.6} rad",
                        sb.index, sa.index
                    ),
                )
                .with_label(sa.seg_span, "the segment before"));
            }
            let da = self.derivs(&a, 1.0)?;
            let db = self.derivs(&b, 0.0)?;
            // Unit rates of the path coordinate on each side.
            let per_s = |d: &Derivs, rot: bool| {
                let rate = if rot { d.w_u.norm() } else { d.p_u.norm() };
                (d.p_u / rate, d.w_u / rate)
            };
            let (pa1, wa1) = per_s(&da, rotation[i]);
            let (pb1, wb1) = per_s(&db, rotation[i + 1]);
            let angle = match (rotation[i], rotation[i + 1]) {
                (false, false) => angle_between(&pa1, &pb1),
                (true, true) => angle_between(&wa1, &wb1),
                _ => std::f64::consts::PI,
            };
            let corner = rotation[i] != rotation[i + 1]
                || (pa1 - pb1).norm() > cfg.corner_tol
                || (wa1 - wb1).norm() > cfg.corner_tol;
            let radius = spec.segments[i + 1].radius;
            kinds.push(match (corner, radius) {
                (false, _) => JoinKind::Smooth,
                (true, Some(r)) if !rotation[i] && !rotation[i + 1] => {
                    JoinKind::Rounded { angle, radius: r }
                }
                (true, _) => JoinKind::Stop { angle },
            });
        }
        // 3. Knot step targets: `cfg.knots` over the translation length, and
        // as many over the rotation angle when there are rotation segments.
        let total_p: f64 = (0..n).filter(|&i| !rotation[i]).map(|i| lengths[i]).sum();
        let total_r: f64 = (0..n).filter(|&i| rotation[i]).map(|i| lengths[i]).sum();
        let h_max = |i: usize| {
            let total = if rotation[i] { total_r } else { total_p };
            let k = (cfg.knots as f64 * lengths[i] / total).max(16.0);
            lengths[i] / k
        };
        let mut seg_knots = Vec::with_capacity(n);
        for i in 0..n {
            seg_knots.push(self.sample(
                &Geo::Segment(i),
                0.0,
                1.0,
                rotation[i],
                h_max(i),
                lengths[i],
                cfg,
            )?);
        }
        // 4. Blends: cut each side at arc distance ℓ from the corner; a cubic
        // Bézier with inner control points λ along the tangents stays in the
        // hull of its control points, all within ℓ + λ ≤ r of the corner.
        let mut cut_start = vec![0.0f64; n];
        let mut cut_end = vec![1.0f64; n];
        let mut blends: Vec<Option<Blend>> = vec![None; n];
        for i in 0..n.saturating_sub(1) {
            let JoinKind::Rounded { radius, .. } = kinds[i] else {
                continue;
            };
            let len_a = seg_knots[i].last().map_or(0.0, |k| k.1);
            let len_b = seg_knots[i + 1].last().map_or(0.0, |k| k.1);
            let ell = (radius * 0.66).min(0.45 * len_a).min(0.45 * len_b);
            let lam = ell * 0.5;
            let ua = u_at(&seg_knots[i], len_a - ell);
            let ub = u_at(&seg_knots[i + 1], ell);
            let (ga, gb) = (Geo::Segment(i), Geo::Segment(i + 1));
            let (pa, pb) = (self.geo_pos(&ga, ua)?, self.geo_pos(&gb, ub)?);
            let (da, db) = (self.derivs(&ga, ua)?, self.derivs(&gb, ub)?);
            let (ta, tb) = (da.p_u.normalize(), db.p_u.normalize());
            let (ra, rb) = (self.geo_rot(&ga, ua)?, self.geo_rot(&gb, ub)?);
            let h1 = (rb * ra.inverse()).scaled_axis();
            let speed0 = 3.0 * lam; // |B'(0)| = |B'(1)|
            let w1a = da.w_u / da.p_u.norm();
            let w1b = db.w_u / db.p_u.norm();
            let blend = Blend {
                ctrl: [pa, pa + ta * lam, pb - tb * lam, pb],
                rot_start: ra,
                h1,
                m0: w1a * speed0,
                m1: left_jacobian_inv(&h1) * (w1b * speed0),
                v_start: self.geo_v(&ga, ua)?,
                v_end: self.geo_v(&gb, ub)?,
                corner: self.geo_pos(&ga, 1.0)?,
                radius,
            };
            cut_end[i] = ua;
            cut_start[i + 1] = ub;
            blends[i] = Some(blend);
        }
        // 5. Pieces and knots in path order.
        let mut s0 = 0.0;
        for i in 0..n {
            let piece = self.pieces.len();
            self.pieces.push(Piece {
                geo: Geo::Segment(i),
                u0: cut_start[i],
                u1: cut_end[i],
                rotation: rotation[i],
                segment: self.segs[i].index,
                s0,
            });
            let ks = &seg_knots[i];
            let base = ks
                .iter()
                .find(|k| k.0 >= cut_start[i])
                .map_or(0.0, |_| s_at(ks, cut_start[i]));
            let mut list: Vec<(f64, f64)> = vec![(cut_start[i], 0.0)];
            list.extend(
                ks.iter()
                    .filter(|k| k.0 > cut_start[i] + 1e-12 && k.0 < cut_end[i] - 1e-12)
                    .map(|k| (k.0, k.1 - base)),
            );
            list.push((cut_end[i], s_at(ks, cut_end[i]) - base));
            let first = self.knots.len();
            for (u, ds) in &list {
                let k = self.knot(piece, *u, s0 + ds)?;
                self.knots.push(k);
            }
            if i > 0 && matches!(kinds[i - 1], JoinKind::Stop { .. }) {
                self.knots[first].stop = true;
            }
            s0 += list.last().map_or(0.0, |k| k.1);
            if i + 1 < n {
                let stop_here = matches!(kinds[i], JoinKind::Stop { .. });
                let corner = self.geo_pos(&Geo::Segment(i), 1.0)?;
                if let Some(b) = blends[i].take() {
                    let piece = self.pieces.len();
                    let geo = Geo::Blend(Box::new(b));
                    let approx = (0..=16)
                        .map(|k| self.geo_pos(&geo, k as f64 / 16.0))
                        .collect::<Result<Vec<_>, _>>()?
                        .windows(2)
                        .map(|w| (w[1] - w[0]).norm())
                        .sum::<f64>();
                    let h = (total_p / cfg.knots as f64).min(approx / 16.0);
                    let list = self.sample(&geo, 0.0, 1.0, false, h, approx, cfg)?;
                    self.pieces.push(Piece {
                        geo,
                        u0: 0.0,
                        u1: 1.0,
                        rotation: false,
                        segment: self.segs[i + 1].index,
                        s0,
                    });
                    for (u, ds) in &list {
                        let k = self.knot(piece, *u, s0 + ds)?;
                        self.knots.push(k);
                    }
                    let len = list.last().map_or(0.0, |k| k.1);
                    self.joins.push(Join {
                        after: self.segs[i].index,
                        kind: kinds[i].clone(),
                        s: s0 + 0.5 * len,
                        corner,
                    });
                    s0 += len;
                } else {
                    if stop_here {
                        if let Some(k) = self.knots.last_mut() {
                            k.stop = true;
                        }
                    }
                    self.joins.push(Join {
                        after: self.segs[i].index,
                        kind: kinds[i].clone(),
                        s: s0,
                        corner,
                    });
                }
            }
        }
        if let Some(k) = self.knots.first_mut() {
            k.stop = true;
        }
        if let Some(k) = self.knots.last_mut() {
            k.stop = true;
        }
        Ok(())
    }

    /// Total path coordinate.
    pub fn length(&self) -> f64 {
        self.knots.last().map_or(0.0, |k| k.s)
    }

    /// Index i of the knot interval [s_i, s_{i+1}] (of positive length)
    /// holding `s`.
    pub fn interval(&self, s: f64) -> usize {
        let n = self.knots.len();
        let i = self.knots.partition_point(|k| k.s <= s);
        let mut i = i.saturating_sub(1).min(n.saturating_sub(2));
        while i + 1 < n - 1 && self.knots[i + 1].s <= self.knots[i].s {
            i += 1;
        }
        i
    }

    /// (piece, u) at path coordinate `s`, by cubic Hermite interpolation of
    /// u(s) between the knots (du/ds = 1/s_u at each).
    pub fn locate(&self, s: f64) -> (usize, f64) {
        let i = self.interval(s);
        let (a, b) = (&self.knots[i], &self.knots[i + 1]);
        let ds = b.s - a.s;
        if b.piece != a.piece || ds <= 0.0 || a.s_u <= 0.0 || b.s_u <= 0.0 {
            let t = if ds > 0.0 {
                ((s - a.s) / ds).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let k = if t < 0.5 || b.piece != a.piece { a } else { b };
            return (
                k.piece,
                a.u + (b.u - a.u) * t * (a.piece == b.piece) as u8 as f64,
            );
        }
        let t = ((s - a.s) / ds).clamp(0.0, 1.0);
        let (t2, t3) = (t * t, t * t * t);
        let u = a.u * (2.0 * t3 - 3.0 * t2 + 1.0)
            + ds / a.s_u * (t3 - 2.0 * t2 + t)
            + b.u * (-2.0 * t3 + 3.0 * t2)
            + ds / b.s_u * (t3 - t2);
        (a.piece, u.clamp(a.u.min(b.u), a.u.max(b.u)))
    }

    /// The planned pose at (piece, u) in the specification's frame.
    pub fn pose(&self, piece: usize, u: f64) -> Result<Iso3, Diagnostic> {
        let g = &self.pieces[piece].geo;
        Ok(Iso3::from_parts(
            na::Translation3::from(self.geo_pos(g, u)?),
            self.geo_rot(g, u)?,
        ))
    }

    /// (p1, w1) at (piece, u): velocity per unit ṡ, world frame. A central
    /// difference with a step 10⁻¹ of the stencil’s: first derivatives only.
    pub fn rates(&self, piece: usize, u: f64) -> Result<(Vec3, Vec3), Diagnostic> {
        let pc = &self.pieces[piece];
        let g = &pc.geo;
        let h = self.stencil * 1e-1;
        let (lo, hi) = match g {
            Geo::Segment(_) => ((u - h).max(0.0), (u + h).min(1.0)),
            Geo::Blend(_) => (u - h, u + h),
        };
        let dh = hi - lo;
        let p_u = (self.geo_pos(g, hi)? - self.geo_pos(g, lo)?) / dh;
        let w_u = if self.geo_turns(g) {
            (self.geo_rot(g, hi)? * self.geo_rot(g, lo)?.inverse()).scaled_axis() / dh
        } else {
            Vec3::zeros()
        };
        let s_u = if pc.rotation { w_u.norm() } else { p_u.norm() };
        if s_u <= 0.0 {
            return Ok((Vec3::zeros(), Vec3::zeros()));
        }
        Ok((p_u / s_u, w_u / s_u))
    }

    /// Start and end poses.
    pub fn start_pose(&self) -> Result<Iso3, Diagnostic> {
        let k = &self.knots[0];
        self.pose(k.piece, k.u)
    }

    pub fn end_pose(&self) -> Result<Iso3, Diagnostic> {
        let k = &self.knots[self.knots.len() - 1];
        self.pose(k.piece, k.u)
    }

    /// The segment parameter c at (piece, u), for reports (a blend gives
    /// the start of the segment whose RAYON made it).
    pub fn param(&self, piece: usize, u: f64) -> f64 {
        let pc = &self.pieces[piece];
        match &pc.geo {
            Geo::Segment(i) => self.segs[*i].c(u),
            Geo::Blend(_) => self.segs[pc.segment - 1].from,
        }
    }

    /// Whether a piece is a corner blend.
    pub fn is_blend(&self, piece: usize) -> bool {
        matches!(self.pieces[piece].geo, Geo::Blend(_))
    }
}

/// u at local arc length `s` from a knot list, linear between knots.
fn u_at(ks: &[(f64, f64)], s: f64) -> f64 {
    if ks.len() < 2 {
        return ks.first().map_or(0.0, |k| k.0);
    }
    let i = ks.partition_point(|k| k.1 <= s).clamp(1, ks.len() - 1);
    let (a, b) = (ks[i - 1], ks[i]);
    if b.1 <= a.1 {
        return a.0;
    }
    a.0 + (b.0 - a.0) * ((s - a.1) / (b.1 - a.1)).clamp(0.0, 1.0)
}

/// Local arc length at u from a knot list, linear between knots.
fn s_at(ks: &[(f64, f64)], u: f64) -> f64 {
    if ks.len() < 2 {
        return ks.first().map_or(0.0, |k| k.1);
    }
    let i = ks.partition_point(|k| k.0 <= u).clamp(1, ks.len() - 1);
    let (a, b) = (ks[i - 1], ks[i]);
    if b.0 <= a.0 {
        return a.1;
    }
    a.1 + (b.1 - a.1) * ((u - a.0) / (b.0 - a.0)).clamp(0.0, 1.0)
}
