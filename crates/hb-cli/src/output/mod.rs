//! Presenting results: a neutral [`report::SolveReport`] built once from a solution, and its
//! renderings as a readable table, as JSON (the keys of docs/cli.md) and as tidy CSV; the
//! same for a continuation branch in [`branch`].

pub mod branch;
pub mod csv;
pub mod json;
pub mod map_file;
pub mod modes;
pub mod plots;
pub mod report;
pub mod simulation;
pub mod stream;
pub mod sweep;
pub mod sweep_resume;
pub mod table;
pub mod target;
pub mod track;

use std::path::Path;

use hb_cli::error::CliError;

/// The formats `--out FILE` can write, by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutFormat {
    /// `.json`: the object `--json` prints.
    Json,
    /// `.csv`: a tidy table.
    Csv,
}

impl OutFormat {
    /// The format of `path` by its extension, or a usage error.
    pub fn of(path: &Path) -> Result<Self, CliError> {
        match extension(path).as_deref() {
            Some("json") => Ok(OutFormat::Json),
            Some("csv") => Ok(OutFormat::Csv),
            _ => Err(CliError::Usage(format!(
                "--out {}: expected a file ending in .json or .csv",
                path.display()
            ))),
        }
    }
}

/// The extension of `path`, lower case.
fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
}

/// Writes `contents` to `path` through a temporary file beside it (`.NAME.PID.tmp`) renamed
/// into place: `path` is either its old self or the complete new contents, never torn, even
/// if the process is killed while writing.
pub fn write_file(path: &Path, contents: &str) -> Result<(), CliError> {
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.{}.tmp", std::process::id()));
    let result = std::fs::write(&tmp, contents)
        .map_err(CliError::writing_temporary(&tmp, path))
        .and_then(|()| std::fs::rename(&tmp, path).map_err(CliError::writing(path)));
    if result.is_err() {
        // Best effort: the temporary file may not exist at all.
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Set by an embedding that takes results from `--out FILE.json` instead of stdout (the
/// Python module): [`print_stdout`] then prints nothing.
pub static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Writes `text` to stdout (unless [`QUIET`]); a closed pipe (`hb ... | head`) is not an
/// error.
pub fn print_stdout(text: &str) -> Result<(), CliError> {
    use std::io::Write;
    if QUIET.load(std::sync::atomic::Ordering::Relaxed) {
        return Ok(());
    }
    let mut stdout = std::io::stdout().lock();
    match stdout
        .write_all(text.as_bytes())
        .and_then(|()| stdout.flush())
    {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(CliError::Write {
            path: "<stdout>".into(),
            target: None,
            source: e,
        }),
        _ => Ok(()),
    }
}

/// The image formats `--plot FILE` names, by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlotFormat {
    /// `.svg`.
    Svg,
    /// `.png`.
    Png,
}

impl PlotFormat {
    /// The format of `path` by its extension, or a usage error.
    pub fn of(path: &Path) -> Result<Self, CliError> {
        match extension(path).as_deref() {
            Some("svg") => Ok(PlotFormat::Svg),
            Some("png") => Ok(PlotFormat::Png),
            _ => Err(CliError::Usage(format!(
                "--plot {}: expected a file ending in .svg or .png",
                path.display()
            ))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_file_replaces_a_file_whole_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("hb-write-file-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("result.json");
        write_file(&path, "old contents, longer than the new ones").unwrap();
        write_file(&path, "new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("result.json")]);
        // A directory that does not exist: an error naming the temporary file that failed
        // and the output it was for, nothing left behind.
        let missing = dir.join("no-such-dir").join("r.json");
        let e = write_file(&missing, "x").unwrap_err();
        assert_eq!(e.exit_code(), hb_cli::error::EXIT_BAD_INPUT);
        let e = e.to_string();
        assert!(
            e.contains(&format!(
                ".r.json.{}.tmp` (the temporary file for `",
                std::process::id()
            )) && e.contains("r.json`)"),
            "{e}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
