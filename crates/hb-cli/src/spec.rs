//! The TOML spec of `docs/CLI.md` as serde structs, exactly as written in the file.
//!
//! Every table rejects unknown keys (`deny_unknown_fields`) and every value that a later
//! semantic check may reject is wrapped in [`Spanned`], so that errors can point at the
//! offending key or value by line and column. Nothing here checks meaning (names of
//! parameters or states, ranges): that is [`crate::load`]'s job.

use std::collections::BTreeMap;
use std::fmt;

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;
use toml::Spanned;

/// A table key with its position in the document.
pub type Key = Spanned<String>;

/// A whole spec file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// `[system]`: a builtin or a user-defined system.
    pub system: Spanned<SystemSpec>,
    /// `[parameters]`: parameter values by name.
    pub parameters: Option<Spanned<BTreeMap<Key, Spanned<f64>>>>,
    /// `[frequency]`: how the base frequency is fixed.
    pub frequency: Option<Spanned<FrequencySpec>>,
    /// `[harmonics]`: the harmonic count, samples and per-state selections.
    pub harmonics: Option<Spanned<HarmonicsSpec>>,
    /// `[solve]`: Newton's options and a starting guess.
    pub solve: Option<Spanned<SolveSpec>>,
    /// `[continuation]`: a branch in one parameter.
    pub continuation: Option<Spanned<ContinuationSpec>>,
    /// `[target]`: the inverse problem.
    pub target: Option<Spanned<TargetSpec>>,
    /// `[simulate]`: time integration.
    pub simulate: Option<Spanned<SimulateSpec>>,
    /// `[sweep]`: a control map over one or two parameters.
    pub sweep: Option<Spanned<SweepSpec>>,
    /// `[matrices]`: `M`, `D`, `K` of a structure (`[system] dofs`).
    pub matrices: Option<Spanned<MatricesSpec>>,
    /// `[[nonlinear]]`: the local elements of a structure.
    pub nonlinear: Option<Vec<Spanned<NonlinearSpec>>>,
    /// `[forcing]`: the external force per dof of a structure, expressions in `t`.
    pub forcing: Option<Spanned<BTreeMap<Key, Spanned<String>>>>,
}

/// `[matrices]`: each a dense list of rows (numbers or parameter expressions), or
/// `{ file = "K.mtx" }`; `D` also `{ rayleigh = [a, b] }`. Read by `load::mechanical`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct MatricesSpec {
    /// The mass matrix.
    pub M: Option<Spanned<toml::Value>>,
    /// The damping matrix.
    pub D: Option<Spanned<toml::Value>>,
    /// The stiffness matrix.
    pub K: Option<Spanned<toml::Value>>,
}

/// A number or a name (a parameter).
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum NumberOrName {
    /// A number.
    Number(f64),
    /// A parameter name.
    Name(String),
}

/// One `[[nonlinear]]` element.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NonlinearSpec {
    /// `cubic_spring`, `unilateral_spring`, `jenkins` or `force`.
    pub kind: Spanned<String>,
    /// One dof (to ground) or two (relative).
    pub dofs: Spanned<Vec<String>>,
    /// Cubic stiffness of a `cubic_spring`.
    pub k3: Option<Spanned<NumberOrName>>,
    /// Gap of a `unilateral_spring`.
    pub gap: Option<Spanned<NumberOrName>>,
    /// Stiffness of a `unilateral_spring` or `jenkins`.
    pub stiffness: Option<Spanned<NumberOrName>>,
    /// Slip force of a `jenkins`.
    pub slip_force: Option<Spanned<NumberOrName>>,
    /// Force law of a `force` element, in `d`, `dv`, `t` and the parameters.
    pub force: Option<Spanned<String>>,
}

/// `[system]`: either `builtin = "name"` or `states` with `equations`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemSpec {
    /// The name of a builtin system (see `hb systems`).
    pub builtin: Option<Spanned<String>>,
    /// The state names of a user-defined system, in order.
    pub states: Option<Spanned<Vec<Spanned<String>>>>,
    /// One right-hand-side expression per state of a user-defined system.
    pub equations: Option<Spanned<BTreeMap<Key, Spanned<String>>>>,
    /// The dofs of a structure (with `[matrices]`, `[[nonlinear]]`, `[forcing]`).
    pub dofs: Option<Spanned<Vec<Spanned<String>>>>,
}

/// `[frequency]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrequencySpec {
    /// A forced system: the parameter that is the base angular frequency.
    pub parameter: Option<Spanned<String>>,
    /// A self-excited system: the frequency is an unknown.
    pub autonomous: Option<Spanned<bool>>,
    /// The first guess of an autonomous system's frequency.
    pub guess: Option<Spanned<f64>>,
}

/// `[harmonics]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HarmonicsSpec {
    /// `H`, the highest harmonic index kept (`--harmonics` overrides it).
    pub max: Option<Spanned<usize>>,
    /// Time samples per period (default: alias-free).
    pub samples: Option<Spanned<usize>>,
    /// Per-state harmonic selections.
    pub select: Option<BTreeMap<Key, Spanned<SelectionSpec>>>,
}

/// One state's selection as written: a name (`"all"`, `"even"`, `"odd"`) or a list of `k`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum SelectionSpec {
    /// `"all"`, `"even"` or `"odd"` (checked later).
    Named(String),
    /// An explicit list of harmonic indices, e.g. `[0, 2, 4]`.
    List(Vec<usize>),
}

