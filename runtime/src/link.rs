//! The linker (thesis ch. 2 §2.3): joins object files and the units a
//! program needs from libraries, checks every call against the called
//! unit's definition and every `EXT` global against the PROGRAMME's
//! declaration, and lays out global memory.

use crate::lme::object::*;
use std::collections::HashMap;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinkErrorKind {
    #[error("no PROGRAMME among the linked units")]
    NoProgram,
    #[error("a second PROGRAMME ({second}); the first is {first} in {first_file}")]
    SeveralPrograms {
        first: String,
        first_file: String,
        second: String,
    },
    #[error("{name} is defined twice; the first definition is in {first_file}")]
    Duplicate { name: String, first_file: String },
    #[error("{name} is called by {unit} but defined in no object file or library")]
    Undefined { name: String, unit: String },
    #[error("{unit} calls {expected_sig} as {found_sig}")]
    Mismatch {
        unit: String,
        expected_sig: String,
        found_sig: String,
    },
    #[error("{unit} uses global {name}, which the PROGRAMME {program} does not declare")]
    UndefinedGlobal {
        name: String,
        unit: String,
        program: String,
    },
    #[error("{unit} declares EXT {found} {name}; the PROGRAMME declares it {expected}")]
    GlobalMismatch {
        name: String,
        unit: String,
        expected: String,
        found: String,
    },
    #[error("global memory of the PROGRAMME is too large ({slots} slots)")]
    TooLarge { slots: u64 },
}

/// A link error with where it arises: the source file of the unit at fault
/// and, when known, the line of the reference.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{kind}")]
pub struct LinkError {
    pub file: String,
    pub line: u32,
    pub kind: LinkErrorKind,
}

fn describe(ty: Type, array: bool) -> String {
    if array {
        format!("TABLEAU {}", ty.keyword())
    } else {
        ty.keyword().to_string()
    }
}

fn unit_source<'a>(o: &'a ObjectFile, u: &'a Unit) -> &'a str {
    if u.source.is_empty() {
        &o.source
    } else {
        &u.source
    }
}

