//! `lm repl [--cell CELL] [--seed N]` (cli.md): the interactive interpreter
//! of thesis ch. 5 §2. Declarations and statements typed at the line
//! editor (or read from standard input when it is not a terminal) run as
//! soon as they are complete, on the cell, by the executive of `lm run`;
//! lines starting with `:` are commands. The session itself (what is kept,
//! how it runs, undo, teaching) is `lm::session`; this is its terminal.

mod editor;
mod pendant;

use clap::Args;
use editor::{Lines, Names, Read};
use lm::cell::{Cell, CellOptions};
use lm::executive::manual::Pendant;
use lm::render;
use lm::session::{Failure, Feed, Session, SessionOptions};
use lm::vm::{FilePolicy, GlobalValue};
use std::cell::RefCell;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::rc::Rc;
use std::sync::{Arc, Mutex};

#[derive(Args)]
pub struct ReplArgs {
    /// the cell file (robots, tools, objects; cell.md); default
    /// models/cells/default.toml
    #[arg(long, value_name = "CELL")]
    cell: Option<PathBuf>,
    /// the seed of every random draw; default the cell's [executive] seed
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
    /// the executive-time budget of the session's program [s]
    #[arg(long, value_name = "S", default_value_t = 3600.0)]
    max_time: f64,
    /// the folder where relative file paths are taken (default: the
    /// working directory)
    #[arg(long = "files", value_name = "DIR")]
    files_dir: Option<PathBuf>,
    /// let the program open files anywhere
    #[arg(long)]
    allow_any_path: bool,
}

