//! Two-parameter continuation of a fold, a period doubling or a Neimark-Sacker point: the
//! curve of such points of a forced or autonomous branch in a second parameter, and the cusps
//! on a fold curve, where two fold curves meet.
//!
//! The unknowns are `z = (Y, lambda_1, lambda_2)`, the orbit's unknowns and both parameters:
//! `Y = X`, the coefficients, for a forced system; `Y = (X, omega)` for an autonomous one,
//! whose equations include the phase condition of [`crate::problem::autonomous`] (its
//! reference moved to each point of the curve as it is accepted). The equations are the HB
//! residual `R(Y; lambda) = 0` (with the phase row) and one scalar condition
//! `g(Y; lambda) = 0`, the last component of the solution of the bordered system
//!
//! ```text
//! [ A  b ] [ v ]   [ 0 ]
//! [ c^T 0 ] [ g ] = [ 1 ]
//! ```
//!
//! (the minimally augmented systems of Govaerts, *Numerical Methods for Bifurcations of
//! Dynamical Equilibria*, SIAM 2000): `g` vanishes exactly where `A` is singular. For a fold
//! `A = dR/dY`: `dR/dX` of a forced system; of an autonomous one, `dR/dX` bordered by the
//! `omega` column `D X` and the phase row, regular on a cycle whose only multiplier at `+1` is
//! the trivial one and singular at a fold of cycles. For a period doubling `A` is the block on the odd harmonics of the Jacobian of
//! the doubled-period problem (base frequency halved, `2H` harmonics) at the orbit written on
//! that basis: a multiplier at `-1` is a `T`-antiperiodic Floquet mode, carried by exactly
//! those harmonics (see [`crate::branch::switch`]); for an autonomous system the doubled
//! basis is taken at `omega / 2` of the cycle's own `omega`, and neither the `omega` column
//! nor the phase row enters the odd block. For a Neimark-Sacker point `A` is
//! `dR/dX + i kappa I` on the full basis (Hill's: every harmonic of every state), realified
//! as `[[J, -kappa I], [kappa I, J]]`: a Floquet exponent `i kappa` is a multiplier on the unit
//! circle; `kappa` is one more unknown and the complex `g` two conditions (its real and
//! imaginary parts), with the borders built from a complex null vector and `i` times it.
//! `b` and `c` are the left and right null vectors of `A` at the event (inverse iteration). The curve is followed by pseudo-arclength
//! continuation in `z`; `dR/dY` is exact, the parameter columns are central differences, and
//! the row of `g` forward differences (one bordered solve per unknown: the method is meant for
//! the small systems whose stability charts users draw, a few hundred unknowns at most).
//!
//! **Cusps.** On a fold curve, the projection onto the parameter plane has a cusp where the
//! tangent's two parameter components vanish together (the curve turns back in the plane
//! while moving on in `X`). A sign change of either component between two points is located
//! by bisection on the step, and it is a cusp when the other component is also within
//! [`CUSP_SPEED`] of zero there (otherwise it is the curve turning in one parameter only).
//! Period-doubling curves are not searched for codimension-two points.

use crate::balance::form::FormBalance;
use crate::branch::continuation::{Event, EventKind};
use crate::error::{HbError, Stage};
use crate::problem::bordered::Bordered;
use crate::problem::HbProblem;
use crate::solver::linear::{LinearSolver, LinearSolverKind};
use crate::solver::null_vector::{inverse_iteration, NullVectorError};
use crate::solver::pattern::SparsityPattern;
use crate::spectral::basis::Coefficient;
use crate::spectral::orbit::Orbit;

/// How a fold is tracked in two parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackOptions {
    /// The branch's own parameter (index), the event's.
    pub first: usize,
    /// Its range: the curve ends when it leaves it.
    pub first_range: (f64, f64),
    /// The second parameter (index).
    pub second: usize,
    /// The second parameter's range: the curve is followed from the event towards each of
    /// its ends in turn, and ends on each side where it leaves either range.
    pub second_range: (f64, f64),
    /// The initial arclength step in `z`. Default `|second_range| / 100`.
    pub step: Option<f64>,
    /// The most points on each side of the event. Default 500.
    pub max_points: usize,
}

