//! The file of a control map (`hb sweep --out FILE.csv`, or its stdout) read back: by
//! `--resume` ([`crate::output::sweep_resume`]) and by `hb merge`.
//!
//! The first line says which map the file belongs to, as a CSV comment:
//!
//! ```text
//! # hb map fingerprint=0123456789abcdef rows=40 columns=30 shard=1/4
//! ```
//!
//! `fingerprint` is [`crate::journal::fingerprint`] of the spec text and the `--set` /
//! `--harmonics` flags (everything that shapes the rows; the same function the continuation
//! journal uses), `rows` and `columns` the grid (`columns=1` for a one-parameter sweep), and
//! `shard` the rows the file holds (`r % n == i`; left out for a whole map). Then the column
//! header and one line per point.

use std::fmt;

use hb_cli::error::CliError;

/// What the first line of a map file says.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MapMeta {
    /// The fingerprint of the spec text and the flags that shape the rows.
    pub fingerprint: String,
    /// Grid rows.
    pub rows: usize,
    /// Grid columns (1 for a one-parameter sweep).
    pub columns: usize,
    /// `(i, n)`: the file holds the rows `r % n == i`; `(0, 1)` a whole map.
    pub shard: (usize, usize),
}

/// How the first line starts.
const MARK: &str = "# hb map ";

impl fmt::Display for MapMeta {
    /// The first line, without its newline.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{MARK}fingerprint={} rows={} columns={}",
            self.fingerprint, self.rows, self.columns
        )?;
        if self.shard.1 > 1 {
            write!(f, " shard={}/{}", self.shard.0, self.shard.1)?;
        }
        Ok(())
    }
}

impl MapMeta {
    /// Reads a first line; `None` if it is not one.
    pub fn parse(line: &str) -> Option<Self> {
        let rest = line.strip_prefix(MARK)?;
        let mut meta = MapMeta {
            fingerprint: String::new(),
            rows: 0,
            columns: 0,
            shard: (0, 1),
        };
        for item in rest.split_whitespace() {
            let (key, value) = item.split_once('=')?;
            match key {
                "fingerprint" => meta.fingerprint = value.to_string(),
                "rows" => meta.rows = value.parse().ok()?,
                "columns" => meta.columns = value.parse().ok()?,
                "shard" => {
                    let (i, n) = value.split_once('/')?;
                    meta.shard = (i.parse().ok()?, n.parse().ok()?);
                }
                _ => return None,
            }
        }
        let valid = !meta.fingerprint.is_empty()
            && meta.rows > 0
            && meta.columns > 0
            && meta.shard.0 < meta.shard.1;
        valid.then_some(meta)
    }

    /// Whether row `r` belongs to this file's shard.
    pub fn holds_row(&self, r: usize) -> bool {
        r % self.shard.1 == self.shard.0
    }
}

/// One point line of a map file.
pub struct MapLine<'t> {
    /// Its line number (1-based).
    pub at: usize,
    /// Its grid row and column.
    pub index: (usize, usize),
    /// The line as written (no newline).
    pub text: &'t str,
    /// Its fields.
    pub cells: Vec<&'t str>,
}

/// A map file read back: its first line, its column header and its point lines (in file
/// order), every line checked to have the header's number of fields and a grid index inside
/// the map and the shard.
pub struct MapFile<'t> {
    /// The first line.
    pub meta: MapMeta,
    /// The column header (no newline).
    pub header: &'t str,
    /// The point lines.
    pub lines: Vec<MapLine<'t>>,
    /// The length of the text up to its last newline (what follows is a torn line).
    pub complete: usize,
}

