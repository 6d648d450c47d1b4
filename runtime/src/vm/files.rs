//! FICHIER variables: where their paths lead, the confinement of file
//! access to the program's folder and the `--files` folder (lm.md §3), and
//! the reading of values as ECRIRE printed them.

use super::error::ErrorKind;
use crate::lme::object::{FileDecl, FileDir};
use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Component, Path, PathBuf};

/// Where a program may open files.
#[derive(Clone, Debug, Default)]
pub struct FilePolicy {
    /// the folder of the program's source (or executable)
    pub program_dir: PathBuf,
    /// `--files DIR`: relative paths are taken there
    pub files_dir: Option<PathBuf>,
    /// `--allow-any-path`
    pub allow_any_path: bool,
    /// A run's own folder laid over the others (`lm validate`: parallel
    /// runs of one program must not share the files they write): every
    /// file written goes there, and a file read is taken there first, then
    /// where the paths are taken without it.
    pub overlay: Option<PathBuf>,
}

impl FilePolicy {
    /// The file `path` names for reading, or an error when the policy
    /// forbids it.
    pub fn resolve(&self, path: &str) -> Result<PathBuf, ErrorKind> {
        // an overlay not made yet holds nothing
        if self.overlay.as_ref().is_some_and(|d| d.is_dir()) {
            if let Some(o) = self.overlaid(path)? {
                if fs::symlink_metadata(&o).is_ok() {
                    return self.regular(path, o);
                }
            }
        }
        let full = self.resolve_path(path)?;
        self.regular(path, full)
    }

    /// The file `path` names for writing: in the overlay when there is one
    /// (made, if it is not yet, inside its existing parent).
    pub fn resolve_write(&self, path: &str) -> Result<PathBuf, ErrorKind> {
        if let Some(d) = &self.overlay {
            match fs::create_dir(d) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(e) => return Err(io_err(path, e)),
            }
        }
        match self.overlaid(path)? {
            Some(o) => self.regular(path, o),
            None => self.resolve(path),
        }
    }

    /// `path` in the overlay (confined like any path: the overlay is the
    /// run's own root).
    fn overlaid(&self, path: &str) -> Result<Option<PathBuf>, ErrorKind> {
        let Some(dir) = &self.overlay else {
            return Ok(None);
        };
        let inner = FilePolicy {
            program_dir: dir.clone(),
            files_dir: None,
            allow_any_path: false,
            overlay: None,
        };
        inner.resolve_path(path).map(Some)
    }

    fn regular(&self, path: &str, full: PathBuf) -> Result<PathBuf, ErrorKind> {
        // A FIFO or a device would be opened for a wait (or an endless
        // read): only regular files, and paths not there yet, are taken.
        if let Ok(meta) = fs::metadata(&full) {
            if !meta.is_file() {
                return Err(ErrorKind::FileIo {
                    path: path.to_string(),
                    reason: "not a regular file (directories, FIFOs and devices are refused)"
                        .to_string(),
                });
            }
        }
        Ok(full)
    }

    fn resolve_path(&self, path: &str) -> Result<PathBuf, ErrorKind> {
        let forbidden = || ErrorKind::ForbiddenPath {
            path: path.to_string(),
        };
        let p = Path::new(path);
        let base = self.files_dir.as_ref().unwrap_or(&self.program_dir);
        if self.allow_any_path {
            return Ok(if p.is_absolute() {
                p.to_path_buf()
            } else {
                base.join(p)
            });
        }
        if p.is_absolute()
            || p.components()
                .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir))
        {
            return Err(forbidden());
        }
        let full = base.join(p);
        // Through a link: the deepest existing ancestor must stay inside a
        // root. "Existing" is the entry itself (lstat), so a dangling link
        // is where the walk stops, and its canonical path (none) refuses
        // it: a write through it would create a file outside.
        let mut existing = full.clone();
        while fs::symlink_metadata(&existing).is_err() {
            if !existing.pop() {
                return Err(forbidden());
            }
        }
        let real = existing.canonicalize().map_err(|_| forbidden())?;
        let roots = [Some(&self.program_dir), self.files_dir.as_ref()];
        let inside = roots.iter().flatten().any(|r| {
            r.canonicalize()
                .map(|root| real.starts_with(root))
                .unwrap_or(false)
        });
        if inside {
            Ok(full)
        } else {
            Err(forbidden())
        }
    }
}

