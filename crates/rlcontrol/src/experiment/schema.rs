//! Every setting of a settings struct one by one — its name, default, type and description —
//! from the struct's JSON schema, which `schemars` derives from the serde attributes
//! (`rename_all`, `tag`, `default`, `deny_unknown_fields`) and the doc comments.
//!
//! The settings struct and its doc comments are the one place a setting is written: the
//! catalog's lists, the Python classes' signatures, docstrings and type stubs, and the tables of
//! `docs/algorithms.md` are generated from these lists (and tested against them).

use schemars::JsonSchema;
use serde::Serialize;
use serde_json::{Map, Value};

/// One setting of a settings struct.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[non_exhaustive]
pub struct SettingInfo {
    /// Its name, the key of experiment and fit files (serde's name of the field).
    pub name: String,
    /// Its default as the settings struct serializes it (`null`: not set by default).
    pub default: Value,
    /// Its type in short: `number`, `integer`, `boolean`, `string`, `null`, a literal
    /// `"name"`, a list `[T]`, or the name of a structured type (`Schedule`, `Exploration`,
    /// `EvaluationMethod`, ...), alternatives separated by ` | `.
    #[serde(rename = "type")]
    pub kind: String,
    /// The first paragraph of the field's doc comment on one line, links shown as code.
    pub description: String,
    /// The literal values it takes, each with the first paragraph of its own doc comment, when
    /// its type is (or includes) a choice of names.
    pub choices: Vec<(String, String)>,
    /// Whether a file must give it (serde has no default for the field).
    pub required: bool,
}

/// The settings of `S` in the order of its fields, with the defaults of `defaults` (the
/// default settings of an algorithm; `gauss-seidel` is `ValueIteration` with another sweep).
pub fn settings_of<S: JsonSchema + Serialize>(defaults: &S) -> Vec<SettingInfo> {
    let schema = schemars::schema_for!(S);
    let root = schema.as_value();
    let empty = Map::new();
    let defs = root
        .get("$defs")
        .and_then(Value::as_object)
        .unwrap_or(&empty);
    let values = match serde_json::to_value(defaults) {
        Ok(Value::Object(map)) => map,
        _ => Map::new(),
    };
    let Some(properties) = root.get("properties").and_then(Value::as_object) else {
        return Vec::new();
    };
    let required: Vec<&str> = root
        .get("required")
        .and_then(Value::as_array)
        .map(|names| names.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    properties
        .iter()
        .map(|(name, field)| {
            let mut choices = Vec::new();
            collect_choices(field, defs, &mut choices);
            SettingInfo {
                name: name.clone(),
                default: values.get(name).cloned().unwrap_or(Value::Null),
                kind: summary(field, defs),
                description: field
                    .get("description")
                    .and_then(Value::as_str)
                    .map(one_line)
                    .unwrap_or_default(),
                choices,
                required: required.contains(&name.as_str()),
            }
        })
        .collect()
}

/// The definition a `$ref` names, with its name.
fn referenced<'a>(schema: &Value, defs: &'a Map<String, Value>) -> Option<(&'a str, &'a Value)> {
    let target = schema.get("$ref")?.as_str()?;
    let name = target.rsplit('/').next()?;
    defs.get_key_value(name).map(|(k, v)| (k.as_str(), v))
}

/// The alternatives of a schema (`oneOf`, `anyOf`), if it has any.
fn alternatives(schema: &Value) -> Option<&Vec<Value>> {
    schema
        .get("oneOf")
        .or_else(|| schema.get("anyOf"))
        .and_then(Value::as_array)
}

/// The literal string of a schema that is one (`const`, or an `enum` of one string).
fn literal(schema: &Value) -> Option<&str> {
    if let Some(s) = schema.get("const").and_then(Value::as_str) {
        return Some(s);
    }
    match schema
        .get("enum")
        .and_then(Value::as_array)
        .map(Vec::as_slice)
    {
        Some([only]) => only.as_str(),
        _ => None,
    }
}

/// Whether a schema is an object or a choice among objects (a struct, a tagged enum): a
/// structured type, named rather than spelled out.
fn is_structured(schema: &Value) -> bool {
    if let Some(items) = alternatives(schema) {
        return items.iter().any(is_structured);
    }
    match schema.get("type") {
        Some(Value::String(t)) => t == "object",
        Some(Value::Array(ts)) => ts.iter().any(|t| t == "object"),
        _ => false,
    }
}

/// The type of a schema in short (see [`SettingInfo::kind`]).
fn summary(schema: &Value, defs: &Map<String, Value>) -> String {
    let mut parts: Vec<String> = Vec::new();
    summarize(schema, defs, &mut parts);
    let mut unique: Vec<String> = Vec::new();
    for part in parts {
        if !unique.contains(&part) {
            unique.push(part);
        }
    }
    // `null` last, as in `T | null`.
    unique.sort_by_key(|part| part == "null");
    unique.join(" | ")
}

fn summarize(schema: &Value, defs: &Map<String, Value>, parts: &mut Vec<String>) {
    if let Some((name, definition)) = referenced(schema, defs) {
        if is_structured(definition) {
            parts.push(name.to_string());
        } else {
            summarize(definition, defs, parts);
        }
        return;
    }
    if let Some(items) = alternatives(schema) {
        for item in items {
            summarize(item, defs, parts);
        }
        return;
    }
    if let Some(s) = literal(schema) {
        parts.push(format!("\"{s}\""));
        return;
    }
    if let Some(items) = schema.get("enum").and_then(Value::as_array) {
        for item in items {
            parts.push(item.to_string());
        }
        return;
    }
    let types: Vec<&str> = match schema.get("type") {
        Some(Value::String(t)) => vec![t.as_str()],
        Some(Value::Array(ts)) => ts.iter().filter_map(Value::as_str).collect(),
        _ => Vec::new(),
    };
    if types.is_empty() {
        parts.push("any".into());
    }
    for t in types {
        match t {
            "array" => {
                let inner = schema
                    .get("items")
                    .map(|items| summary(items, defs))
                    .unwrap_or_else(|| "any".into());
                parts.push(format!("[{inner}]"));
            }
            other => parts.push(other.to_string()),
        }
    }
}

