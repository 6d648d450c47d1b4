//! `lm run --checkpoint FILE` and `--resume FILE` (LM-EX): the binary's
//! side of `lm::executive::checkpoint` — the fingerprint of what the run is
//! made of, reading a checkpoint with its errors as `FILE:LINE:COL: error:`,
//! and the run's doors (standard streams, process channels, the terminal
//! pendant) put behind the session.

use lm::cell::Cell;
use lm::executive::channel::{ChannelInfo, Process};
use lm::executive::checkpoint::{
    debug_hash, Checkpoint, FileHash, Fingerprint, LoggedDevice, NamedHash, Session, Settings,
};
use lm::executive::Executive;
use lm::hash::fnv1a_64;
use lm::lme::Executable;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The options of the run that shape its simulation.
pub struct RunSettings<'a> {
    pub seed: u64,
    pub cycles: Option<u64>,
    pub max_time: f64,
    pub warn_collisions: bool,
    pub files_dir: Option<&'a Path>,
    pub allow_any_path: bool,
}

/// Reads the checkpoint at `path`; `Err` is the message to print.
pub fn load(path: &Path) -> Result<Checkpoint, String> {
    let bytes = std::fs::read(path)
        .map_err(|e| format!("{}: error: cannot read the checkpoint: {e}", path.display()))?;
    Checkpoint::read(&bytes).map_err(|e| {
        let (line, col) = e.position();
        format!("{}:{line}:{col}: error: {e}", path.display())
    })
}

/// The fingerprint of a run of `files` (read again: their bytes), linked
/// as `exe`, in `cell` (its file `cell_file`), with `settings`.
pub fn fingerprint(
    files: &[PathBuf],
    exe: &Executable,
    cell_file: &Path,
    cell: &Cell,
    settings: &RunSettings,
) -> Result<Fingerprint, String> {
    let hash_file = |p: &Path| -> Result<FileHash, String> {
        let bytes =
            std::fs::read(p).map_err(|e| format!("{}: error: cannot read: {e}", p.display()))?;
        Ok(FileHash {
            path: p.display().to_string(),
            fnv64: fnv1a_64(&bytes),
        })
    };
    Ok(Fingerprint {
        files: files
            .iter()
            .map(|f| hash_file(f))
            .collect::<Result<_, _>>()?,
        program: fnv1a_64(&lm::lme::codec::write_executable(exe)),
        cell: hash_file(cell_file)?,
        robots: cell
            .robots
            .iter()
            .map(|r| NamedHash {
                name: r.name.clone(),
                fnv64: debug_hash(r),
            })
            .collect(),
        objects: cell
            .objects
            .iter()
            .map(|o| NamedHash {
                name: o.name.clone(),
                fnv64: debug_hash(o),
            })
            .collect(),
        settings: Settings {
            seed: settings.seed,
            cycles: settings.cycles,
            max_time: settings.max_time,
            collisions: if settings.warn_collisions {
                "warn"
            } else {
                "error"
            }
            .into(),
            files_dir: settings.files_dir.map(|d| d.display().to_string()),
            allow_any_path: settings.allow_any_path,
        },
    })
}

/// Puts the channels served by a process behind `session`: their reads
/// logged, and replayed before the resume point (the process not asked).
pub fn log_process_channels(exec: &mut Executive, cell: &Cell, session: &Arc<Session>) {
    // a process's program and arguments, and the channels it serves
    type Command<'a> = (&'a (PathBuf, Vec<String>), Vec<ChannelInfo>);
    let mut commands: Vec<Command> = Vec::new();
    for c in &cell.channels {
        let Some(cmd) = &c.command else { continue };
        let info = ChannelInfo {
            number: c.number as i64,
            name: c.name.clone(),
            kind: c.kind,
        };
        match commands.iter_mut().find(|(k, _)| *k == cmd) {
            Some((_, infos)) => infos.push(info),
            None => commands.push((cmd, vec![info])),
        }
    }
    for ((program, args), infos) in commands {
        let process = Box::new(Process::new(program.clone(), args.clone()));
        exec.channels.add(
            infos,
            Box::new(LoggedDevice::new(process, Arc::clone(session))),
        );
    }
}
