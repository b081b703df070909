//! Memory estimates of a harmonic-balance computation from its sizes alone, so that a harmonic
//! or sample count that cannot fit is refused before anything big is allocated.
//!
//! [`estimate`] needs only the system's dimension and Jacobian pattern (a list of entries),
//! the harmonic count, the per-state selections and the sample count: it never builds the
//! spectral basis, the Jacobian pattern or a matrix. Its arithmetic is in `f64`, so sizes far
//! beyond the address space are estimated (and refused) without overflow.
//!
//! # What is counted
//! The numbers follow where hb-core allocates; the constants per entry were measured with a
//! counting allocator (`tests/memory_estimate.rs` keeps the estimate within a factor of the
//! measured peak).
//!
//! | component | bytes |
//! | --- | --- |
//! | FFT buffers of each [`crate::Balance`] (Newton's, and Hill's on the full basis) | `8 N (2 n + E + 8)`: `n` states, `E` Jacobian pattern entries |
//! | Jacobian structure and values | `56` per non-zero of `dR/dX` (the block layout with its construction), `40` more per non-zero for a bordered system, `8` per non-zero of Newton's values |
//! | dense LU ([`LinearSolverKind::Dense`]) | `8 M^2` for the matrix, `8` per non-zero for the solver's copy of the pattern |
//! | sparse LU | `14` per factor entry (`L + U`: values, indices, numeric workspace), `16` per non-zero of the pattern |
//! | Hill stability ([`crate::hill_stability`]) | `48 M_f^2`, six dense `M_f x M_f` real matrices (the dense Jacobian, the Hill matrix, the Schur form and its vectors, the complex eigenvectors), and `64` per non-zero of the full basis' Jacobian; `M_f = n (2H + 1)` |
//! | warm start of an autonomous system | `16 (n + aux) + 100` per time sample, up to [`WARM_START_SAMPLES`] ([`crate::time::warmstart`]) |
//! | a continuation branch | `16 M + 128 n + 256` per point (coefficients, tangent, stability and the report) |
//! | a sweep's results | `2 (96 + 8 k)` per grid point with `k` outputs (the rows, then the sorted whole) |
//!
//! faer also keeps a one-time workspace of a few tens of MiB after its first dense
//! factorisation and eigendecomposition; it does not grow with the problem and is not counted.
//!
//! Which LU is used is the rule of [`LinearSolverKind::Auto`] applied to the sizes
//! ([`LinearSolverKind::resolve_size`]). The sparse fill is estimated on the blocks: the
//! HB Jacobian has one block per pattern entry, full (`n_i x n_j`) for an entry that varies
//! over the orbit and diagonal for a constant one. A symbolic Cholesky factorisation of the
//! block structure of `A^T A` (the column elimination graph that bounds the LU factors under
//! partial pivoting, George and Ng 1987) with a minimum-degree ordering gives which blocks of
//! the factors fill in; a block is full when any block it is computed from is full. Each extra
//! (dense) row and column of a bordered system adds its length to each factor.
//!
//! The total is the sum of the components, which is what a continuation holds at once (its
//! corrector, the Hill eigenproblem of the current point and the branch so far); a single
//! solve frees its Newton system before the stability, so the sum overestimates it by at
//! most a factor of two.

use std::collections::BTreeMap;

use crate::error::HbError;
use crate::model::dynamics::Dynamics;
use crate::model::info::FrequencyKind;
use crate::model::simulation;
use crate::problem::HbProblem;
use crate::solver::linear::LinearSolverKind;
use crate::spectral::basis::default_samples;
use crate::spectral::selection::HarmonicSelection;

/// One kibibyte.
pub const KIB: u64 = 1 << 10;
/// One mebibyte.
pub const MIB: u64 = 1 << 20;
/// One gibibyte.
pub const GIB: u64 = 1 << 30;

/// The most samples a warm-start time integration keeps ([`crate::time::warmstart`]: 4800 time
/// units at a step of 0.02, plus the first sample).
pub const WARM_START_SAMPLES: usize = 240_001;

/// Above this much work (pairs of blocks visited), the block fill estimate gives up and takes
/// the factors as dense.
const FILL_WORK_CAP: f64 = 2.0e7;

