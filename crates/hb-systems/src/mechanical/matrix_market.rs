//! A Matrix Market reader (`.mtx`): the coordinate and array formats, `real` or `integer`,
//! `general` or `symmetric`, into a [`Matrix`]. Errors are [`MatrixMarketError`] values with
//! the 1-based line they are about.
//!
//! ```
//! use hb_systems::mechanical::matrix_market;
//!
//! let text = "%%MatrixMarket matrix coordinate real symmetric\n% K\n2 2 3\n1 1 2\n2 1 -1\n2 2 2\n";
//! let m = matrix_market::parse(text)?;
//! assert_eq!(m.shape(), (2, 2));
//! # Ok::<(), matrix_market::MatrixMarketError>(())
//! ```

use super::builder::Matrix;
use super::element::Value;

/// A malformed Matrix Market text: what is wrong and on which line (1-based).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct MatrixMarketError {
    /// The 1-based line.
    pub line: usize,
    /// What was expected.
    pub message: String,
}

fn err(line: usize, message: impl Into<String>) -> MatrixMarketError {
    MatrixMarketError {
        line,
        message: message.into(),
    }
}

/// Parses a Matrix Market text.
pub fn parse(text: &str) -> Result<Matrix, MatrixMarketError> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    let (hl, header) = lines.next().ok_or_else(|| err(1, "the file is empty"))?;
    let words: Vec<String> = header.split_whitespace().map(str::to_lowercase).collect();
    if words.len() != 5 || words[0] != "%%matrixmarket" || words[1] != "matrix" {
        return Err(err(
            hl,
            "expected the header `%%MatrixMarket matrix <coordinate|array> real <general|symmetric>`",
        ));
    }
    let coordinate = match words[2].as_str() {
        "coordinate" => true,
        "array" => false,
        other => {
            return Err(err(
                hl,
                format!("format `{other}`: expected coordinate or array"),
            ))
        }
    };
    if !matches!(words[3].as_str(), "real" | "integer" | "double") {
        return Err(err(
            hl,
            format!("field `{}`: expected real or integer", words[3]),
        ));
    }
    let symmetric = match words[4].as_str() {
        "general" => false,
        "symmetric" => true,
        other => {
            return Err(err(
                hl,
                format!("symmetry `{other}`: expected general or symmetric"),
            ))
        }
    };
    let mut data = lines.filter(|(_, l)| {
        let t = l.trim();
        !t.is_empty() && !t.starts_with('%')
    });
    let (sl, size) = data
        .next()
        .ok_or_else(|| err(hl + 1, "expected the size line"))?;
    let nums: Vec<&str> = size.split_whitespace().collect();
    let want = if coordinate { 3 } else { 2 };
    let parse_usize = |s: &str, line: usize, what: &str| {
        s.parse::<usize>().map_err(|_| {
            err(
                line,
                format!("{what} `{s}`: expected a non-negative integer"),
            )
        })
    };
    if nums.len() != want {
        return Err(err(
            sl,
            if coordinate {
                "expected `rows cols entries`"
            } else {
                "expected `rows cols`"
            },
        ));
    }
    let rows = parse_usize(nums[0], sl, "rows")?;
    let cols = parse_usize(nums[1], sl, "cols")?;
    if symmetric && rows != cols {
        return Err(err(
            sl,
            format!("a symmetric matrix must be square, got {rows} x {cols}"),
        ));
    }
    let value = |s: &str, line: usize| {
        s.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| err(line, format!("value `{s}`: expected a finite number")))
    };
    let mut entries = Vec::new();
    let mut push = |i: usize, j: usize, v: f64| {
        if v != 0.0 {
            entries.push((i, j, Value::Number(v)));
            if symmetric && i != j {
                entries.push((j, i, Value::Number(v)));
            }
        }
    };
    let mut last = sl;
    if coordinate {
        let count = parse_usize(nums[2], sl, "entries")?;
        for k in 0..count {
            let (l, line) = data.next().ok_or_else(|| {
                err(
                    last + 1,
                    format!("expected {count} entries, the file ends after {k}"),
                )
            })?;
            last = l;
            let f: Vec<&str> = line.split_whitespace().collect();
            if f.len() != 3 {
                return Err(err(l, "expected `row col value`"));
            }
            let (i, j) = (parse_usize(f[0], l, "row")?, parse_usize(f[1], l, "col")?);
            if i == 0 || j == 0 || i > rows || j > cols {
                return Err(err(
                    l,
                    format!("entry ({i}, {j}) is outside {rows} x {cols} (indices start at 1)"),
                ));
            }
            if symmetric && j > i {
                return Err(err(
                    l,
                    format!("entry ({i}, {j}) is above the diagonal of a symmetric matrix"),
                ));
            }
            push(i - 1, j - 1, value(f[2], l)?);
        }
    } else {
        // Column-major; symmetric: the lower triangle only.
        for j in 0..cols {
            let start = if symmetric { j } else { 0 };
            for i in start..rows {
                let (l, line) = data
                    .next()
                    .ok_or_else(|| err(last + 1, "the file ends before the last value"))?;
                last = l;
                let f: Vec<&str> = line.split_whitespace().collect();
                if f.len() != 1 {
                    return Err(err(l, "expected one value per line"));
                }
                push(i, j, value(f[0], l)?);
            }
        }
    }
    if let Some((l, _)) = data.next() {
        return Err(err(l, "unexpected data after the last entry"));
    }
    Ok(Matrix::sparse(rows, cols, entries))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coordinate_symmetric_and_array_general_read_the_same_matrix() {
        let c =
            parse("%%MatrixMarket matrix coordinate real symmetric\n2 2 3\n1 1 2\n2 1 -1\n2 2 3\n")
                .unwrap();
        let a = parse("%%MatrixMarket matrix array real general\n% col-major\n2 2\n2\n-1\n-1\n3\n")
            .unwrap();
        let dense = |m: &Matrix| {
            let mut d = [[0.0; 2]; 2];
            for (i, j, v) in &m.entries_for_tests() {
                d[*i][*j] += v;
            }
            d
        };
        assert_eq!(dense(&c), [[2.0, -1.0], [-1.0, 3.0]]);
        assert_eq!(dense(&a), dense(&c));
        let s = parse("%%MatrixMarket matrix array real symmetric\n2 2\n2\n-1\n3\n").unwrap();
        assert_eq!(dense(&s), dense(&c));
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse("%%MatrixMarket matrix coordinate real general\n2 2 2\n1 1 1\n3 1 1\n")
            .unwrap_err();
        assert_eq!(e.line, 4);
        assert!(e.message.contains("outside 2 x 2"));
        let e = parse("%%MatrixMarket matrix coordinate real general\n2 2 2\n1 1 x\n").unwrap_err();
        assert_eq!(
            (e.line, e.message.as_str()),
            (3, "value `x`: expected a finite number")
        );
        let e = parse("%%MatrixMarket matrix coordinate real general\n2 2 2\n1 1 1\n").unwrap_err();
        assert_eq!(e.line, 4);
        let e = parse("%%MatrixMarket tensor\n").unwrap_err();
        assert_eq!(e.line, 1);
        let e = parse("%%MatrixMarket matrix coordinate complex general\n1 1 0\n").unwrap_err();
        assert!(e.message.contains("complex"));
    }
}
