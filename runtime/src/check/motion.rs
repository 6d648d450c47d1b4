//! Physical statements (lm.md §6): robots, motion options, modes and
//! the frames a motion reads.

use super::{const_int, const_real, Builtin, Checker, ExprInfo, Resolution, Type};
use crate::syntax::ast::*;

impl Checker<'_> {
    pub(super) fn robot(&mut self, r: Option<&RobotRef>) {
        if let Some(RobotRef {
            number: Some(n), ..
        }) = r
        {
            self.want(n, &Type::Entier, "the robot number");
            if let Some(k) = const_int(n) {
                if k < 1 {
                    self.error(n.span, format!("robots are numbered from 1, found {k}"));
                }
            }
        }
    }

    pub(super) fn opts(&mut self, opts: &[MoveOpt]) {
        for o in opts {
            match &o.kind {
                MoveOptKind::Speed(e) => {
                    self.want_num(e, "the speed coefficient");
                    if let Some(v) = const_real(e) {
                        if !(v > 0.0 && v <= 1.0) {
                            self.error(
                                e.span,
                                format!("the speed coefficient must be in (0, 1], found {v}"),
                            );
                        }
                    }
                }
                MoveOptKind::Duration(e) => self.want_num(e, "the duration"),
                MoveOptKind::Frequency(e) => self.want_num(e, "the frequency"),
                MoveOptKind::Until(c) => self.cond(c, "the stop condition of JUSQUA"),
                MoveOptKind::NoWait => {}
                MoveOptKind::When { cond, body } => {
                    self.cond(cond, "the condition of QUAND");
                    self.when_body(o.span, body);
                }
            }
        }
    }

    pub(super) fn mode(&mut self, m: &Option<ModeSpec>) {
        if let Some(ModeSpec {
            mode: MoveMode::Evitant { margin: Some(e) },
            ..
        }) = m
        {
            self.want_num(e, "the margin");
        }
    }

    pub(super) fn motion(&mut self, m: &Move) {
        match &m.target {
            MoveTarget::Frame(f) => {
                let t = self.expr(f);
                if !matches!(t, Type::Repere | Type::Error) {
                    self.error(
                        f.span,
                        format!("DEPLACER moves a frame (REPERE), found {t}"),
                    );
                } else if let Some(ExprInfo {
                    res: Some(Resolution::Builtin(Builtin::Station)),
                    ..
                }) = self.out.expr(f)
                {
                    self.error(
                        f.span,
                        "STATION is the fixed reference frame: it cannot be moved",
                    );
                }
            }
            MoveTarget::Axes { goals, robot } => {
                for g in goals {
                    self.want(&g.joint, &Type::Entier, "the joint number");
                    if let Some(k) = const_int(&g.joint) {
                        if k < 1 {
                            self.error(
                                g.joint.span,
                                format!("joints are numbered from 1, found {k}"),
                            );
                        }
                    }
                    self.want_num(&g.value, "the joint value");
                }
                self.robot(robot.as_ref());
            }
        }
        match &m.path {
            MovePath::To { goal, mode } => {
                self.want(goal, &Type::Trsf, "the destination");
                self.mode(mode);
            }
            MovePath::By { delta, mode } => {
                self.want(delta, &Type::Trsf, "the relative displacement");
                self.mode(mode);
            }
            MovePath::Via { points, goal, mode } => {
                for p in points {
                    self.want(&p.point, &Type::Trsf, "a via point");
                    self.mode(&p.mode);
                    self.opts(&p.opts);
                }
                self.want(goal, &Type::Trsf, "the destination");
                self.mode(mode);
            }
            MovePath::Circle { arc, p1, p2, .. } => {
                if let Some(a) = arc {
                    self.want_num(a, "the arc angle");
                }
                self.want(p1, &Type::Trsf, "the first point of the circle");
                self.want(p2, &Type::Trsf, "the second point of the circle");
            }
            MovePath::Achieve(_) => self.geo_refused(m.span),
            MovePath::Table(TableSource::File(f)) => self.file_name(f),
            MovePath::Table(TableSource::Path(..)) | MovePath::Axes | MovePath::Error => {}
        }
        self.opts(&m.opts);
    }

    /// The frame moved by LIER: a REPERE variable (not a state frame).
    pub(super) fn frame_var(&mut self, e: &Expr, what: &str) {
        let t = self.expr(e);
        if !matches!(t, Type::Repere | Type::Error) {
            self.error(e.span, format!("{what} links a frame (REPERE), found {t}"));
        }
    }
}
