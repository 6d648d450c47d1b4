//! Where `lm repl` reads its lines: the line editor on a terminal
//! (rustyline: editing, history, completion of the keywords of both tables
//! and of the session's names), else standard input line by line.

use rustyline::completion::Completer;
use rustyline::highlight::Highlighter;
use rustyline::hint::Hinter;
use rustyline::history::FileHistory;
use rustyline::validate::Validator;
use rustyline::{Context, Editor, Helper};
use std::cell::RefCell;
use std::io::BufRead;
use std::path::PathBuf;
use std::rc::Rc;

/// One read.
pub enum Read {
    Line(String),
    /// Ctrl-C at the prompt: the item being typed is dropped
    Interrupted,
    Eof,
}

/// The names the completion offers beyond the keywords (the session's
/// variables), updated by the REPL after each item.
pub type Names = Rc<RefCell<Vec<String>>>;

pub enum Lines {
    Editor {
        editor: Box<Editor<Completion, FileHistory>>,
        history: Option<PathBuf>,
    },
    Stdin,
}

/// The history file: `LM_REPL_HISTORY` if set (empty: none), else
/// `$XDG_DATA_HOME/lm/repl_history`, else `~/.local/share/lm/repl_history`;
/// never in the working tree.
fn history_path() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("LM_REPL_HISTORY") {
        return (!p.is_empty()).then(|| PathBuf::from(p));
    }
    let data = std::env::var_os("XDG_DATA_HOME")
        .filter(|d| !d.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".local/share")))?;
    Some(data.join("lm").join("repl_history"))
}

impl Lines {
    /// The line editor when standard input is a terminal, else plain lines.
    pub fn open(terminal: bool, names: Names) -> Lines {
        if !terminal {
            return Lines::Stdin;
        }
        let config = rustyline::Config::builder()
            .auto_add_history(true)
            .max_history_size(1000)
            .map(|b| b.build())
            .unwrap_or_default();
        let Ok(mut editor) = Editor::<Completion, FileHistory>::with_config(config) else {
            return Lines::Stdin;
        };
        editor.set_helper(Some(Completion { names }));
        let history = history_path();
        if let Some(h) = &history {
            // a first session has none yet
            let _ = editor.load_history(h);
        }
        Lines::Editor {
            editor: Box::new(editor),
            history,
        }
    }

    pub fn read(&mut self, prompt: &str) -> Read {
        match self {
            Lines::Editor { editor, .. } => match editor.readline(prompt) {
                Ok(l) => Read::Line(l),
                Err(rustyline::error::ReadlineError::Interrupted) => Read::Interrupted,
                Err(_) => Read::Eof,
            },
            Lines::Stdin => {
                let mut l = String::new();
                match std::io::stdin().lock().read_line(&mut l) {
                    Ok(0) | Err(_) => Read::Eof,
                    Ok(_) => Read::Line(l.trim_end_matches(['\n', '\r']).to_string()),
                }
            }
        }
    }

    /// Writes the history back (at the end of the session).
    pub fn close(&mut self) {
        if let Lines::Editor {
            editor,
            history: Some(h),
        } = self
        {
            if let Some(dir) = h.parent() {
                let _ = std::fs::create_dir_all(dir);
            }
            if let Err(e) = editor.save_history(h) {
                eprintln!("note: the history was not saved to {}: {e}", h.display());
            }
        }
    }
}

/// Completes the word before the cursor: keywords (French and English),
/// the session's names and the REPL's commands.
pub struct Completion {
    names: Names,
}

const COMMANDS: [&str; 9] = [
    ":undo", ":vars", ":show", ":where", ":teach", ":load", ":save", ":help", ":quit",
];

impl Completer for Completion {
    type Candidate = String;

    fn complete(
        &self,
        line: &str,
        pos: usize,
        _: &Context<'_>,
    ) -> rustyline::Result<(usize, Vec<String>)> {
        let before = &line[..pos];
        let start = before
            .rfind(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
            .map_or(0, |i| {
                i + before[i..].chars().next().map_or(1, char::len_utf8)
            });
        let word = &before[start..];
        if word.is_empty() {
            return Ok((start, Vec::new()));
        }
        let mut out: Vec<String> = if word.starts_with(':') {
            COMMANDS
                .iter()
                .filter(|c| c.starts_with(word))
                .map(|c| c.to_string())
                .collect()
        } else {
            let upper = word.to_uppercase();
            let names = self.names.borrow();
            lm::syntax::keywords::spellings()
                .map(|(w, _)| w.to_string())
                .chain(names.iter().cloned())
                .filter(|w| w.starts_with(&upper))
                .collect()
        };
        out.sort();
        out.dedup();
        Ok((start, out))
    }
}

impl Hinter for Completion {
    type Hint = String;
}
impl Highlighter for Completion {}
impl Validator for Completion {}
impl Helper for Completion {}