impl TrackOptions {
    /// Options for the fold of a branch in parameter `first` (range `first_range`) tracked in
    /// parameter `second` over `second_range`, defaults elsewhere.
    pub fn new(
        first: usize,
        first_range: (f64, f64),
        second: usize,
        second_range: (f64, f64),
    ) -> Self {
        Self {
            first,
            first_range,
            second,
            second_range,
            step: None,
            max_points: 500,
        }
    }
}

/// One point of a fold curve.
#[derive(Clone, Debug)]
pub struct CurvePoint {
    /// The first parameter's value.
    pub parameter: f64,
    /// The second parameter's value.
    pub second: f64,
    /// The orbit at the fold.
    pub orbit: Orbit,
    /// Every parameter, in the system's order.
    pub parameters: Vec<f64>,
}

/// Why a fold curve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CurveEnd {
    /// It left the range of one of the parameters (both sides of the event).
    LeftRange,
    /// The point budget ran out.
    PointBudget,
    /// The corrector failed down to the smallest step.
    StepTooSmall,
}

/// A fold curve: its points in order along the curve (from the `second_range.0` side to the
/// `second_range.1` side through the event), its cusps, and why it ended.
#[derive(Clone, Debug)]
pub struct FoldCurve {
    /// The points.
    pub points: Vec<CurvePoint>,
    /// The cusps located on it.
    pub cusps: Vec<CurvePoint>,
    /// Why it ended (the worse of its two sides).
    pub end: CurveEnd,
}

/// A sign change of one parameter component of the tangent is a cusp when the other is
/// below this there (components of the unit tangent in `z`).
pub const CUSP_SPEED: f64 = 1e-3;

/// The stage of a failed track.
const TRACK: &str = "the fold curve";

/// Tracks the fold, period doubling or Neimark-Sacker `event` of a branch of `problem` in
/// two parameters as `options` says.
///
/// Errors: [`HbError::InvalidInput`] for another kind of event, the same parameter twice, or
/// a Neimark-Sacker point of an autonomous system or of a structure in second-order form; [`HbError::Numerical`] when the event cannot be corrected onto
/// the fold curve.
pub fn track_fold(
    problem: &HbProblem<'_>,
    event: &Event,
    options: &TrackOptions,
) -> Result<FoldCurve, HbError> {
    if event.kind == EventKind::NeimarkSacker && problem.is_second_order() {
        return Err(HbError::InvalidInput(
            "a Neimark-Sacker point of a structure in second-order form cannot be tracked yet"
                .into(),
        ));
    }
    let condition = match event.kind {
        EventKind::Fold => Condition::Fold,
        EventKind::PeriodDoubling => Condition::PeriodDoubling,
        EventKind::NeimarkSacker => Condition::NeimarkSacker,
        other => {
            return Err(HbError::InvalidInput(format!(
                "two-parameter tracking follows a fold, a period doubling or a Neimark-Sacker \
                 point, not a {}",
                other.name()
            )))
        }
    };
    if event.kind == EventKind::NeimarkSacker && problem.is_autonomous() {
        return Err(HbError::InvalidInput(
            "a Neimark-Sacker point of an autonomous system cannot be tracked yet".into(),
        ));
    }
    if options.first == options.second {
        return Err(HbError::InvalidInput(
            "a fold is tracked in two different parameters".into(),
        ));
    }
    let mut at = problem.clone();
    for (i, &v) in event.parameters.iter().enumerate() {
        at = at.with_parameter_index(i, v)?;
    }
    let mut fold = Fold::new(&at, options, condition)?;
    // A Neimark-Sacker point's extra unknown: the exponent's imaginary part kappa, from the
    // critical multiplier e^{i kappa T}.
    let kappa = event
        .multiplier
        .map_or(0.0, |mu| mu.arg().abs() / event.orbit.period());
    let mut z0 = fold.pack(&event.orbit, &event.parameters, kappa);
    fold.set_phase_reference(&z0)?;
    fold.set_border(&z0)?;
    // Onto the curve at the event's second parameter, then the first tangent.
    let n = z0.len();
    let m = fold.m();
    let mut fix = vec![0.0; n];
    fix[m + 1] = 1.0;
    let target = z0.clone();
    if !fold.correct(&mut z0, &fix, &target)? {
        return Err(HbError::numerical(
            Stage::new(TRACK),
            "the fold could not be corrected onto the fold curve at its own parameters",
        ));
    }
    let t0 = fold.tangent(&z0, &fix)?;
    let step = options
        .step
        .unwrap_or((options.second_range.1 - options.second_range.0).abs() / 100.0);
    // One side towards each end of the second range.
    let towards_hi = if t0[m + 1] >= 0.0 { 1.0 } else { -1.0 };
    let mut sides = Vec::new();
    let mut cusps = Vec::new();
    let mut end = CurveEnd::LeftRange;
    for sign in [-towards_hi, towards_hi] {
        let t: Vec<f64> = t0.iter().map(|v| v * sign).collect();
        let (points, side_cusps, side_end) = fold.follow(&z0, &t, step, options)?;
        if side_end != CurveEnd::LeftRange {
            end = side_end;
        }
        sides.push(points);
        cusps.extend(side_cusps);
    }
    // From the low end of the second range through the event to the high end.
    let mut low = sides.remove(0);
    low.reverse();
    let event_point = fold.point(&z0);
    let mut points = low;
    points.push(event_point);
    points.extend(sides.remove(0));
    if points
        .first()
        .zip(points.last())
        .is_some_and(|(a, b)| a.second > b.second)
    {
        points.reverse();
    }
    Ok(FoldCurve { points, cusps, end })
}

