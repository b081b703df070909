//! The journal of `hb continue --out FILE`: `FILE.journal`, what `--resume` goes on from.
//!
//! JSON Lines, written and flushed one line at a time: a header (format version, the
//! fingerprint of the spec text and flags, the parameter), then one record per branch point
//! in full (coefficients, tangent, next step, stability, and the events located just before
//! it), and an `end` record once the branch reached the end of its interval. Every number is
//! written so that it reads back bit for bit (shortest round-trip decimal; `inf`, `-inf` and
//! `NaN` as strings), so a resumed branch is the uninterrupted one exactly.
//!
//! A run killed mid-write (SIGKILL, power cut) can leave a last line without its newline:
//! [`Journal::resume`] drops it and cuts the file back to its last complete record. A
//! damaged line anywhere else is an error that names it.

use std::path::{Path, PathBuf};

use hb_cli::error::CliError;
use hb_core::problem::packed::PackedLayout;
use hb_core::{Branch, BranchEnd, BranchPoint, Event, EventKind, HbProblem, Orbit, Stability};
use num_complex::Complex64;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::output::stream::StreamFile;

/// The journal format version written in the header.
const VERSION: u32 = 1;

/// The journal next to the output file `out`: `out` with `.journal` appended.
pub fn path_for(out: &Path) -> PathBuf {
    let mut name = out.as_os_str().to_os_string();
    name.push(".journal");
    PathBuf::from(name)
}

/// A fingerprint of what determines a branch: the spec text and the flags that change the
/// problem (`--set`, `--harmonics`), as 16 hex digits of FNV-1a. Any edit of the spec, a
/// comment included, makes a journal stale: resuming across an edit could splice two
/// different branches.
pub fn fingerprint(spec_text: &str, flags: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in spec_text.bytes().chain([0u8]).chain(flags.bytes()) {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// A float that survives JSON: finite values as numbers, the others as strings.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Num(f64);

impl Serialize for Num {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let v = self.0;
        if v.is_finite() {
            s.serialize_f64(v)
        } else if v.is_nan() {
            s.serialize_str("NaN")
        } else if v > 0.0 {
            s.serialize_str("inf")
        } else {
            s.serialize_str("-inf")
        }
    }
}

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Repr {
            Number(f64),
            Text(String),
        }
        match Repr::deserialize(d)? {
            Repr::Number(v) => Ok(Num(v)),
            Repr::Text(t) => t
                .parse()
                .map(Num)
                .map_err(|_| serde::de::Error::custom(format!("`{t}` is not a number"))),
        }
    }
}

fn nums(v: &[f64]) -> Vec<Num> {
    v.iter().copied().map(Num).collect()
}

fn floats(v: &[Num]) -> Vec<f64> {
    v.iter().map(|n| n.0).collect()
}

fn complexes(v: &[Complex64]) -> Vec<[Num; 2]> {
    v.iter().map(|z| [Num(z.re), Num(z.im)]).collect()
}

fn from_pairs(v: &[[Num; 2]]) -> Vec<Complex64> {
    v.iter()
        .map(|[re, im]| Complex64::new(re.0, im.0))
        .collect()
}

/// What every record of a journal must fit: the problem's sizes and the branch's end.
struct Expect {
    /// Where the parts of a packed point (and its tangent) lie.
    layout: PackedLayout,
    /// The end of the branch's interval and its direction (the sign of `to - from`).
    to: f64,
    direction: f64,
}

/// `Err` naming `what` unless every value is finite.
fn finite(values: &[Num], what: &str) -> Result<(), String> {
    match values.iter().position(|v| !v.0.is_finite()) {
        Some(i) => Err(format!("{what} {i} is {}", values[i].0)),
        None => Ok(()),
    }
}

#[derive(Serialize, Deserialize)]
struct Header {
    hb_journal: u32,
    command: String,
    fingerprint: String,
    parameter: String,
}

