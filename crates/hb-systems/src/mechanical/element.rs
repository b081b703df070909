//! Local nonlinear elements: what a user gives ([`Element`]) and their force laws with exact
//! (piecewise) derivatives.
//!
//! An element acts on one dof (to ground, `d = q_a`) or between two (`d = q_a - q_b`, `+f` on
//! `q_a`, `-f` on `q_b`); `dv` is the velocity of `d`.
//!
//! | kind | force | derivative |
//! | --- | --- | --- |
//! | cubic spring | `k3 d^3` | `3 k3 d^2` |
//! | unilateral spring | `stiffness max(d - gap, 0)` | `stiffness` in contact, else 0 (piecewise) |
//! | Jenkins | spring `stiffness` in series with a Coulomb slider of limit `slip_force` (hysteretic) | `stiffness` sticking, 0 slipping (the tangent; see below) |
//! | force | an expression in `d`, `dv`, `t` and the parameters | symbolic, by `d` and `dv` |
//!
//! The Jenkins element has memory: over a period its force is found by marching over the time
//! samples twice from an unstressed slider (the first pass settles the slider's state, the
//! second is recorded), as NLvib and pyHarm do. Its Jacobian is the exact derivative of that
//! march: the tangent at each sample (`stiffness` while sticking, 0 while slipping) and, for a
//! sticking sample, `-stiffness` on the displacement of the sample where the slider last
//! slipped (a [`hb_core::MemoryEntry`]: the force there is `stiffness (d_j - d_s) +- slip`).

use super::expressions::ForceLaw;

/// A number or the name of a parameter (so that continuation, targets and sweeps can vary it).
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A fixed number.
    Number(f64),
    /// For matrix entries an expression in the parameters (`"1 + kc"`); for element values
    /// the name of a parameter.
    Expression(String),
}

impl From<f64> for Value {
    fn from(v: f64) -> Self {
        Value::Number(v)
    }
}

impl From<&str> for Value {
    fn from(s: &str) -> Self {
        Value::Expression(s.to_string())
    }
}

impl From<String> for Value {
    fn from(s: String) -> Self {
        Value::Expression(s)
    }
}

/// What kind of element, with its values.
#[derive(Clone, Debug, PartialEq)]
pub enum ElementKind {
    /// `f = k3 d^3`.
    CubicSpring {
        /// The cubic stiffness (any sign).
        k3: Value,
    },
    /// `f = stiffness max(d - gap, 0)`.
    UnilateralSpring {
        /// The gap before contact (at least 0).
        gap: Value,
        /// The contact stiffness (positive).
        stiffness: Value,
    },
    /// Elastic dry friction: a spring in series with a Coulomb slider.
    Jenkins {
        /// The spring's stiffness (positive).
        stiffness: Value,
        /// The slider's limit force (positive).
        slip_force: Value,
    },
    /// A force law given as an expression in `d`, `dv`, `t` and the parameters.
    Force {
        /// The expression.
        law: String,
    },
}

impl ElementKind {
    /// The kind's name as the spec writes it (`cubic_spring`, ...).
    pub fn name(&self) -> &'static str {
        match self {
            ElementKind::CubicSpring { .. } => "cubic_spring",
            ElementKind::UnilateralSpring { .. } => "unilateral_spring",
            ElementKind::Jenkins { .. } => "jenkins",
            ElementKind::Force { .. } => "force",
        }
    }
}

/// A local element on one dof or between two.
#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    /// The kind and its values.
    pub kind: ElementKind,
    /// One dof (to ground) or two (relative: `d = q1 - q2`).
    pub dofs: Vec<String>,
}

impl Element {
    fn on<S: Into<String>>(kind: ElementKind, dofs: impl IntoIterator<Item = S>) -> Self {
        Self {
            kind,
            dofs: dofs.into_iter().map(Into::into).collect(),
        }
    }

    /// A cubic spring `k3 d^3`.
    pub fn cubic_spring<S: Into<String>>(
        dofs: impl IntoIterator<Item = S>,
        k3: impl Into<Value>,
    ) -> Self {
        Self::on(ElementKind::CubicSpring { k3: k3.into() }, dofs)
    }

    /// A unilateral spring `stiffness max(d - gap, 0)`.
    pub fn unilateral_spring<S: Into<String>>(
        dofs: impl IntoIterator<Item = S>,
        gap: impl Into<Value>,
        stiffness: impl Into<Value>,
    ) -> Self {
        Self::on(
            ElementKind::UnilateralSpring {
                gap: gap.into(),
                stiffness: stiffness.into(),
            },
            dofs,
        )
    }