/// What is computed with a problem, for [`estimate`]. Every default is documented on its
/// field; the constructors set what each computation of the CLI needs.
#[derive(Clone, Debug, PartialEq)]
pub struct Workload {
    /// Unknowns added to the coefficients besides an autonomous frequency: 1 for a
    /// continuation (its parameter), `k` for an inverse problem with `k` free parameters.
    /// Default 0.
    pub extra_unknowns: usize,
    /// Whether Hill stability is computed. Default `true`.
    pub stability: bool,
    /// Whether an autonomous problem may start from a time integration. Default `true`.
    pub warm_start: bool,
    /// How many points of a branch are kept. Default 0.
    pub branch_points: usize,
    /// How many solves run at the same time (a sweep's rows in parallel). Default 1.
    pub parallel: usize,
    /// How many grid points of a sweep are kept, and the outputs of each. Default `(0, 0)`.
    pub grid: (usize, usize),
}

impl Default for Workload {
    fn default() -> Self {
        Self {
            extra_unknowns: 0,
            stability: true,
            warm_start: true,
            branch_points: 0,
            parallel: 1,
            grid: (0, 0),
        }
    }
}

impl Workload {
    /// One solve with its stability ([`HbProblem::solve`], then [`crate::hill_stability`]).
    pub fn solve() -> Self {
        Self::default()
    }

    /// A continuation keeping up to `max_points` points, with stability at every point.
    pub fn continuation(max_points: usize) -> Self {
        Self {
            extra_unknowns: 1,
            branch_points: max_points,
            ..Self::default()
        }
    }

    /// An inverse problem with `free` free parameters; a single goal out of reach is
    /// followed by a continuation of up to `max_points` points (without stability).
    pub fn target(free: usize, max_points: usize) -> Self {
        Self {
            extra_unknowns: free.max(1),
            branch_points: if free == 1 { max_points } else { 0 },
            ..Self::default()
        }
    }

    /// A sweep of `rows x columns` points with `outputs` outputs each: solves without
    /// stability, as many at the same time as rayon runs rows in parallel (its thread count,
    /// at most `rows`), and every point's result kept.
    pub fn sweep(rows: usize, columns: usize, outputs: usize) -> Self {
        Self {
            stability: false,
            parallel: rows.clamp(1, rayon::current_num_threads().max(1)),
            grid: (rows.saturating_mul(columns.max(1)), outputs),
            ..Self::default()
        }
    }
}

/// The kinds of [`MemoryComponent`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ComponentKind {
    /// The FFT collocation's sample buffers (grow with the sample count).
    Samples,
    /// The Jacobian's structure and values (grow with its non-zeros).
    Jacobian,
    /// The LU factorisation of Newton's matrix.
    Factorisation,
    /// Hill's eigenproblem.
    Stability,
    /// The time integration of an autonomous warm start.
    WarmStart,
    /// The points of a continuation branch.
    Branch,
    /// The results of a sweep's grid points.
    Grid,
}

/// One part of a [`MemoryEstimate`].
#[derive(Clone, Debug, PartialEq)]
pub struct MemoryComponent {
    /// Which part.
    pub kind: ComponentKind,
    /// What it is, e.g. `dense LU of 70002 unknowns`.
    pub what: String,
    /// Its estimated size in bytes.
    pub bytes: u64,
}

/// The estimated memory of a computation, by component.
#[derive(Clone, Debug, PartialEq)]
pub struct MemoryEstimate {
    /// The sum of the components, in bytes.
    pub total: u64,
    /// The components, largest first.
    pub components: Vec<MemoryComponent>,
    /// The number of HB coefficients `M` (the length of `X`).
    pub coefficients: usize,
    /// The number of unknowns of the Newton system (with the frequency and free parameters).
    pub unknowns: usize,
    /// The number of time samples per period `N`.
    pub samples: usize,
    /// The structural non-zeros of `dR/dX` (`M x M`, before any bordering).
    pub jacobian_nnz: u64,
    /// The LU used (never `Auto`).
    pub solver: LinearSolverKind,
    /// The estimated entries of the LU factors (`M^2`-ish for dense LU).
    pub factor_entries: u64,
}