/// Creates (or empties) the file at `path` for writing without following
/// a final symbolic link (`O_NOFOLLOW`): a link put there after the path
/// was checked cannot send the write elsewhere. A link is an error
/// ("a symbolic link: refused").
pub fn create_no_follow(path: &Path) -> std::io::Result<fs::File> {
    use std::os::unix::fs::OpenOptionsExt;
    fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(true)
        .custom_flags(libc::O_NOFOLLOW)
        .open(path)
        .map_err(|e| match e.raw_os_error() {
            Some(libc::ELOOP) => {
                std::io::Error::other("it is a symbolic link (refused: a write would follow it)")
            }
            _ => e,
        })
}

/// Why a value could not be read.
#[derive(Debug, Clone, PartialEq)]
pub enum InputError {
    End {
        line: u32,
    },
    Bad {
        line: u32,
        expected: &'static str,
        found: String,
    },
}

/// A cursor over text being read by LIRE; more text can be fed as it comes
/// (standard input, line by line).
#[derive(Debug, Default, Clone)]
pub struct Scanner {
    text: String,
    pos: usize,
    /// 1-based line of the cursor
    pub line: u32,
}

/// A source of more text for a scanner: `None` at the end.
pub type More<'a> = &'a mut dyn FnMut() -> Option<String>;

fn is_sep(c: char) -> bool {
    c.is_whitespace() || c == ','
}

impl Scanner {
    pub fn new(text: String) -> Scanner {
        Scanner {
            text,
            pos: 0,
            line: 1,
        }
    }

    /// Skips separators; false at the end of all input.
    fn skip(&mut self, more: More) -> bool {
        loop {
            while let Some(c) = self.text[self.pos..].chars().next() {
                if !is_sep(c) {
                    return true;
                }
                if c == '\n' {
                    self.line += 1;
                }
                self.pos += c.len_utf8();
            }
            match more() {
                Some(t) => {
                    self.text.drain(..self.pos);
                    self.pos = 0;
                    self.text.push_str(&t);
                }
                None => return false,
            }
        }
    }

    pub fn at_end(&mut self, more: More) -> bool {
        !self.skip(more)
    }

    fn word(&mut self, more: More) -> Result<String, InputError> {
        if !self.skip(more) {
            return Err(InputError::End { line: self.line });
        }
        let rest = &self.text[self.pos..];
        let n = rest
            .find(|c: char| is_sep(c) || c == '(' || c == ')')
            .unwrap_or(rest.len());
        let n = if n == 0 {
            rest.chars().next().map_or(0, |c| c.len_utf8())
        } else {
            n
        };
        let w = rest[..n].to_string();
        self.pos += n;
        Ok(w)
    }

    fn bad(&self, expected: &'static str, found: String) -> InputError {
        InputError::Bad {
            line: self.line,
            expected,
            found,
        }
    }

    pub fn read_int(&mut self, more: More) -> Result<i64, InputError> {
        let w = self.word(more)?;
        w.parse::<i64>()
            .ok()
            .ok_or_else(|| self.bad("an ENTIER", w))
    }

    pub fn read_real(&mut self, more: More) -> Result<f64, InputError> {
        let w = self.word(more)?;
        let ok = w.chars().all(|c| c.is_ascii_digit() || "+-.eE".contains(c))
            && w.chars().any(|c| c.is_ascii_digit());
        match w.parse::<f64>() {
            Ok(x) if ok && x.is_finite() => Ok(x),
            _ => Err(self.bad("a REEL", w)),
        }
    }

    pub fn read_bool(&mut self, more: More) -> Result<bool, InputError> {
        let w = self.word(more)?;
        match w.to_uppercase().as_str() {
            "VRAI" | "TRUE" => Ok(true),
            "FAUX" | "FALSE" => Ok(false),
            _ => Err(self.bad("VRAI or FAUX", w)),
        }
    }

