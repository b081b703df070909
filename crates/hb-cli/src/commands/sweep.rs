//! `hb sweep SPEC`: a control map, outputs of the periodic solution over a grid of one or two
//! parameters (`[sweep]`), computed by [`hb_core::branch::sweep::sweep`] with rows in parallel and
//! each point warm-started from its neighbour; `--shard i/n` keeps every n-th row;
//! `--resume` computes only the rows an interrupted run did not finish.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use hb_core::branch::sweep::{sweep_with, SweepPoint, SweepRun};

use crate::cli::{GlobalArgs, SweepArgs};
use crate::commands::{check_files, flags_text, overrides, warn};
use crate::interrupt::{self, Ended};
use crate::journal;
use crate::output::map_file::MapMeta;
use crate::output::stream::StreamFile;
use crate::output::sweep::{self as out, SweepReport};
use crate::output::sweep_resume::{read_done, Done};
use crate::output::{print_stdout, write_file, OutFormat};
use crate::progress::Progress;
use hb_cli::error::CliError;
use hb_cli::load::{load, Purpose};

/// Runs `hb sweep`. Points that do not converge are left empty (a warning counts them); no
/// converged point at all is a numerical failure (exit 1). Ctrl-C stops starting points:
/// the rows finished are written, in grid order, and [`Ended::Interrupted`] (exit 130) says
/// how `--resume` computes the rest.
pub fn run(a: &SweepArgs, g: &GlobalArgs) -> Result<(), Ended> {
    let out_file = check_files(g)?;
    let shard = a.shard.unwrap_or((0, 1));
    let resume_from = match (a.resume, out_file) {
        (false, _) => None,
        (true, Some((path, OutFormat::Csv))) => Some(path),
        (true, _) => {
            return Err(CliError::Usage(
                "--resume needs --out FILE.csv: the map file of the run to resume".into(),
            )
            .into())
        }
    };
    let loaded = load(&a.spec, &overrides(g), Purpose::Sweep)?;
    warn(&loaded.warnings);
    let Some(spec) = loaded.sweep.clone() else {
        return Err(CliError::Usage(format!(
            "{}: `hb sweep` needs a [sweep] section",
            loaded.source.name
        ))
        .into());
    };
    let problem = loaded.problem()?;
    let rows = spec.rows.clone();
    let columns = spec.columns.clone();
    let two = columns.is_some();
    let header = out::csv_header(&rows, columns.as_ref(), &spec.output_names);
    let meta = MapMeta {
        fingerprint: journal::fingerprint(&loaded.source.text, &flags_text(g)),
        rows: rows.axis.values.len(),
        columns: columns.as_ref().map_or(1, |c| c.axis.values.len()),
        shard,
    };
    interrupt::catch();

    let done = match resume_from {
        Some(path) => {
            let d = read_done(
                path,
                &meta,
                &header,
                &rows.axis,
                columns.as_ref().map(|c| &c.axis),
                spec.outputs.len(),
            )?;
            if d.dropped > 0 {
                warn(&[format!(
                    "{}: dropped {} lines of rows cut short by the interruption (they are \
                     computed again)",
                    path.display(),
                    d.dropped
                )]);
            }
            d
        }
        None => Done {
            points: Vec::new(),
            rows: Vec::new(),
            dropped: 0,
        },
    };
    let stream = match out_file {
        Some((path, OutFormat::Csv)) => Some(Mutex::new(StreamFile::create(
            path,
            &format!("{meta}\n{header}{}", out::csv_rows(&done.points, two)),
        )?)),
        _ => None,
    };
    let write_error: Mutex<Option<CliError>> = Mutex::new(None);
    let wanted = (0..rows.axis.values.len())
        .filter(|r| r % shard.1 == shard.0)
        .count();
    let progress = Progress::counted(wanted as u64, "rows");
    let finished = AtomicUsize::new(done.rows.len());
    progress.start_at(done.rows.len() as u64);
    let on_row = |row: &[SweepPoint]| {
        let n = finished.fetch_add(1, Ordering::Relaxed) + 1;
        progress.set_position(n as u64);
        if let Some(s) = &stream {
            let lines = out::csv_rows(row, two);
            // A poisoned lock means another row's writer panicked: nothing more to write.
            if let Ok(mut s) = s.lock() {
                if let Err(e) = s.append(&lines) {
                    if let Ok(mut slot) = write_error.lock() {
                        slot.get_or_insert(e);
                    }
                }
            }
        }
        interrupt::finished_one();
    };
    let run = SweepRun {
        shard,
        skip_rows: &done.rows,
        stop: Some(interrupt::flag()),
    };
    let mut points = sweep_with(
        &problem,
        &rows.axis,
        columns.as_ref().map(|c| &c.axis),
        &spec.outputs,
        &run,
        &on_row,
    )
    .map_err(|e| loaded.core_error(e))?;
    let interrupted = interrupt::interrupted();
    progress.finish();
    let write_error = write_error
        .into_inner()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some(e) = write_error {
        return Err(e.into());
    }
    points.extend(done.points);
    points.sort_by_key(|p| p.index);
    let report = SweepReport {
        system: loaded.system.info().name().to_string(),
        rows,
        columns,
        outputs: spec.output_names.clone(),
        shard,
        points,
        meta,
        warnings: loaded.warnings.clone(),
    };

    let csv = out::csv(&report);
    if let Some(s) = stream {
        s.into_inner()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .finish(&csv)?;
    }
    if let Some((path, OutFormat::Json)) = out_file {
        write_file(path, &out::json(&report)?)?;
    }
    if g.json {
        print_stdout(&out::json(&report)?)?;
    } else {
        match out_file {
            Some((path, _)) => print_stdout(&out::summary(&report, path))?,
            None => print_stdout(&csv)?,
        }
    }
    if let Some(path) = &g.plot {
        out::plot(&report, path)?;
    }
    if interrupted {
        let n_cols = report.columns.as_ref().map_or(1, |c| c.axis.values.len());
        let finished = report.points.len() / n_cols.max(1);
        return Err(Ended::Interrupted(match out_file {
            Some((path, OutFormat::Csv)) => format!(
                "{finished} of {wanted} rows done, all in {}: rerun the same command with \
                 --resume to compute the rest",
                path.display()
            ),
            _ => format!(
                "{finished} of {wanted} rows done (with --out FILE.csv the map could be \
                 resumed)"
            ),
        }));
    }
    let failed = report.points.iter().filter(|p| !p.converged).count();
    if failed > 0 && failed == report.points.len() {
        return Err(CliError::Numerical(hb_core::HbError::no_convergence(
            hb_core::Stage::new("the map"),
            format!("none of the {failed} points of the map converged"),
        ))
        .into());
    }
    if failed > 0 {
        warn(&[format!(
            "{failed} of {} points did not converge (their outputs are left empty)",
            report.points.len()
        )]);
    }
    Ok(())
}