#[derive(Serialize, Deserialize)]
struct StabilityRecord {
    stable: bool,
    multipliers: Vec<[Num; 2]>,
    exponents: Vec<[Num; 2]>,
    trivial: Option<usize>,
    unstable: usize,
    /// Absent in journals written before the monodromy check existed.
    #[serde(default)]
    trusted: Option<bool>,
    /// The monodromy's steps per period, which a resumed branch starts its next integration
    /// from; absent in journals written before it was recorded.
    #[serde(default)]
    steps: Option<usize>,
}

#[derive(Serialize, Deserialize)]
struct PointRecord {
    parameter: Num,
    omega: Num,
    coefficients: Vec<Num>,
    stability: Option<StabilityRecord>,
    tangent_parameter: Num,
    iterations: usize,
    tangent: Vec<Num>,
    next_step: Num,
}

#[derive(Serialize, Deserialize)]
struct EventRecord {
    kind: String,
    parameter: Num,
    point: usize,
    omega: Num,
    coefficients: Vec<Num>,
    multiplier: Option<[Num; 2]>,
}

/// One line after the header: a point with the events before it, or the end.
#[derive(Serialize, Deserialize)]
struct Line {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    point: Option<PointRecord>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    events: Vec<EventRecord>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    end: Option<String>,
}

/// What turns a record back into a branch point or event: the problem's shared basis and its
/// parameter vector, with the branch's parameter (by index) taken from each record.
struct Rebuild<'p, 'a> {
    problem: &'p HbProblem<'a>,
    parameter: usize,
}

impl Rebuild<'_, '_> {
    fn orbit(&self, coefficients: &[Num], omega: Num) -> Orbit {
        Orbit::new(
            self.problem.shared_basis().clone(),
            floats(coefficients),
            omega.0,
        )
    }

    fn parameters(&self, value: Num) -> Vec<f64> {
        let mut p = self.problem.parameters().to_vec();
        if let Some(v) = p.get_mut(self.parameter) {
            *v = value.0;
        }
        p
    }
}

impl PointRecord {
    fn new(p: &BranchPoint) -> Self {
        Self {
            parameter: Num(p.parameter),
            omega: Num(p.orbit.omega()),
            coefficients: nums(p.orbit.coefficients()),
            stability: p.stability.as_ref().map(|s| StabilityRecord {
                stable: s.stable,
                multipliers: complexes(&s.multipliers),
                exponents: complexes(&s.exponents),
                trivial: s.trivial,
                unstable: s.unstable,
                trusted: s.trusted,
                steps: s.steps,
            }),
            tangent_parameter: Num(p.tangent_parameter),
            iterations: p.iterations,
            tangent: nums(&p.tangent),
            next_step: Num(p.next_step),
        }
    }

    /// Checks the sizes and values of a point record against the problem.
    fn check(&self, e: &Expect) -> Result<(), String> {
        if self.coefficients.len() != e.layout.coefficient_count() {
            return Err(format!(
                "{} coefficients, the problem has {}",
                self.coefficients.len(),
                e.layout.coefficient_count()
            ));
        }
        if self.tangent.len() != e.layout.len() {
            return Err(format!(
                "a tangent of {} components, the branch has {}",
                self.tangent.len(),
                e.layout.len()
            ));
        }
        finite(
            &[
                self.parameter,
                self.omega,
                self.tangent_parameter,
                self.next_step,
            ],
            "value",
        )
        .map_err(|_| "a parameter, frequency or step that is not finite".to_string())?;
        finite(&self.coefficients, "coefficient")?;
        finite(&self.tangent, "tangent component")?;
        if !(self.omega.0 > 0.0 && self.next_step.0 > 0.0) {
            return Err("a frequency or next step that is not positive".into());
        }
        let norm = self.tangent.iter().map(|v| v.0 * v.0).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > 1e-6 {
            return Err(format!("a tangent of length {norm}, not a unit tangent"));
        }
        if let Some(s) = &self.stability {
            let n = s.multipliers.len();
            if s.exponents.len() != n || s.trivial.is_some_and(|t| t >= n) || s.unstable > n {
                return Err("a stability record whose counts do not agree".into());
            }
        }
        Ok(())
    }