    fn literal(
        &mut self,
        more: More,
        head: &'static str,
        n: usize,
        expected: &'static str,
    ) -> Result<Vec<f64>, InputError> {
        let w = self.word(more)?;
        if !w.eq_ignore_ascii_case(head) {
            return Err(self.bad(expected, w));
        }
        let open = self.word(more)?;
        if open != "(" {
            return Err(self.bad(expected, open));
        }
        let mut v = Vec::with_capacity(n);
        for _ in 0..n {
            v.push(self.read_real(more)?);
        }
        let close = self.word(more)?;
        if close != ")" {
            return Err(self.bad(expected, close));
        }
        Ok(v)
    }

    pub fn read_vect(&mut self, more: More) -> Result<[f64; 3], InputError> {
        let v = self.literal(more, "VECT", 3, "VECT(x,y,z)")?;
        Ok([v[0], v[1], v[2]])
    }

    pub fn read_trsf(&mut self, more: More) -> Result<[f64; 6], InputError> {
        let v = self.literal(more, "TRSF", 6, "TRSF(x,y,z,psi,theta,phi)")?;
        Ok([v[0], v[1], v[2], v[3], v[4], v[5]])
    }

    pub fn rewind(&mut self) {
        self.pos = 0;
        self.line = 1;
    }
}

enum State {
    Closed,
    Reading(Scanner),
    Writing(BufWriter<fs::File>),
}

/// One FICHIER variable during a run.
pub struct FileSlot {
    pub decl: FileDecl,
    state: State,
}

fn io_err(path: &str, e: std::io::Error) -> ErrorKind {
    ErrorKind::FileIo {
        path: path.to_string(),
        reason: e.to_string(),
    }
}

impl FileSlot {
    pub fn new(decl: FileDecl) -> FileSlot {
        FileSlot {
            decl,
            state: State::Closed,
        }
    }

    /// Writes one line; the file is opened (emptied) on its first write.
    pub fn write_line(&mut self, policy: &FilePolicy, line: &[u8]) -> Result<(), ErrorKind> {
        if self.decl.dir == FileDir::Input {
            return Err(ErrorKind::FileDirection {
                file: self.decl.name.clone(),
                dir: "ENTREE",
                action: "written",
            });
        }
        if !matches!(self.state, State::Writing(_)) {
            let path = policy.resolve_write(&self.decl.path)?;
            // confined: the path was checked, and no link swapped in since
            // may lead the write out (--allow-any-path follows links)
            let f = match policy.allow_any_path {
                true => fs::File::create(&path),
                false => create_no_follow(&path),
            }
            .map_err(|e| io_err(&self.decl.path, e))?;
            self.state = State::Writing(BufWriter::new(f));
        }
        if let State::Writing(w) = &mut self.state {
            w.write_all(line)
                .and_then(|_| w.write_all(b"\n"))
                .map_err(|e| io_err(&self.decl.path, e))?;
        }
        Ok(())
    }

    /// The scanner of the file, opened for reading on first use.
    pub fn reader(&mut self, policy: &FilePolicy) -> Result<&mut Scanner, ErrorKind> {
        if self.decl.dir == FileDir::Output {
            return Err(ErrorKind::FileDirection {
                file: self.decl.name.clone(),
                dir: "SORTIE",
                action: "read",
            });
        }
        if !matches!(self.state, State::Reading(_)) {
            self.close()?;
            let path = policy.resolve(&self.decl.path)?;
            if !path.exists() {
                let shown = path.strip_prefix(".").unwrap_or(&path);
                return Err(ErrorKind::MissingInput {
                    path: shown.display().to_string(),
                });
            }
            let text = fs::read_to_string(&path).map_err(|e| io_err(&self.decl.path, e))?;
            self.state = State::Reading(Scanner::new(text));
        }
        match &mut self.state {
            State::Reading(s) => Ok(s),
            _ => Err(super::error::corrupt("file state")),
        }
    }

    /// REWIND: a file being read starts again from its beginning; a file
    /// being written is closed, and the next ECRIRE empties it again.
    pub fn rewind(&mut self) -> Result<(), ErrorKind> {
        match &mut self.state {
            State::Reading(s) => {
                s.rewind();
                Ok(())
            }
            _ => self.close(),
        }
    }