/// The fold system in `z = (Y, lambda_1, lambda_2)`.
struct Fold<'a, 'p> {
    problem: &'p HbProblem<'a>,
    /// `R` and the phase condition with both parameters free: its unknowns are `z`'s first
    /// `m + 2`.
    core: Bordered<'a>,
    first: usize,
    second: usize,
    ranges: [(f64, f64); 2],
    values: Vec<f64>,
    /// A residual buffer of the core's length.
    r: Vec<f64>,
    /// What vanishes on the curve.
    condition: Condition,
    /// The border columns `b` and rows `c` of the bordered matrix (one each, or two for the
    /// complex condition of a Neimark-Sacker point, realified).
    b: Vec<Vec<f64>>,
    c: Vec<Vec<f64>>,
    /// The dense LU of the bordered matrix `(k + 1)` and of the Newton matrix `(m + 2)`.
    bordered: LinearSolver,
    newton: LinearSolver,
    /// For a period doubling: the doubled-period problem's balance, the indices of its odd
    /// harmonics (where the critical block lives) and a buffer for the embedded orbit.
    doubled: Option<Doubled<'a>>,
    /// For a Neimark-Sacker point: the balance on the full basis (every harmonic of every
    /// state, as Hill's method uses) and a buffer for the orbit written on it.
    full: Option<Full<'a>>,
}

/// What is tracked.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Condition {
    /// `dR/dX` singular.
    Fold,
    /// The doubled-period Jacobian's odd block singular.
    PeriodDoubling,
    /// `dR/dX + i kappa I` on the full basis singular (a Floquet exponent `i kappa`).
    NeimarkSacker,
}

/// The full basis of a Neimark-Sacker curve.
struct Full<'a> {
    balance: crate::balance::residual::Balance<'a>,
    x: Vec<f64>,
    values: Vec<f64>,
}

/// The doubled-period side of a period-doubling curve.
struct Doubled<'a> {
    problem: HbProblem<'a>,
    balance: FormBalance<'a>,
    odd: Vec<usize>,
    x: Vec<f64>,
    values: Vec<f64>,
}

/// A corrected point of the curve in `z` with its unit tangent.
type PointAndTangent = (Vec<f64>, Vec<f64>);

/// Newton iterations of the corrector before a step is halved.
const CORRECTOR_ITERATIONS: usize = 10;

