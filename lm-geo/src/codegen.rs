//! Plain LM from an LM-GEO program (lm-geo.md §4): the OBJET and
//! SITUATION arrays, their initialisation, and each LM-GEO construct
//! rewritten. The rest of the text is copied byte for byte (edits are made
//! by source spans), so comments and layout stay.

pub mod literal;

use crate::program::{Binding, Geometry};
use lm::diagnostic::{Diagnostic, Span};
use lm::math::{trsf_params, Iso3, Real};
use lm::syntax::ast::{self, DeclItem, Item, MovePath, MoveTarget, Stmt, StmtKind};
use lm::syntax::token::{Kw, TokenKind};
use lm::syntax::Parsed;
use std::fmt::Write;

/// A real literal that reads back to the same f64: 17 significant digits.
pub fn literal(x: Real) -> String {
    let mut s = String::with_capacity(24);
    push_literal(&mut s, x);
    s
}

/// [`literal`], appended to `out`.
pub fn push_literal(out: &mut String, x: Real) {
    let x = if x == 0.0 { 0.0 } else { x };
    literal::push_e17(out, x);
}

/// `TRSF(x,y,z,psi,theta,phi)` of a transform, exact to the last bit of
/// each parameter.
pub fn trsf_literal(t: &Iso3) -> String {
    let mut s = String::with_capacity(160);
    push_trsf_literal(&mut s, t);
    s
}

/// [`trsf_literal`], appended to `out`.
pub fn push_trsf_literal(out: &mut String, t: &Iso3) {
    out.push_str("TRSF(");
    for (k, v) in trsf_params(t).iter().enumerate() {
        if k > 0 {
            out.push(',');
        }
        push_literal(out, *v);
    }
    out.push(')');
}

/// The array names: OBJET and SITUATION unless the program uses them.
#[derive(Clone, Debug, PartialEq)]
pub struct ArrayNames {
    pub objects: String,
    pub situations: String,
}

struct Edit {
    start: usize,
    end: usize,
    text: String,
}

/// The statements of the unit (or fragment) that holds the declarations,
/// and where its body begins.
struct Host<'a> {
    body: &'a [Stmt],
    /// Byte offset where the initialisation goes.
    insert_at: usize,
}

fn holds(decls: &[DeclItem], first: Span) -> bool {
    decls
        .iter()
        .any(|d| matches!(d, DeclItem::Geo(g) if crate::program::geo_span(g) == first))
}

fn find_host<'a>(
    decls: &'a [DeclItem],
    body: &'a [Stmt],
    first: Span,
    parsed: &Parsed,
    unit: Option<&ast::Unit>,
) -> Option<Host<'a>> {
    if holds(decls, first) {
        let insert_at = match unit {
            Some(u) => {
                let after = decls
                    .iter()
                    .map(decl_end)
                    .max()
                    .unwrap_or(u.name.span.end as usize);
                parsed
                    .lexed
                    .tokens
                    .iter()
                    .find(|t| t.is_kw(Kw::Debut) && t.span.start as usize >= after)
                    .map(|t| t.span.end as usize)
                    .unwrap_or(after)
            }
            None => body
                .first()
                .map(|s| s.span.start as usize)
                .unwrap_or(first.end as usize),
        };
        return Some(Host { body, insert_at });
    }
    for d in decls {
        if let DeclItem::Unit(u) = d {
            if let Some(h) = find_host(&u.decls, &u.body, first, parsed, Some(u)) {
                return Some(h);
            }
        }
    }
    None
}

fn decl_end(d: &DeclItem) -> usize {
    (match d {
        DeclItem::Decl(ast::Decl::Var { span, .. })
        | DeclItem::Decl(ast::Decl::File { span, .. })
        | DeclItem::Decl(ast::Decl::ExtUnit { span, .. })
        | DeclItem::Decl(ast::Decl::ExtVar { span, .. }) => span.end,
        DeclItem::Unit(u) => u.end.end,
        DeclItem::Include(i) => i.span.end,
        DeclItem::Geo(g) => crate::program::geo_span(g).end,
    }) as usize
}

/// Which robot a move target names: `ROBOT` (1) or `ROBOT(n)`.
fn robot_number(e: &ast::Expr) -> Option<i64> {
    match &e.kind {
        ast::ExprKind::Name(n) if n.text == "ROBOT" => Some(1),
        ast::ExprKind::Call { name, args } if name.text == "ROBOT" && args.len() == 1 => {
            match args[0].kind {
                ast::ExprKind::Int(i) => Some(i),
                _ => None,
            }
        }
        _ => None,
    }
}

