//! [`ContinuationOptions`]: what a continuation run follows (a parameter, by its index, over an
//! interval) and how (steps, point budget, stability, corrector cap).

/// The point budget of a run unless set: [`ContinuationOptions::max_points`].
pub const DEFAULT_MAX_POINTS: usize = 5000;

/// Options of a continuation run. Every default is documented on its field.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuationOptions {
    /// The free parameter: its index in the system's order (from a name by
    /// [`crate::HbProblem::parameter_index`]).
    pub parameter: usize,
    /// Where the branch starts.
    pub from: f64,
    /// Where it ends.
    pub to: f64,
    /// The initial arclength step. Default `|to - from| / 100`.
    pub step: Option<f64>,
    /// The smallest step before giving up. Default `1e-6 * step`.
    pub min_step: Option<f64>,
    /// The largest step. Default `10 * step`.
    pub max_step: Option<f64>,
    /// The point budget. Default [`DEFAULT_MAX_POINTS`] (5000).
    pub max_points: usize,
    /// Whether to compute stability (and stability events) at every point. Default `true`.
    pub stability: bool,
    /// The corrector's iteration cap. Default 12.
    pub max_corrector_iterations: usize,
    /// Whether the corrector takes chord steps ([`crate::NewtonOptions::chord`]): its start is
    /// close enough that one full step and a chord step usually converge. Default `true`; the
    /// points then meet the corrector's tolerance without the last full step's overshoot.
    pub chord: bool,
    /// Whether each verdict of Hill's method is checked against the monodromy matrix
    /// ([`crate::Hill::with_check`]); `None` (the default) checks systems with at most
    /// [`crate::branch::stability::CHECKED_STATES`] states (which use Hill's method only with
    /// [`crate::StabilityMethod::Hill`]).
    pub check_stability: Option<bool>,
    /// How stability is computed ([`crate::StabilityMethod`]); default `Auto`: the monodromy
    /// of each orbit's linearisation for small systems, Hill's method for large ones.
    pub stability_method: crate::branch::floquet::StabilityMethod,
}

impl ContinuationOptions {
    /// Options for a branch in the parameter with index `parameter` from `from` to `to`,
    /// defaults elsewhere.
    pub fn new(parameter: usize, from: f64, to: f64) -> Self {
        Self {
            parameter,
            from,
            to,
            step: None,
            min_step: None,
            max_step: None,
            max_points: DEFAULT_MAX_POINTS,
            stability: true,
            max_corrector_iterations: 12,
            chord: true,
            check_stability: None,
            stability_method: Default::default(),
        }
    }
}
