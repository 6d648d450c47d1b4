//! The operator of `lm run` (MODFON, lm.md §9; MANUEL, cell.md): where the
//! run waits, shown on stderr with the statement's source text, and the
//! keys that answer, read from `--keys FILE` or the terminal; the jog moves
//! of MANUEL typed at the terminal. The executive decides when to wait; this
//! is only the operator's side of it.

use lm::executive::manual::{parse_jog, Jog, Pendant};
use lm::executive::modfon::{Key, Keys, RunMode};
use lm::math::Iso3;
use lm::vm::host::{WorkAt, WorkKind};
use std::collections::HashMap;
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

/// The source lines of the files a run shows, read once each (only
/// regular files: the name comes from the executable).
#[derive(Default)]
struct Sources(HashMap<String, Option<Vec<String>>>);

impl Sources {
    fn line(&mut self, file: &str, line: u32) -> String {
        let lines = self.0.entry(file.to_string()).or_insert_with(|| {
            std::fs::metadata(file)
                .ok()
                .filter(|m| m.is_file())
                .and_then(|_| std::fs::read_to_string(file).ok())
                .map(|t| t.lines().map(String::from).collect())
        });
        lines
            .as_ref()
            .and_then(|l| l.get(line.saturating_sub(1) as usize))
            .map_or(String::new(), |s| s.trim().to_string())
    }
}

/// What the operator sees at a wait: `[mode] FILE:LINE: source text`.
fn where_text(sources: &mut Sources, at: &WorkAt, mode: RunMode) -> String {
    let what = match at.kind {
        WorkKind::Cycle { turn } => format!("   (turn {turn} of the CYCLE)"),
        WorkKind::Start => "   (the start of the run: the program has no CYCLE)".to_string(),
        WorkKind::Segment { index, of } => format!("   (segment {index} of {of})"),
        _ => String::new(),
    };
    format!(
        "[{}] {}:{}: {}{}",
        mode.name(),
        at.file,
        at.line,
        sources.line(at.file, at.line),
        what
    )
}

/// The keys of a `--keys` script, one a line: `a`, `c`, `l`, `s` (go on in
/// that mode), `q` (stop), or an empty line (go on).
pub struct KeyScript {
    path: PathBuf,
    keys: Vec<Key>,
    next: usize,
    sources: Sources,
}

impl KeyScript {
    /// Reads and checks the whole script: `Err` is `FILE:LINE:COL: error: …`.
    pub fn load(path: &Path) -> Result<KeyScript, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("{}: error: cannot read the keys: {e}", path.display()))?;
        let mut keys = Vec::new();
        for (n, l) in text.lines().enumerate() {
            let t = l.trim();
            let mut chars = t.chars();
            let key = match (chars.next(), chars.next()) {
                (None, _) => Some(Key::Next),
                (Some(c), None) => Key::from_char(c),
                _ => None,
            };
            let Some(key) = key else {
                let col = l.len() - l.trim_start().len() + 1;
                return Err(format!(
                    "{}:{}:{}: error: `{t}` is not a key\nhelp: one key a line: a (automatic), c (cycle), l (line), s (step), q (stop), or an empty line to go on",
                    path.display(),
                    n + 1,
                    col
                ));
            };
            keys.push(key);
        }
        Ok(KeyScript {
            path: path.to_path_buf(),
            keys,
            next: 0,
            sources: Sources::default(),
        })
    }
}

fn key_name(k: Key) -> &'static str {
    match k {
        Key::Mode(m) => &m.name()[..1],
        Key::Next => "(enter)",
        Key::Quit => "q",
    }
}

impl Keys for KeyScript {
    fn key(&mut self, at: &WorkAt, mode: RunMode) -> Result<Key, String> {
        eprintln!("{}", where_text(&mut self.sources, at, mode));
        let Some(&k) = self.keys.get(self.next) else {
            return Err(format!(
                "the key script {} ended while the run waited for a key",
                self.path.display()
            ));
        };
        self.next += 1;
        eprintln!("key: {}", key_name(k));
        Ok(k)
    }
}

/// The terminal (`/dev/tty`: standard input belongs to the program), one
/// line a key.
pub struct TerminalKeys {
    tty: BufReader<std::fs::File>,
    sources: Sources,
}

/// The controlling terminal, for reading.
fn open_tty() -> Result<std::fs::File, String> {
    std::fs::File::open("/dev/tty").map_err(|e| format!("cannot open the terminal: {e}"))
}

impl TerminalKeys {
    pub fn open() -> Result<TerminalKeys, String> {
        Ok(TerminalKeys {
            tty: BufReader::new(open_tty()?),
            sources: Sources::default(),
        })
    }
}

impl Keys for TerminalKeys {
    fn key(&mut self, at: &WorkAt, mode: RunMode) -> Result<Key, String> {
        loop {
            eprint!(
                "{}\nkey (Enter: go on; a c l s: that mode; q: stop)? ",
                where_text(&mut self.sources, at, mode)
            );
            let _ = std::io::stderr().flush();
            let mut line = String::new();
            match self.tty.read_line(&mut line) {
                Ok(0) => return Err("the terminal closed while the run waited for a key".into()),
                Ok(_) => {}
                Err(e) => return Err(format!("cannot read the terminal: {e}")),
            }
            let t = line.trim();
            let mut chars = t.chars();
            match (chars.next(), chars.next()) {
                (None, _) => return Ok(Key::Next),
                (Some(c), None) => {
                    if let Some(k) = Key::from_char(c) {
                        return Ok(k);
                    }
                }
                _ => {}
            }
            eprintln!("`{t}` is not a key");
        }
    }
}

/// MANUEL's jog moves typed at the terminal (the cell's `jog = "terminal"`).
pub struct TerminalPendant {
    tty: Option<BufReader<std::fs::File>>,
}

impl TerminalPendant {
    pub fn new() -> TerminalPendant {
        TerminalPendant { tty: None }
    }
}

impl Pendant for TerminalPendant {
    fn next(&mut self, robot: u32, pose: &Iso3) -> Result<Jog, String> {
        if self.tty.is_none() {
            self.tty = Some(BufReader::new(open_tty()?));
        }
        let Some(tty) = self.tty.as_mut() else {
            return Err("cannot open the terminal".into());
        };
        loop {
            let p = lm::math::trsf_params(pose);
            eprint!(
                "MANUEL: ROBOT({robot}) = TRSF({:.3},{:.3},{:.3},{:.4},{:.4},{:.4})\njog (AXE j d, DE TRSF(…), A TRSF(…), RENDRE)? ",
                p[0], p[1], p[2], p[3], p[4], p[5]
            );
            let _ = std::io::stderr().flush();
            let mut line = String::new();
            match tty.read_line(&mut line) {
                Ok(0) => return Err("the terminal closed before RENDRE".into()),
                Ok(_) => {}
                Err(e) => return Err(format!("cannot read the terminal: {e}")),
            }
            match parse_jog(&line) {
                Ok(Some(j)) => return Ok(j),
                Ok(None) => {}
                Err(e) => eprintln!("{e}"),
            }
        }
    }
}