    /// The packed unknowns of the point (coefficients, frequency, parameter).
    fn packed(&self, e: &Expect) -> Vec<f64> {
        e.layout.pack(
            &floats(&self.coefficients),
            self.omega.0,
            &[self.parameter.0],
        )
    }

    /// Checks that this point follows `previous` along the branch: a step forward along the
    /// previous tangent no longer than the previous next step (the predictor moves `ds <=
    /// next_step` along the tangent and the corrector keeps that component), except for the
    /// point that lands on the end of the interval. A repeated record fails this.
    fn follows(&self, previous: &PointRecord, e: &Expect) -> Result<(), String> {
        let (y0, y1) = (previous.packed(e), self.packed(e));
        let along: f64 = previous
            .tangent
            .iter()
            .zip(y0.iter().zip(&y1))
            .map(|(t, (a, b))| t.0 * (b - a))
            .sum();
        let at_end = (self.parameter.0 - e.to) * e.direction >= 0.0;
        let limit = previous.next_step.0 * (1.0 + 1e-6) + 1e-12;
        let forward = along > 0.0; // false for NaN too
        if !forward || (along > limit && !at_end) {
            return Err(format!(
                "it is not the step after the previous point (a step of {along:e} along its \
                 tangent, where 0 < step <= {:e}): a repeated, reordered or foreign record",
                previous.next_step.0
            ));
        }
        Ok(())
    }

    fn point(&self, at: &Rebuild<'_, '_>) -> BranchPoint {
        BranchPoint {
            parameter: self.parameter.0,
            orbit: at.orbit(&self.coefficients, self.omega),
            parameters: at.parameters(self.parameter),
            stability: self.stability.as_ref().map(|s| Stability {
                stable: s.stable,
                multipliers: from_pairs(&s.multipliers),
                exponents: from_pairs(&s.exponents),
                trivial: s.trivial,
                unstable: s.unstable,
                trusted: s.trusted,
                steps: s.steps,
            }),
            tangent_parameter: self.tangent_parameter.0,
            iterations: self.iterations,
            tangent: floats(&self.tangent),
            next_step: self.next_step.0,
        }
    }
}

fn kind_of(name: &str) -> Option<EventKind> {
    [
        EventKind::Fold,
        EventKind::PeriodDoubling,
        EventKind::NeimarkSacker,
        EventKind::BranchPoint,
        EventKind::Hopf,
    ]
    .into_iter()
    .find(|k| k.name() == name)
}

impl EventRecord {
    fn new(e: &Event) -> Self {
        Self {
            kind: e.kind.name().to_string(),
            parameter: Num(e.parameter),
            point: e.point,
            omega: Num(e.orbit.omega()),
            coefficients: nums(e.orbit.coefficients()),
            multiplier: e.multiplier.map(|z| [Num(z.re), Num(z.im)]),
        }
    }

    /// Checks an event record against the problem and the `points` read before it.
    fn check(&self, e: &Expect, points: usize) -> Result<(), String> {
        if self.coefficients.len() != e.layout.coefficient_count() {
            return Err(format!(
                "an event with {} coefficients, the problem has {}",
                self.coefficients.len(),
                e.layout.coefficient_count()
            ));
        }
        finite(&[self.parameter, self.omega], "event value")?;
        finite(&self.coefficients, "event coefficient")?;
        if self.point >= points {
            return Err(format!(
                "an event after point {} of {points} read so far",
                self.point
            ));
        }
        Ok(())
    }

    fn event(&self, at: &Rebuild<'_, '_>) -> Option<Event> {
        Some(Event {
            kind: kind_of(&self.kind)?,
            parameter: self.parameter.0,
            point: self.point,
            orbit: at.orbit(&self.coefficients, self.omega),
            parameters: at.parameters(self.parameter),
            multiplier: self.multiplier.map(|[re, im]| Complex64::new(re.0, im.0)),
        })
    }
}

/// An open journal, appended to one flushed line at a time.
pub struct Journal {
    file: StreamFile,
}

