//! DEPLACER in all its forms and the tool statements (lm.md §8).

use super::Parser;
use crate::syntax::ast::*;
use crate::syntax::keywords::{word, Role};
use crate::syntax::token::{Kw, Sym, TokenKind};

impl Parser<'_> {
    fn eat_dest_word(&mut self) -> bool {
        self.eat_word(word::A, Role::A).is_some() || self.eat_kw(Kw::To, Role::A).is_some()
    }

    fn eat_rel_word(&mut self) -> bool {
        self.eat_word(word::DE, Role::DeBy).is_some()
            || self.eat_word(word::BY, Role::DeBy).is_some()
    }

    fn eat_immediate(&mut self) -> bool {
        self.eat_kw(Kw::Immediat, Role::Immediat).is_some()
    }

    /// `[DU] ROBOT [n]`, n an integer literal or a parenthesised expression.
    pub(crate) fn robot_ref(&mut self) -> Option<RobotRef> {
        let start = self.peek().span;
        let has_du = self.at_word(word::DU) && self.nth_is_word(1, word::ROBOT);
        if !(has_du || self.at_word(word::ROBOT)) {
            return None;
        }
        if has_du {
            self.eat_word(word::DU, Role::Du);
        }
        self.eat_word(word::ROBOT, Role::Robot);
        let number = self.small_operand();
        Some(RobotRef {
            number,
            span: start.to(self.prev_span()),
        })
    }

    /// An integer literal or a parenthesised expression (robot and tool
    /// numbers, which stand before other words).
    fn small_operand(&mut self) -> Option<Expr> {
        let t = self.peek();
        match t.kind {
            TokenKind::Int => {
                self.bump();
                let v = t.text.parse::<i64>().unwrap_or(i64::MAX);
                Some(self.mk_expr(ExprKind::Int(v), t.span))
            }
            TokenKind::Sym(Sym::LParen) => {
                self.bump();
                let mut e = self.expr();
                self.expect_sym(Sym::RParen);
                e.span = t.span.to(self.prev_span());
                Some(e)
            }
            _ => None,
        }
    }

    /// `[EN] LIBRE | [EN] CARTESIEN | EN EVITANT [AVEC MARGE = e]`.
    fn move_mode(&mut self) -> Option<ModeSpec> {
        let start_tok = self.pos;
        let start = self.peek().span;
        let has_en = self.at_word(word::EN);
        let off = usize::from(has_en);
        let next_is = |p: &Self, w: &[&str]| p.nth_is_word(off, w);
        let (mode, role) = if next_is(self, word::LIBRE) {
            (MoveMode::Libre, Role::EnLibre)
        } else if next_is(self, word::CARTESIEN) {
            (MoveMode::Cartesien, Role::EnCartesien)
        } else if (has_en && next_is(self, word::EVITANT))
            || (!has_en && self.at_word(word::AVOIDING))
        {
            (MoveMode::Evitant { margin: None }, Role::EnEvitant)
        } else {
            if has_en {
                self.bump();
                self.error_expected("`LIBRE`, `CARTESIEN` or `EVITANT` after `EN`");
                return Some(ModeSpec {
                    mode: MoveMode::Libre,
                    span: start,
                });
            }
            return None;
        };
        self.bump();
        if has_en {
            self.bump();
        }
        self.role_from(start_tok, role);
        let mut mode = mode;
        if let MoveMode::Evitant { margin } = &mut mode {
            if self.at_word(word::AVEC) && self.nth_is_word(1, word::MARGE) {
                let p = self.pos;
                self.bump();
                self.bump();
                self.role_from(p, Role::AvecMarge);
                self.expect_sym(Sym::Eq);
                *margin = Some(self.expr());
            }
        }
        Some(ModeSpec {
            mode,
            span: start.to(self.prev_span()),
        })
    }

    /// `AVEC VITESSE = e` and friends, JUSQUA, SANS ATTENTE, QUAND.
    /// `via_only` restricts to the options of a via point.
    fn move_opts(&mut self, via_only: bool) -> Vec<MoveOpt> {
        let mut opts = Vec::new();
        loop {
            let start = self.peek().span;
            let p = self.pos;
            let kind = if self.at_word(word::AVEC) {
                let which = if self.nth_is_word(1, word::VITESSE) {
                    Some(Role::AvecVitesse)
                } else if self.nth_is_word(1, word::DUREE) {
                    Some(Role::AvecDuree)
                } else if !via_only && self.nth_is_word(1, word::FREQUENCE) {
                    Some(Role::AvecFrequence)
                } else {
                    None
                };
                let Some(role) = which else {
                    if via_only {
                        return opts;
                    }
                    self.bump();
                    self.error_expected("`VITESSE`, `DUREE` or `FREQUENCE` after `AVEC`");
                    return opts;
                };
                self.bump();
                self.bump();
                self.role_from(p, role);
                self.expect_sym(Sym::Eq);
                let e = self.expr();
                match role {
                    Role::AvecVitesse => MoveOptKind::Speed(e),
                    Role::AvecDuree => MoveOptKind::Duration(e),
                    _ => MoveOptKind::Frequency(e),
                }
            } else if via_only {
                return opts;
            } else if self.eat_kw(Kw::Jusqua, Role::JusquaStop).is_some() {
                MoveOptKind::Until(self.expr())
            } else if self.at_kw(Kw::Sans) {
                self.bump();
                if self.at_word(word::ATTENTE) {
                    self.bump();
                } else {
                    self.error_expected("`ATTENTE` after `SANS`");
                }
                self.role_from(p, Role::SansAttente);
                MoveOptKind::NoWait
            } else if self.eat_kw(Kw::Nowait, Role::SansAttente).is_some() {
                MoveOptKind::NoWait
            } else if self.eat_kw(Kw::Quand, Role::Quand).is_some() {
                let cond = self.expr();
                self.expect_sym(Sym::FatArrow);
                let s = self.peek().span;
                let inner = self.stmt_body();
                let body = Stmt {
                    label: None,
                    kind: inner.kind,
                    span: s.to(self.prev_span()),
                };
                MoveOptKind::When {
                    cond,
                    body: Box::new(body),
                }
            } else {
                return opts;
            };
            opts.push(MoveOpt {
                kind,
                span: start.to(self.prev_span()),
            });
        }
    }

    pub(crate) fn move_stmt(&mut self) -> StmtKind {
        let start = self.peek().span;
        self.eat_kw(Kw::Deplacer, Role::Deplacer);
        let immediate = self.eat_immediate();
        // `AXE j …` is a joint motion unless AXE is followed by a path word
        // (then it is a frame that happens to be called AXE).
        let path_word_follows = |p: &Self| {
            p.nth_is_word(1, word::A)
                || p.nth(1).is_kw(Kw::To)
                || p.nth_is_word(1, word::DE)
                || p.nth_is_word(1, word::BY)
                || p.nth_is_word(1, word::VIA)
                || p.nth_is_word(1, word::SUIVANT)
        };
        if self.at_word(word::AXE) && !path_word_follows(self) {
            let mut goals = Vec::new();
            loop {
                let gs = self.peek().span;
                self.eat_word(word::AXE, Role::Axe);
                let joint = self.expr();
                let relative = if self.eat_dest_word() {
                    false
                } else if self.eat_rel_word() {
                    true
                } else {
                    self.error_expected("`A` or `DE` after the joint number");
                    return StmtKind::Error;
                };
                let value = self.expr();
                goals.push(AxisGoal {
                    joint,
                    relative,
                    value,
                    span: gs.to(self.prev_span()),
                });
                if self.at_sym(Sym::Comma) && self.nth_is_word(1, word::AXE) {
                    self.bump();
                    continue;
                }
                break;
            }
            let robot = self.robot_ref();
            let opts = self.move_opts(false);
            return StmtKind::Move(Box::new(Move {
                immediate,
                target: MoveTarget::Axes { goals, robot },
                path: MovePath::Axes,
                opts,
                span: start.to(self.prev_span()),
            }));
        }
        let frame = self.designator("the frame to move");
        if matches!(frame.kind, ExprKind::Error) {
            return StmtKind::Error;
        }
        let path = self.move_path();
        if matches!(path, MovePath::Error) {
            return StmtKind::Error;
        }
        let opts = self.move_opts(false);
        StmtKind::Move(Box::new(Move {
            immediate,
            target: MoveTarget::Frame(frame),
            path,
            opts,
            span: start.to(self.prev_span()),
        }))
    }

    fn move_path(&mut self) -> MovePath {
        if self.at_achieve_path() {
            return self.achieve_path();
        }
        if self.eat_dest_word() {
            let goal = self.expr();
            let mode = self.move_mode();
            return MovePath::To { goal, mode };
        }
        if self.eat_rel_word() {
            let delta = self.expr();
            let mode = self.move_mode();
            return MovePath::By { delta, mode };
        }
        if self.eat_word(word::VIA, Role::Via).is_some() {
            let mut points = Vec::new();
            loop {
                let point = self.expr();
                let mode = self.move_mode();
                let opts = self.move_opts(true);
                points.push(ViaPoint { point, mode, opts });
                if self.eat_sym(Sym::Comma) {
                    continue;
                }
                break;
            }
            if !self.eat_dest_word() {
                self.error_expected("`,` and another via point, or `A` and the destination");
                return MovePath::Error;
            }
            let goal = self.expr();
            let mode = self.move_mode();
            return MovePath::Via { points, goal, mode };
        }
        if self.eat_word(word::SUIVANT, Role::Suivant).is_some() {
            let circle = self.at_word(word::CERCLE)
                && (self.nth_is_word(1, word::TANGENT)
                    || self.nth(1).is_sym(Sym::LParen)
                    || self.nth_is_word(1, word::PAR)
                    || self.nth_is_word(1, word::THROUGH));
            if circle {
                self.eat_word(word::CERCLE, Role::Cercle);
                let tangent = self.eat_word(word::TANGENT, Role::Tangent).is_some();
                let arc = if self.eat_sym(Sym::LParen) {
                    let e = self.expr();
                    self.expect_sym(Sym::RParen);
                    Some(e)
                } else {
                    None
                };
                if self.eat_word(word::PAR, Role::ParCercle).is_none()
                    && self.eat_word(word::THROUGH, Role::ParCercle).is_none()
                {
                    self.error_expected("`PAR [p1, p2]`");
                    return MovePath::Error;
                }
                if !self.expect_sym(Sym::LBracket) {
                    return MovePath::Error;
                }
                let p1 = self.expr();
                self.expect_sym(Sym::Comma);
                let p2 = self.expr();
                self.expect_sym(Sym::RBracket);
                return MovePath::Circle {
                    tangent,
                    arc,
                    p1,
                    p2,
                };
            }
            let t = self.peek();
            return match t.kind {
                TokenKind::Str => {
                    self.bump();
                    MovePath::Table(TableSource::Path(t.text.clone(), t.span))
                }
                TokenKind::Ident => {
                    self.bump();
                    MovePath::Table(TableSource::File(Name {
                        text: t.text.clone(),
                        span: t.span,
                    }))
                }
                _ => {
                    self.error_expected("`CERCLE`, a file or a table's path after `SUIVANT`");
                    MovePath::Error
                }
            };
        }
        self.error_expected("`A`, `DE`, `VIA` or `SUIVANT`");
        MovePath::Error
    }

    pub(crate) fn tool_stmt(&mut self, kw: Kw) -> StmtKind {
        match kw {
            Kw::Fixer => {
                self.eat_kw(Kw::Fixer, Role::Fixer);
                let immediate = self.eat_immediate();
                if self.eat_word(word::VITESSE, Role::Vitesse).is_none() {
                    self.error_expected("`VITESSE`");
                    return StmtKind::Error;
                }
                let robot = self.robot_ref();
                if !self.eat_dest_word() {
                    self.error_expected("`A` and the speed coefficient");
                    return StmtKind::Error;
                }
                let value = self.expr();
                StmtKind::SetSpeed {
                    immediate,
                    robot: robot.map(Box::new),
                    value: Box::new(value),
                }
            }
            Kw::Ouvrir | Kw::Fermer | Kw::Ecarter => {
                let role = match kw {
                    Kw::Ouvrir => Role::Ouvrir,
                    Kw::Fermer => Role::Fermer,
                    _ => Role::Ecarter,
                };
                self.eat_kw(kw, role);
                let immediate = self.eat_immediate();
                if self.eat_word(word::PINCE, Role::Pince).is_none() {
                    self.error_expected("`PINCE`");
                    return StmtKind::Error;
                }
                let robot = self.robot_ref();
                let action = match kw {
                    Kw::Ouvrir => GripperAction::Open,
                    Kw::Fermer => GripperAction::Close,
                    _ => {
                        let relative = if self.eat_dest_word() {
                            false
                        } else if self.eat_rel_word() {
                            true
                        } else {
                            self.error_expected("`A` or `DE` and the opening");
                            return StmtKind::Error;
                        };
                        GripperAction::Spread {
                            relative,
                            value: Box::new(self.expr()),
                        }
                    }
                };
                let opts = self.move_opts(false);
                StmtKind::Gripper {
                    immediate,
                    action,
                    robot: robot.map(Box::new),
                    opts,
                }
            }
            Kw::Actionner => {
                self.eat_kw(Kw::Actionner, Role::Actionner);
                let immediate = self.eat_immediate();
                if self.eat_word(word::OUTIL, Role::Outil).is_none() {
                    self.error_expected("`OUTIL`");
                    return StmtKind::Error;
                }
                let tool = self.small_operand();
                let robot = self.robot_ref();
                let mut params = Vec::new();
                if self.at_word(word::AVEC) && self.nth(1).is_sym(Sym::LBracket) {
                    self.eat_word(word::AVEC, Role::Avec);
                    self.bump();
                    loop {
                        params.push(self.expr());
                        if !self.eat_sym(Sym::Comma) {
                            break;
                        }
                    }
                    self.expect_sym(Sym::RBracket);
                }
                let opts = self.move_opts(false);
                StmtKind::Actuate {
                    immediate,
                    tool,
                    robot: robot.map(Box::new),
                    params,
                    opts,
                }
            }
            _ => {
                self.eat_kw(Kw::Arreter, Role::Arreter);
                if self.eat_word(word::ROBOT, Role::Robot).is_some() {
                    StmtKind::StopRobot(self.small_operand())
                } else if self.eat_word(word::OUTIL, Role::Outil).is_some() {
                    let tool = self.small_operand();
                    let robot = self.robot_ref();
                    StmtKind::StopTool {
                        tool,
                        robot: robot.map(Box::new),
                    }
                } else {
                    self.error_expected("`ROBOT` or `OUTIL`");
                    StmtKind::Error
                }
            }
        }
    }
}
