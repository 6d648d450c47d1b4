//! LM-GEO constructs (lm-geo.md): OBJET, SITUATION, ASSEMBLAGE among the
//! declarations, `REALISER s` and `DEPLACER x POUR REALISER s` among the
//! statements. They are parsed in every file — none can be mistaken for
//! plain LM — and the checker of plain LM refuses them with a pointer to
//! `lmgeo`, which rewrites them.

use super::Parser;
use crate::syntax::ast::*;
use crate::syntax::keywords::{word, Role};
use crate::syntax::token::{Kw, Sym, TokenKind};

impl Parser<'_> {
    /// An LM-GEO declaration starts here: its word, then a name.
    pub(crate) fn at_geo_decl(&self) -> bool {
        (self.at_word(word::OBJET)
            || self.at_word(word::SITUATION)
            || self.at_word(word::ASSEMBLAGE))
            && self.nth(1).kind == TokenKind::Ident
    }

    pub(crate) fn geo_decl(&mut self) -> GeoDecl {
        let start = self.peek().span;
        if self.eat_word(word::OBJET, Role::Objet).is_some() {
            let name = self.expect_name("the object's name");
            let mut linked = None;
            let mut cell = None;
            if self.at_word(word::LIE)
                && (self.nth_is_word(1, word::A) || self.nth(1).is_kw(Kw::To))
            {
                let p = self.pos;
                self.bump();
                self.bump();
                self.role_from(p, Role::LieA);
                let robot = self.robot_ref().unwrap_or_else(|| {
                    self.error_expected("`ROBOT`");
                    RobotRef {
                        number: None,
                        span: self.peek().span,
                    }
                });
                let by = if self.eat_word(word::PAR, Role::ParLier).is_some()
                    || self.eat_word(word::BY, Role::ParLier).is_some()
                {
                    Some(self.expr())
                } else {
                    None
                };
                linked = Some(ObjectLink { robot, by });
            }
            if self.eat_word(word::CELLULE, Role::Cellule).is_some() {
                let t = self.peek();
                if t.kind == TokenKind::Str {
                    self.bump();
                    cell = Some((t.text.clone(), t.span));
                } else {
                    self.error_expected("the cell object's name as a string");
                }
            }
            if !self.expect_sym(Sym::Semi) {
                self.recover_to_semi();
            }
            return GeoDecl::Object {
                name,
                linked,
                cell,
                span: start.to(self.prev_span()),
            };
        }
        if self.eat_word(word::ASSEMBLAGE, Role::Assemblage).is_some() {
            let name = self.expect_name("the assembly's name");
            self.expect_sym(Sym::Eq);
            let mut parts = vec![self.expect_name("an object")];
            while self.eat_sym(Sym::Plus) {
                parts.push(self.expect_name("an object"));
            }
            if self.eat_word(word::SELON, Role::Selon).is_none() {
                self.error_expected("`SELON` and the situation that joins the parts");
            }
            let using = self.expect_name("a situation");
            if !self.expect_sym(Sym::Semi) {
                self.recover_to_semi();
            }
            return GeoDecl::Assembly {
                name,
                parts,
                using,
                span: start.to(self.prev_span()),
            };
        }
        let opener = self.peek();
        self.eat_word(word::SITUATION, Role::Situation);
        let name = self.expect_name("the situation's name");
        if !self.expect_sym(Sym::Semi) {
            self.recover_to_semi();
        }
        let mut relations = Vec::new();
        loop {
            while self.eat_sym(Sym::Semi) {}
            if self.at_word(word::FINSITUATION) || self.at_eof() || self.at_recovery() {
                break;
            }
            let before = self.pos;
            if let Some(r) = self.relation() {
                relations.push(r);
            } else {
                self.recover_in_situation();
            }
            if self.pos == before {
                self.bump();
            }
        }
        if self
            .eat_word(word::FINSITUATION, Role::Finsituation)
            .is_some()
        {
            if !self.expect_sym(Sym::Semi) {
                self.recover_to_semi();
            }
        } else {
            let t = self.peek();
            let d = crate::diagnostic::Diagnostic::error(
                t.span,
                format!(
                    "expected `FINSITUATION` to close `SITUATION`, found {}",
                    super::describe(t)
                ),
            )
            .with_label(opener.span, "this `SITUATION` is not closed");
            self.push_diag(d);
        }
        GeoDecl::Situation {
            name,
            relations,
            span: start.to(self.prev_span()),
        }
    }

    /// Skip a broken relation, but never past the FINSITUATION.
    fn recover_in_situation(&mut self) {
        while !(self.at_word(word::FINSITUATION) || self.at_recovery()) {
            if self.eat_sym(Sym::Semi) {
                return;
            }
            self.bump();
        }
    }

    /// `entity DE object {DE object}`.
    fn entity_ref(&mut self) -> EntityRef {
        let start = self.peek().span;
        let mut path = vec![self.expect_name("an entity (a plane, line or point of a model)")];
        if self.eat_word(word::OF, Role::DeOf).is_none() {
            self.error_expected("`DE` and the object the entity belongs to");
            return EntityRef { path, span: start };
        }
        path.push(self.expect_name("an object"));
        while self.at_word(word::OF) && self.nth(1).kind == TokenKind::Ident {
            self.eat_word(word::OF, Role::DeOf);
            path.push(self.expect_name("an object"));
        }
        EntityRef {
            path,
            span: start.to(self.prev_span()),
        }
    }

    fn relation(&mut self) -> Option<Relation> {
        let start = self.peek().span;
        let placed = self.entity_ref();
        let (kind, role) = if self.at_word(word::CONTRE) {
            (RelationKind::Contre, Role::EstContre)
        } else if self.at_word(word::PARALLELE) {
            (RelationKind::ParalleleA, Role::EstParalleleA)
        } else if self.at_word(word::ALIGNE) {
            (RelationKind::AligneAvec, Role::EstAligneAvec)
        } else if self.at_word(word::SUR_POINT) {
            (RelationKind::Sur, Role::EstSur)
        } else {
            self.error_expected(
                "a relation (EST-CONTRE, EST-PARALLELE-A, EST-ALIGNE-AVEC, EST-SUR)",
            );
            return None;
        };
        let p = self.pos;
        self.bump();
        self.role_from(p, role);
        let distance = if self.at_sym(Sym::LParen) {
            self.bump();
            let e = self.expr();
            self.expect_sym(Sym::RParen);
            Some(e)
        } else {
            None
        };
        let reference = self.entity_ref();
        if !self.expect_sym(Sym::Semi) {
            self.recover_in_situation();
        }
        Some(Relation {
            placed,
            kind,
            distance,
            reference,
            span: start.to(self.prev_span()),
        })
    }

    /// `REALISER s` as a statement: the word, then a name (a plain LM call
    /// would need parentheses).
    pub(crate) fn at_achieve_stmt(&self) -> bool {
        self.at_word(word::REALISER) && self.nth(1).kind == TokenKind::Ident
    }

    pub(crate) fn achieve_stmt(&mut self) -> StmtKind {
        self.eat_word(word::REALISER, Role::Realiser);
        StmtKind::Achieve(self.expect_name("a situation"))
    }

    /// `POUR REALISER s` / `TO ACHIEVE s` after the moved frame.
    pub(crate) fn at_achieve_path(&self) -> bool {
        (self.at_kw(Kw::Pour) || self.at_kw(Kw::To)) && self.nth_is_word(1, word::REALISER)
    }

    pub(crate) fn achieve_path(&mut self) -> MovePath {
        let p = self.pos;
        self.bump();
        self.bump();
        self.role_from(p, Role::PourRealiser);
        MovePath::Achieve(self.expect_name("a situation"))
    }
}
