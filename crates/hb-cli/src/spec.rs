//! The TOML spec of docs/spec.md as serde structs, exactly as written in the file.
//!
//! Every table rejects unknown keys (`deny_unknown_fields`) and every value that a later
//! semantic check may reject is wrapped in [`Spanned`], so that errors can point at the
//! offending key or value by line and column. Nothing here checks meaning (names of
//! parameters or states, ranges): that is [`crate::load`]'s job.
//!
//! The same types derive [`JsonSchema`] (each spanned field described by its plain type), so
//! `hb schema` ([`schema`]) prints the keys the loader accepts and cannot drift from them.

use std::collections::BTreeMap;
use std::fmt;

use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;
use toml::Spanned;

use crate::harmonic_count::HarmonicCount;

/// A table key with its position in the document.
pub type Key = Spanned<String>;

/// A whole spec file.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// `[system]`: a builtin or a user-defined system.
    #[schemars(with = "SystemSpec")]
    pub system: Spanned<SystemSpec>,
    /// `[parameters]`: parameter values by name.
    #[schemars(with = "Option<BTreeMap<String, f64>>")]
    pub parameters: Option<Spanned<BTreeMap<Key, Spanned<f64>>>>,
    /// `[frequency]`: how the base frequency is fixed.
    #[schemars(with = "Option<FrequencySpec>")]
    pub frequency: Option<Spanned<FrequencySpec>>,
    /// `[harmonics]`: the harmonic count, samples and per-state selections.
    #[schemars(with = "Option<HarmonicsSpec>")]
    pub harmonics: Option<Spanned<HarmonicsSpec>>,
    /// `[solve]`: Newton's options and a starting guess.
    #[schemars(with = "Option<SolveSpec>")]
    pub solve: Option<Spanned<SolveSpec>>,
    /// `[continuation]`: a branch in one parameter.
    #[schemars(with = "Option<ContinuationSpec>")]
    pub continuation: Option<Spanned<ContinuationSpec>>,
    /// `[target]`: the inverse problem.
    #[schemars(with = "Option<TargetSpec>")]
    pub target: Option<Spanned<TargetSpec>>,
    /// `[simulate]`: time integration.
    #[schemars(with = "Option<SimulateSpec>")]
    pub simulate: Option<Spanned<SimulateSpec>>,
    /// `[sweep]`: a control map over one or two parameters.
    #[schemars(with = "Option<SweepSpec>")]
    pub sweep: Option<Spanned<SweepSpec>>,
    /// `[matrices]`: `M`, `D`, `K` of a structure (`[system] dofs`).
    #[schemars(with = "Option<MatricesSpec>")]
    pub matrices: Option<Spanned<MatricesSpec>>,
    /// `[[nonlinear]]`: the local elements of a structure.
    #[schemars(with = "Option<Vec<NonlinearSpec>>")]
    pub nonlinear: Option<Vec<Spanned<NonlinearSpec>>>,
    /// `[forcing]`: the external force per dof of a structure, expressions in `t`.
    #[schemars(with = "Option<BTreeMap<String, String>>")]
    pub forcing: Option<Spanned<BTreeMap<Key, Spanned<String>>>>,
    /// `[modes]`: a nonlinear mode of a structure (`hb modes`).
    #[schemars(with = "Option<ModesSpec>")]
    pub modes: Option<Spanned<ModesSpec>>,
}

/// `[modes]`: the nonlinear mode `hb modes` follows, from the linear mode `mode` at amplitude
/// `from` of dof `dof` up to `to`, with the step control of `[continuation]`.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ModesSpec {
    /// The linear mode the branch starts from, counted from 1 in ascending frequency.
    #[schemars(with = "usize")]
    pub mode: Spanned<usize>,
    /// The dof whose maximum over the period is the amplitude.
    #[schemars(with = "String")]
    pub dof: Key,
    /// The amplitude of the first point (positive).
    #[schemars(with = "f64")]
    pub from: Spanned<f64>,
    /// The amplitude where the branch ends (above `from`).
    #[schemars(with = "f64")]
    pub to: Spanned<f64>,
    /// The initial arclength step.
    #[schemars(with = "Option<f64>")]
    pub step: Option<Spanned<f64>>,
    /// The smallest step.
    #[schemars(with = "Option<f64>")]
    pub min_step: Option<Spanned<f64>>,
    /// The largest step.
    #[schemars(with = "Option<f64>")]
    pub max_step: Option<Spanned<f64>>,
    /// The most points computed.
    #[schemars(with = "Option<usize>")]
    pub max_points: Option<Spanned<usize>>,
}