impl<'a, 'p> Fold<'a, 'p> {
    fn new(
        problem: &'p HbProblem<'a>,
        options: &TrackOptions,
        condition: Condition,
    ) -> Result<Self, HbError> {
        let period_doubling = condition == Condition::PeriodDoubling;
        let core = Bordered::new(problem, &[options.first, options.second])?;
        let m = core.free_start();
        let dense = |n: usize| {
            LinearSolver::new(&SparsityPattern::dense(n), LinearSolverKind::Dense)
                .map_err(|e| HbError::InvalidInput(e.to_string()))
        };
        let doubled = if period_doubling {
            let h = problem.basis().harmonics();
            // An autonomous cycle's half frequency is `omega / 2` of its own: no subharmonic.
            let p2 = if problem.is_autonomous() {
                problem.clone()
            } else {
                problem
                    .clone()
                    .with_subharmonic(2 * problem.subharmonic())?
            }
            .with_harmonics(2 * h)?;
            let b2 = p2.balance()?;
            let odd: Vec<usize> = p2
                .basis()
                .states()
                .iter()
                .flat_map(|sb| {
                    (0..sb.len()).filter_map(move |a| match sb.describe(a) {
                        Coefficient::Cos(k) | Coefficient::Sin(k) if k % 2 == 1 => {
                            Some(sb.offset + a)
                        }
                        _ => None,
                    })
                })
                .collect();
            Some(Doubled {
                x: vec![0.0; b2.len()],
                values: vec![0.0; b2.pattern().nnz()],
                balance: b2,
                problem: p2,
                odd,
            })
        } else {
            None
        };
        let full = if condition == Condition::NeimarkSacker {
            let system = problem.system();
            let h = problem.basis().harmonics();
            let n = system.info().dim();
            let degree = system.info().hints().polynomial_degree;
            let samples = problem
                .basis()
                .samples()
                .max(crate::spectral::basis::default_samples(h, degree));
            let basis = crate::spectral::basis::SpectralBasis::new(
                h,
                &vec![crate::spectral::selection::HarmonicSelection::All; n],
                degree,
                Some(samples),
            )?;
            let balance = crate::balance::residual::Balance::new(system, basis)?;
            Some(Full {
                x: vec![0.0; balance.len()],
                values: vec![0.0; balance.pattern().nnz()],
                balance,
            })
        } else {
            None
        };
        let k = match (&doubled, &full) {
            (Some(d), _) => d.odd.len(),
            (_, Some(f)) => 2 * f.balance.len(),
            _ => m,
        };
        let conditions = if condition == Condition::NeimarkSacker {
            2
        } else {
            1
        };
        Ok(Self {
            condition,
            full,
            doubled,
            problem,
            values: vec![0.0; core.pattern().nnz()],
            r: vec![0.0; core.pattern().dim()],
            core,
            first: options.first,
            second: options.second,
            ranges: [options.first_range, options.second_range],
            b: vec![vec![0.0; k]; conditions],
            c: vec![vec![0.0; k]; conditions],
            bordered: dense(k + conditions)?,
            newton: dense(m + 1 + conditions)?,
        })
    }

    /// The number of the orbit's unknowns `Y` (`M`, or `M + 1` with `omega`).
    fn m(&self) -> usize {
        self.core.free_start()
    }

    /// The number of HB coefficients `M`.
    fn coefficients(&self) -> usize {
        self.core.coefficients()
    }

    /// The number of scalar conditions (1, or 2 for the complex one).
    fn conditions(&self) -> usize {
        self.b.len()
    }

    /// The number of unknowns: `Y`, both parameters, and `kappa` for a Neimark-Sacker curve.
    fn n(&self) -> usize {
        self.m() + 1 + self.conditions()
    }

    fn pack(&self, orbit: &Orbit, p: &[f64], kappa: f64) -> Vec<f64> {
        let mut z = orbit.coefficients().to_vec();
        if self.core.autonomous() {
            z.push(orbit.omega());
        }
        z.push(p[self.first]);
        z.push(p[self.second]);
        if self.condition == Condition::NeimarkSacker {
            z.push(kappa);
        }
        z
    }

