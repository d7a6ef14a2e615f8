//! Every JSON Schema in `schemas/` stays inside the subset that Foxglove's JSON Schema parser
//! accepts (the rules are in docs/foxglove-json-schema.md, read from `parseJsonSchema.ts` of
//! the Lichtblick repository). Foxglove drops a channel whose schema its parser rejects, so a
//! schema outside the subset means a topic the user never sees. The checker below applies those
//! rules and is itself tested on the six failures Foxglove reported for the earlier schemas.

use serde_json::{Map, Value};
use std::path::Path;

/// Keywords the parser reads, or that only constrain validation (Ajv, `jsonschema`) without
/// changing what the parser builds. Anything else (`$ref`, `$defs`, `anyOf`, `allOf`,
/// `prefixItems`, `patternProperties`, ...) either changes the message's shape in a way the
/// parser ignores or makes it throw, so it is refused.
const KEYWORDS: [&str; 21] = [
    "$comment",
    "title",
    "description",
    "type",
    "properties",
    "required",
    "additionalProperties",
    "items",
    "minItems",
    "maxItems",
    "minimum",
    "maximum",
    "exclusiveMinimum",
    "exclusiveMaximum",
    "enum",
    "const",
    "oneOf",
    "contentEncoding",
    "pattern",
    "minLength",
    "maxLength",
];

/// Why Foxglove's parser would refuse `schema` (a channel's root schema), or drop part of what
/// Ajv validates, if it would.
fn foxglove_problem(schema: &Value) -> Option<String> {
    let Some(root) = schema.as_object() else {
        return Some("the root: a schema must be a JSON object".into());
    };
    let mut rest = root.clone();
    // The dialect URI is read by validators, never by the parser.
    rest.remove("$schema");
    object_problem(&Value::Object(rest), "")
}

/// `path` names the field the way the parser's messages do (`fields.type`).
fn object_problem(schema: &Value, path: &str) -> Option<String> {
    let Some(object) = schema.as_object() else {
        return Some(format!("{}: a schema must be a JSON object", name(path)));
    };
    if let Some(problem) = keyword_problem(object, path) {
        return Some(problem);
    }
    if object.get("type") != Some(&Value::String("object".into())) {
        return Some(format!("{}: expected \"type\": \"object\", got {:?}", name(path), object.get("type")));
    }
    if let Some(additional) = object.get("additionalProperties")
        && !additional.is_boolean()
    {
        return Some(format!("{}: additionalProperties must be true or false, not a schema", name(path)));
    }
    // No `properties`: a message without fields, which the parser accepts.
    let Some(properties) = object.get("properties")?.as_object() else {
        return Some(format!("{}: properties must be an object", name(path)));
    };
    properties.iter().find_map(|(field, field_schema)| field_problem(field_schema, &join(path, field)))
}

fn field_problem(schema: &Value, path: &str) -> Option<String> {
    let Some(object) = schema.as_object() else {
        return Some(format!("{path}: a schema must be a JSON object"));
    };
    if let Some(problem) = keyword_problem(object, path) {
        return Some(problem);
    }
    // The parser tries `oneOf` first: numeric constants, each named by its title.
    if let Some(alternatives) = object.get("oneOf") {
        let named_numbers = alternatives.as_array().is_some_and(|alternatives| {
            alternatives.iter().all(|alternative| {
                alternative.get("const").is_some_and(Value::is_number)
                    && alternative.get("title").is_some_and(Value::is_string)
            })
        });
        return (!named_numbers)
            .then(|| format!("{path}: oneOf alternatives must each have a numeric const and a title"));
    }
    match object.get("type").and_then(Value::as_str) {
        Some("boolean" | "number" | "integer") => None,
        Some("string") => match object.get("contentEncoding") {
            None => None,
            Some(Value::String(encoding)) if encoding == "base64" => None,
            Some(other) => Some(format!("{path}: unsupported contentEncoding {other}")),
        },
        Some("object") => object_problem(schema, path),
        Some("array") => {
            let Some(items) = object.get("items").and_then(Value::as_object) else {
                return Some(format!("{path}: an array needs one items schema"));
            };
            if let Some(problem) = keyword_problem(items, path) {
                return Some(problem);
            }
            match items.get("type").and_then(Value::as_str) {
                Some("boolean" | "number" | "integer") => None,
                Some("string") if items.contains_key("contentEncoding") => {
                    Some(format!("{path}: array items cannot have a contentEncoding"))
                }
                Some("string") => None,
                Some("object") => object_problem(&Value::Object(items.clone()), path),
                other => Some(format!("{path}: unsupported type {other:?} for array items")),
            }
        }
        other => Some(format!("{path}: unsupported type {other:?}")),
    }
}