    pub fn close(&mut self) -> Result<(), ErrorKind> {
        if let State::Writing(w) = &mut self.state {
            w.flush().map_err(|e| io_err(&self.decl.path, e))?;
        }
        self.state = State::Closed;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn create_no_follow_refuses_a_link_and_leaves_its_target() {
        let d = tempfile::tempdir().unwrap();
        let target = d.path().join("target.txt");
        fs::write(&target, "KEEP").unwrap();
        let link = d.path().join("link.txt");
        std::os::unix::fs::symlink(&target, &link).unwrap();
        let e = create_no_follow(&link).unwrap_err();
        assert!(e.to_string().contains("it is a symbolic link"), "{e}");
        assert_eq!(fs::read_to_string(&target).unwrap(), "KEEP");
        // a dangling link is not followed to create its target either
        let gone = d.path().join("gone.txt");
        let dangling = d.path().join("dangling.txt");
        std::os::unix::fs::symlink(&gone, &dangling).unwrap();
        assert!(create_no_follow(&dangling).is_err());
        assert!(!gone.exists());
        // a plain file is created, then emptied
        let plain = d.path().join("plain.txt");
        create_no_follow(&plain).unwrap().write_all(b"x").unwrap();
        create_no_follow(&plain).unwrap();
        assert_eq!(fs::read_to_string(&plain).unwrap(), "");
    }

    #[test]
    fn scanner_reads_printed_forms() {
        let mut s = Scanner::new("12, -3.5 VRAI\nVECT(1.,2.,3.) TRSF(1,2,3,0.,0.,3.25)".into());
        let mut none = || None;
        assert_eq!(s.read_int(&mut none), Ok(12));
        assert_eq!(s.read_real(&mut none), Ok(-3.5));
        assert_eq!(s.read_bool(&mut none), Ok(true));
        assert_eq!(s.read_vect(&mut none), Ok([1.0, 2.0, 3.0]));
        assert_eq!(s.line, 2);
        assert_eq!(s.read_trsf(&mut none).unwrap()[5], 3.25);
        assert!(s.at_end(&mut none));
        assert_eq!(s.read_int(&mut none), Err(InputError::End { line: 2 }));
    }

    #[test]
    fn wrong_values_are_named() {
        let mut s = Scanner::new("1.5".into());
        let mut none = || None;
        assert!(matches!(
            s.read_int(&mut none),
            Err(InputError::Bad {
                expected: "an ENTIER",
                ..
            })
        ));
    }

    #[test]
    fn paths_are_confined() {
        let dir = std::env::temp_dir().join(format!("lm-files-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let p = FilePolicy {
            program_dir: dir.clone(),
            ..FilePolicy::default()
        };
        assert!(p.resolve("data.txt").is_ok());
        assert!(p.resolve("sub/data.txt").is_ok());
        assert!(p.resolve("../x").is_err());
        assert!(p.resolve("/etc/passwd").is_err());
        #[cfg(unix)]
        {
            let link = dir.join("out");
            let _ = fs::remove_file(&link);
            std::os::unix::fs::symlink("/tmp", &link).unwrap();
            assert!(p.resolve("out/x").is_err());
        }
        let any = FilePolicy {
            allow_any_path: true,
            ..p
        };
        assert!(any.resolve("/etc/passwd").is_ok());
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn an_overlay_takes_the_writes_and_is_read_first() {
        let base = std::env::temp_dir().join(format!("lm-overlay-{}", std::process::id()));
        let (prog, over) = (base.join("prog"), base.join("over"));
        fs::create_dir_all(&prog).unwrap();
        let _ = fs::remove_dir_all(&over);
        fs::write(prog.join("in.txt"), "1").unwrap();
        let p = FilePolicy {
            program_dir: prog.clone(),
            overlay: Some(over.clone()),
            ..FilePolicy::default()
        };
        // the overlay is made at the first write
        assert_eq!(p.resolve("in.txt").unwrap(), prog.join("in.txt"));
        assert!(!over.exists());
        assert_eq!(p.resolve_write("in.txt").unwrap(), over.join("in.txt"));
        assert!(over.is_dir());
        fs::write(over.join("in.txt"), "2").unwrap();
        assert_eq!(p.resolve("in.txt").unwrap(), over.join("in.txt"));
        assert!(p.resolve_write("../x").is_err());
        let _ = fs::remove_dir_all(&base);
    }
}