    /// The parameters at `z` and the base frequency, checked positive.
    fn set(&self, z: &[f64]) -> Result<(Vec<f64>, f64), HbError> {
        let y = &z[..self.m() + 2];
        let omega = self.core.omega_at(y);
        if omega.is_finite() && omega > 0.0 {
            Ok((self.core.parameters_at(y), omega))
        } else {
            Err(HbError::numerical(
                Stage::new(TRACK),
                format!("the base frequency left the positive axis ({omega})"),
            ))
        }
    }

    /// Moves the phase condition's reference to the orbit of `z` (autonomous only).
    fn set_phase_reference(&mut self, z: &[f64]) -> Result<(), HbError> {
        if self.core.autonomous() {
            let k = self.coefficients();
            self.core.set_phase_reference(&z[..k])?;
        }
        Ok(())
    }

    /// `R` and the phase condition at `z` into `r[..m]`.
    fn residual(&mut self, z: &[f64], r: &mut [f64]) -> Result<(), HbError> {
        let m = self.m();
        self.core.equations(&z[..m + 2], &mut self.r)?;
        r[..m].copy_from_slice(&self.r[..m]);
        Ok(())
    }

    /// `J_Y` at `z` (with the `omega` column and the phase row of an autonomous system),
    /// dense column-major `m x m`.
    fn jx(&mut self, z: &[f64]) -> Result<Vec<f64>, HbError> {
        let m = self.m();
        self.core.jacobian_block(&z[..m + 2], &mut self.values)?;
        let mut d = vec![0.0; m * m];
        for ((r, c), v) in self.core.pattern().positions().zip(&self.values) {
            if r < m && c < m {
                d[c * m + r] = *v;
            }
        }
        Ok(d)
    }

    /// The matrix singular on the curve, dense column-major `k x k`: `J_X` for a fold; for a
    /// period doubling, the block on the odd harmonics of the doubled-period Jacobian at the
    /// orbit written on that basis.
    fn critical(&mut self, z: &[f64]) -> Result<Vec<f64>, HbError> {
        let (parameters, omega) = self.set(z)?;
        let (m, coefficients) = (self.m(), self.coefficients());
        if let Some(f) = self.full.as_mut() {
            let orbit = Orbit::new(
                self.problem.shared_basis().clone(),
                z[..coefficients].to_vec(),
                omega,
            );
            orbit.write_on(f.balance.basis(), &mut f.x);
            f.balance
                .jacobian(&f.x, omega, &parameters, &mut f.values)?;
            let kf = f.balance.len();
            let kappa = z[m + 2];
            // [[J, -kappa I], [kappa I, J]], column-major 2 kf.
            let k = 2 * kf;
            let mut a = vec![0.0; k * k];
            for ((r, c), v) in f.balance.pattern().positions().zip(&f.values) {
                a[c * k + r] = *v;
                a[(c + kf) * k + r + kf] = *v;
            }
            for i in 0..kf {
                a[(i + kf) * k + i] = -kappa;
                a[i * k + i + kf] = kappa;
            }
            return Ok(a);
        }
        let Some(d) = self.doubled.as_mut() else {
            return self.jx(z);
        };
        let orbit = Orbit::new(
            self.problem.shared_basis().clone(),
            z[..coefficients].to_vec(),
            omega,
        );
        orbit.write_on_multiple(d.problem.basis(), 2, &mut d.x);
        d.balance
            .jacobian(&d.x, omega / 2.0, &parameters, &mut d.values)?;
        let k = d.odd.len();
        // Dense position of each full index in the odd block (usize::MAX elsewhere).
        let mut at = vec![usize::MAX; d.balance.len()];
        for (j, &i) in d.odd.iter().enumerate() {
            at[i] = j;
        }
        let mut a = vec![0.0; k * k];
        for ((r, c), v) in d.balance.pattern().positions().zip(&d.values) {
            let (rr, cc) = (at[r], at[c]);
            if rr != usize::MAX && cc != usize::MAX {
                a[cc * k + rr] = *v;
            }
        }
        Ok(a)
    }

    /// The size of the critical matrix.
    fn k(&self) -> usize {
        self.b[0].len()
    }

