//! Files, units, declarations, parameter lists and types.

use super::{Parser, DECL_START, UNIT_START};
use crate::syntax::ast::*;
use crate::syntax::keywords::{word, Role};
use crate::syntax::lexer::kw_has_distinct_english;
use crate::syntax::token::{Kw, Lang, Sym, TokenKind};

impl Parser<'_> {
    pub(crate) fn file(&mut self) -> File {
        let mut items = Vec::new();
        loop {
            while self.eat_sym(Sym::Semi) {}
            if self.at_eof() {
                break;
            }
            if self.at_any_kw(UNIT_START) {
                items.push(Item::Unit(self.unit()));
            } else {
                items.push(Item::Fragment(self.fragment()));
            }
        }
        File {
            items,
            expr_count: self.next_expr,
        }
    }

    /// Declarations and statements outside any unit.
    fn fragment(&mut self) -> Fragment {
        let start = self.peek().span;
        let decls = self.decl_items(false);
        let mut body = Vec::new();
        loop {
            body.extend(self.stmts());
            if self.at_eof() || self.at_any_kw(UNIT_START) {
                break;
            }
            // A stray closer at top level: report and skip it, to progress.
            let t = self.bump();
            self.error(
                t.span,
                format!("unexpected `{}`: nothing here to close", t.text),
            );
        }
        Fragment {
            decls,
            body,
            span: start.to(self.prev_span()),
        }
    }

    fn unit(&mut self) -> Unit {
        let opener = self.peek();
        let start = self.pos;
        let kind = match opener.kind {
            TokenKind::Kw(Kw::Programme) => UnitKind::Programme,
            TokenKind::Kw(Kw::Fonction) => UnitKind::Fonction,
            _ => UnitKind::Procedure,
        };
        self.bump();
        self.role_from(
            start,
            match kind {
                UnitKind::Programme => Role::Programme,
                UnitKind::Procedure => Role::Procedure,
                UnitKind::Fonction => Role::Fonction,
            },
        );
        let name = self.expect_name("the unit's name");
        let params = if kind != UnitKind::Programme && self.at_sym(Sym::LParen) {
            self.params()
        } else {
            Vec::new()
        };
        let result = if kind == UnitKind::Fonction {
            if self.expect_sym(Sym::Colon) {
                Some(self.type_spec(false))
            } else {
                None
            }
        } else {
            None
        };
        if !self.expect_sym(Sym::Semi) {
            self.recover_to_semi();
        }
        let decls = self.decl_items(true);
        let mut body = Vec::new();
        let debut = self.peek();
        let end;
        if self.eat_kw(Kw::Debut, Role::Debut).is_some() {
            body = self.stmts();
            end = self.peek().span;
            if self.expect_closer(Kw::Fin, Role::Fin, debut) {
                self.expect_sym(Sym::Semi);
            } else {
                self.eat_sym(Sym::Semi);
            }
        } else {
            self.error_expected("`DEBUT`");
            end = self.peek().span;
        }
        let lang = self.unit_lang(start);
        Unit {
            kind,
            name,
            params,
            result,
            decls,
            body,
            lang,
            span: self.tokens[start].span.to(self.prev_span()),
            end,
        }
    }

    /// A unit's table is that of its first keyword spelled differently in
    /// the two tables (`PROCEDURE` is both).
    fn unit_lang(&self, start: usize) -> Lang {
        self.tokens[start..self.pos]
            .iter()
            .find_map(|t| match t.kind {
                TokenKind::Kw(k) if kw_has_distinct_english(k) => Some(t.lang()),
                _ => None,
            })
            .unwrap_or(Lang::Fr)
    }

    /// The declarations before `DEBUT` (or before a fragment's statements).
    /// Nested units are allowed in a unit (`in_unit`) and at fragment level.
    pub(crate) fn decl_items(&mut self, in_unit: bool) -> Vec<DeclItem> {
        let mut items = Vec::new();
        loop {
            while self.eat_sym(Sym::Semi) {}
            if self.at_any_kw(DECL_START) {
                items.push(self.decl_item());
            } else if self.at_geo_decl() {
                items.push(DeclItem::Geo(self.geo_decl()));
            } else if in_unit && self.at_any_kw(UNIT_START) && !self.at_kw(Kw::Programme) {
                if !self.enter() {
                    return items;
                }
                items.push(DeclItem::Unit(self.unit()));
                self.leave();
            } else {
                return items;
            }
        }
    }

    fn decl_item(&mut self) -> DeclItem {
        let start = self.peek().span;
        if self.eat_kw(Kw::Inclure, Role::Inclure).is_some() {
            let t = self.peek();
            let path = if t.kind == TokenKind::Str {
                self.bump();
                t.text.clone()
            } else {
                self.error_expected("the included file's name as a string");
                String::new()
            };
            if !self.expect_sym(Sym::Semi) {
                self.recover_to_semi();
            }
            return DeclItem::Include(Include {
                path,
                span: start.to(self.prev_span()),
                items: Vec::new(),
            });
        }
        if self.eat_kw(Kw::Ext, Role::Ext).is_some() {
            return DeclItem::Decl(self.ext_decl(start));
        }
        if self.at_kw(Kw::Fichier) {
            return DeclItem::Decl(self.file_decl(start));
        }
        let ty = self.type_spec(true);
        let names = self.name_list("a variable name");
        if !self.expect_sym(Sym::Semi) {
            self.recover_to_semi();
        }
        DeclItem::Decl(Decl::Var {
            ty,
            names,
            span: start.to(self.prev_span()),
        })
    }

    fn name_list(&mut self, what: &str) -> Vec<Name> {
        let mut names = vec![self.expect_name(what)];
        while self.eat_sym(Sym::Comma) {
            names.push(self.expect_name(what));
        }
        names
    }

    fn file_decl(&mut self, start: crate::diagnostic::Span) -> Decl {
        self.eat_kw(Kw::Fichier, Role::Fichier);
        let dir = if self.eat_word(word::ENTREE, Role::Entree).is_some() {
            Some(FileDir::Entree)
        } else if self.eat_word(word::SORTIE, Role::Sortie).is_some() {
            Some(FileDir::Sortie)
        } else {
            None
        };
        let mut entries = Vec::new();
        loop {
            let name = self.expect_name("a file name");
            let path = if self.eat_sym(Sym::Eq) {
                let t = self.peek();
                if t.kind == TokenKind::Str {
                    self.bump();
                    Some((t.text.clone(), t.span))
                } else {
                    self.error_expected("the file's path as a string");
                    None
                }
            } else {
                None
            };
            entries.push(FileEntry { name, path });
            if !self.eat_sym(Sym::Comma) {
                break;
            }
        }
        if !self.expect_sym(Sym::Semi) {
            self.recover_to_semi();
        }
        Decl::File {
            dir,
            entries,
            span: start.to(self.prev_span()),
        }
    }

    fn ext_decl(&mut self, start: crate::diagnostic::Span) -> Decl {
        let kind = if self.eat_kw(Kw::Procedure, Role::Procedure).is_some() {
            Some(UnitKind::Procedure)
        } else if self.eat_kw(Kw::Fonction, Role::Fonction).is_some() {
            Some(UnitKind::Fonction)
        } else {
            None
        };
        let Some(kind) = kind else {
            let ty = self.type_spec(true);
            let names = self.name_list("a global's name");
            if !self.expect_sym(Sym::Semi) {
                self.recover_to_semi();
            }
            return Decl::ExtVar {
                ty,
                names,
                span: start.to(self.prev_span()),
            };
        };
        let name = self.expect_name("the external unit's name");
        let mut params = Vec::new();
        if self.eat_sym(Sym::LParen) {
            if !self.at_sym(Sym::RParen) {
                loop {
                    let mode = self.param_mode().unwrap_or_default();
                    let ty = self.type_spec(false);
                    params.push(ParamType { mode, ty });
                    if !(self.eat_sym(Sym::Semi) || self.eat_sym(Sym::Comma)) {
                        break;
                    }
                }
            }
            self.expect_sym(Sym::RParen);
        }
        let result = if kind == UnitKind::Fonction && self.expect_sym(Sym::Colon) {
            Some(self.type_spec(false))
        } else {
            None
        };
        if !self.expect_sym(Sym::Semi) {
            self.recover_to_semi();
        }
        Decl::ExtUnit {
            kind,
            name,
            params,
            result,
            span: start.to(self.prev_span()),
        }
    }

    fn param_mode(&mut self) -> Option<ParamMode> {
        if self.eat_kw(Kw::Val, Role::Val).is_some() {
            Some(ParamMode::Val)
        } else if self.eat_kw(Kw::Adr, Role::Adr).is_some() {
            Some(ParamMode::Adr)
        } else if self.eat_kw(Kw::Etat, Role::Etat).is_some() {
            Some(ParamMode::Etat)
        } else {
            None
        }
    }

    fn at_param_start(&self) -> bool {
        self.at_any_kw(&[Kw::Val, Kw::Adr, Kw::Etat, Kw::Tableau]) || self.at_base_type()
    }

    fn at_base_type(&self) -> bool {
        self.at_any_kw(&[
            Kw::Entier,
            Kw::Reel,
            Kw::Booleen,
            Kw::Vecteur,
            Kw::Trsf,
            Kw::Transformation,
            Kw::Repere,
            Kw::Fichier,
        ])
    }

    /// `( param {(, | ;) param} )`, where `REEL X, Y` is two parameters.
    fn params(&mut self) -> Vec<Param> {
        self.bump(); // (
        let mut params = Vec::new();
        if self.eat_sym(Sym::RParen) {
            return params;
        }
        loop {
            let mode = self.param_mode();
            let ty = self.type_spec(false);
            loop {
                let name = self.expect_name("a parameter name");
                params.push(Param {
                    mode: mode.unwrap_or_default(),
                    mode_written: mode.is_some(),
                    ty: ty.clone(),
                    name,
                });
                if self.at_sym(Sym::Comma) && !matches!(self.nth(1).kind, TokenKind::Kw(_)) {
                    self.bump();
                    continue;
                }
                break;
            }
            if (self.at_sym(Sym::Comma) || self.at_sym(Sym::Semi)) && {
                let save = self.pos;
                self.pos += 1;
                let ok = self.at_param_start();
                self.pos = save;
                ok
            } {
                self.bump();
                continue;
            }
            break;
        }
        if !self.expect_sym(Sym::RParen) {
            // Skip to the closing parenthesis or the end of the header.
            while !self.at_eof() && !self.at_sym(Sym::Semi) && !self.at_recovery() {
                if self.eat_sym(Sym::RParen) {
                    break;
                }
                self.bump();
            }
        }
        params
    }

    /// `[TABLEAU ['(' dims ')']] base`. Dimensions are allowed only in
    /// declarations (`with_dims`).
    pub(crate) fn type_spec(&mut self, with_dims: bool) -> TypeSpec {
        let start = self.peek().span;
        let mut array = None;
        if self.eat_kw(Kw::Tableau, Role::Tableau).is_some() {
            let mut dims = Vec::new();
            if self.at_sym(Sym::LParen) {
                let open = self.peek().span;
                self.bump();
                loop {
                    dims.push(self.expr());
                    if !self.eat_sym(Sym::Comma) {
                        break;
                    }
                }
                self.expect_sym(Sym::RParen);
                if !with_dims {
                    self.error(
                        open.to(self.prev_span()),
                        "array bounds are given where the array is declared, not in a parameter type",
                    );
                }
            } else if with_dims {
                self.error_expected("the array's bounds `(n)`");
            }
            array = Some(ArraySpec { dims });
        }
        let t = self.peek();
        let (base, role) = match t.kind {
            TokenKind::Kw(Kw::Entier) => (BaseType::Entier, Role::Entier),
            TokenKind::Kw(Kw::Reel) => (BaseType::Reel, Role::Reel),
            TokenKind::Kw(Kw::Booleen) => (BaseType::Booleen, Role::Booleen),
            TokenKind::Kw(Kw::Vecteur) => (BaseType::Vecteur, Role::Vecteur),
            TokenKind::Kw(Kw::Trsf) | TokenKind::Kw(Kw::Transformation) => {
                (BaseType::Trsf, Role::Trsf)
            }
            TokenKind::Kw(Kw::Repere) => (BaseType::Repere, Role::Repere),
            TokenKind::Kw(Kw::Fichier) => (BaseType::Fichier, Role::Fichier),
            _ => {
                self.error_expected(
                    "a type (ENTIER, REEL, BOOLEEN, VECTEUR, TRSF, REPERE, FICHIER)",
                );
                return TypeSpec {
                    base: BaseType::Entier,
                    array,
                    span: start,
                };
            }
        };
        let p = self.pos;
        self.bump();
        // TRANSFORMATION translates to TRANSFORM, which comes back as TRSF.
        self.role_from(p, role);
        TypeSpec {
            base,
            array,
            span: start.to(t.span),
        }
    }
}