impl MemoryEstimate {
    /// The components as `what size, what size, ...`, the small ones (below 1% of the total,
    /// after the third) summed as `other`.
    pub fn breakdown(&self) -> String {
        let mut parts = Vec::new();
        let mut other = 0u64;
        for (i, c) in self.components.iter().enumerate() {
            if i < 3 || c.bytes.saturating_mul(100) >= self.total {
                parts.push(format!("{} {}", c.what, format_bytes(c.bytes)));
            } else {
                other = other.saturating_add(c.bytes);
            }
        }
        if other > 0 {
            parts.push(format!("other {}", format_bytes(other)));
        }
        parts.join(", ")
    }

    /// [`HbError::TooLarge`] when the total exceeds `limit` bytes.
    pub fn check(&self, limit: u64) -> Result<(), HbError> {
        if self.total > limit {
            Err(HbError::TooLarge {
                estimate: self.total,
                limit,
                breakdown: self.breakdown(),
            })
        } else {
            Ok(())
        }
    }
}

/// The harmonics one state keeps, without listing them (a range, or an explicit list).
#[derive(Clone, Debug)]
enum Kept {
    /// `first, first + step, ... <= h`, `step` 1 or 2.
    Step { first: usize, step: usize, h: usize },
    /// Sorted, without duplicates, all `<= h`.
    List(Vec<usize>),
}

impl Kept {
    fn new(selection: &HarmonicSelection, h: usize) -> Self {
        match selection {
            HarmonicSelection::All => Kept::Step {
                first: 0,
                step: 1,
                h,
            },
            HarmonicSelection::Even => Kept::Step {
                first: 0,
                step: 2,
                h,
            },
            HarmonicSelection::Odd => Kept::Step {
                first: 1,
                step: 2,
                h,
            },
            HarmonicSelection::List(_) => Kept::List(selection.resolve(h)),
        }
    }

    fn contains(&self, k: usize) -> bool {
        match self {
            Kept::Step { first, step, h } => k >= *first && k <= *h && (k - first) % step == 0,
            Kept::List(ks) => ks.binary_search(&k).is_ok(),
        }
    }

    /// The number of kept `k`, the mean included.
    fn count(&self) -> usize {
        match self {
            Kept::Step { first, step, h } if first <= h => (h - first) / step + 1,
            Kept::Step { .. } => 0,
            Kept::List(ks) => ks.len(),
        }
    }

    fn has_mean(&self) -> bool {
        self.contains(0)
    }

    /// The number of kept `k >= 1`.
    fn harmonics(&self) -> usize {
        self.count() - usize::from(self.has_mean())
    }

    /// The number of real coefficients.
    fn len(&self) -> usize {
        usize::from(self.has_mean()) + 2 * self.harmonics()
    }

    /// The coefficients kept by both (the diagonal of a constant block).
    fn common(&self, other: &Kept) -> usize {
        let weight = |k: usize| if k == 0 { 1 } else { 2 };
        match (self, other) {
            (Kept::List(ks), o) | (o, Kept::List(ks)) => ks
                .iter()
                .filter(|&&k| o.contains(k))
                .map(|&k| weight(k))
                .sum(),
            (Kept::Step { step: 1, .. }, o) | (o, Kept::Step { step: 1, .. }) => o.len(),
            (Kept::Step { first: a, .. }, Kept::Step { first: b, .. }) => {
                if a == b {
                    self.len()
                } else {
                    0
                }
            }
        }
    }
}

/// The sizes a problem's memory follows, gathered without building anything big.
struct Sizes {
    /// Coefficients per state.
    lens: Vec<usize>,
    /// The blocks of `dR/dX` from the pattern: `(row, col) -> varies`.
    blocks: BTreeMap<(usize, usize), bool>,
    /// The structural non-zeros of `dR/dX`.
    nnz: f64,
}

fn sizes(
    system: &dyn Dynamics,
    h: usize,
    selections: &[HarmonicSelection],
) -> Result<Sizes, HbError> {
    let n = system.info().dim();
    if selections.len() != n {
        return Err(HbError::InvalidInput(format!(
            "{} harmonic selections for the {n} states of `{}`",
            selections.len(),
            system.info().name()
        )));
    }
    let kept: Vec<Kept> = selections.iter().map(|s| Kept::new(s, h)).collect();
    let mut blocks: BTreeMap<(usize, usize), bool> = BTreeMap::new();
    for e in system.jacobian_pattern() {
        if e.row >= n || e.col >= n {
            return Err(HbError::InvalidInput(format!(
                "Jacobian pattern entry ({}, {}) is outside the {n} states",
                e.row, e.col
            )));
        }
        *blocks.entry((e.row, e.col)).or_insert(false) |= e.varies;
    }
    let lens: Vec<usize> = kept.iter().map(Kept::len).collect();
    let mut nnz = 0.0;
    for (&(i, j), &varies) in &blocks {
        nnz += if varies {
            lens[i] as f64 * lens[j] as f64
        } else {
            kept[i].common(&kept[j]) as f64
        };
    }
    // omega D: a (cos k, sin k) pair of entries per kept harmonic, unless a full diagonal
    // block already holds them.
    for (i, k) in kept.iter().enumerate() {
        if blocks.get(&(i, i)) != Some(&true) {
            nnz += 2.0 * k.harmonics() as f64;
        }
    }
    Ok(Sizes { lens, blocks, nnz })
}

