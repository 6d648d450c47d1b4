//! Teaching by example (thesis ch. 5 §3, UTILITAIRE): the jog moves of a
//! MANUEL typed in the REPL, recorded and written back as the DEPLACER
//! statements they were, and `:teach`'s `DEPLACER ROBOT A TRSF(…)`.

use crate::executive::manual::{Jog, Pendant};
use crate::math::{trsf_params, Iso3};
use std::sync::{Arc, Mutex};

/// A jog move and the robot (from 1) it moved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Recorded {
    pub robot: u32,
    pub jog: Jog,
}

/// A pendant that keeps every jog move its inner pendant gives.
pub struct Recorder {
    pub inner: Box<dyn Pendant>,
    pub jogs: Arc<Mutex<Vec<Recorded>>>,
}

impl Pendant for Recorder {
    fn next(&mut self, robot: u32, pose: &Iso3) -> Result<Jog, String> {
        let jog = self.inner.next(robot, pose)?;
        self.jogs
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .push(Recorded { robot, jog });
        Ok(jog)
    }
}

/// A REEL literal that reads back as the same f64 (Rust's shortest
/// round-trip digits, never an exponent).
pub fn real(x: f64) -> String {
    let s = format!("{x}");
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// `TRSF(x,y,z,psi,theta,phi)` of `pose`, every digit kept.
pub fn trsf_literal(pose: &Iso3) -> String {
    let p = trsf_params(pose);
    let parts: Vec<String> = p.iter().map(|&x| real(x)).collect();
    format!("TRSF({})", parts.join(","))
}

/// The frame of robot `robot` (from 1) in a statement.
fn robot_frame(robot: u32) -> String {
    if robot == 1 {
        "ROBOT".into()
    } else {
        format!("ROBOT({robot})")
    }
}

/// `:teach`: the statement that brings ROBOT(robot) to `pose`.
pub fn deplacer_a(robot: usize, pose: &Iso3) -> String {
    format!(
        "DEPLACER {} A {};",
        robot_frame(robot as u32),
        trsf_literal(pose)
    )
}

/// One jog move as the DEPLACER it is (a free motion, as MANUEL's are).
pub fn jog_statement(r: &Recorded) -> Option<String> {
    let frame = robot_frame(r.robot);
    Some(match r.jog {
        Jog::Axis { joint, delta } => format!(
            "DEPLACER AXE {} DE {} DU ROBOT {};",
            joint + 1,
            real(delta),
            r.robot
        ),
        Jog::By(t) => format!("DEPLACER {frame} DE {};", trsf_literal(&t)),
        Jog::To(p) => format!("DEPLACER {frame} A {};", trsf_literal(&p)),
        Jog::Rendre => return None,
    })
}

/// `text` (an item typed with MANUEL statements standing alone) with each
/// MANUEL replaced by its jog moves (`jogs`, each MANUEL's ending with
/// RENDRE) as statements.
pub fn jogs_as_statements(text: &str, jogs: &[Recorded]) -> String {
    use crate::diagnostic::FileId;
    use crate::syntax::ast::{Item, StmtKind};
    let parsed = crate::syntax::parse(text, FileId(0));
    let mut spans = Vec::new();
    for it in &parsed.file.items {
        if let Item::Fragment(f) = it {
            for s in &f.body {
                if matches!(s.kind, StmtKind::Manuel(_)) {
                    spans.push(s.span);
                }
            }
        }
    }
    let mut groups = jogs.split(|r| r.jog == Jog::Rendre);
    let mut out = String::new();
    let mut at = 0usize;
    for s in spans {
        out.push_str(&text[at..s.start as usize]);
        // the statement's `;` goes with it
        let mut end = s.end as usize;
        let rest = &text[end..];
        let t = rest.trim_start();
        if t.starts_with(';') {
            end += rest.len() - t.len() + 1;
        }
        let moves: Vec<String> = groups
            .next()
            .unwrap_or_default()
            .iter()
            .filter_map(jog_statement)
            .collect();
        out.push_str("CO MANUEL, its jog moves:;");
        for m in moves {
            out.push('\n');
            out.push_str(&m);
        }
        at = end;
    }
    out.push_str(&text[at..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn manuel_becomes_its_jog_moves() {
        let jogs = [
            Recorded {
                robot: 1,
                jog: Jog::Axis {
                    joint: 0,
                    delta: 0.1,
                },
            },
            Recorded {
                robot: 1,
                jog: Jog::Rendre,
            },
        ];
        let t = jogs_as_statements("MANUEL;\n", &jogs);
        assert_eq!(
            t,
            "CO MANUEL, its jog moves:;\nDEPLACER AXE 1 DE 0.1 DU ROBOT 1;\n"
        );
    }

    #[test]
    fn literals_read_back() {
        assert_eq!(real(-0.0), "0");
        assert_eq!(real(1e-7), "0.0000001");
        let p = crate::math::trsf(1.5, 2.0, 3.0, 0.1, 0.2, 0.3);
        assert!(trsf_literal(&p).starts_with("TRSF(1.5"));
    }
}