/// A journal read back by [`Journal::resume`].
pub struct Resumed {
    /// The journal, open for appending after its last complete record.
    pub journal: Journal,
    /// The branch so far (`end` is `ReachedEnd` if the journal says so, else `Stopped`).
    pub branch: Branch,
    /// Whether a torn last line was dropped.
    pub torn: bool,
}

impl Journal {
    /// Starts a new journal at `path` (replacing any old one) for a branch in `parameter`.
    pub fn create(path: &Path, fingerprint: &str, parameter: &str) -> Result<Self, CliError> {
        let mut j = Self {
            file: StreamFile::create(path, "")?,
        };
        let header = Header {
            hb_journal: VERSION,
            command: "continue".into(),
            fingerprint: fingerprint.into(),
            parameter: parameter.into(),
        };
        j.append(&header)?;
        Ok(j)
    }

    /// Appends point `p` with the events located just before it.
    pub fn point(&mut self, p: &BranchPoint, events: &[Event]) -> Result<(), CliError> {
        self.append(&Line {
            point: Some(PointRecord::new(p)),
            events: events.iter().map(EventRecord::new).collect(),
            end: None,
        })
    }

    /// Records that the branch reached the end of its interval.
    pub fn reached_end(&mut self) -> Result<(), CliError> {
        self.append(&Line {
            point: None,
            events: Vec::new(),
            end: Some("reached_end".into()),
        })
    }

    fn append<T: Serialize>(&mut self, record: &T) -> Result<(), CliError> {
        let mut line = serde_json::to_string(record).map_err(CliError::Encode)?;
        line.push('\n');
        self.file.append(&line)
    }