fn keyword_problem(object: &Map<String, Value>, path: &str) -> Option<String> {
    object
        .keys()
        .find(|key| !KEYWORDS.contains(&key.as_str()))
        .map(|key| format!("{}: keyword {key:?} is outside the subset Foxglove's parser reads", name(path)))
}

fn join(path: &str, field: &str) -> String {
    if path.is_empty() { field.to_string() } else { format!("{path}.{field}") }
}

fn name(path: &str) -> &str {
    if path.is_empty() { "the root" } else { path }
}

fn parse(text: &str) -> Value {
    serde_json::from_str(text).expect("valid JSON")
}

#[test]
fn every_schema_in_schemas_is_inside_the_foxglove_subset() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas");
    let mut checked = 0;
    for entry in std::fs::read_dir(&dir).expect("list schemas/") {
        let path = entry.expect("entry").path();
        if path.extension().is_none_or(|extension| extension != "json") {
            continue;
        }
        let schema: Value = serde_json::from_slice(&std::fs::read(&path).expect("read")).expect("JSON");
        assert_eq!(foxglove_problem(&schema), None, "{}", path.display());
        checked += 1;
    }
    // Every channel schema the writer embeds is a file here.
    assert_eq!(checked, squirm::log::ALL_SCHEMAS.len());
    for schema in squirm::log::ALL_SCHEMAS {
        let file = std::fs::read(dir.join(schema.file)).expect("schema file");
        assert_eq!(file, schema.bytes, "{}", schema.file);
    }
}

#[test]
fn the_checker_refuses_what_foxglove_refused() {
    // The forms of the six failures Foxglove reported ("Unsupported type undefined for ..."):
    // a $ref to $defs, and a numeric enum without a type.
    let reference = parse(
        r##"{ "type": "object", "properties": { "mean_velocity": { "$ref": "#/$defs/vector3" } },
             "$defs": { "vector3": { "type": "array", "items": { "type": "number" } } } }"##,
    );
    assert!(foxglove_problem(&reference).is_some_and(|problem| problem.contains("$defs")));
    let nested_reference = parse(
        r##"{ "type": "object", "properties": { "deletions": { "type": "array", "items": { "type": "object",
             "properties": { "timestamp": { "$ref": "#/x" } } } } } }"##,
    );
    assert!(foxglove_problem(&nested_reference).is_some_and(|problem| problem.starts_with("deletions.timestamp")));
    let untyped_enum = parse(r#"{ "type": "object", "properties": { "normal": { "enum": ["x", "y"] } } }"#);
    assert!(foxglove_problem(&untyped_enum).is_some_and(|problem| problem.starts_with("normal: unsupported type")));
    let unnamed_constants =
        parse(r#"{ "type": "object", "properties": { "type": { "oneOf": [{ "const": 0 }, { "const": 1 }] } } }"#);
    assert!(foxglove_problem(&unnamed_constants).is_some());
    // What the parser cannot express even with a type: nested arrays, base64 array items, a
    // non-object root, a list of types.
    for text in [
        r#"{ "type": "object", "properties": { "m": { "type": "array", "items": { "type": "array" } } } }"#,
        r#"{ "type": "object", "properties": { "m": { "type": "array", "items": { "type": "string", "contentEncoding": "base64" } } } }"#,
        r#"{ "type": "array", "items": { "type": "number" } }"#,
        r#"{ "type": "object", "properties": { "m": { "type": ["number", "null"] } } }"#,
    ] {
        assert!(foxglove_problem(&parse(text)).is_some(), "{text}");
    }
}

#[test]
fn the_checker_accepts_the_official_forms() {
    // The form @foxglove/schemas writes a numeric enum in, and a typed string enum.
    let accepted = parse(
        r#"{ "$schema": "https://json-schema.org/draft/2020-12/schema", "type": "object", "properties": {
             "type": { "title": "foxglove.NumericType", "oneOf": [{ "title": "UINT8", "const": 1 }, { "title": "FLOAT64", "const": 8 }] },
             "normal": { "type": "string", "enum": ["x", "y", "z"] },
             "data": { "type": "string", "contentEncoding": "base64" },
             "pose": { "type": "object", "properties": { "x": { "type": "number" } } },
             "ids": { "type": "array", "items": { "type": "integer", "minimum": 0 } } } }"#,
    );
    assert_eq!(foxglove_problem(&accepted), None);
}