/// Write the plain LM. `src` is the LM-GEO text `parsed` came from.
pub fn generate(
    src: &str,
    parsed: &Parsed,
    geo: &Geometry,
) -> (String, ArrayNames, Vec<Diagnostic>) {
    let mut diags = Vec::new();
    let tokens = &parsed.lexed.tokens;
    // Declaration spans are in source order and disjoint.
    let decl_ranges: Vec<(usize, usize)> = geo
        .decl_spans
        .iter()
        .map(|d| (d.start as usize, d.end as usize))
        .collect();
    let in_decl = |s: usize| in_spans(&decl_ranges, s);
    // The program's own OBJET / SITUATION: the first use of each outside
    // the LM-GEO declarations, found in one pass over the tokens.
    let mut own: [Option<Span>; 2] = [None, None];
    for t in tokens {
        if t.kind != TokenKind::Ident {
            continue;
        }
        let k = match t.text.as_str() {
            "OBJET" => 0,
            "SITUATION" => 1,
            _ => continue,
        };
        if own[k].is_none() && !in_decl(t.span.start as usize) {
            own[k] = Some(t.span);
            if own.iter().all(Option::is_some) {
                break;
            }
        }
    }
    let names = ArrayNames {
        objects: if own[0].is_some() {
            "OBJET_GEO".into()
        } else {
            "OBJET".into()
        },
        situations: if own[1].is_some() {
            "SITUATION_GEO".into()
        } else {
            "SITUATION".into()
        },
    };
    for (k, (word, chosen)) in [("OBJET", &names.objects), ("SITUATION", &names.situations)]
        .into_iter()
        .enumerate()
    {
        if let Some(span) = own[k] {
            diags.push(Diagnostic::warning(
                span,
                format!(
                    "the program uses `{word}` itself: lmgeo's array is called `{chosen}` instead"
                ),
            ));
        }
    }
    let obj = |k: usize| element(&names.objects, k);
    // One edit per declaration and about one per situation's use.
    let mut edits: Vec<Edit> = Vec::with_capacity(2 * geo.decl_spans.len() + 8);
    let mut skip: Vec<(usize, usize)> = Vec::with_capacity(2 * geo.decl_spans.len() + 8);

    // 1. Declarations: the arrays at the first one, a comment for each.
    let mut first = true;
    let mut canon = String::new();
    for span in &geo.decl_spans {
        let text = &src[span.range()];
        let mut comment = String::with_capacity(64);
        // "OBJET pince", "SITUATION prise-boite": the first two words.
        let mut words = text.split(';').next().unwrap_or("").split_whitespace();
        let (word, name) = (words.next().unwrap_or(""), words.next());
        let slot = name.and_then(|n| {
            canon.clear();
            canon.extend(n.chars().flat_map(char::to_uppercase).map(|c| {
                if c == '-' {
                    '_'
                } else {
                    c
                }
            }));
            geo.object(&canon)
                .map(|o| (&names.objects, o.index))
                .or_else(|| geo.situation(&canon).map(|s| (&names.situations, s.index)))
                .or_else(|| geo.frame_index(&canon).map(|k| (&names.objects, k)))
        });
        if first {
            first = false;
            let line_start = src[..span.start as usize]
                .rfind('\n')
                .map(|i| i + 1)
                .unwrap_or(0);
            let indent: String = src[line_start..span.start as usize]
                .chars()
                .take_while(|c| c.is_whitespace())
                .collect();
            // "TABLEAU(n) REPERE OBJET; CO lmgeo: objects 1 pince, 2 boite;"
            // and the same for the situations, written in place: the list
            // has an entry per situation.
            let mut s = String::with_capacity(64 + 24 * geo.situations.len());
            if !geo.objects.is_empty() {
                let _ = write!(
                    s,
                    "TABLEAU({}) REPERE {}; CO lmgeo: objects ",
                    geo.objects.len(),
                    names.objects
                );
                for (k, o) in geo.objects.iter().enumerate() {
                    if k > 0 {
                        s.push_str(", ");
                    }
                    push_usize(&mut s, o.index);
                    s.push(' ');
                    s.push_str(&o.spelling);
                }
                s.push_str(";\n");
                s.push_str(&indent);
            }
            if !geo.situations.is_empty() {
                let _ = write!(
                    s,
                    "TABLEAU({}) TRSF {}; CO lmgeo: situations ",
                    geo.situations.len(),
                    names.situations
                );
                for (k, sit) in geo.situations.iter().enumerate() {
                    if k > 0 {
                        s.push_str(", ");
                    }
                    push_usize(&mut s, sit.index);
                    s.push(' ');
                    s.push_str(&sit.spelling);
                }
                s.push_str(";\n");
                s.push_str(&indent);
            }
            comment.push_str(&s);
        }
        // The words without parentheses: they would end the comment's
        // reading as LM (`CO … ;` holds no `(`).
        comment.push_str("CO lmgeo: ");
        comment.extend(word.chars().filter(|c| !matches!(c, '(' | ')')));
        if let Some(n) = name {
            comment.push(' ');
            comment.extend(n.chars().filter(|c| !matches!(c, '(' | ')')));
        }
        // Writing into a String cannot fail.
        let _ = match slot {
            Some((array, k)) => write!(comment, " is {array}({k});"),
            None => write!(comment, ";"),
        };
        edits.push(Edit {
            start: span.start as usize,
            end: span.end as usize,
            text: comment,
        });
        skip.push((span.start as usize, span.end as usize));
    }

    // 2. Initialisation at the start of the host's body.
    let first_decl = geo.decl_spans.first().copied();
    let host = first_decl.and_then(|f| {
        parsed.file.items.iter().find_map(|it| match it {
            Item::Unit(u) => find_host(&u.decls, &u.body, f, parsed, Some(u))
                .map(|h| (h.insert_at, h.body.first().map(|s| s.span.start as usize))),
            Item::Fragment(fr) => find_host(&fr.decls, &fr.body, f, parsed, None)
                .map(|h| (h.insert_at, h.body.first().map(|s| s.span.start as usize))),
        })
    });
    if let Some((at, first_stmt)) = host {
        // Indent like the first statement.
        let indent = first_stmt
            .map(|s| {
                let line_start = src[..s].rfind('\n').map(|i| i + 1).unwrap_or(0);
                src[line_start..s]
                    .chars()
                    .take_while(|c| c.is_whitespace())
                    .collect::<String>()
            })
            .unwrap_or_else(|| "  ".into());
        // One line each, written straight into the block: with thousands
        // of situations, a String per line would cost more than the text.
        let before = first_stmt.is_some_and(|s| s == at);
        let mut block = String::with_capacity(geo.situations.len() * 200);
        let open = |b: &mut String| {
            if !before {
                b.push('\n');
                b.push_str(&indent);
            }
        };
        let close = |b: &mut String| {
            if before {
                b.push('\n');
                b.push_str(&indent);
            }
        };
        // Writing into a String cannot fail: the results are ignored.
        for s in &geo.situations {
            if let Some(sol) = &s.solution {
                open(&mut block);
                let _ = write!(block, "{}({}) := ", names.situations, s.index);
                push_trsf_literal(&mut block, &sol.placed_in_reference);
                let _ = write!(block, "; CO {};", s.spelling);
                close(&mut block);
            }
        }
        for o in &geo.objects {
            match &o.binding {
                Binding::Cell { object, pose } => {
                    let t = lm::math::trsf(pose[0], pose[1], pose[2], pose[3], pose[4], pose[5]);
                    open(&mut block);
                    let _ = write!(block, "{} := ", obj(o.index));
                    push_trsf_literal(&mut block, &t);
                    let _ = write!(block, "; CO {} as cell object {object};", o.spelling);
                    close(&mut block);
                }
                Binding::Linked { robot, by } => {
                    let r = if *robot == 1 {
                        "ROBOT".to_string()
                    } else {
                        format!("ROBOT({robot})")
                    };
                    open(&mut block);
                    let _ = match by {
                        Some(t) => write!(
                            block,
                            "LIER {} A {r} PAR {t}; CO {};",
                            obj(o.index),
                            o.spelling
                        ),
                        // Without PAR the object coincides with the robot (lm-geo.md
                        // §4); a bare LIER would keep its current, unset offset.
                        None => write!(
                            block,
                            "LIER {} A {r} PAR ID; CO {};",
                            obj(o.index),
                            o.spelling
                        ),
                    };
                    close(&mut block);
                }
                Binding::World => {}
            }
        }
        if !block.is_empty() {
            edits.push(Edit {
                start: at,
                end: at,
                text: block,
            });
        }
    }

    // 3. LM-GEO statements.
    let mut achieve = Vec::new();
    for it in &parsed.file.items {
        match it {
            Item::Unit(u) => collect_unit(u, &mut achieve),
            Item::Fragment(f) => {
                for d in &f.decls {
                    if let DeclItem::Unit(u) = d {
                        collect_unit(u, &mut achieve);
                    }
                }
                collect_stmts(&f.body, &mut achieve);
            }
        }
    }
    let token_index = |span: Span| {
        tokens
            .binary_search_by_key(&span.start, |t| t.span.start)
            .ok()
            .filter(|&i| tokens[i].span == span)
    };
    for a in achieve {
        let (situation, target) = match &a {
            Found::Realiser(n) => (n, None),
            Found::Move(n, t) => (n, Some(*t)),
        };
        let Some(s) = geo.situation(&situation.text) else {
            diags.push(Diagnostic::error(
                situation.span,
                format!("no situation `{}` is declared", situation.text),
            ));
            continue;
        };
        let (Some(p), Some(r)) = (geo.frame_index(&s.placed), geo.frame_index(&s.reference)) else {
            // Not solved: already reported.
            continue;
        };
        let Some(ni) = token_index(situation.span) else {
            continue;
        };
        let from = tokens[ni.saturating_sub(if target.is_some() { 2 } else { 1 })]
            .span
            .start as usize;
        let to = situation.span.end as usize;
        // `OBJET(r) * SITUATION(j)` after `lead`.
        let goal = |lead: &str| {
            let mut g = String::with_capacity(lead.len() + 40);
            g.push_str(lead);
            push_element(&mut g, &names.objects, r);
            g.push_str(" * ");
            push_element(&mut g, &names.situations, s.index);
            g
        };
        match target {
            None => edits.push(Edit {
                start: from,
                end: to,
                text: goal(&(obj(p) + " := ")),
            }),
            Some(t) => {
                if let Some(n) = robot_number(t) {
                    let linked = geo.object(&s.placed).is_some_and(
                        |o| matches!(o.binding, Binding::Linked { robot, .. } if robot == n),
                    );
                    if !linked {
                        diags.push(Diagnostic::error(
                            t.span,
                            format!(
                                "`{}` places `{}`, which is not linked to this robot: declare `OBJET {} LIE A ROBOT` to move the robot for it",
                                s.spelling,
                                geo.object(&s.placed).map(|o| o.spelling.as_str()).unwrap_or(&s.placed),
                                geo.object(&s.placed).map(|o| o.spelling.as_str()).unwrap_or(&s.placed)
                            ),
                        ));
                        continue;
                    }
                    // Moving the linked frame moves the robot (lm.md §7).
                    edits.push(Edit {
                        start: t.span.start as usize,
                        end: t.span.end as usize,
                        text: obj(p),
                    });
                    skip.push((t.span.start as usize, t.span.end as usize));
                } else if !matches!(&t.kind, ast::ExprKind::Name(n) if geo.frame_index(&n.text) == Some(p))
                {
                    diags.push(Diagnostic::error(
                        t.span,
                        format!(
                            "`{}` places `{}`: move that object (or ROBOT, if it is linked to it)",
                            s.spelling, s.placed
                        ),
                    ));
                    continue;
                }
                edits.push(Edit {
                    start: from,
                    end: to,
                    text: goal("A "),
                });
            }
        }
        skip.push((from, to));
    }

    // 4. Object names used as frames; a contextual keyword (`PINCE` of
    // `OUVRIR PINCE`) is no name.
    skip.sort_unstable();
    let mut merged: Vec<(usize, usize)> = Vec::with_capacity(skip.len());
    for (a, b) in skip {
        match merged.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => merged.push((a, b)),
        }
    }
    let mut keyword = vec![false; tokens.len()];
    for r in &parsed.roles {
        let (first, last) = (r.first as usize, r.last as usize);
        if let Some(run) = keyword.get_mut(first..=last.min(tokens.len().saturating_sub(1))) {
            run.fill(true);
        }
    }
    // Tokens and skipped spans are both in source order: one cursor.
    let mut next_skip = 0;
    for (i, t) in tokens.iter().enumerate() {
        if t.kind != TokenKind::Ident || keyword[i] {
            continue;
        }
        let s = t.span.start as usize;
        while next_skip < merged.len() && merged[next_skip].1 <= s {
            next_skip += 1;
        }
        if merged.get(next_skip).is_some_and(|&(a, _)| a <= s) {
            continue;
        }
        if let Some(k) = geo.frame_index(&t.text) {
            edits.push(Edit {
                start: s,
                end: t.span.end as usize,
                text: obj(k),
            });
        }
    }

    edits.sort_by_key(|e| (e.start, e.end));
    let grown: usize = edits.iter().map(|e| e.text.len()).sum();
    let mut out = String::with_capacity(src.len() + grown);
    let mut pos = 0;
    for e in edits {
        if e.start < pos {
            continue;
        }
        out.push_str(&src[pos..e.start]);
        out.push_str(&e.text);
        pos = e.end;
    }
    out.push_str(&src[pos..]);
    (out, names, diags)
}