/// The literal strings a schema may take, with their descriptions.
fn collect_choices(schema: &Value, defs: &Map<String, Value>, out: &mut Vec<(String, String)>) {
    if let Some((_, definition)) = referenced(schema, defs) {
        if !is_structured(definition) {
            collect_choices(definition, defs, out);
        }
        return;
    }
    if let Some(items) = alternatives(schema) {
        for item in items {
            collect_choices(item, defs, out);
        }
        return;
    }
    if let Some(s) = literal(schema) {
        let description = schema
            .get("description")
            .and_then(Value::as_str)
            .map(one_line)
            .unwrap_or_default();
        out.push((s.to_string(), description));
    }
}

/// The first paragraph of a doc comment on one line, with rustdoc links shown as their text:
/// ``[`Name`]`` and ``[`Name`](path)`` as `` `Name` ``, `[text](path)` as `text`.
pub(crate) fn one_line(doc: &str) -> String {
    let paragraph = doc.split("\n\n").next().unwrap_or("");
    let joined = paragraph
        .lines()
        .map(str::trim)
        .collect::<Vec<_>>()
        .join(" ");
    unlink(&joined)
}

/// `text` with its rustdoc links replaced by their text (outside code spans only).
fn unlink(text: &str) -> String {
    let chars: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut in_code = false;
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c == '`' {
            in_code = !in_code;
            out.push(c);
            i += 1;
            continue;
        }
        if c == '[' && !in_code {
            if let Some(close) = matching(&chars, i, '[', ']') {
                let inner: String = chars[i + 1..close].iter().collect();
                let target = match chars.get(close + 1) {
                    Some('(') => matching(&chars, close + 1, '(', ')'),
                    _ => None,
                };
                if let Some(end) = target {
                    out.push_str(&inner);
                    i = end + 1;
                    continue;
                }
                let code_link = inner.len() >= 2 && inner.starts_with('`') && inner.ends_with('`');
                if code_link {
                    out.push_str(&inner);
                    i = close + 1;
                    continue;
                }
            }
        }
        out.push(c);
        i += 1;
    }
    out
}

/// The index of the bracket closing the one at `open`.
fn matching(chars: &[char], open: usize, left: char, right: char) -> Option<usize> {
    let mut depth = 0usize;
    for (j, &c) in chars.iter().enumerate().skip(open) {
        if c == left {
            depth += 1;
        } else if c == right {
            depth -= 1;
            if depth == 0 {
                return Some(j);
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dp::{PolicyIteration, QIteration};
    use crate::offline::Lspi;
    use crate::td::QLambda;

    fn find<'a>(settings: &'a [SettingInfo], name: &str) -> &'a SettingInfo {
        settings.iter().find(|s| s.name == name).unwrap()
    }

    #[test]
    fn fields_in_order_with_defaults_types_and_doc_comments() {
        let settings = settings_of(&QIteration::default());
        let names: Vec<&str> = settings.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "tolerance",
                "stopping",
                "max_iterations",
                "record_iterates",
                "parallelism",
                "single_precision_gather"
            ]
        );
        let tolerance = find(&settings, "tolerance");
        assert_eq!(tolerance.default, serde_json::json!(1e-9));
        assert_eq!(tolerance.kind, "number");
        assert_eq!(tolerance.description, "`ε_QI` of the stopping rule (≥ 0).");
        let stopping = find(&settings, "stopping");
        assert_eq!(stopping.kind, r#""residual" | "distance-to-optimum""#);
        assert_eq!(stopping.default, serde_json::json!("residual"));
        assert_eq!(stopping.choices.len(), 2);
        assert_eq!(find(&settings, "max_iterations").kind, "integer");
        assert_eq!(find(&settings, "record_iterates").kind, "boolean");
    }

    #[test]
    fn options_lists_structured_types_and_custom_schemas() {
        let pi = settings_of(&PolicyIteration::default());
        assert_eq!(find(&pi, "initial_policy").kind, "[integer] | null");
        assert_eq!(find(&pi, "initial_policy").default, Value::Null);
        assert_eq!(find(&pi, "tie_tolerance").kind, "number | null");
        assert_eq!(find(&pi, "evaluation").kind, "EvaluationMethod");
        let q_lambda = settings_of(&QLambda::default());
        assert_eq!(find(&q_lambda, "alpha").kind, "Schedule");
        assert_eq!(
            find(&q_lambda, "traces").kind,
            r#""replacing" | "accumulating" | null"#
        );
        assert_eq!(find(&q_lambda, "watkins_reset").kind, "boolean | null");
        let lspi = settings_of(&Lspi::default());
        assert_eq!(find(&lspi, "initial_policy").kind, r#"integer | "greedy""#);
        assert_eq!(find(&lspi, "initial_policy").default, serde_json::json!(0));
    }

    #[test]
    fn links_become_their_text_outside_code() {
        assert_eq!(
            one_line("See [`Error::Unsupported`] and\n[the notes](crate::dp), `[0, 1]`.\n\nMore."),
            "See `Error::Unsupported` and the notes, `[0, 1]`."
        );
        assert_eq!(
            one_line("[`greedy_on_rewards`](super::greedy) gives [0, 1]"),
            "`greedy_on_rewards` gives [0, 1]"
        );
    }
}
