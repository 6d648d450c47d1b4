//! `lm dis`: LM-E as text, one instruction a line, with the source line of
//! each statement above its code and the operands resolved through the
//! unit's tables.

use super::object::*;
use super::opcode::Sensor;
use super::{decode, ArgKind, Opcode};
use crate::lme::codec::local_area;
use std::fmt::Write;

/// Source text for the listing, when the source file can be read.
pub type SourceLines<'a> = Option<&'a str>;

/// The listing of one unit. `source` is the text of the unit's source file.
pub fn unit_listing(u: &Unit, source: SourceLines) -> String {
    let mut out = String::new();
    let lines: Vec<&str> = source.map(|s| s.lines().collect()).unwrap_or_default();
    let _ = writeln!(out, "{}", u.signature());
    let counts: Vec<String> = u
        .locals
        .iter()
        .enumerate()
        .filter(|(_, &n)| n > 0)
        .map(|(a, n)| format!("{} {n}", area::NAMES[a]))
        .collect();
    if !counts.is_empty() {
        let _ = writeln!(out, "  locals: {}", counts.join(", "));
    }
    for d in &u.defs {
        let dims: Vec<String> = d.dims.iter().map(|x| x.to_string()).collect();
        let dims = if dims.is_empty() {
            String::new()
        } else {
            format!("TABLEAU({}) ", dims.join(","))
        };
        let file = match &d.file {
            Some(f) => format!(" = \"{}\"", f.path),
            None => String::new(),
        };
        let _ = writeln!(out, "  defines {dims}{} {}{file}", d.ty.keyword(), d.name);
    }
    for (k, g) in u.globals.iter().enumerate() {
        let _ = writeln!(
            out,
            "  global {k}: {}{} {}{}",
            if g.array { "TABLEAU " } else { "" },
            g.ty.keyword(),
            g.name,
            if g.ext { " (EXT)" } else { "" }
        );
    }
    for (k, c) in u.calls.iter().enumerate() {
        let _ = writeln!(
            out,
            "  call {k}: {}",
            signature_text(&c.name, c.kind, &c.params)
        );
    }
    let code = match decode(&u.code, &u.wide) {
        Ok(c) => c,
        Err(e) => {
            let _ = writeln!(out, "  undecodable code: {e}");
            return out;
        }
    };
    let mut next_line = 0usize;
    let mut last_line_shown = 0u32;
    for (i, ins) in code.iter().enumerate() {
        while next_line < u.lines.len() && u.lines[next_line].code as usize <= i {
            let l = u.lines[next_line].line;
            if l != last_line_shown {
                let text = lines
                    .get(l as usize - 1)
                    .map(|s| s.trim_end())
                    .unwrap_or("");
                let _ = writeln!(out, "{l:>6} | {text}");
                last_line_shown = l;
            }
            next_line += 1;
        }
        for (k, &b) in u.branches.iter().enumerate() {
            if b as usize == i {
                let _ = writeln!(out, "    L{k}:");
            }
        }
        let word = u.code[i];
        let operand = operand_text(u, ins.op, ins.arg);
        let _ = writeln!(
            out,
            "  {i:04}  {word:04x}  {:<12}{}",
            ins.op.mnemonic(),
            operand
        );
    }
    for (k, &b) in u.branches.iter().enumerate() {
        if b as usize == code.len() {
            let _ = writeln!(out, "    L{k}:");
        }
    }
    out
}

fn operand_text(u: &Unit, op: Opcode, arg: u32) -> String {
    let a = arg as usize;
    match op.arg_kind() {
        ArgKind::None => String::new(),
        ArgKind::Count => format!("{arg}"),
        ArgKind::Const => match u.consts.get(a) {
            Some(Const::Int(i)) => format!("k{a}  ; {i}"),
            Some(Const::Real(x)) => format!("k{a}  ; {}", crate::math::print_real(*x)),
            Some(Const::Bool(b)) => format!("k{a}  ; {}", if *b { "VRAI" } else { "FAUX" }),
            Some(Const::Str(s)) => format!("k{a}  ; \"{}\"", s.replace('"', "\"\"")),
            None => format!("k{a}"),
        },
        ArgKind::Branch => match u.branches.get(a) {
            Some(t) => format!("L{a}  ; -> {t:04}"),
            None => format!("L{a}"),
        },
        ArgKind::Global => match u.globals.get(a) {
            Some(g) => format!("g{a}  ; {}", g.name),
            None => format!("g{a}"),
        },
        ArgKind::Call => match u.calls.get(a) {
            Some(c) => format!("c{a}  ; {}", c.name),
            None => format!("c{a}"),
        },
        ArgKind::Desc => match u.motions.get(a) {
            Some(m) => format!("d{a}  ; {m}"),
            None => format!("d{a}"),
        },
        ArgKind::Sensor => match Sensor::from_code(arg) {
            Some(s) => s.name().to_string(),
            None => format!("sensor {arg}"),
        },
        ArgKind::Local => {
            let ar = local_area(op) as u8;
            match u.names.iter().find(|n| n.area == ar && n.index == arg) {
                Some(n) => format!("{arg}  ; {}", n.name),
                None => format!("{arg}"),
            }
        }
    }
}

/// The listing of an object file; `source_of(name)` gives the text of a
/// source file when it can be read (units brought by INCLURE name theirs).
pub fn object_listing(o: &ObjectFile, source_of: impl Fn(&str) -> Option<String>) -> String {
    let mut out = format!("; object file of {}\n", o.source);
    let main_text = source_of(&o.source);
    for u in &o.units {
        out.push('\n');
        if u.source.is_empty() {
            out.push_str(&unit_listing(u, main_text.as_deref()));
        } else {
            let _ = writeln!(out, "; from {}", u.source);
            out.push_str(&unit_listing(u, source_of(&u.source).as_deref()));
        }
    }
    out
}

/// The listing of an executable; `source_of(i)` gives the text of source
/// file `i` when it can be read.
pub fn executable_listing<'a>(
    x: &Executable,
    source_of: impl Fn(usize) -> Option<&'a str>,
) -> String {
    let mut out = String::from("; executable\n");
    for g in &x.globals {
        let dims: Vec<String> = g.dims.iter().map(|d| d.to_string()).collect();
        let _ = writeln!(
            out,
            "; global {} {}{} at {} {}",
            g.ty.keyword(),
            g.name,
            if dims.is_empty() {
                String::new()
            } else {
                format!("({})", dims.join(","))
            },
            if g.dims.is_empty() {
                area::NAMES[area::of(g.ty)]
            } else {
                "array"
            },
            g.slot
        );
    }
    for (i, lu) in x.units.iter().enumerate() {
        let main = if i as u32 == x.main { " (main)" } else { "" };
        let src = x
            .sources
            .get(lu.source as usize)
            .map(|s| s.as_str())
            .unwrap_or("?");
        let _ = writeln!(out, "\n; unit {i}{main} from {src}");
        out.push_str(&unit_listing(&lu.unit, source_of(lu.source as usize)));
    }
    out
}