/// The size of a block of the factors: full, or diagonal (a 2 x 2 block per harmonic).
fn block_size(li: usize, lj: usize, full: bool) -> f64 {
    if full {
        li as f64 * lj as f64
    } else {
        2.0 * li.max(lj) as f64
    }
}

/// The estimated entries of `L + U` of the sparse LU of the `M x M` HB Jacobian (see the
/// module docs), or `M^2` when the estimate would take too long (a nearly dense structure).
fn sparse_fill(s: &Sizes) -> f64 {
    let n = s.lens.len();
    let m: f64 = s.lens.iter().map(|&l| l as f64).sum();
    let dense = m * m;
    // Rows of blocks, with the diagonal block always present (omega D or a constant).
    let mut rows: Vec<BTreeMap<usize, bool>> = vec![BTreeMap::new(); n];
    for (&(i, j), &varies) in &s.blocks {
        *rows[i].entry(j).or_insert(false) |= varies;
    }
    for (i, r) in rows.iter_mut().enumerate() {
        r.entry(i).or_insert(false);
    }
    // The block structure of A^T A.
    let mut adj: Vec<BTreeMap<usize, bool>> = vec![BTreeMap::new(); n];
    let mut self_full = vec![false; n];
    let mut work = 0.0;
    for r in &rows {
        work += (r.len() * r.len()) as f64;
        if work > FILL_WORK_CAP {
            return dense;
        }
        for (&j, &fj) in r {
            for (&k, &fk) in r {
                if j == k {
                    self_full[j] |= fj;
                } else {
                    *adj[j].entry(k).or_insert(false) |= fj || fk;
                }
            }
        }
    }
    // Symbolic elimination, minimum degree first (natural order for many states).
    let mut done = vec![false; n];
    let mut fill = 0.0;
    for step in 0..n {
        let k = if n <= 4000 {
            match (0..n)
                .filter(|&i| !done[i])
                .min_by_key(|&i| (adj[i].len(), i))
            {
                Some(k) => k,
                None => break,
            }
        } else {
            step
        };
        done[k] = true;
        let nbrs: Vec<(usize, bool)> = std::mem::take(&mut adj[k]).into_iter().collect();
        fill += block_size(s.lens[k], s.lens[k], self_full[k]);
        for &(j, f) in &nbrs {
            fill += 2.0 * block_size(s.lens[k], s.lens[j], f);
        }
        work += (nbrs.len() * nbrs.len()) as f64;
        if work > FILL_WORK_CAP {
            return dense;
        }
        for &(i, fi) in &nbrs {
            adj[i].remove(&k);
            self_full[i] |= fi || self_full[k];
            for &(j, fj) in &nbrs {
                if i != j {
                    *adj[i].entry(j).or_insert(false) |= fi || fj || self_full[k];
                }
            }
        }
    }
    fill.min(dense)
}