    /// Factors `[A B; C^T 0]` at `z`, `A` the critical matrix.
    fn factor_bordered(&mut self, z: &[f64]) -> Result<(), HbError> {
        let (k, e) = (self.k(), self.conditions());
        let crit = self.critical(z)?;
        let n = k + e;
        let mut a = vec![0.0; n * n];
        for c in 0..k {
            a[c * n..c * n + k].copy_from_slice(&crit[c * k..c * k + k]);
            for j in 0..e {
                a[c * n + k + j] = self.c[j][c];
            }
        }
        for j in 0..e {
            a[(k + j) * n..(k + j) * n + k].copy_from_slice(&self.b[j]);
        }
        self.bordered
            .factor(&a)
            .map_err(|_| HbError::numerical(Stage::new(TRACK), "a singular bordered matrix"))
    }

    /// The conditions at `z`: `g`, or `(Re g, Im g)` of the complex one.
    fn g(&mut self, z: &[f64]) -> Result<Vec<f64>, HbError> {
        self.factor_bordered(z)?;
        let (m, e) = (self.k(), self.conditions());
        let mut rhs = vec![0.0; m + e];
        rhs[m] = 1.0;
        self.bordered
            .solve_in_place(&mut rhs)
            .map_err(|_| HbError::numerical(Stage::new(TRACK), "a singular bordered matrix"))?;
        Ok(rhs[m..].to_vec())
    }

    /// `b` and `c`: the left and right null vectors of the critical matrix at `z`
    /// (normalised; inverse iteration with it and its transpose, shifted a little since it is
    /// singular there), so that the bordered matrix is regular on the curve near `z`.
    fn set_border(&mut self, z: &[f64]) -> Result<(), HbError> {
        let k = self.k();
        let a = self.critical(z)?;
        let transposed: Vec<f64> = (0..k * k).map(|i| a[(i % k) * k + i / k]).collect();
        let right = null_vector(&a, k)?;
        let left = null_vector(&transposed, k)?;
        if self.conditions() == 1 {
            self.c = vec![right];
            self.b = vec![left];
        } else {
            // A complex null vector u + i v realified as (u, v), and i (u + i v) as (-v, u).
            let times_i = |w: &[f64]| {
                let h = w.len() / 2;
                let mut out: Vec<f64> = w[h..].iter().map(|v| -v).collect();
                out.extend_from_slice(&w[..h]);
                out
            };
            self.c = vec![times_i(&right), right].into_iter().rev().collect();
            self.b = vec![times_i(&left), left].into_iter().rev().collect();
        }
        Ok(())
    }

    /// `dF/dz_k` for a parameter unknown `k >= m` by central differences of `R` (and `g`).
    fn parameter_column(&mut self, z: &[f64], k: usize) -> Result<Vec<f64>, HbError> {
        let m = self.m();
        let h = 1e-6 * z[k].abs().max(1.0);
        let mut zp = z.to_vec();
        zp[k] += h;
        let mut rp = vec![0.0; m];
        self.residual(&zp, &mut rp)?;
        zp[k] = z[k] - h;
        let mut rm = vec![0.0; m];
        self.residual(&zp, &mut rm)?;
        Ok(rp
            .iter()
            .zip(&rm)
            .map(|(a, b)| (a - b) / (2.0 * h))
            .collect())
    }

    /// `F(z) = (R, g)`.
    fn equations(&mut self, z: &[f64]) -> Result<Vec<f64>, HbError> {
        let m = self.m();
        let mut f = vec![0.0; m];
        self.residual(z, &mut f)?;
        f.extend(self.g(z)?);
        Ok(f)
    }

    /// The Newton matrix `[DF(z); a^T]`, dense column-major `(m + 2)^2`.
    fn newton_matrix(&mut self, z: &[f64], a: &[f64]) -> Result<Vec<f64>, HbError> {
        let m = self.m();
        let (n, e) = (self.n(), self.conditions());
        let mut d = vec![0.0; n * n];
        let g0 = self.g(z)?;
        let jx = self.jx(z)?;
        for c in 0..m {
            d[c * n..c * n + m].copy_from_slice(&jx[c * m..c * m + m]);
        }
        // The parameters' columns of R (kappa, the last unknown of a Neimark-Sacker curve,
        // does not enter R).
        for k in m..m + 2 {
            let col = self.parameter_column(z, k)?;
            d[k * n..k * n + m].copy_from_slice(&col);
        }
        // The rows of the conditions by forward differences.
        let mut zp = z.to_vec();
        for k in 0..n {
            let h = 1e-7 * z[k].abs().max(1.0);
            zp[k] = z[k] + h;
            let gk = self.g(&zp)?;
            zp[k] = z[k];
            for j in 0..e {
                d[k * n + m + j] = (gk[j] - g0[j]) / h;
            }
        }
        for k in 0..n {
            d[k * n + n - 1] = a[k];
        }
        Ok(d)
    }