impl<'de> Deserialize<'de> for SelectionSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct SelectionVisitor;

        impl<'de> Visitor<'de> for SelectionVisitor {
            type Value = SelectionSpec;

            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(r#""all", "even", "odd" or a list of harmonic indices like [0, 2, 4]"#)
            }

            fn visit_str<E: de::Error>(self, v: &str) -> Result<SelectionSpec, E> {
                Ok(SelectionSpec::Named(v.to_string()))
            }

            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<SelectionSpec, A::Error> {
                let mut ks = Vec::new();
                while let Some(k) = seq.next_element::<usize>()? {
                    ks.push(k);
                }
                Ok(SelectionSpec::List(ks))
            }
        }

        deserializer.deserialize_any(SelectionVisitor)
    }
}

/// `[solve]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolveSpec {
    /// Newton's residual tolerance.
    pub tolerance: Option<Spanned<f64>>,
    /// Newton's iteration cap.
    pub max_iterations: Option<Spanned<usize>>,
    /// A starting guess per state.
    pub guess: Option<BTreeMap<Key, Spanned<StateGuess>>>,
}

/// The starting guess of one state: `{ mean = .., cos = [..], sin = [..] }`, lists from `k = 1`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateGuess {
    /// The mean (`k = 0`).
    pub mean: Option<f64>,
    /// `cos_k` for `k = 1, 2, ...`.
    pub cos: Option<Vec<f64>>,
    /// `sin_k` for `k = 1, 2, ...`.
    pub sin: Option<Vec<f64>>,
}

/// `[continuation]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContinuationSpec {
    /// The continuation parameter.
    pub parameter: Spanned<String>,
    /// Where the branch starts.
    pub from: Spanned<f64>,
    /// Where the branch ends.
    pub to: Spanned<f64>,
    /// The initial step.
    pub step: Option<Spanned<f64>>,
    /// The smallest step.
    pub min_step: Option<Spanned<f64>>,
    /// The largest step.
    pub max_step: Option<Spanned<f64>>,
    /// The most points computed.
    pub max_points: Option<Spanned<usize>>,
}

/// `[target]`: free parameters, demand output values (flags may complete it). Each of `free`,
/// `output`, `value` and `guess` is one value or an array (several goals at once).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// The parameter(s) set free.
    pub free: Option<Spanned<OneOrMany<String>>>,
    /// The output(s) to match.
    pub output: Option<Spanned<OneOrMany<String>>>,
    /// The demanded output value(s).
    pub value: Option<Spanned<OneOrMany<f64>>>,
    /// A first guess of the free parameter(s).
    pub guess: Option<Spanned<OneOrMany<f64>>>,
    /// `[a, b]`: where to look for the closest reachable value when a goal is out of reach.
    pub range: Option<Spanned<Vec<Spanned<f64>>>>,
}

/// One value or an array of values, each array element with its own span.
#[derive(Debug, Clone, PartialEq)]
pub enum OneOrMany<T> {
    /// A single value (its span is the enclosing [`Spanned`]'s).
    One(T),
    /// An array.
    Many(Vec<Spanned<T>>),
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for OneOrMany<T> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        use serde::de::IntoDeserializer;

        struct OneOrManyVisitor<T>(std::marker::PhantomData<T>);

        impl<'de, T: Deserialize<'de>> Visitor<'de> for OneOrManyVisitor<T> {
            type Value = OneOrMany<T>;

            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a value or an array of values")
            }

            fn visit_str<E: de::Error>(self, v: &str) -> Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(OneOrMany::One)
            }

            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(OneOrMany::One)
            }

            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(OneOrMany::One)
            }

            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(OneOrMany::One)
            }

            fn visit_bool<E: de::Error>(self, v: bool) -> Result<Self::Value, E> {
                T::deserialize(v.into_deserializer()).map(OneOrMany::One)
            }

            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                let mut all = Vec::new();
                while let Some(v) = seq.next_element::<Spanned<T>>()? {
                    all.push(v);
                }
                Ok(OneOrMany::Many(all))
            }
        }

        deserializer.deserialize_any(OneOrManyVisitor(std::marker::PhantomData))
    }
}

/// `[sweep]`: a grid of one or two parameters and the outputs computed at every point.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// The first parameter (one grid row per value).
    pub rows: Spanned<AxisSpec>,
    /// The second parameter (one grid column per value), if any.
    pub columns: Option<Spanned<AxisSpec>>,
    /// The outputs evaluated at every point.
    pub outputs: Spanned<Vec<Spanned<String>>>,
}

/// One axis of a sweep: `{ parameter, from, to, count }`, evenly spaced, ends included.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// The parameter.
    pub parameter: Spanned<String>,
    /// The first value.
    pub from: Spanned<f64>,
    /// The last value.
    pub to: Spanned<f64>,
    /// The number of values (at least 1).
    pub count: Spanned<usize>,
}

/// `[simulate]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulateSpec {
    /// The number of forcing periods integrated.
    pub periods: Option<Spanned<usize>>,
    /// The initial state by name (unnamed states start at 0).
    pub initial: Option<BTreeMap<Key, Spanned<f64>>>,
    /// For autonomous systems: the time span integrated (default 400).
    pub span: Option<Spanned<f64>>,
}