/// `ARRAY(k)`.
fn element(array: &str, k: usize) -> String {
    let mut s = String::with_capacity(array.len() + 8);
    push_element(&mut s, array, k);
    s
}

/// [`element`], appended to `out`: with no formatting machinery, as code
/// generation writes thousands of these.
fn push_element(out: &mut String, array: &str, k: usize) {
    out.push_str(array);
    out.push('(');
    push_usize(out, k);
    out.push(')');
}

/// The decimal digits of `k`, appended to `out`.
fn push_usize(out: &mut String, mut k: usize) {
    let mut buf = [0u8; 20];
    let mut i = buf.len();
    loop {
        i -= 1;
        buf[i] = b'0' + (k % 10) as u8;
        k /= 10;
        if k == 0 {
            break;
        }
    }
    // ASCII digits.
    out.push_str(std::str::from_utf8(&buf[i..]).unwrap_or_default());
}

/// Whether `s` lies in one of the sorted, disjoint `[start, end)` spans.
fn in_spans(spans: &[(usize, usize)], s: usize) -> bool {
    let i = spans.partition_point(|(a, _)| *a <= s);
    i > 0 && s < spans[i - 1].1
}

enum Found<'a> {
    Realiser(&'a ast::Name),
    Move(&'a ast::Name, &'a ast::Expr),
}