/// `[matrices]`: each a dense list of rows (numbers or parameter expressions), or
/// `{ file = "K.mtx" }`; `D` also `{ rayleigh = [a, b] }`. Read by `load::mechanical`.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct MatricesSpec {
    /// The mass matrix: rows, or `{ file = "M.mtx" }`.
    #[schemars(with = "Option<serde_json::Value>")]
    pub M: Option<Spanned<toml::Value>>,
    /// The damping matrix: rows, `{ file = "D.mtx" }` or `{ rayleigh = [a, b] }`.
    #[schemars(with = "Option<serde_json::Value>")]
    pub D: Option<Spanned<toml::Value>>,
    /// The stiffness matrix: rows, or `{ file = "K.mtx" }`.
    #[schemars(with = "Option<serde_json::Value>")]
    pub K: Option<Spanned<toml::Value>>,
}

/// A number or a name (a parameter).
#[derive(Clone, Debug, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum NumberOrName {
    /// A number.
    Number(f64),
    /// A parameter name.
    Name(String),
}

/// One `[[nonlinear]]` element.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct NonlinearSpec {
    /// `cubic_spring`, `unilateral_spring`, `jenkins` or `force`.
    #[schemars(with = "String")]
    pub kind: Spanned<String>,
    /// One dof (to ground) or two (relative).
    #[schemars(with = "Vec<String>")]
    pub dofs: Spanned<Vec<String>>,
    /// Cubic stiffness of a `cubic_spring`.
    #[schemars(with = "Option<NumberOrName>")]
    pub k3: Option<Spanned<NumberOrName>>,
    /// Gap of a `unilateral_spring`.
    #[schemars(with = "Option<NumberOrName>")]
    pub gap: Option<Spanned<NumberOrName>>,
    /// Stiffness of a `unilateral_spring` or `jenkins`.
    #[schemars(with = "Option<NumberOrName>")]
    pub stiffness: Option<Spanned<NumberOrName>>,
    /// Slip force of a `jenkins`.
    #[schemars(with = "Option<NumberOrName>")]
    pub slip_force: Option<Spanned<NumberOrName>>,
    /// Force law of a `force` element, in `d`, `dv`, `t` and the parameters.
    #[schemars(with = "Option<String>")]
    pub force: Option<Spanned<String>>,
}

/// `[system]`: either `builtin = "name"` or `states` with `equations`.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SystemSpec {
    /// The name of a builtin system (see `hb systems`).
    #[schemars(with = "Option<String>")]
    pub builtin: Option<Spanned<String>>,
    /// The state names of a user-defined system, in order.
    #[schemars(with = "Option<Vec<String>>")]
    pub states: Option<Spanned<Vec<Spanned<String>>>>,
    /// One right-hand-side expression per state of a user-defined system.
    #[schemars(with = "Option<BTreeMap<String, String>>")]
    pub equations: Option<Spanned<BTreeMap<Key, Spanned<String>>>>,
    /// The dofs of a structure (with `[matrices]`, `[[nonlinear]]`, `[forcing]`).
    #[schemars(with = "Option<Vec<String>>")]
    pub dofs: Option<Spanned<Vec<Spanned<String>>>>,
}

/// `[frequency]`: how the base angular frequency is fixed: a parameter (forced) or an unknown
/// (autonomous, with a first guess).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FrequencySpec {
    /// A forced system: the parameter that is the base angular frequency.
    #[schemars(with = "Option<String>")]
    pub parameter: Option<Spanned<String>>,
    /// A self-excited system: the frequency is an unknown.
    #[schemars(with = "Option<bool>")]
    pub autonomous: Option<Spanned<bool>>,
    /// The first guess of an autonomous system's frequency.
    #[schemars(with = "Option<f64>")]
    pub guess: Option<Spanned<f64>>,
}

/// `[harmonics]`: the highest harmonic kept, the time samples per period and per-state
/// selections.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HarmonicsSpec {
    /// `H`, the highest harmonic index kept, or `"auto"` (`--harmonics` overrides it).
    #[schemars(with = "Option<HarmonicCount>")]
    pub max: Option<Spanned<HarmonicCount>>,
    /// The resolution tolerance: the spectral tail (and, with `max = "auto"`, the change of
    /// the reported quantities) above which an orbit is under-resolved. Default `1e-8`.
    #[schemars(with = "Option<f64>")]
    pub tolerance: Option<Spanned<f64>>,
    /// Time samples per period (default: alias-free).
    #[schemars(with = "Option<usize>")]
    pub samples: Option<Spanned<usize>>,
    /// Per-state harmonic selections.
    #[schemars(with = "Option<BTreeMap<String, SelectionSpec>>")]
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