const HELP: &str = "\
Type declarations and statements: each runs as soon as it is complete (a
block goes on over several lines until it is closed). Commands:
  :vars           the session's variables and their values
  :show NAME      one variable, or the value of any expression
  :where          every robot's joints and ROBOT(i), and the clock
  :undo           back to the state before the last statement (variables,
                  robots, tools, objects, links, clock)
  :teach [N]      record ROBOT(N) (default 1) as `DEPLACER ROBOT A TRSF(…)`
  :load FILE      type the declarations and statements of FILE (a saved
                  session's PROGRAMME too)
  :save FILE      the statements kept, less those undone, as a program that
                  `lm run` replays to the same state
  :help           this text
  :quit           leave (also Ctrl-D)
MANUEL jogs the robot from the keyboard, one key a line, until RENDRE:";

/// The terminal side of a session.
struct Repl {
    session: Session,
    terminal: bool,
    names: Names,
    /// the lines MANUEL's pendant read during the last run
    keys: Arc<Mutex<Vec<String>>>,
}

pub fn run(args: ReplArgs) -> ExitCode {
    if args.max_time.is_nan() || args.max_time <= 0.0 {
        eprintln!("error: --max-time must be a positive number of seconds");
        return ExitCode::from(2);
    }
    let cell = match Cell::load(
        &crate::default_cell::cell_or_default(args.cell.as_ref()),
        &CellOptions::from_env(),
    ) {
        Ok(c) => {
            for n in &c.notes {
                eprintln!("note: {n}");
            }
            c
        }
        Err(e) => {
            eprint!("{}", render::cell_error(&e));
            return ExitCode::from(1);
        }
    };
    let opts = SessionOptions {
        seed: args.seed,
        max_time: args.max_time,
        files: FilePolicy {
            program_dir: PathBuf::from("."),
            files_dir: args.files_dir.clone(),
            allow_any_path: args.allow_any_path,
            overlay: None,
        },
    };
    let session = match Session::new(cell, opts) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let terminal = std::io::stdin().is_terminal();
    let names: Names = Rc::new(RefCell::new(Vec::new()));
    let mut lines = Lines::open(terminal, Rc::clone(&names));
    let mut repl = Repl {
        session,
        terminal,
        names,
        keys: Arc::default(),
    };
    if terminal {
        println!(
            "lm repl: statements run as they are typed; :help for the commands, :quit to leave"
        );
    }
    loop {
        let prompt = if repl.session.is_pending() {
            "...> "
        } else {
            "lm> "
        };
        let line = match lines.read(prompt) {
            Read::Line(l) => l,
            Read::Interrupted => {
                repl.session.cancel();
                continue;
            }
            Read::Eof => {
                if repl.session.is_pending() {
                    // what was left open is reported where it stops
                    repl.submit();
                }
                break;
            }
        };
        if !repl.session.is_pending() && line.trim_start().starts_with(':') {
            repl.session.note_line(&line);
            if repl.command(line.trim()) == Flow::Quit {
                break;
            }
            continue;
        }
        if repl.session.feed(&line) == Feed::Complete {
            repl.submit();
        }
    }
    lines.close();
    ExitCode::SUCCESS
}

#[derive(PartialEq, Eq)]
enum Flow {
    Go,
    Quit,
}

impl Repl {
    fn pendant(&self) -> Option<Box<dyn Pendant>> {
        Some(Box::new(pendant::KeyPendant::new(
            self.terminal,
            Arc::clone(&self.keys),
        )))
    }

    /// Runs the item typed; its errors on stderr.
    fn submit(&mut self) -> bool {
        let stdout = std::io::stdout();
        let mut out = stdout.lock();
        let mut input = StdinLines::default();
        let pendant = self.pendant();
        let r = self.session.submit(&mut input, &mut out, pendant);
        drop(out);
        // MANUEL's keys are lines of the session too
        let keys = std::mem::take(&mut *self.keys.lock().unwrap_or_else(|p| p.into_inner()));
        for k in keys {
            self.session.note_line(&k);
        }
        self.after(r.map(|_| ()))
    }

    /// Shows a failure; refreshes the completion's names.
    fn after(&mut self, r: Result<(), Failure>) -> bool {
        *self.names.borrow_mut() = self
            .session
            .state()
            .globals
            .iter()
            .map(|g| g.name.clone())
            .collect();
        match r {
            Ok(()) => true,
            Err(f) => {
                self.show_failure(&f);
                false
            }
        }
    }

    fn show_failure(&self, f: &Failure) {
        let sources = self.session.sources();
        let ds = match f {
            Failure::Diagnostics(ds) => ds.clone(),
            Failure::Runtime { diagnostic, .. } => vec![diagnostic.clone()],
        };
        eprint!("{}", render::human(&sources, &ds));
    }

    /// An error of a command, at its line.
    fn command_error(&self, message: &str, help: Option<&str>) {
        let line = self.session.next_line().saturating_sub(1);
        eprintln!("{}:{line}:1: error: {message}", lm::session::REPL_FILE);
        if let Some(h) = help {
            eprintln!("help: {h}");
        }
    }

    fn command(&mut self, line: &str) -> Flow {
        let (word, rest) = line
            .split_once(char::is_whitespace)
            .map_or((line, ""), |(w, r)| (w, r.trim()));
        match word {
            ":quit" | ":q" => return Flow::Quit,
            ":help" => {
                println!("{HELP}\n{}", pendant::KEYS);
            }
            ":vars" => {
                let globals = &self.session.state().globals;
                if globals.is_empty() {
                    println!("(no variables)");
                }
                for g in globals {
                    println!("{}", variable_line(g));
                }
            }
            ":show" if rest.is_empty() => {
                self.command_error(":show takes a name or an expression", Some(":show X"))
            }
            ":show" => self.show(rest),
            ":where" => self.where_(),
            ":undo" => match self.session.undo() {
                Ok(item) => {
                    let first = item.text.lines().find(|l| !l.trim().is_empty());
                    println!("undone: {}", first.unwrap_or("").trim());
                    let _ = self.after(Ok(()));
                }
                Err(e) => self.command_error(&e.to_string(), None),
            },
            ":teach" => {
                let robot = if rest.is_empty() {
                    Ok(1)
                } else {
                    rest.parse::<usize>().map_err(|_| ())
                };
                match robot {
                    Ok(n) if n >= 1 => {
                        let mut out = std::io::stdout().lock();
                        match self.session.teach(n - 1, &mut out) {
                            Ok(text) => {
                                drop(out);
                                println!("taught: {text}");
                            }
                            Err(f) => {
                                drop(out);
                                self.show_failure(&f);
                            }
                        }
                    }
                    _ => self.command_error(
                        &format!("`{rest}` is not a robot number"),
                        Some(":teach, or :teach 2 for ROBOT(2)"),
                    ),
                }
            }
            ":load" if rest.is_empty() => self.command_error(":load takes a file", None),
            ":load" => self.load(Path::new(rest)),
            ":save" if rest.is_empty() => self.command_error(":save takes a file", None),
            ":save" => self.save(Path::new(rest)),
            _ => self.command_error(
                &format!("`{word}` is not a command"),
                Some(":vars :show :where :undo :teach :load :save :help :quit"),
            ),
        }
        let _ = std::io::stdout().flush();
        Flow::Go
    }

    fn show(&mut self, what: &str) {
        let folded = lm::syntax::keywords::fold(what);
        if let Some(g) = self
            .session
            .state()
            .globals
            .iter()
            .find(|g| g.name == folded)
        {
            println!("{}", variable_line(g));
            return;
        }
        match self.session.probe(what) {
            Ok(text) => println!("{what} = {text}"),
            Err(f) => self.show_failure(&f),
        }
    }

    fn where_(&self) {
        let state = self.session.state();
        println!("t = {} s", lm::math::print_real(state.time_s));
        for (i, r) in state.exec.robots.iter().enumerate() {
            let q: Vec<String> = r.q.iter().map(|&x| lm::math::print_real(x)).collect();
            let pose = r.arm.robot_in_station(&r.q);
            println!(
                "robot {} ({}): joints [{}]  ROBOT({}) = {}",
                i + 1,
                r.name,
                q.join(", "),
                i + 1,
                lm::vm::print::trsf(&pose)
            );
        }
    }

    fn save(&self, path: &Path) {
        let text = self.session.program();
        match std::fs::write(path, &text) {
            Ok(()) => println!(
                "saved {} items to {}",
                self.session.items().len(),
                path.display()
            ),
            Err(e) => self.command_error(&format!("cannot write {}: {e}", path.display()), None),
        }
    }

    /// `:load FILE`: its lines typed one by one (a PROGRAMME: the lines
    /// between its heading and DEBUT, then those up to its last FIN).
    fn load(&mut self, path: &Path) {
        let text = match std::fs::read_to_string(path) {
            Ok(t) => t,
            Err(e) => {
                return self.command_error(&format!("cannot read {}: {e}", path.display()), None)
            }
        };
        let lines: Vec<&str> = text.lines().collect();
        for l in program_lines(&lines) {
            if self.session.feed(l) == Feed::Complete && !self.submit() {
                eprintln!("note: :load stopped at the first error");
                self.session.cancel();
                return;
            }
        }
        if self.session.is_pending() {
            self.submit();
        }
    }
}

/// The lines of a file to type: a PROGRAMME's declarations and body (its
/// heading, DEBUT and last FIN left out), or the whole file.
fn program_lines<'a>(lines: &[&'a str]) -> Vec<&'a str> {
    let up = |l: &str| lm::syntax::keywords::fold(l.trim());
    let head = lines
        .iter()
        .position(|l| up(l).starts_with("PROGRAMME ") || up(l).starts_with("PROGRAM "));
    let debut = lines
        .iter()
        .position(|l| matches!(up(l).as_str(), "DEBUT" | "BEGIN"));
    let fin = lines
        .iter()
        .rposition(|l| matches!(up(l).as_str(), "FIN;" | "END;" | "FIN" | "END"));
    match (head, debut, fin) {
        (Some(h), Some(d), Some(f)) if h < d && d < f => lines[h + 1..d]
            .iter()
            .chain(&lines[d + 1..f])
            .copied()
            .collect(),
        _ => lines.to_vec(),
    }
}