    /// A Jenkins element (spring `stiffness` in series with a slider of limit `slip_force`).
    pub fn jenkins<S: Into<String>>(
        dofs: impl IntoIterator<Item = S>,
        stiffness: impl Into<Value>,
        slip_force: impl Into<Value>,
    ) -> Self {
        Self::on(
            ElementKind::Jenkins {
                stiffness: stiffness.into(),
                slip_force: slip_force.into(),
            },
            dofs,
        )
    }

    /// A force law `f(d, dv, t, p)` given as an expression.
    pub fn force<S: Into<String>>(dofs: impl IntoIterator<Item = S>, law: &str) -> Self {
        Self::on(
            ElementKind::Force {
                law: law.to_string(),
            },
            dofs,
        )
    }
}

/// A number or a parameter index, resolved once.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Coef {
    Const(f64),
    Param(usize),
}

impl Coef {
    #[inline]
    pub(super) fn at(self, p: &[f64]) -> f64 {
        match self {
            Coef::Const(v) => v,
            Coef::Param(k) => p[k],
        }
    }
}

/// An element's law with resolved values.
#[derive(Clone, Debug)]
pub(super) enum Law {
    Cubic(Coef),
    Unilateral { gap: Coef, stiffness: Coef },
    Jenkins { stiffness: Coef, slip: Coef },
    Expression(Box<ForceLaw>),
}

impl Law {
    /// `(f, df/dd, df/ddv)` at one instant. For the Jenkins element (defined over a period
    /// only) this is the sticking spring from an unstressed slider.
    #[inline]
    pub(super) fn eval(&self, d: f64, dv: f64, t: f64, p: &[f64]) -> (f64, f64, f64) {
        match self {
            Law::Cubic(k3) => {
                let k3 = k3.at(p);
                (k3 * d * d * d, 3.0 * k3 * d * d, 0.0)
            }
            Law::Unilateral { gap, stiffness } => {
                let (g, k) = (gap.at(p), stiffness.at(p));
                if d > g {
                    (k * (d - g), k, 0.0)
                } else {
                    (0.0, 0.0, 0.0)
                }
            }
            Law::Jenkins { stiffness, .. } => {
                let k = stiffness.at(p);
                (k * d, k, 0.0)
            }
            Law::Expression(law) => law.eval(d, dv, t, p),
        }
    }

    /// Whether the force depends on `d` / on `dv`.
    pub(super) fn uses(&self) -> (bool, bool) {
        match self {
            Law::Expression(l) => (l.uses_displacement(), l.uses_velocity()),
            _ => (true, false),
        }
    }

    /// The polynomial degree in `(d, dv)` for the sample-count rule: 15 for a kink (so that
    /// `N >= 16 H + 1`), the law's degree otherwise (`None`: not a polynomial).
    pub(super) fn degree(&self) -> Option<u32> {
        match self {
            Law::Cubic(_) => Some(3),
            Law::Unilateral { .. } | Law::Jenkins { .. } => Some(KINK_DEGREE),
            Law::Expression(l) => l.degree,
        }
    }
}

/// The degree the sample-count rule is given for a piecewise law: `N >= 16 H + 1` samples.
pub const KINK_DEGREE: u32 = 15;

/// Marches a Jenkins element over `d` (one period of samples) twice from an unstressed slider
/// and writes the second pass's force and tangent into `f` and `g`. Writes into `source`
/// (when given) for each sticking sample the index (as a float) of the sample whose
/// displacement fixed the slider (the last slip, or sample 0 if it never slipped), and -1 for
/// slipping samples: a sticking force is `stiffness (d_j - d_source) +- slip`, so
/// `df_j / dd_source = -stiffness`.
pub(super) fn jenkins_march(
    d: &[f64],
    stiffness: f64,
    slip: f64,
    f: &mut [f64],
    g: &mut [f64],
    mut source: Option<&mut [f64]>,
) {
    let Some(&d0) = d.first() else {
        return;
    };
    let mut z = d0;
    let mut fixed_by = 0;
    for pass in 0..2 {
        for (j, &dj) in d.iter().enumerate() {
            let trial = stiffness * (dj - z);
            let (force, tangent) = if trial.abs() > slip {
                let s = trial.signum();
                z = dj - s * slip / stiffness;
                fixed_by = j;
                (s * slip, 0.0)
            } else {
                (trial, stiffness)
            };
            if pass == 1 {
                f[j] = force;
                g[j] = tangent;
                if let Some(src) = source.as_deref_mut() {
                    src[j] = if tangent == 0.0 {
                        -1.0
                    } else {
                        fixed_by as f64
                    };
                }
            }
        }
    }
}