impl JsonSchema for SelectionSpec {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Selection".into()
    }

    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "The harmonics a state keeps: \"all\", \"even\", \"odd\" or a list of harmonic indices like [0, 2, 4].",
            "anyOf": [
                { "enum": ["all", "even", "odd"] },
                { "type": "array", "items": { "type": "integer", "minimum": 0 } }
            ]
        })
    }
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

/// `[solve]`: Newton's tolerance and iteration cap, and a starting guess per state.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SolveSpec {
    /// Newton's residual tolerance.
    #[schemars(with = "Option<f64>")]
    pub tolerance: Option<Spanned<f64>>,
    /// Newton's iteration cap.
    #[schemars(with = "Option<usize>")]
    pub max_iterations: Option<Spanned<usize>>,
    /// A starting guess per state.
    #[schemars(with = "Option<BTreeMap<String, StateGuess>>")]
    pub guess: Option<BTreeMap<Key, Spanned<StateGuess>>>,
    /// Whether a structure's linear dofs are condensed out of each Newton solve: `"auto"`
    /// (the default), `true` or `false`.
    pub condense: Option<CondenseSpec>,
    /// Whether `hb solve`, `validate` and `target` compute the Floquet multipliers (Hill's
    /// method) of the solution (default true; false for models too large for the dense
    /// Hill eigenproblem).
    pub stability: Option<bool>,
}

/// `[solve] condense` as written: `"auto"`, `true` or `false`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CondenseSpec {
    /// `"auto"`: condense large structures whose nonlinear elements touch few dofs.
    Auto,
    /// `true` or `false`.
    Choice(bool),
}

impl JsonSchema for CondenseSpec {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "Condense".into()
    }

    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": "Condense a structure's linear dofs out of each Newton solve (a Schur complement onto the dofs the nonlinear elements touch): \"auto\" (at least 400 unknowns, at most one in ten and at most 300 kept), true or false.",
            "anyOf": [
                { "enum": ["auto"] },
                { "type": "boolean" }
            ]
        })
    }
}

impl<'de> Deserialize<'de> for CondenseSpec {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct CondenseVisitor;

        impl Visitor<'_> for CondenseVisitor {
            type Value = CondenseSpec;

            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(r#""auto", true or false"#)
            }

            fn visit_bool<E: de::Error>(self, v: bool) -> Result<CondenseSpec, E> {
                Ok(CondenseSpec::Choice(v))
            }

            fn visit_str<E: de::Error>(self, v: &str) -> Result<CondenseSpec, E> {
                match v {
                    "auto" => Ok(CondenseSpec::Auto),
                    other => Err(E::invalid_value(de::Unexpected::Str(other), &self)),
                }
            }
        }

        deserializer.deserialize_any(CondenseVisitor)
    }
}

/// The starting guess of one state: `{ mean = .., cos = [..], sin = [..] }`, lists from `k = 1`.
#[derive(Debug, Clone, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StateGuess {
    /// The mean (`k = 0`).
    pub mean: Option<f64>,
    /// `cos_k` for `k = 1, 2, ...`.
    pub cos: Option<Vec<f64>>,
    /// `sin_k` for `k = 1, 2, ...`.
    pub sin: Option<Vec<f64>>,
}

/// `[continuation]`: a branch in one parameter from `from` to `to`, with its step control.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ContinuationSpec {
    /// The continuation parameter.
    #[schemars(with = "String")]
    pub parameter: Spanned<String>,
    /// Where the branch starts.
    #[schemars(with = "f64")]
    pub from: Spanned<f64>,
    /// Where the branch ends.
    #[schemars(with = "f64")]
    pub to: Spanned<f64>,
    /// The initial step.
    #[schemars(with = "Option<f64>")]
    pub step: Option<Spanned<f64>>,
    /// The smallest step.
    #[schemars(with = "Option<f64>")]
    pub min_step: Option<Spanned<f64>>,
    /// The largest step.
    #[schemars(with = "Option<f64>")]
    pub max_step: Option<Spanned<f64>>,
    /// The most points computed.
    #[schemars(with = "Option<usize>")]
    pub max_points: Option<Spanned<usize>>,
    /// Whether Floquet multipliers (and the stability events) are computed at every point
    /// (default true).
    pub stability: Option<bool>,
    /// The second parameter of `hb continue --track K` (two-parameter continuation).
    #[schemars(with = "Option<String>")]
    pub second: Option<Spanned<String>>,
    /// Where the second parameter's range starts.
    #[schemars(with = "Option<f64>")]
    pub second_from: Option<Spanned<f64>>,
    /// Where it ends.
    #[schemars(with = "Option<f64>")]
    pub second_to: Option<Spanned<f64>>,
}