fn collect_unit<'a>(u: &'a ast::Unit, out: &mut Vec<Found<'a>>) {
    for d in &u.decls {
        if let DeclItem::Unit(inner) = d {
            collect_unit(inner, out);
        }
    }
    collect_stmts(&u.body, out);
}

fn collect_stmts<'a>(body: &'a [Stmt], out: &mut Vec<Found<'a>>) {
    for s in body {
        collect_stmt(s, out);
    }
}

fn collect_stmt<'a>(s: &'a Stmt, out: &mut Vec<Found<'a>>) {
    match &s.kind {
        StmtKind::Achieve(n) => out.push(Found::Realiser(n)),
        StmtKind::Move(m) => {
            if let (MovePath::Achieve(n), MoveTarget::Frame(t)) = (&m.path, &m.target) {
                out.push(Found::Move(n, t));
            }
            for o in &m.opts {
                if let ast::MoveOptKind::When { body, .. } = &o.kind {
                    collect_stmt(body, out);
                }
            }
        }
        StmtKind::If {
            then_branch,
            else_branch,
            ..
        } => {
            collect_stmts(then_branch, out);
            if let Some(e) = else_branch {
                collect_stmts(e, out);
            }
        }
        StmtKind::While { body, .. }
        | StmtKind::For { body, .. }
        | StmtKind::Block(body)
        | StmtKind::Cycle(body)
        | StmtKind::Cobegin(body) => collect_stmts(body, out),
        StmtKind::Case { arms, otherwise } => {
            for a in arms {
                collect_stmt(&a.stmt, out);
            }
            if let Some(o) = otherwise {
                collect_stmt(o, out);
            }
        }
        StmtKind::Pause(arms) => {
            for a in arms {
                collect_stmt(&a.stmt, out);
            }
        }
        StmtKind::When { body, .. } => collect_stmt(body, out),
        StmtKind::Gripper { opts, .. } | StmtKind::Actuate { opts, .. } => {
            for o in opts {
                if let ast::MoveOptKind::When { body, .. } = &o.kind {
                    collect_stmt(body, out);
                }
            }
        }
        _ => {}
    }
}
