//! The rules by which the Foxglove viewer (Lichtblick's `mcap-support` `parseJsonSchema`) turns a channel's JSON
//! Schema into message definitions, as a check: a schema that breaks one of them makes the viewer drop the whole
//! channel, although the `jsonschema` crate, which validates the messages, accepts it.
//!
//! The viewer reads a schema field by field, from an object whose `type` is the one string `"object"` and whose
//! `properties` it lists. Every field either is a `oneOf` whose alternatives all have a numeric `const` (an enum),
//! or has exactly one `type`: `boolean`, `number`, `integer`, `string` (without a `contentEncoding`, or `base64`),
//! `object` (read by the same rules), or `array` whose `items` has one of those types (an item string without any
//! `contentEncoding`). It resolves no `$ref` and knows no `anyOf`, no `allOf`, no type unions and no `null`.

use serde_json::Value;

/// Every reason why the viewer would refuse `schema` as the schema of a channel's messages, each naming the field
/// it is about; empty when the viewer reads it.
pub(crate) fn viewer_refusals(schema: &Value) -> Vec<String> {
    let mut refusals = Vec::new();
    // The viewer never follows a reference, wherever it is; a referenced definition is not a field it reads.
    find_refs(schema, "", &mut refusals);
    object(schema, "(root)", &mut refusals);
    refusals
}

fn find_refs(value: &Value, path: &str, refusals: &mut Vec<String>) {
    match value {
        Value::Object(map) => {
            for (key, inner) in map {
                let inner_path = format!("{path}/{key}");
                if key == "$ref" {
                    refusals.push(format!(
                        "{inner_path}: a $ref, which the viewer does not resolve"
                    ));
                }
                find_refs(inner, &inner_path, refusals);
            }
        }
        Value::Array(items) => {
            for (k, inner) in items.iter().enumerate() {
                find_refs(inner, &format!("{path}/{k}"), refusals);
            }
        }
        _ => {}
    }
}

/// The rules of an object: `type` is `"object"`, and every one of its `properties` is a field the viewer reads.
fn object(schema: &Value, path: &str, refusals: &mut Vec<String>) {
    if schema.get("type") != Some(&Value::from("object")) {
        refusals.push(format!(
            "{path}: type {}, not the one type \"object\"",
            schema.get("type").unwrap_or(&Value::Null)
        ));
        return;
    }
    // The viewer lists the properties unconditionally: an object without them (a map) is an error.
    let Some(properties) = schema.get("properties").and_then(Value::as_object) else {
        refusals.push(format!("{path}: an object without \"properties\""));
        return;
    };
    for (name, field) in properties {
        let field_path = if path == "(root)" {
            name.clone()
        } else {
            format!("{path}.{name}")
        };
        self::field(field, &field_path, refusals);
    }
}

fn field(schema: &Value, path: &str, refusals: &mut Vec<String>) {
    if let Some(alternatives) = schema.get("oneOf").and_then(Value::as_array) {
        // An enum, and the only `oneOf` the viewer takes.
        if !alternatives
            .iter()
            .all(|alternative| alternative.get("const").is_some_and(Value::is_number))
        {
            refusals.push(format!(
                "{path}: a oneOf whose alternatives are not all numeric consts"
            ));
        }
        return;
    }
    match schema.get("type").and_then(Value::as_str) {
        Some("boolean" | "number" | "integer") => {}
        Some("string") => match schema.get("contentEncoding") {
            None => {}
            Some(encoding) if encoding == "base64" => {}
            Some(encoding) => {
                refusals.push(format!("{path}: a string of contentEncoding {encoding}"))
            }
        },
        Some("object") => object(schema, path, refusals),
        Some("array") => {
            let items = schema.get("items").unwrap_or(&Value::Null);
            match items.get("type").and_then(Value::as_str) {
                Some("boolean" | "number" | "integer") => {}
                Some("string") if items.get("contentEncoding").is_none() => {}
                Some("object") => object(items, &format!("{path}[]"), refusals),
                _ => refusals.push(format!(
                    "{path}: an array whose items are {items}, not of one type the viewer reads"
                )),
            }
        }
        _ => refusals.push(format!(
            "{path}: type {}, not one type the viewer reads",
            schema.get("type").unwrap_or(&Value::Null)
        )),
    }
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    use super::*;

    #[test]
    fn a_schema_of_single_types_nested_objects_arrays_and_numeric_enums_is_read() {
        let schema = json!({
            "type": "object",
            "properties": {
                "flag": {"type": "boolean"},
                "count": {"type": "integer"},
                "value": {"type": "number"},
                "name": {"type": "string"},
                "data": {"type": "string", "contentEncoding": "base64"},
                "level": {"oneOf": [{"title": "INFO", "const": 2}, {"title": "WARN", "const": 3}]},
                "pose": {"type": "object", "properties": {"x": {"type": "number"}}},
                "genes": {"type": "array", "items": {"type": "integer"}},
                "points": {"type": "array", "items": {"type": "object", "properties": {"y": {"type": "number"}}}},
            },
            "required": ["flag"],
        });
        assert_eq!(viewer_refusals(&schema), Vec::<String>::new());
    }

    #[test]
    fn unions_nulls_refs_maps_and_string_enums_are_refused_by_name() {
        let cases = [
            (
                json!({"type": ["object", "null"], "properties": {}}),
                "(root)",
            ),
            (
                json!({"type": "object", "properties": {"f": {"type": ["number", "null"]}}}),
                "f:",
            ),
            (
                json!({"type": "object", "properties": {"f": {"type": "null"}}}),
                "f:",
            ),
            (
                json!({"type": "object", "properties": {"p": {"type": "object", "properties": {"q": {"anyOf": [{"type": "number"}, {"type": "null"}]}}}}}),
                "p.q:",
            ),
            (
                json!({"type": "object", "properties": {"f": {"$ref": "#/$defs/F"}}, "$defs": {"F": {"type": "object", "properties": {}}}}),
                "$ref",
            ),
            (
                json!({"type": "object", "properties": {"m": {"type": "object", "additionalProperties": {"type": "number"}}}}),
                "m: an object without",
            ),
            (
                json!({"type": "object", "properties": {"e": {"oneOf": [{"const": "a"}, {"const": "b"}]}}}),
                "e: a oneOf",
            ),
            (
                json!({"type": "object", "properties": {"a": {"type": "array", "items": {"type": ["number", "null"]}}}}),
                "a: an array",
            ),
            (
                json!({"type": "object", "properties": {"a": {"type": "array", "items": {"type": "object", "properties": {"b": {"type": ["string", "null"]}}}}}}),
                "a[].b:",
            ),
            (
                json!({"type": "object", "properties": {"s": {"type": "string", "contentEncoding": "base16"}}}),
                "s: a string",
            ),
        ];
        for (schema, named) in cases {
            let refusals = viewer_refusals(&schema);
            assert!(
                refusals.iter().any(|refusal| refusal.contains(named)),
                "{schema}: {refusals:?}"
            );
        }
    }

    #[test]
    fn what_schemars_writes_for_an_option_by_default_is_refused() {
        #[derive(schemars::JsonSchema)]
        #[allow(dead_code)]
        struct WithOption {
            reading: Option<f64>,
        }
        let schema: Value =
            serde_json::from_str(&super::super::own_schema::<WithOption>()).unwrap();
        assert_eq!(viewer_refusals(&schema).len(), 1, "{schema}");
    }
}