/// `[target]`: free parameters, demand output values (flags may complete it). Each of `free`,
/// `output`, `value` and `guess` is one value or an array (several goals at once).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TargetSpec {
    /// The parameter(s) set free.
    #[schemars(with = "Option<OneOrMany<String>>")]
    pub free: Option<Spanned<OneOrMany<String>>>,
    /// The output(s) to match.
    #[schemars(with = "Option<OneOrMany<String>>")]
    pub output: Option<Spanned<OneOrMany<String>>>,
    /// The demanded output value(s).
    #[schemars(with = "Option<OneOrMany<f64>>")]
    pub value: Option<Spanned<OneOrMany<f64>>>,
    /// A first guess of the free parameter(s).
    #[schemars(with = "Option<OneOrMany<f64>>")]
    pub guess: Option<Spanned<OneOrMany<f64>>>,
    /// `[a, b]`: where to look for the closest reachable value when a goal is out of reach.
    #[schemars(with = "Option<Vec<f64>>")]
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

impl<T: JsonSchema> JsonSchema for OneOrMany<T> {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        format!("OneOrMany_{}", T::schema_name()).into()
    }

    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        let one = generator.subschema_for::<T>();
        json_schema!({
            "description": "One value, or an array of values (one per goal).",
            "anyOf": [one, { "type": "array", "items": one }]
        })
    }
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
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// The first parameter (one grid row per value).
    #[schemars(with = "AxisSpec")]
    pub rows: Spanned<AxisSpec>,
    /// The second parameter (one grid column per value), if any.
    #[schemars(with = "Option<AxisSpec>")]
    pub columns: Option<Spanned<AxisSpec>>,
    /// The outputs evaluated at every point.
    #[schemars(with = "Vec<String>")]
    pub outputs: Spanned<Vec<Spanned<String>>>,
}

/// One axis of a sweep: `{ parameter, from, to, count }`, evenly spaced, ends included.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AxisSpec {
    /// The parameter.
    #[schemars(with = "String")]
    pub parameter: Spanned<String>,
    /// The first value.
    #[schemars(with = "f64")]
    pub from: Spanned<f64>,
    /// The last value.
    #[schemars(with = "f64")]
    pub to: Spanned<f64>,
    /// The number of values (at least 1).
    #[schemars(with = "usize")]
    pub count: Spanned<usize>,
}

/// `[simulate]`: time integration: forcing periods (forced) or a time span (autonomous),
/// and the initial state.
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SimulateSpec {
    /// The number of forcing periods integrated.
    #[schemars(with = "Option<usize>")]
    pub periods: Option<Spanned<usize>>,
    /// The initial state by name (unnamed states start at 0).
    #[schemars(with = "Option<BTreeMap<String, f64>>")]
    pub initial: Option<BTreeMap<Key, Spanned<f64>>>,
    /// For autonomous systems: the time span integrated (default 400).
    #[schemars(with = "Option<f64>")]
    pub span: Option<Spanned<f64>>,
}

/// The JSON Schema of a spec (`hb schema`): every section and key of [`Spec`] with its type
/// and documentation, unknown keys refused as the loader refuses them. TOML has no null: an
/// optional key is simply not required, and the `null` that schemars allows for `Option`
/// is removed.
pub fn schema() -> serde_json::Value {
    let mut schema = schemars::generate::SchemaSettings::draft2020_12()
        .into_generator()
        .into_root_schema_for::<Spec>();
    schema.insert("title".into(), "hb spec".into());
    schema.insert(
        "description".into(),
        "A TOML spec of the hb command (harmonic balance): see docs/spec.md.".into(),
    );
    let mut value = serde_json::Value::from(schema);
    strip_null(&mut value);
    value
}

/// Removes `null` from every `type` list and every `{ "type": "null" }` alternative (and an
/// `anyOf` left with one alternative).
fn strip_null(v: &mut serde_json::Value) {
    use serde_json::Value;
    match v {
        Value::Object(map) => {
            if let Some(Value::Array(types)) = map.get_mut("type") {
                types.retain(|t| t != "null");
                if let [only] = types.as_slice() {
                    let only = only.clone();
                    map.insert("type".into(), only);
                }
            }
            for key in ["anyOf", "oneOf"] {
                if let Some(Value::Array(alts)) = map.get_mut(key) {
                    alts.retain(|a| a.get("type").is_none_or(|t| t != "null"));
                    // One alternative left (an optional section): the alternative itself.
                    if let [Value::Object(only)] = alts.as_slice() {
                        let only = only.clone();
                        map.remove(key);
                        for (k, v) in only {
                            map.entry(k).or_insert(v);
                        }
                    }
                }
            }
            map.values_mut().for_each(strip_null);
        }
        Value::Array(items) => items.iter_mut().for_each(strip_null),
        _ => {}
    }
}