impl<'t> MapFile<'t> {
    /// Reads `text`, the contents of the map file `name`. A torn last line (no newline)
    /// is left out (see [`MapFile::complete`]); any other damage is an error naming the line.
    pub fn parse(name: &str, text: &'t str) -> Result<Self, CliError> {
        let complete = text.rfind('\n').map_or(0, |i| i + 1);
        let mut lines = text[..complete].lines().enumerate();
        let bad = |at: usize, what: String| CliError::Usage(format!("{name}:{at}: {what}"));
        let meta = match lines.next() {
            Some((_, l)) => MapMeta::parse(l).ok_or_else(|| {
                bad(
                    1,
                    format!(
                        "expected the first line of a map written by `hb sweep` (`{MARK}\
                         fingerprint=... rows=... columns=...`), found `{l}`"
                    ),
                )
            })?,
            None => return Err(bad(1, "the file is empty or has no complete line".into())),
        };
        let header = match lines.next() {
            Some((_, h)) if h.starts_with("row,col,") => h,
            Some((_, h)) => {
                return Err(bad(
                    2,
                    format!("expected the header `row,col,...`, found `{h}`"),
                ))
            }
            None => {
                return Err(bad(
                    2,
                    "the header `row,col,...` is missing (the file was cut short)".into(),
                ))
            }
        };
        let fields = header.split(',').count();
        let mut points = Vec::new();
        for (i, text) in lines {
            let at = i + 1;
            let cells: Vec<&str> = text.split(',').collect();
            if cells.len() != fields {
                return Err(bad(
                    at,
                    format!(
                        "{} fields in `{text}`, the header has {fields}; the file is damaged",
                        cells.len()
                    ),
                ));
            }
            let index = |k: usize| {
                cells[k]
                    .parse::<usize>()
                    .map_err(|_| bad(at, format!("`{}` is not a grid index", cells[k])))
            };
            let (r, c) = (index(0)?, index(1)?);
            if r >= meta.rows || c >= meta.columns {
                return Err(bad(
                    at,
                    format!(
                        "the point ({r}, {c}) is outside the map's {} x {} grid",
                        meta.rows, meta.columns
                    ),
                ));
            }
            if !meta.holds_row(r) {
                return Err(bad(
                    at,
                    format!(
                        "row {r} is not in shard {}/{} of the first line",
                        meta.shard.0, meta.shard.1
                    ),
                ));
            }
            points.push(MapLine {
                at,
                index: (r, c),
                text,
                cells,
            });
        }
        Ok(Self {
            meta,
            header,
            lines: points,
            complete,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_line_reads_back() {
        for shard in [(0, 1), (2, 3)] {
            let m = MapMeta {
                fingerprint: "00ff".into(),
                rows: 7,
                columns: 1,
                shard,
            };
            assert_eq!(MapMeta::parse(&m.to_string()), Some(m));
        }
        assert_eq!(
            MapMeta {
                fingerprint: "ab".into(),
                rows: 4,
                columns: 3,
                shard: (1, 2)
            }
            .to_string(),
            "# hb map fingerprint=ab rows=4 columns=3 shard=1/2"
        );
        for bad in [
            "row,col,A",
            "# hb map rows=1 columns=1",
            "# hb map fingerprint=a rows=0 columns=1",
            "# hb map fingerprint=a rows=1 columns=1 shard=2/2",
            "# hb map fingerprint=a rows=1 columns=1 colour=red",
        ] {
            assert_eq!(MapMeta::parse(bad), None, "{bad}");
        }
    }

    #[test]
    fn damaged_lines_are_named_and_a_torn_line_is_left_out() {
        let head = "# hb map fingerprint=f rows=3 columns=1 shard=1/2\nrow,col,A,converged,v\n";
        let text = format!("{head}1,0,0.5,true,2\n1,0");
        let f = MapFile::parse("m.csv", &text).unwrap();
        assert_eq!(f.lines.len(), 1);
        assert_eq!(f.complete, head.len() + "1,0,0.5,true,2\n".len());
        for (body, line) in [("1,0,0.5,true\n", ":3:"), ("0,0,0.5,true,2\n", ":3:")] {
            let e = MapFile::parse("m.csv", &format!("{head}{body}"))
                .err()
                .unwrap()
                .to_string();
            assert!(e.starts_with("m.csv") && e.contains(line), "{e}");
        }
        let e = MapFile::parse("m.csv", "row,col,A\n")
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("m.csv:1:"), "{e}");
    }
}