/// `NAME : TYPE = value` (arrays: their elements).
fn variable_line(g: &GlobalValue) -> String {
    let shown = |v: &Option<String>| v.clone().unwrap_or_else(|| "(unassigned)".into());
    let ty = g.ty.keyword();
    if g.dims.is_empty() {
        let v = g.values.first().map_or("(unassigned)".into(), shown);
        format!("{} : {ty} = {v}", g.name)
    } else {
        let dims: Vec<String> = g.dims.iter().map(u32::to_string).collect();
        let n: u32 = g.dims.iter().product();
        let mut vs: Vec<String> = g.values.iter().map(shown).collect();
        if (vs.len() as u32) < n {
            vs.push("…".into());
        }
        format!(
            "{} : TABLEAU({}) {ty} = [{}]",
            g.name,
            dims.join(","),
            vs.join(", ")
        )
    }
}

/// Standard input for LIRE, a line at a time, taking std's lock only while
/// it reads: MANUEL's pendant reads the same input during the run.
#[derive(Default)]
struct StdinLines {
    line: Vec<u8>,
    pos: usize,
}

impl std::io::Read for StdinLines {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        use std::io::BufRead;
        let avail = self.fill_buf()?;
        let n = avail.len().min(buf.len());
        buf[..n].copy_from_slice(&avail[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl std::io::BufRead for StdinLines {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        if self.pos >= self.line.len() {
            self.line.clear();
            self.pos = 0;
            std::io::stdin().lock().read_until(b'\n', &mut self.line)?;
        }
        Ok(&self.line[self.pos..])
    }

    fn consume(&mut self, n: usize) {
        self.pos = (self.pos + n).min(self.line.len());
    }
}
