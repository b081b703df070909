//! Memory estimates of a harmonic-balance computation from its sizes alone, so that a harmonic
//! or sample count that cannot fit is refused before anything big is allocated.
//!
//! [`estimate()`] needs only the system's dimension and Jacobian pattern (a list of entries),
//! the harmonic count, the per-state selections (which harmonics each state keeps, as
//! [`crate::SpectralBasis`] resolves them) and the sample count: it never builds the time
//! samples, the Jacobian pattern or a matrix. Its arithmetic is in `f64`, so sizes far beyond
//! the address space are estimated (and refused) without overflow. Printing sizes and the
//! machine's memory are the command line's (hb-cli's `size` and `memory` modules).
//!
//! - [`workload`]: what is computed ([`Workload`]: a solve, a branch, a sweep, ...).
//! - [`estimate`](mod@estimate): the components and their sum ([`MemoryEstimate`]).
//! - `blocks`: the block structure of `dR/dX` and the fill of its sparse LU.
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
//! | dense LU ([`LinearSolverKind::Dense`](crate::LinearSolverKind::Dense)) | `8 M^2` for the matrix, `8` per non-zero for the solver's copy of the pattern |
//! | sparse LU | `14` per factor entry (`L + U`: values, indices, numeric workspace), `16` per non-zero of the pattern |
//! | Stability of a system of at most 16 states ([`crate::floquet_stability`], the orbit's monodromy) | `8 ((4n)^2 + 8 n^2 + 4 n^2 + 8 (H + 1))` for the collocation, plus for forced systems of at most 600 unknowns the parity check's `24 M^2 + 128 nnz` and a second set of FFT buffers |
//! | Hill stability of larger systems ([`crate::hill_stability`]) | `48 M_f^2`, six dense `M_f x M_f` real matrices (the dense Jacobian, the Hill matrix, the Schur form and its vectors, the complex eigenvectors), and `64` per non-zero of the full basis' Jacobian; `M_f = n (2H + 1)` |
//! | warm start of an autonomous system | `16 (n + aux) + 100` per time sample, up to [`WARM_START_SAMPLES`] ([`crate::time::warmstart`]) |
//! | a continuation branch | `16 M + 128 n + 256` per point (coefficients, tangent, stability and the report) |
//! | a sweep's results | `2 (96 + 8 k)` per grid point with `k` outputs (the rows, then the sorted whole) |
//!
//! faer also keeps a one-time workspace of a few tens of MiB after its first dense
//! factorisation and eigendecomposition; it does not grow with the problem and is not counted.
//!
//! Which LU is used is the rule of [`LinearSolverKind::Auto`](crate::LinearSolverKind::Auto) applied to the sizes
//! ([`LinearSolverKind::resolve_size`](crate::LinearSolverKind::resolve_size)). The sparse fill is estimated on the blocks: the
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

pub mod estimate;
pub mod workload;

mod blocks;

pub use estimate::{estimate, ComponentKind, MemoryComponent, MemoryEstimate};
pub use workload::Workload;

/// The most samples a warm-start time integration keeps ([`crate::time::warmstart`]: 4800 time
/// units at a step of 0.02, plus the first sample).
pub const WARM_START_SAMPLES: usize = 240_001;
