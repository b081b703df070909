//! `hb merge PART.csv... --out MAP.csv`: the shards of one `hb sweep --shard i/n` map into the
//! file the unsharded run writes, byte for byte.
//!
//! The shards must belong together: the same first line (fingerprint of the spec text and the
//! flags, grid, shard count n; see [`crate::output::map_file`]) and header, each shard
//! `0..n` exactly once, and every point of each shard's rows present once. Anything else is
//! refused with the file and line (exit 2), and nothing is written. The point lines are
//! copied as they are (every number was written in shortest round-trip form), in grid order.

use std::path::PathBuf;

use crate::cli::{GlobalArgs, MergeArgs};
use crate::commands::check_files;
use crate::output::map_file::{MapFile, MapMeta};
use crate::output::{print_stdout, write_file, OutFormat};
use hb_cli::error::CliError;

/// A shard read from its file.
struct Part {
    name: String,
    text: String,
}

/// Runs `hb merge`.
pub fn run(a: &MergeArgs, g: &GlobalArgs) -> Result<(), CliError> {
    let out = match check_files(g)? {
        Some((path, OutFormat::Csv)) => path,
        _ => {
            return Err(CliError::Usage(
                "hb merge needs --out MAP.csv: the file of the whole map".into(),
            ))
        }
    };
    let parts = a
        .parts
        .iter()
        .map(read)
        .collect::<Result<Vec<Part>, CliError>>()?;
    let merged = merge(&parts)?;
    write_file(out, &merged)?;
    print_stdout(&format!(
        "merged {} shards into {}\n",
        parts.len(),
        out.display()
    ))
}

fn read(path: &PathBuf) -> Result<Part, CliError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| CliError::Read {
        path: name.clone(),
        source,
    })?;
    Ok(Part { name, text })
}

/// The text of the whole map from its shards, or why they do not make one.
fn merge(parts: &[Part]) -> Result<String, CliError> {
    let files = parts
        .iter()
        .map(|p| {
            let f = MapFile::parse(&p.name, &p.text)?;
            if f.complete < p.text.len() {
                return Err(CliError::Usage(format!(
                    "{}:{}: a torn last line: the shard was interrupted; finish it with `hb \
                     sweep SPEC --shard {}/{} --out {} --resume`",
                    p.name,
                    f.lines.len() + 3,
                    f.meta.shard.0,
                    f.meta.shard.1,
                    p.name
                )));
            }
            Ok(f)
        })
        .collect::<Result<Vec<MapFile>, CliError>>()?;
    let Some(first) = files.first() else {
        return Err(CliError::Usage("hb merge needs at least one shard".into()));
    };
    let n = first.meta.shard.1;
    let mut owner: Vec<Option<&str>> = vec![None; n];
    for (f, p) in files.iter().zip(parts) {
        let same_map = MapMeta {
            shard: first.meta.shard,
            ..f.meta.clone()
        } == first.meta
            && f.meta.shard.1 == n;
        if !same_map {
            return Err(CliError::Usage(format!(
                "{}:1: `{}` is not the map of {} (`{}`): the shards of one map share the \
                 fingerprint (spec text, --set, --harmonics), the grid and the shard count",
                p.name, f.meta, parts[0].name, first.meta
            )));
        }
        if f.header != first.header {
            return Err(CliError::Usage(format!(
                "{}:2: the header `{}` differs from {}'s `{}`",
                p.name, f.header, parts[0].name, first.header
            )));
        }
        let i = f.meta.shard.0;
        if let Some(other) = owner[i].replace(&p.name) {
            return Err(CliError::Usage(format!(
                "{}:1: shard {i}/{n} is given twice (also {other})",
                p.name
            )));
        }
    }
    if let Some(i) = owner.iter().position(Option::is_none) {
        return Err(CliError::Usage(format!(
            "shard {i}/{n} is missing: the map has {n} shards, {} given",
            parts.len()
        )));
    }
    let meta = &first.meta;
    let mut grid: Vec<Option<&str>> = vec![None; meta.rows * meta.columns];
    for (f, p) in files.iter().zip(parts) {
        for line in &f.lines {
            let (r, c) = line.index;
            if grid[r * meta.columns + c].replace(line.text).is_some() {
                return Err(CliError::Usage(format!(
                    "{}:{}: a second line for the point ({r}, {c})",
                    p.name, line.at
                )));
            }
        }
    }
    if let Some(k) = grid.iter().position(Option::is_none) {
        let (r, c) = (k / meta.columns, k % meta.columns);
        let name = owner[r % n].unwrap_or_default();
        return Err(CliError::Usage(format!(
            "{name}: the point ({r}, {c}) is missing: the shard is incomplete (an interrupted \
             run); finish it with `hb sweep SPEC --shard {}/{n} --out {name} --resume`",
            r % n
        )));
    }
    let whole = MapMeta {
        shard: (0, 1),
        ..meta.clone()
    };
    let mut out = format!("{whole}\n{}\n", first.header);
    for line in grid.into_iter().flatten() {
        out.push_str(line);
        out.push('\n');
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn part(name: &str, text: &str) -> Part {
        Part {
            name: name.into(),
            text: text.into(),
        }
    }

    const HEAD: &str = "row,col,A,converged,v\n";

    #[test]
    fn shards_merge_in_grid_order_and_strangers_are_refused() {
        let a = part(
            "a.csv",
            &format!("# hb map fingerprint=f rows=3 columns=1 shard=0/2\n{HEAD}2,0,3,true,9\n0,0,1,true,7\n"),
        );
        let b = part(
            "b.csv",
            &format!("# hb map fingerprint=f rows=3 columns=1 shard=1/2\n{HEAD}1,0,2,false,\n"),
        );
        assert_eq!(
            merge(&[b, a]).unwrap(),
            format!("# hb map fingerprint=f rows=3 columns=1\n{HEAD}0,0,1,true,7\n1,0,2,false,\n2,0,3,true,9\n")
        );
        let cases = [
            (
                "fingerprint=g rows=3 columns=1 shard=1/2",
                "1,0,2,true,1\n",
                "c.csv:1:",
            ),
            (
                "fingerprint=f rows=3 columns=1 shard=0/2",
                "0,0,1,true,1\n",
                "c.csv:1: shard 0/2 is given twice",
            ),
            (
                "fingerprint=f rows=3 columns=1 shard=1/2",
                "",
                "the point (1, 0) is missing",
            ),
            (
                "fingerprint=f rows=3 columns=1 shard=1/2",
                "1,0,2,true,1\n1,0,2,true,1\n",
                "c.csv:4: a second line",
            ),
        ];
        for (meta, body, message) in cases {
            let a = part(
                "a.csv",
                &format!("# hb map fingerprint=f rows=3 columns=1 shard=0/2\n{HEAD}0,0,1,true,7\n2,0,3,true,9\n"),
            );
            let c = part("c.csv", &format!("# hb map {meta}\n{HEAD}{body}"));
            let e = merge(&[a, c]).err().unwrap();
            assert_eq!(e.exit_code(), hb_cli::error::EXIT_BAD_INPUT);
            assert!(e.to_string().contains(message), "{e}");
        }
    }
}
