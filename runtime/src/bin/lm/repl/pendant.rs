//! MANUEL typed in `lm repl`: a teach pendant on the keyboard. One key (or
//! one jog line of the cell's jog script) a line, read from standard input
//! (the terminal, or the script piped in):
//!
//! ```text
//! 1+ 1- … 9+ 9-    joint i by ± the joint step (rad; mm for a prismatic joint)
//! x+ x- y+ y- z+ z- ROBOT(i) along STATION's axes by ± the linear step (mm)
//! a+ a- b+ b- c+ c- ROBOT(i) turned about its own x, y, z axes by ± the angular step (rad)
//! > <              steps ×10 / ÷10 (the pendant's speed steps)
//! AXE j d | DE TRSF(…) | A TRSF(…)   a jog line, as in a jog script
//! RENDRE or .      control back to the program
//! ?                these keys
//! ```

use lm::executive::manual::{parse_jog, Jog, Pendant};
use lm::math::{self, print_real, Iso3, Vec3};
use std::io::{BufRead, Write};

/// The keys, for `:help` and `?`.
pub const KEYS: &str =
    "  1+ 1- … 9+ 9-      joint i by ± the joint step (rad, or mm for a prismatic joint)
  x+ x- y+ y- z+ z-  ROBOT along STATION's x, y, z by ± the linear step (mm)
  a+ a- b+ b- c+ c-  ROBOT turned about its own x, y, z axes by ± the angular step (rad)
  > <                all steps ×10 / ÷10 (linear 0.1 to 100 mm, angular 0.001 to 1 rad)
  AXE j d | DE TRSF(…) | A TRSF(…)   a jog line, as in a cell's jog script
  RENDRE or .        hand control back to the program
  ?                  these keys";

/// The pendant's steps, as (linear mm, angular rad), slowest first.
const STEPS: [(f64, f64); 4] = [(0.1, 0.001), (1.0, 0.01), (10.0, 0.1), (100.0, 1.0)];

pub struct KeyPendant {
    /// show the pose and a prompt (a terminal); a script reads silently
    interactive: bool,
    /// every line read, for the REPL's line count
    pub read: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
    /// the index in [`STEPS`]
    level: usize,
}

impl KeyPendant {
    pub fn new(
        interactive: bool,
        read: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
    ) -> KeyPendant {
        KeyPendant {
            interactive,
            read,
            level: 2,
        }
    }

    fn steps(&self) -> (f64, f64) {
        STEPS[self.level]
    }

    /// The jog move of key `key` for a robot at `pose`; `Ok(None)` for a
    /// key that changes the steps or asks for help.
    fn jog_of(&mut self, key: &str, pose: &Iso3) -> Result<Option<Jog>, String> {
        let k = key.trim();
        match k {
            "." => return Ok(Some(Jog::Rendre)),
            "?" => {
                eprintln!("{KEYS}");
                return Ok(None);
            }
            ">" | "<" => {
                self.level = if k == ">" {
                    (self.level + 1).min(STEPS.len() - 1)
                } else {
                    self.level.saturating_sub(1)
                };
                let (l, a) = self.steps();
                eprintln!("steps: {} mm, {} rad", print_real(l), print_real(a));
                return Ok(None);
            }
            _ => {}
        }
        let b = k.as_bytes();
        if b.len() == 2 && (b[1] == b'+' || b[1] == b'-') {
            let sign = if b[1] == b'+' { 1.0 } else { -1.0 };
            let c = b[0].to_ascii_lowercase();
            let axis = |i: usize| -> Vec3 {
                let mut v = Vec3::zeros();
                v[i] = 1.0;
                v
            };
            return match c {
                b'1'..=b'9' => Ok(Some(Jog::Axis {
                    joint: (c - b'1') as usize,
                    delta: sign * self.steps().1,
                })),
                b'x' | b'y' | b'z' => {
                    let t = math::translat(&(axis((c - b'x') as usize) * (sign * self.steps().0)));
                    Ok(Some(Jog::To(t * pose)))
                }
                b'a' | b'b' | b'c' => {
                    let r = math::rot(&axis((c - b'a') as usize), sign * self.steps().1)
                        .ok_or_else(|| format!("`{k}`: no rotation"))?;
                    Ok(Some(Jog::By(r)))
                }
                _ => Err(format!("`{k}` is not a key of the pendant (? lists them)")),
            };
        }
        match parse_jog(k) {
            Ok(j) => Ok(j),
            Err(e) => Err(format!("{e} (? lists the keys)")),
        }
    }
}

impl Pendant for KeyPendant {
    fn next(&mut self, robot: u32, pose: &Iso3) -> Result<Jog, String> {
        loop {
            if self.interactive {
                let p = math::trsf_params(pose);
                eprint!(
                    "MANUEL: ROBOT({robot}) = TRSF({:.3},{:.3},{:.3},{:.4},{:.4},{:.4})  steps {} mm {} rad\njog (? for the keys)> ",
                    p[0],
                    p[1],
                    p[2],
                    p[3],
                    p[4],
                    p[5],
                    print_real(self.steps().0),
                    print_real(self.steps().1)
                );
                let _ = std::io::stderr().flush();
            }
            let mut line = String::new();
            match std::io::stdin().lock().read_line(&mut line) {
                Ok(0) => return Err("the input ended before RENDRE".into()),
                Ok(_) => {}
                Err(e) => return Err(format!("cannot read the keys: {e}")),
            }
            self.read
                .lock()
                .unwrap_or_else(|p| p.into_inner())
                .push(line.clone());
            if line.trim().is_empty() || line.trim_start().starts_with('#') {
                continue;
            }
            match self.jog_of(&line, pose) {
                Ok(Some(j)) => return Ok(j),
                Ok(None) => {}
                Err(e) => eprintln!("MANUEL: {e}"),
            }
        }
    }
}