/// The estimated memory of `workload` on `system` with `h` harmonics, the per-state
/// `selections` (one per state), `samples` time samples (`None`: the default of
/// [`crate::spectral::basis`]) and the linear solver `solver` ([`LinearSolverKind::Auto`] is resolved by
/// its rule), computed from the sizes alone.
///
/// Errors: [`HbError::InvalidInput`] when the selections do not match the states or the
/// Jacobian pattern leaves the states.
pub fn estimate(
    system: &dyn Dynamics,
    h: usize,
    selections: &[HarmonicSelection],
    samples: Option<usize>,
    solver: LinearSolverKind,
    workload: &Workload,
) -> Result<MemoryEstimate, HbError> {
    let n_states = system.info().dim();
    let entries = system.jacobian_pattern().len() as f64;
    let degree = system.info().hints().polynomial_degree;
    let ns = samples.unwrap_or_else(|| default_samples(h, degree));
    let s = sizes(system, h, selections)?;
    let m: usize = s.lens.iter().sum();
    let autonomous = matches!(system.info().frequency(), FrequencyKind::Autonomous);
    let extra = workload.extra_unknowns + usize::from(autonomous);
    let nb = m + extra;
    let nbf = nb as f64;
    let border = 2.0 * extra as f64 * nbf - (extra * extra) as f64;
    let nnz_b = s.nnz + border;
    let parallel = workload.parallel.max(1) as f64;
    let mut parts: Vec<(ComponentKind, String, f64)> = Vec::new();

    // The evaluator's sample buffers and FFT plans.
    let fft = |n: usize| 8.0 * n as f64 * (2.0 * n_states as f64 + entries + 8.0);
    // Hill's method samples on at least the default count (its own evaluator).
    let ns_full = ns.max(default_samples(h, degree));
    let mut sample_bytes = fft(ns);
    if workload.stability {
        sample_bytes += fft(ns_full);
    }
    parts.push((
        ComponentKind::Samples,
        format!("FFT buffers of {ns} samples"),
        parallel * sample_bytes,
    ));
    // The Jacobian's structure and values.
    let mut structure = 56.0 * s.nnz + 8.0 * nnz_b + 48.0 * nbf;
    if extra > 0 {
        structure += 40.0 * s.nnz + 16.0 * border;
    }
    parts.push((
        ComponentKind::Jacobian,
        format!("Jacobian of {} non-zeros", count(s.nnz)),
        parallel * structure,
    ));
    // The LU.
    let kind = solver.resolve_size(nb, nnz_b.min(usize::MAX as f64) as usize);
    let (lu_what, lu_bytes, factors) = match kind {
        LinearSolverKind::Sparse => {
            let fill = sparse_fill(&s) + 2.0 * extra as f64 * nbf;
            (
                format!(
                    "sparse LU of {nb} unknowns with about {} factor entries",
                    count(fill)
                ),
                14.0 * fill + 16.0 * nnz_b,
                fill,
            )
        }
        _ => (
            format!("dense LU of {nb} unknowns"),
            8.0 * nbf * nbf + 8.0 * nnz_b + 24.0 * nbf,
            nbf * nbf,
        ),
    };
    parts.push((ComponentKind::Factorisation, lu_what, parallel * lu_bytes));
    // Hill's method on the full basis.
    if workload.stability {
        let full = vec![HarmonicSelection::All; n_states];
        let sf = sizes(system, h, &full)?;
        let m_full: f64 = sf.lens.iter().map(|&l| l as f64).sum();
        let bytes = 48.0 * m_full * m_full + 64.0 * sf.nnz;
        parts.push((
            ComponentKind::Stability,
            format!("Hill eigenproblem of {m_full} unknowns"),
            parallel * bytes,
        ));
    }
    // The time integration of an autonomous warm start.
    if autonomous && workload.warm_start {
        let n_aux = simulation::auxiliary_names(system).len() as f64;
        let per_sample = 16.0 * (n_states as f64 + n_aux) + 100.0;
        parts.push((
            ComponentKind::WarmStart,
            format!("warm-start integration of {WARM_START_SAMPLES} samples"),
            parallel * per_sample * WARM_START_SAMPLES as f64,
        ));
    }
    // The points of a branch.
    if workload.branch_points > 0 {
        let per_point = 16.0 * nbf + 128.0 * n_states as f64 + 256.0;
        parts.push((
            ComponentKind::Branch,
            format!("branch of up to {} points", workload.branch_points),
            per_point * workload.branch_points as f64,
        ));
    }

    // The results of a sweep: each point, kept per row and then in the sorted whole.
    if workload.grid.0 > 0 {
        let per_point = 2.0 * (96.0 + 8.0 * workload.grid.1 as f64);
        parts.push((
            ComponentKind::Grid,
            format!("sweep results of {} points", workload.grid.0),
            per_point * workload.grid.0 as f64,
        ));
    }

    parts.sort_by(|a, b| b.2.total_cmp(&a.2));
    let total: f64 = parts.iter().map(|p| p.2).sum();
    Ok(MemoryEstimate {
        total: to_bytes(total),
        components: parts
            .into_iter()
            .map(|(kind, what, b)| MemoryComponent {
                kind,
                what,
                bytes: to_bytes(b),
            })
            .collect(),
        coefficients: m,
        unknowns: nb,
        samples: ns,
        jacobian_nnz: to_bytes(s.nnz),
        solver: kind,
        factor_entries: to_bytes(factors),
    })
}

