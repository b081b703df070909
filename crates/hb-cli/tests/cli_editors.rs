//! `hb schema` and `hb completions SHELL`: the schema accepts every shipped example, refuses
//! unknown keys and wrong types as the loader does, and names every key of docs/spec.md; the
//! completion scripts offer the subcommands and their flags (and bash's parses).

mod common;

use std::process::Command;

use common::{hb, root, stdout};
use serde_json::Value;

fn schema() -> Value {
    let o = hb(&["schema"]);
    assert_eq!(o.status.code(), Some(0));
    serde_json::from_str(&stdout(&o)).expect("hb schema prints JSON")
}

/// Follows `$ref` (`#/$defs/NAME`) to the schema it names.
fn resolve<'a>(root: &'a Value, s: &'a Value) -> &'a Value {
    match s.get("$ref").and_then(Value::as_str) {
        Some(r) => {
            let name = r.trim_start_matches("#/$defs/");
            &root["$defs"][name]
        }
        None => s,
    }
}

/// The problems of `v` against schema `s` (the subset of JSON Schema `hb schema` uses:
/// `$ref`, `type`, `properties`, `required`, `additionalProperties`, `items`, `anyOf`,
/// `enum`, `minimum`), each with its path.
fn check(root: &Value, s: &Value, v: &Value, path: &str, problems: &mut Vec<String>) {
    let s = resolve(root, s);
    if let Some(alts) = s.get("anyOf").and_then(Value::as_array) {
        let fits = alts.iter().any(|a| {
            let mut p = Vec::new();
            check(root, a, v, path, &mut p);
            p.is_empty()
        });
        if !fits {
            problems.push(format!("{path}: matches none of anyOf"));
        }
    }
    if let Some(options) = s.get("enum").and_then(Value::as_array) {
        if !options.contains(v) {
            problems.push(format!("{path}: {v} not in {options:?}"));
        }
    }
    if let Some(t) = s.get("type").and_then(Value::as_str) {
        let ok = match t {
            "object" => v.is_object(),
            "array" => v.is_array(),
            "string" => v.is_string(),
            "boolean" => v.is_boolean(),
            "number" => v.is_number(),
            "integer" => v.is_i64() || v.is_u64(),
            _ => false,
        };
        if !ok {
            problems.push(format!("{path}: {v} is not of type {t}"));
            return;
        }
    }
    if let (Some(min), Some(x)) = (s.get("minimum").and_then(Value::as_f64), v.as_f64()) {
        if x < min {
            problems.push(format!("{path}: {x} below {min}"));
        }
    }
    if let Some(map) = v.as_object() {
        let props = s.get("properties").and_then(Value::as_object);
        for key in s
            .get("required")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            if !key.as_str().is_some_and(|k| map.contains_key(k)) {
                problems.push(format!("{path}: missing {key}"));
            }
        }
        for (k, x) in map {
            let sub = format!("{path}.{k}");
            match (props.and_then(|p| p.get(k)), s.get("additionalProperties")) {
                (Some(p), _) => check(root, p, x, &sub, problems),
                (None, Some(Value::Bool(false))) => problems.push(format!("{sub}: unknown key")),
                (None, Some(extra)) => check(root, extra, x, &sub, problems),
                (None, None) => {}
            }
        }
    }
    if let (Some(items), Some(list)) = (s.get("items"), v.as_array()) {
        for (i, x) in list.iter().enumerate() {
            check(root, items, x, &format!("{path}[{i}]"), problems);
        }
    }
}

fn problems_of(schema: &Value, toml_text: &str) -> Vec<String> {
    let doc: toml::Value = toml::from_str(toml_text).expect("valid TOML");
    let json = serde_json::to_value(doc).unwrap();
    let mut problems = Vec::new();
    check(schema, schema, &json, "spec", &mut problems);
    problems
}