    /// Newton on `F(z) = 0`, `a^T (z - target) = 0` from `z`; whether it converged.
    fn correct(&mut self, z: &mut [f64], a: &[f64], target: &[f64]) -> Result<bool, HbError> {
        let m = self.m();
        for _ in 0..CORRECTOR_ITERATIONS {
            let f = match self.equations(z) {
                Ok(f) => f,
                Err(e) if e.is_input() => return Err(e),
                Err(_) => return Ok(false),
            };
            let constraint: f64 = a
                .iter()
                .zip(z.iter().zip(target))
                .map(|(ai, (zi, ti))| ai * (zi - ti))
                .sum();
            let mut rhs: Vec<f64> = f.iter().map(|v| -v).collect();
            rhs.push(-constraint);
            let scale = 1.0 + norm(&z[..m]);
            if norm(&rhs) <= 1e-10 * scale {
                return Ok(true);
            }
            let Ok(d) = self.newton_matrix(z, a) else {
                return Ok(false);
            };
            if self.newton.factor(&d).is_err() || self.newton.solve_in_place(&mut rhs).is_err() {
                return Ok(false);
            }
            for (zi, dz) in z.iter_mut().zip(&rhs) {
                *zi += dz;
            }
            if z.iter().any(|v| !v.is_finite()) {
                return Ok(false);
            }
        }
        let f = self.equations(z).ok();
        Ok(f.is_some_and(|f| norm(&f) <= 1e-9 * (1.0 + norm(&z[..m]))))
    }

    /// The unit tangent at `z` with `previous^T t > 0`.
    fn tangent(&mut self, z: &[f64], previous: &[f64]) -> Result<Vec<f64>, HbError> {
        let n = self.n();
        let d = self.newton_matrix(z, previous)?;
        let mut t = vec![0.0; n];
        t[n - 1] = 1.0;
        self.newton
            .factor(&d)
            .and_then(|()| self.newton.solve_in_place(&mut t))
            .map_err(|_| HbError::numerical(Stage::new(TRACK), "a singular tangent system"))?;
        let nt = norm(&t);
        if !(nt.is_finite() && nt > 0.0) {
            return Err(HbError::numerical(Stage::new(TRACK), "no tangent"));
        }
        t.iter_mut().for_each(|v| *v /= nt);
        Ok(t)
    }

    fn inside(&self, z: &[f64]) -> bool {
        let m = self.m();
        [0, 1].iter().all(|&j| {
            let (a, b) = self.ranges[j];
            let v = z[m + j];
            v >= a.min(b) && v <= a.max(b)
        })
    }

    fn point(&self, z: &[f64]) -> CurvePoint {
        let m = self.m();
        let y = &z[..m + 2];
        let orbit = Orbit::new(
            self.problem.shared_basis().clone(),
            z[..self.coefficients()].to_vec(),
            self.core.omega_at(y),
        );
        CurvePoint {
            parameter: z[m],
            second: z[m + 1],
            orbit,
            parameters: self.core.parameters_at(y),
        }
    }

    /// The corrected point at arclength `sigma` from `z` along `t`, with its tangent.
    fn step_from(
        &mut self,
        z: &[f64],
        t: &[f64],
        sigma: f64,
    ) -> Result<Option<PointAndTangent>, HbError> {
        let target: Vec<f64> = z.iter().zip(t).map(|(a, b)| a + sigma * b).collect();
        let mut y = target.clone();
        if !self.correct(&mut y, t, &target)? {
            return Ok(None);
        }
        let tn = self.tangent(&y, t)?;
        Ok(Some((y, tn)))
    }