impl HbProblem<'_> {
    /// The estimated memory of `workload` on this problem ([`estimate`] with its harmonic
    /// count, selections, sample count and linear solver).
    pub fn memory_estimate(&self, workload: &Workload) -> Result<MemoryEstimate, HbError> {
        let basis = self.basis();
        let selections: Vec<HarmonicSelection> = basis
            .states()
            .iter()
            .map(|sb| {
                let mut ks = sb.harmonics.clone();
                if sb.has_mean {
                    ks.insert(0, 0);
                }
                HarmonicSelection::List(ks)
            })
            .collect();
        estimate(
            self.system(),
            basis.harmonics(),
            &selections,
            Some(basis.samples()),
            self.newton.linear_solver,
            workload,
        )
    }
}

/// A non-negative `f64` byte count as `u64` (saturating).
fn to_bytes(v: f64) -> u64 {
    if v.is_finite() && v > 0.0 {
        v.ceil() as u64
    } else if v > 0.0 {
        u64::MAX
    } else {
        0
    }
}

/// A count for messages: exact below a million, else like `2.6e9`.
fn count(v: f64) -> String {
    if v < 1e6 {
        format!("{}", v.round() as u64)
    } else {
        format!("{v:.1e}")
    }
}

/// A byte count with a binary unit: `512 B`, `3.0 KiB`, `37.2 GiB`.
pub fn format_bytes(bytes: u64) -> String {
    let units = [
        ("TiB", 1u64 << 40),
        ("GiB", GIB),
        ("MiB", MIB),
        ("KiB", KIB),
    ];
    for (name, size) in units {
        if bytes >= size {
            return format!("{:.1} {name}", bytes as f64 / size as f64);
        }
    }
    format!("{bytes} B")
}

/// Parses a size: a number of bytes (`1000000`, `1e9`) or a number with a unit, `K`/`KiB`,
/// `M`/`MiB`, `G`/`GiB`, `T`/`TiB` (binary) or `KB`, `MB`, `GB`, `TB` (decimal), case
/// ignored, spaces allowed (`4 GiB`, `512m`). `None` when it is not such a size or not
/// positive.
pub fn parse_size(text: &str) -> Option<u64> {
    let t = text.trim();
    let split = t
        .find(|c: char| c.is_ascii_alphabetic() && c != 'e' && c != 'E')
        .unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let value: f64 = number.trim().parse().ok()?;
    let scale = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1.0,
        "k" | "kib" => KIB as f64,
        "m" | "mib" => MIB as f64,
        "g" | "gib" => GIB as f64,
        "t" | "tib" => (1u64 << 40) as f64,
        "kb" => 1e3,
        "mb" => 1e6,
        "gb" => 1e9,
        "tb" => 1e12,
        _ => return None,
    };
    let bytes = value * scale;
    (bytes.is_finite() && bytes >= 1.0).then(|| to_bytes(bytes))
}

/// The machine's total memory from `/proc/meminfo` (`MemTotal`), if it can be read.
pub fn machine_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    parse_meminfo(&text)
}