#[test]
fn the_schema_accepts_every_shipped_example() {
    let schema = schema();
    assert_eq!(schema["title"], "hb spec");
    let mut n = 0;
    for entry in std::fs::read_dir(root().join("examples")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let problems = problems_of(&schema, &std::fs::read_to_string(&path).unwrap());
            assert!(problems.is_empty(), "{}: {problems:?}", path.display());
            n += 1;
        }
    }
    assert!(n >= 9, "only {n} examples found");
}

#[test]
fn the_schema_refuses_what_the_loader_refuses_by_key_and_type() {
    let schema = schema();
    let bad = [
        (
            "[system]\nkind = \"sleigh\"\n",
            "spec.system.kind: unknown key",
        ),
        (
            "[system]\nbuiltin = \"sleigh\"\n[harmonic]\nmax = 2\n",
            "spec.harmonic: unknown key",
        ),
        (
            "[system]\nbuiltin = \"sleigh\"\n[harmonics]\nmax = \"two\"\n",
            // An integer or "auto".
            "spec.harmonics.max: matches none of anyOf",
        ),
        (
            "[system]\nbuiltin = \"sleigh\"\n[harmonics]\nmax = -1\n",
            "spec.harmonics.max: matches none of anyOf",
        ),
        (
            "[system]\nbuiltin = \"sleigh\"\n[harmonics]\nselect = { u = \"twice\" }\n",
            "anyOf",
        ),
        ("[parameters]\nA = 1.0\n", "missing \"system\""),
        (
            "[system]\nbuiltin = \"sleigh\"\n[continuation]\nparameter = \"A\"\nfrom = 0.5\n",
            "missing \"to\"",
        ),
    ];
    for (text, want) in bad {
        let problems = problems_of(&schema, text);
        assert!(
            problems.iter().any(|p| p.contains(want)),
            "{text:?}: {problems:?} lacks {want:?}"
        );
        // The loader refuses them too (exit 2).
        let path = common::spec_path("schema-bad.toml", text);
        assert_eq!(hb(&["solve", &path]).status.code(), Some(2), "{text:?}");
    }
}

#[test]
fn the_schema_names_every_key_of_the_spec_reference() {
    // docs/spec.md's "Sections at a glance": | `[section]` | required | `key`, `key` ... |
    let schema = schema();
    let text = std::fs::read_to_string(root().join("docs/spec.md")).unwrap();
    let mut sections = 0;
    for line in text.lines().filter(|l| l.starts_with("| `[")) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let section = cells[1].trim_matches(|c| c == '`' || c == '[' || c == ']');
        let s = resolve(&schema, &schema["properties"][section]);
        // An array of tables (`[[nonlinear]]`): the keys are those of its items.
        let s = match s.get("items") {
            Some(items) => resolve(&schema, items),
            None => s,
        };
        assert!(s.is_object(), "no section [{section}] in the schema");
        sections += 1;
        if section == "parameters" {
            continue; // any parameter name
        }
        for key in cells[3].split('`').skip(1).step_by(2) {
            assert!(
                s["properties"].get(key).is_some(),
                "no key `{key}` in the schema's [{section}]"
            );
        }
    }
    assert!(
        sections >= 9,
        "only {sections} sections read from docs/spec.md"
    );
}

#[test]
fn completions_offer_the_subcommands_and_their_flags() {
    for shell in ["bash", "zsh", "fish"] {
        let o = hb(&["completions", shell]);
        assert_eq!(o.status.code(), Some(0), "{shell}");
        let script = stdout(&o);
        for word in [
            "solve",
            "continue",
            "sweep",
            "modes",
            "schema",
            "harmonics",
            "until-steady",
        ] {
            assert!(script.contains(word), "{shell} completions lack {word}");
        }
    }
    let o = hb(&["completions", "tcsh"]);
    assert_eq!(o.status.code(), Some(2));
    // The bash script parses.
    let path = common::tmp("hb.bash");
    std::fs::write(&path, stdout(&hb(&["completions", "bash"]))).unwrap();
    let check = Command::new("bash").arg("-n").arg(&path).status().unwrap();
    assert!(check.success());
}
