//! [`Workload`]: what is computed with a problem, which decides what an
//! [`estimate`](super::estimate()) counts.

/// What is computed with a problem, for [`estimate`](super::estimate()). Every default is documented on its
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
    /// One solve with its stability ([`crate::HbProblem::solve`], then [`crate::hill_stability`]).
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