    /// Follows the curve from `z` along `t`: its points (not `z`), cusps and end.
    fn follow(
        &mut self,
        z: &[f64],
        t: &[f64],
        step: f64,
        options: &TrackOptions,
    ) -> Result<(Vec<CurvePoint>, Vec<CurvePoint>, CurveEnd), HbError> {
        let m = self.m();
        let (min_step, max_step) = (step * 1e-5, step * 10.0);
        let mut sigma = step;
        let (mut z, mut t) = (z.to_vec(), t.to_vec());
        let mut points = Vec::new();
        let mut cusps = Vec::new();
        while points.len() < options.max_points {
            match self.step_from(&z, &t, sigma)? {
                None => {
                    sigma /= 2.0;
                    if sigma < min_step {
                        return Ok((points, cusps, CurveEnd::StepTooSmall));
                    }
                }
                Some((y, tn)) => {
                    // One cusp per step at most (both components change sign at one); cusps
                    // are where fold curves meet.
                    let folds = self.doubled.is_none();
                    for j in [0, 1].into_iter().filter(|_| folds) {
                        if t[m + j] * tn[m + j] < 0.0 {
                            if let Some(c) = self.locate_cusp(&z, &t, sigma, j)? {
                                cusps.push(c);
                                break;
                            }
                        }
                    }
                    if !self.inside(&y) {
                        return Ok((points, cusps, CurveEnd::LeftRange));
                    }
                    points.push(self.point(&y));
                    // The phase condition's reference moves to the accepted orbit; the
                    // tangent follows it.
                    let tn = if self.core.autonomous() {
                        self.set_phase_reference(&y)?;
                        self.tangent(&y, &tn)?
                    } else {
                        tn
                    };
                    (z, t) = (y, tn);
                    sigma = (sigma * 1.3).min(max_step);
                }
            }
        }
        Ok((points, cusps, CurveEnd::PointBudget))
    }

    /// Bisection on the step from `z` along `t` for the sign change of tangent component
    /// `m + j` within `(0, sigma)`; a cusp when the other parameter component is below
    /// [`CUSP_SPEED`] there.
    fn locate_cusp(
        &mut self,
        z: &[f64],
        t: &[f64],
        sigma: f64,
        j: usize,
    ) -> Result<Option<CurvePoint>, HbError> {
        let m = self.m();
        let (mut lo, mut hi) = (0.0, sigma);
        let sign0 = t[m + j].signum();
        let mut found: Option<PointAndTangent> = None;
        for _ in 0..50 {
            let mid = 0.5 * (lo + hi);
            let Some((y, tn)) = self.step_from(z, t, mid)? else {
                return Ok(None);
            };
            if tn[m + j].signum() == sign0 {
                lo = mid;
            } else {
                hi = mid;
            }
            found = Some((y, tn));
            if hi - lo <= 1e-12 * sigma.max(1e-300) {
                break;
            }
        }
        Ok(found.and_then(|(y, tn)| (tn[m + 1 - j].abs() < CUSP_SPEED).then(|| self.point(&y))))
    }
}

/// The null vector of the nearly singular dense column-major `k x k` matrix `a`, normalised:
/// three steps of inverse iteration (the diagonal shifted by `1e-12`).
fn null_vector(a: &[f64], k: usize) -> Result<Vec<f64>, HbError> {
    let mut lu = LinearSolver::new(&SparsityPattern::dense(k), LinearSolverKind::Dense)
        .map_err(|e| HbError::InvalidInput(e.to_string()))?;
    let mut shifted = a.to_vec();
    for i in 0..k {
        shifted[i * k + i] += 1e-12;
    }
    let singular = |_| HbError::numerical(Stage::new(TRACK), "the critical matrix at the event");
    lu.factor(&shifted).map_err(singular)?;
    inverse_iteration(&mut lu, k, None).map_err(|e| match e {
        NullVectorError::Solve(e) => singular(e),
        NullVectorError::Vanished => {
            HbError::numerical(Stage::new(TRACK), "no null vector at the event")
        }
    })
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}
