//! The files a command writes, claimed before any work: `--out`, `--plot` and the journal
//! beside `hb continue --out FILE`.
//!
//! Three rules, one place:
//! - A symbolic link is written through: `--out link.csv` replaces (or streams into) the file
//!   the link points to, through a temporary file beside that file, and the link stays. Every
//!   command and every way of writing (streamed, whole) follows the link the same way, because
//!   the paths are resolved here once and the commands only see the resolved ones.
//! - An output that is one of the command's inputs (the spec, a shard given to `hb merge`),
//!   also through a link or a hard link, is refused (exit 2): writing it would destroy the
//!   input.
//! - Each output is locked: an advisory lock on `.NAME.lock` beside it, held until the process
//!   ends. A second run writing the same file is refused (exit 2) instead of interleaving
//!   its rows with the first one's. The lock file stays behind (removing it would race with a
//!   run that just opened it); it is empty and can be deleted when no run is going.

use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};

use fs4::fs_std::FileExt;

use crate::cli::GlobalArgs;
use crate::journal;
use hb_cli::error::CliError;

/// The locks of a command's outputs, released when dropped (at the end of the process).
pub struct Claimed {
    _locks: Vec<File>,
}

/// `path` with a symbolic link followed to the file it names (which may not exist yet).
fn resolve(path: &Path) -> PathBuf {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(path).unwrap_or_else(|_| {
            // A dangling link: the file it names is created.
            match std::fs::read_link(path) {
                Ok(target) => path.parent().map_or(target.clone(), |d| d.join(&target)),
                Err(_) => path.to_path_buf(),
            }
        }),
        _ => path.to_path_buf(),
    }
}

/// Whether `a` and `b` are the same existing file (links followed, hard links included).
fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => {
            #[cfg(unix)]
            {
                use std::os::unix::fs::MetadataExt;
                x.dev() == y.dev() && x.ino() == y.ino()
            }
            #[cfg(not(unix))]
            {
                let _ = (x, y);
                std::fs::canonicalize(a).ok() == std::fs::canonicalize(b).ok()
            }
        }
        _ => false,
    }
}

/// The lock file of `path`: `.NAME.lock` beside it.
fn lock_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.lock"))
}

/// Takes the lock of `path`, or says that another run holds it.
fn lock(path: &Path, flag: &str) -> Result<File, CliError> {
    let at = lock_path(path);
    let file = OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&at)
        .map_err(CliError::writing(&at))?;
    match FileExt::try_lock_exclusive(&file) {
        Ok(true) => Ok(file),
        Ok(false) => Err(CliError::Usage(format!(
            "{flag} {}: another hb run is writing this file (it holds the lock `{}`); wait \
             for it to finish, or choose another {flag}",
            path.display(),
            at.display()
        ))),
        Err(source) => Err(CliError::Write {
            path: at.display().to_string(),
            target: None,
            source,
        }),
    }
}

/// Resolves `--out` and `--plot` in `g` (links followed), refuses an output that is one of
/// `inputs`, and locks each output.
pub fn claim(g: &mut GlobalArgs, inputs: &[&Path]) -> Result<Claimed, CliError> {
    // Extensions first, so that a refused name leaves no lock file behind.
    super::check_files(g)?;
    let mut locks = Vec::new();
    for (slot, flag) in [(&mut g.out, "--out"), (&mut g.plot, "--plot")] {
        let Some(path) = slot.as_mut() else { continue };
        *path = resolve(path);
        let written = [path.clone(), journal::path_for(path)];
        for w in &written {
            if let Some(input) = inputs.iter().find(|i| same_file(i, w)) {
                return Err(CliError::Usage(format!(
                    "{flag} {}: `{}` is an input of this command (the same file as `{}`); \
                     writing it would destroy it: choose another {flag}",
                    path.display(),
                    w.display(),
                    input.display()
                )));
            }
        }
        locks.push(lock(path, flag)?);
    }
    Ok(Claimed { _locks: locks })
}