/// `MemTotal` of a `/proc/meminfo` text, in bytes.
fn parse_meminfo(text: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let mut words = line["MemTotal:".len()..].split_whitespace();
    let value: u64 = words.next()?.parse().ok()?;
    let scale = match words.next() {
        Some("kB") | Some("KB") | Some("kb") => 1024,
        None => 1,
        Some(_) => return None,
    };
    value.checked_mul(scale)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::balance::residual::Balance;
    use crate::model::test_models::{DenseDefault, Ring};

    /// The estimate's coefficient count, sample count and Jacobian non-zeros are those of
    /// the basis and pattern hb-core actually builds, for every kind of selection.
    #[test]
    fn sizes_match_the_real_basis_and_pattern() {
        let selections = [
            vec![HarmonicSelection::All; 3],
            vec![
                HarmonicSelection::Even,
                HarmonicSelection::Odd,
                HarmonicSelection::All,
            ],
            vec![
                HarmonicSelection::List(vec![0, 3, 3, 9, 1]),
                HarmonicSelection::Odd,
                HarmonicSelection::List(vec![2, 4]),
            ],
            vec![
                HarmonicSelection::Odd,
                HarmonicSelection::Odd,
                HarmonicSelection::Even,
            ],
        ];
        let system = Ring::new(3);
        for sels in &selections {
            for h in [1, 2, 5, 8] {
                for samples in [None, Some(4 * h + 7)] {
                    let basis = crate::SpectralBasis::new(h, sels, None, samples).unwrap();
                    let balance = Balance::new(&system, basis.clone()).unwrap();
                    let e = estimate(
                        &system,
                        h,
                        sels,
                        samples,
                        LinearSolverKind::Auto,
                        &Workload::solve(),
                    )
                    .unwrap();
                    assert_eq!(e.coefficients, basis.len(), "{sels:?} H = {h}");
                    assert_eq!(e.samples, basis.samples());
                    assert_eq!(
                        e.jacobian_nnz,
                        balance.pattern().nnz() as u64,
                        "{sels:?} H = {h}"
                    );
                    assert_eq!(
                        e.solver,
                        LinearSolverKind::Auto.resolve(balance.pattern()),
                        "{sels:?} H = {h}"
                    );
                }
            }
        }
    }

    #[test]
    fn dense_default_pattern_counts_full_blocks() {
        // The default pattern: every entry varying, so dR/dX is dense.
        let e = estimate(
            &DenseDefault,
            10,
            &[HarmonicSelection::All, HarmonicSelection::All],
            None,
            LinearSolverKind::Auto,
            &Workload::solve(),
        )
        .unwrap();
        assert_eq!(e.jacobian_nnz, 42 * 42);
        // Autonomous: the frequency is one more unknown.
        assert_eq!(e.unknowns, 43);
        assert_eq!(e.solver, LinearSolverKind::Dense);
        assert!(e
            .components
            .iter()
            .any(|c| c.kind == ComponentKind::WarmStart));
    }

    #[test]
    fn huge_counts_are_estimated_without_overflow_and_refused() {
        let system = Ring::new(4);
        let sels = vec![HarmonicSelection::All; 4];
        let e = estimate(
            &system,
            100_000,
            &sels,
            None,
            LinearSolverKind::Dense,
            &Workload::solve(),
        )
        .unwrap();
        assert_eq!(e.unknowns, 4 * 200_001);
        let err = e.check(8 * GIB).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("dense LU of 800004 unknowns"), "{msg}");
        assert!(msg.contains("above the limit of 8.0 GiB"), "{msg}");
        assert!(matches!(err, HbError::TooLarge { limit, .. } if limit == 8 * GIB));
        // A sample count near the end of usize saturates instead of overflowing.
        let e = estimate(
            &system,
            10,
            &sels,
            Some(usize::MAX / 2),
            LinearSolverKind::Auto,
            &Workload::solve(),
        )
        .unwrap();
        assert_eq!(e.total, u64::MAX);
        assert!(e.check(u64::MAX - 1).is_err());
    }

    #[test]
    fn sizes_parse_and_print() {
        assert_eq!(parse_size("1000"), Some(1000));
        assert_eq!(parse_size("1e9"), Some(1_000_000_000));
        assert_eq!(parse_size("4GiB"), Some(4 * GIB));
        assert_eq!(parse_size(" 512 m "), Some(512 * MIB));
        assert_eq!(parse_size("2.5 GB"), Some(2_500_000_000));
        assert_eq!(parse_size("1.5KiB"), Some(1536));
        assert_eq!(parse_size("lots"), None);
        assert_eq!(parse_size("-3G"), None);
        assert_eq!(parse_size("0"), None);
        assert_eq!(parse_size("3 parsecs"), None);
        assert_eq!(format_bytes(512), "512 B");
        assert_eq!(format_bytes(3 * KIB), "3.0 KiB");
        assert_eq!(format_bytes(37 * GIB + GIB / 5), "37.2 GiB");
        assert_eq!(
            parse_meminfo("MemTotal:       16318412 kB\nMemFree: 1 kB\n"),
            Some(16318412 * 1024)
        );
        assert_eq!(parse_meminfo("nothing here"), None);
    }
}