/// Links `objects` (all their units are taken) with the units of
/// `libraries` that are needed.
// A link error is built once, when linking stops: its size costs nothing.
#[allow(clippy::result_large_err)]
pub fn link(objects: &[ObjectFile], libraries: &[Library]) -> Result<Executable, LinkError> {
    let mut sources: Vec<String> = Vec::new();
    let mut units: Vec<LinkedUnit> = Vec::new();
    let mut by_name: HashMap<String, usize> = HashMap::new();
    let source_index = |s: &str, sources: &mut Vec<String>| -> u32 {
        match sources.iter().position(|x| x == s) {
            Some(i) => i as u32,
            None => {
                sources.push(s.to_string());
                sources.len() as u32 - 1
            }
        }
    };
    for o in objects {
        for u in &o.units {
            let src = source_index(unit_source(o, u), &mut sources);
            let key = u.name.to_uppercase();
            if let Some(&prev) = by_name.get(&key) {
                return Err(LinkError {
                    file: o.source.clone(),
                    line: u.lines.first().map(|l| l.line).unwrap_or(0),
                    kind: LinkErrorKind::Duplicate {
                        name: u.name.clone(),
                        first_file: sources[units[prev].source as usize].clone(),
                    },
                });
            }
            by_name.insert(key, units.len());
            units.push(LinkedUnit {
                unit: u.clone(),
                source: src,
                global_map: Vec::new(),
                call_map: Vec::new(),
            });
        }
    }
    let mut main: Option<usize> = None;
    for (i, lu) in units.iter().enumerate() {
        if lu.unit.kind == UnitKind::Program {
            if let Some(m) = main {
                return Err(LinkError {
                    file: sources[lu.source as usize].clone(),
                    line: lu.unit.lines.first().map(|l| l.line).unwrap_or(0),
                    kind: LinkErrorKind::SeveralPrograms {
                        first: units[m].unit.name.clone(),
                        first_file: sources[units[m].source as usize].clone(),
                        second: lu.unit.name.clone(),
                    },
                });
            }
            main = Some(i);
        }
    }
    let main = main.ok_or(LinkError {
        file: objects
            .first()
            .map(|o| o.source.clone())
            .unwrap_or_default(),
        line: 0,
        kind: LinkErrorKind::NoProgram,
    })?;

    // Resolve calls; library units join the program as they are needed.
    let mut i = 0;
    while i < units.len() {
        let mut call_map = Vec::new();
        for c in units[i].unit.calls.clone() {
            let key = c.name.to_uppercase();
            let target = match by_name.get(&key) {
                Some(&t) => t,
                None => {
                    let found = libraries.iter().flat_map(|l| &l.objects).find_map(|o| {
                        o.units
                            .iter()
                            .find(|u| u.name.to_uppercase() == key && u.kind != UnitKind::Program)
                            .map(|u| (o, u))
                    });
                    match found {
                        Some((o, u)) => {
                            let src = source_index(unit_source(o, u), &mut sources);
                            by_name.insert(key, units.len());
                            units.push(LinkedUnit {
                                unit: u.clone(),
                                source: src,
                                global_map: Vec::new(),
                                call_map: Vec::new(),
                            });
                            units.len() - 1
                        }
                        None => {
                            return Err(LinkError {
                                file: sources[units[i].source as usize].clone(),
                                line: c.line,
                                kind: LinkErrorKind::Undefined {
                                    name: c.name.clone(),
                                    unit: units[i].unit.name.clone(),
                                },
                            })
                        }
                    }
                }
            };
            let def = &units[target].unit;
            if def.kind != c.kind || def.params != c.params {
                return Err(LinkError {
                    file: sources[units[i].source as usize].clone(),
                    line: c.line,
                    kind: LinkErrorKind::Mismatch {
                        unit: units[i].unit.name.clone(),
                        expected_sig: def.signature(),
                        found_sig: signature_text(&c.name, c.kind, &c.params),
                    },
                });
            }
            call_map.push(target as u32);
        }
        units[i].call_map = call_map;
        i += 1;
    }

    // Lay out the PROGRAMME's variables.
    let mut globals = units[main].unit.defs.clone();
    let mut sizes = [0u64; area::COUNT];
    for g in globals.iter_mut() {
        if g.dims.is_empty() {
            g.slot = sizes[area::of(g.ty)] as u32;
            sizes[area::of(g.ty)] += 1;
        } else {
            g.slot = sizes[area::ARRAY] as u32;
            sizes[area::ARRAY] += 1;
            g.base = sizes[area::of(g.ty)] as u32;
            sizes[area::of(g.ty)] += g.dims.iter().map(|&d| d as u64).product::<u64>();
        }
        let total: u64 = sizes.iter().sum();
        if total > crate::lme::codec::MAX_CELLS {
            return Err(LinkError {
                file: sources[units[main].source as usize].clone(),
                line: 0,
                kind: LinkErrorKind::TooLarge { slots: total },
            });
        }
    }
    let program = units[main].unit.name.clone();
    for lu in units.iter_mut() {
        let mut map = Vec::new();
        for r in &lu.unit.globals {
            let file = sources[lu.source as usize].clone();
            let Some(k) = globals
                .iter()
                .position(|g| g.name.eq_ignore_ascii_case(&r.name))
            else {
                return Err(LinkError {
                    file,
                    line: 0,
                    kind: LinkErrorKind::UndefinedGlobal {
                        name: r.name.clone(),
                        unit: lu.unit.name.clone(),
                        program: program.clone(),
                    },
                });
            };
            let g = &globals[k];
            if g.ty != r.ty || g.dims.is_empty() == r.array {
                return Err(LinkError {
                    file,
                    line: 0,
                    kind: LinkErrorKind::GlobalMismatch {
                        name: r.name.clone(),
                        unit: lu.unit.name.clone(),
                        expected: describe(g.ty, !g.dims.is_empty()),
                        found: describe(r.ty, r.array),
                    },
                });
            }
            map.push(k as u32);
        }
        lu.global_map = map;
    }
    let mut global_sizes = [0u32; area::COUNT];
    for (s, n) in global_sizes.iter_mut().zip(sizes) {
        *s = n as u32;
    }
    Ok(Executable {
        sources,
        units,
        main: main as u32,
        globals,
        global_sizes,
    })
}