    /// Reads the journal at `path` written for `fingerprint` and a branch of `problem` in its
    /// parameter with index `index` towards `to` from `from`, drops a torn last line (cutting
    /// the file back to its complete records) and opens it for appending. The points and
    /// events read back carry their orbits on `problem`'s shared basis. Every record is
    /// checked before use: its sizes against the problem, every number finite, each point
    /// one step after the one before (no repeat, no gap, no reordering), events after a
    /// point, and an end record only last and only at `to`; a record that fails is refused
    /// with its line.
    pub fn resume(
        path: &Path,
        fingerprint: &str,
        problem: &HbProblem<'_>,
        index: usize,
        (from, to): (f64, f64),
    ) -> Result<Resumed, CliError> {
        let at = Rebuild {
            problem,
            parameter: index,
        };
        let expect = Expect {
            layout: PackedLayout::new(problem.shared_basis().len(), problem.is_autonomous(), 1),
            to,
            direction: (to - from).signum(),
        };
        let name = path.display().to_string();
        let parameter = problem
            .parameter_name(index)
            .map_err(|e| CliError::from_core(&name, e))?;
        let text = std::fs::read_to_string(path).map_err(|source| match source.kind() {
            std::io::ErrorKind::NotFound => CliError::Usage(format!(
                "--resume: there is no journal `{name}` to resume from (it is written next to \
                 --out FILE by a run of `hb continue`); run without --resume to start the branch"
            )),
            _ => CliError::Read {
                path: name.clone(),
                source,
            },
        })?;
        let complete = text.rfind('\n').map_or(0, |i| i + 1);
        let torn = complete < text.len();
        let damaged = |line: usize, what: String| {
            CliError::Usage(format!(
                "{name}:{line}: {what}; the journal is damaged: run without --resume to start \
                 the branch again"
            ))
        };
        let mut lines = text[..complete].lines().enumerate();
        let header: Header = match lines.next() {
            Some((_, l)) => serde_json::from_str(l)
                .map_err(|e| damaged(1, format!("not a journal header ({e})")))?,
            None => return Err(damaged(1, "the journal is empty".into())),
        };
        if header.hb_journal != VERSION || header.command != "continue" {
            return Err(damaged(
                1,
                format!(
                    "a journal of format {} for `{}`, expected format {VERSION} for `continue`",
                    header.hb_journal, header.command
                ),
            ));
        }
        if header.fingerprint != fingerprint || header.parameter != parameter {
            return Err(CliError::Usage(format!(
                "--resume: `{name}` was written for another spec or other --set/--harmonics \
                 flags (the spec or the flags changed since); rerun with the same spec and \
                 flags, or without --resume to start again"
            )));
        }
        let mut branch = Branch {
            parameter: index,
            points: Vec::new(),
            events: Vec::new(),
            end: BranchEnd::Stopped,
        };
        let mut previous: Option<PointRecord> = None;
        for (i, l) in lines {
            let line: Line = serde_json::from_str(l)
                .map_err(|e| damaged(i + 1, format!("not a journal record ({e})")))?;
            if branch.end == BranchEnd::ReachedEnd {
                return Err(damaged(
                    i + 1,
                    "a record after the end record of the branch".into(),
                ));
            }
            let bad = |what: String| damaged(i + 1, what);
            match (line.point, line.end.as_deref()) {
                (Some(p), None) => {
                    p.check(&expect).map_err(bad)?;
                    if let Some(q) = &previous {
                        p.follows(q, &expect).map_err(bad)?;
                    }
                    for e in &line.events {
                        e.check(&expect, branch.points.len()).map_err(bad)?;
                        let ev = e.event(&at).ok_or_else(|| {
                            damaged(i + 1, format!("unknown event kind `{}`", e.kind))
                        })?;
                        branch.events.push(ev);
                    }
                    branch.points.push(p.point(&at));
                    previous = Some(p);
                }
                (None, Some("reached_end")) if line.events.is_empty() => {
                    let last = previous.as_ref().map_or(f64::NAN, |p| p.parameter.0);
                    let margin = 1e-9 * (1.0 + (to - from).abs());
                    let reached = (last - to) * expect.direction >= -margin; // false for NaN too
                    if !reached {
                        return Err(bad(format!(
                            "an end record at {last}, before the end of the interval {to}"
                        )));
                    }
                    branch.end = BranchEnd::ReachedEnd;
                }
                _ => {
                    return Err(bad(
                        "neither a point (with its events) nor the end record".into()
                    ))
                }
            }
        }
        if branch.points.is_empty() {
            return Err(CliError::Usage(format!(
                "--resume: `{name}` holds no point yet (the run stopped before its first \
                 point); run without --resume to start the branch"
            )));
        }
        Ok(Resumed {
            journal: Self {
                file: StreamFile::continue_after(path, complete as u64)?,
            },
            branch,
            torn,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_bit_for_bit() {
        let values = [
            0.1,
            -1.0 / 3.0,
            1e-300,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let text = serde_json::to_string(&nums(&values)).unwrap();
        let back: Vec<Num> = serde_json::from_str(&text).unwrap();
        for (a, b) in values.iter().zip(&back) {
            assert_eq!(a.to_bits(), b.0.to_bits(), "{a} came back as {}", b.0);
        }
        let nan: Vec<Num> =
            serde_json::from_str(&serde_json::to_string(&[Num(f64::NAN)]).unwrap()).unwrap();
        assert!(nan[0].0.is_nan());
    }

    /// A Duffing problem at H = 1 and two points of a branch in Omega, one step apart.
    fn two_points() -> (HbProblem<'static>, usize, BranchPoint, BranchPoint) {
        static SYSTEM: hb_systems::Duffing = hb_systems::Duffing;
        let problem = HbProblem::new(&SYSTEM, 1).unwrap();
        let omega = problem.parameter_index("Omega").unwrap();
        let n = problem.shared_basis().len();
        let point = |at: f64| {
            let mut parameters = problem.parameters().to_vec();
            parameters[omega] = at;
            let mut tangent = vec![0.0; n + 1];
            tangent[n] = 1.0;
            BranchPoint {
                parameter: at,
                orbit: Orbit::new(problem.shared_basis().clone(), vec![-1.0 / 3.0; n], at),
                parameters,
                stability: None,
                tangent_parameter: 1.0,
                iterations: 3,
                tangent,
                next_step: 0.02,
            }
        };
        let (a, b) = (point(0.5), point(0.51));
        (problem, omega, a, b)
    }

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("hb-journal-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir.join("b.csv.journal")
    }

    #[test]
    fn a_torn_last_line_is_dropped_and_cut_off() {
        let path = scratch("torn");
        let (problem, omega, first, second) = two_points();
        {
            let mut j = Journal::create(&path, "f", "Omega").unwrap();
            j.point(&first, &[]).unwrap();
            j.point(&second, &[]).unwrap();
        }
        let full = std::fs::read_to_string(&path).unwrap();
        let torn_at = full.len() - 10;
        std::fs::write(&path, &full[..torn_at]).unwrap();
        let r = Journal::resume(&path, "f", &problem, omega, (0.5, 2.0)).unwrap();
        assert!(r.torn);
        assert_eq!(r.branch.points, vec![first.clone()]);
        drop(r);
        let cut = std::fs::read_to_string(&path).unwrap();
        assert!(cut.ends_with('\n') && cut.lines().count() == 2);
        assert!(Journal::resume(&path, "other", &problem, omega, (0.5, 2.0)).is_err());
        std::fs::write(&path, format!("{}garbage\n{}", cut, &full[cut.len()..])).unwrap();
        let e = Journal::resume(&path, "f", &problem, omega, (0.5, 2.0))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains(":3:"), "{e}");
        let _ = std::fs::remove_dir_all(path.parent().unwrap());
    }

    #[test]
    fn every_record_is_checked_before_use() {
        let path = scratch("records");
        let (problem, omega, first, second) = two_points();
        let line = |p: &BranchPoint| {
            let mut l = serde_json::to_string(&Line {
                point: Some(PointRecord::new(p)),
                events: Vec::new(),
                end: None,
            })
            .unwrap();
            l.push('\n');
            l
        };
        let end = "{\"end\":\"reached_end\"}\n";
        let mut short = first.clone();
        short.orbit = Orbit::new(problem.shared_basis().clone(), vec![0.0], 0.5);
        let mut nan = second.clone();
        nan.parameter = f64::NAN;
        let mut far = second.clone();
        far.parameter = 0.6;
        let cases: Vec<(String, &str)> = vec![
            (line(&short), "1 coefficients, the problem has"),
            (
                format!("{}{}", line(&first), line(&first)),
                "not the step after",
            ),
            (
                format!("{}{}", line(&second), line(&first)),
                "not the step after",
            ),
            (
                format!("{}{}", line(&first), line(&far)),
                "not the step after",
            ),
            (format!("{}{}", line(&first), line(&nan)), "not finite"),
            (
                format!("{}{end}", line(&first)),
                "before the end of the interval",
            ),
            (
                format!("{}{end}{}", line(&first), line(&second)),
                "before the end",
            ),
            ("{}\n".to_string(), "neither a point"),
        ];
        for (records, message) in cases {
            {
                let _ = Journal::create(&path, "f", "Omega").unwrap();
            }
            let header = std::fs::read_to_string(&path).unwrap();
            std::fs::write(&path, format!("{header}{records}")).unwrap();
            let e = Journal::resume(&path, "f", &problem, omega, (0.5, 2.0))
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default();
            assert!(
                e.contains(message) && e.contains("b.csv.journal:"),
                "{records}: {e}"
            );
        }
        // A branch that ends at `to` is read back as ended.
        let mut last = second.clone();
        last.parameter = 0.51;
        {
            let _ = Journal::create(&path, "f", "Omega").unwrap();
        }
        let header = std::fs::read_to_string(&path).unwrap();
        std::fs::write(
            &path,
            format!("{header}{}{}{end}", line(&first), line(&last)),
        )
        .unwrap();
        let r = Journal::resume(&path, "f", &problem, omega, (0.5, 0.51)).unwrap();
        assert_eq!(r.branch.end, BranchEnd::ReachedEnd);
        let _ = std::fs::remove_dir_all(path.parent().unwrap());
    }
}
