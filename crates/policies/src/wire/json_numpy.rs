//! `json_numpy`, the body format of OpenVLA's REST deploy: a numpy array is the JSON object
//! `{"__numpy__": <standard base64 of the C-order bytes>, "dtype": "<f4", "shape": [..]}`
//! (`shape: []` for a scalar); everything else is plain JSON.

use base64::Engine;
use base64::engine::general_purpose::STANDARD;
use serde_json::Value;

use super::{Dtype, Field, NdArray, Request, WireError};

/// The JSON value of an array.
pub fn array_value(a: &NdArray) -> Value {
    serde_json::json!({
        "__numpy__": STANDARD.encode(&a.data),
        "dtype": a.dtype.descr(),
        "shape": a.shape,
    })
}

/// Encodes a request as a JSON body, fields in order (arrays written straight into the text, so
/// a large image is base64-encoded once).
pub fn pack(r: &Request) -> Vec<u8> {
    let mut out = String::with_capacity(r.payload_bytes() * 4 / 3 + 256);
    out.push('{');
    for (i, (k, f)) in r.fields.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        out.push_str(&Value::String(k.clone()).to_string());
        out.push_str(": ");
        match f {
            Field::Array(a) => {
                out.push_str("{\"__numpy__\": \"");
                STANDARD.encode_string(&a.data, &mut out);
                out.push_str("\", \"dtype\": \"");
                out.push_str(a.dtype.descr());
                out.push_str("\", \"shape\": [");
                let dims: Vec<String> = a.shape.iter().map(ToString::to_string).collect();
                out.push_str(&dims.join(", "));
                out.push_str("]}");
            }
            Field::Text(t) => out.push_str(&Value::String(t.clone()).to_string()),
            Field::Json(j) => out.push_str(&j.to_string()),
        }
    }
    out.push('}');
    out.into_bytes()
}

/// The array a JSON value encodes: `Some(Ok)` for a `__numpy__` object, `Some(Err)` when such an
/// object is malformed, `None` otherwise.
pub fn array_of(v: &Value) -> Option<Result<NdArray, WireError>> {
    let b64 = v.get("__numpy__")?;
    let bad = |m: String| WireError::Malformed {
        format: "json",
        message: m,
    };
    let parse = || -> Result<NdArray, WireError> {
        let b64 = b64
            .as_str()
            .ok_or_else(|| bad("__numpy__ is not a string".into()))?;
        let data = STANDARD
            .decode(b64)
            .map_err(|e| bad(format!("__numpy__ is not base64: {e}")))?;
        let dtype = v.get("dtype").and_then(Value::as_str).unwrap_or("");
        let d = Dtype::parse(dtype).ok_or_else(|| super::ArrayError::Dtype(dtype.into()))?;
        let shape: Vec<usize> = match v.get("shape") {
            Some(Value::Array(s)) => s
                .iter()
                .map(|x| x.as_u64().map(|x| x as usize))
                .collect::<Option<_>>()
                .ok_or_else(|| bad("shape holds a non-integer".into()))?,
            _ => return Err(bad("__numpy__ without a shape".into())),
        };
        Ok(NdArray::new(d, shape, data)?)
    };
    Some(parse())
}

/// The action chunk of a REST reply: a `json_numpy` array, a plain JSON list (`[7]` or
/// `[[7], …]`), an object with an `"actions"` entry of either kind, or a JSON string holding
/// one of these (the deploy's double-encoded mode).
///
/// # Errors
/// [`WireError::Actions`] for the deploy's error reply (the string `"error"`, sent with HTTP 200)
/// and anything without usable actions.
pub fn reply_actions(v: &Value) -> Result<Vec<[f64; 7]>, WireError> {
    if let Some(a) = array_of(v) {
        return super::actions_of(&a?);
    }
    match v {
        Value::String(s) if s.trim() == "error" => Err(WireError::Actions(
            "the server answered \"error\" (its log has the traceback)".into(),
        )),
        Value::String(s) => match serde_json::from_str::<Value>(s) {
            Ok(inner) if !inner.is_string() => reply_actions(&inner),
            _ => Err(WireError::Actions(format!(
                "the reply is the string {:?}, not actions",
                s.chars().take(80).collect::<String>()
            ))),
        },
        Value::Object(m) if m.contains_key("actions") => reply_actions(&m["actions"]),
        Value::Array(rows) => {
            let nested = rows.iter().all(Value::is_array);
            let rows: Vec<Vec<f64>> = if nested {
                rows.iter()
                    .map(|r| {
                        r.as_array()
                            .map(|r| r.iter().filter_map(Value::as_f64).collect())
                            .unwrap_or_default()
                    })
                    .collect()
            } else {
                vec![rows.iter().filter_map(Value::as_f64).collect()]
            };
            let flat: Vec<f64> = rows.iter().flatten().copied().collect();
            let d = rows.first().map_or(0, Vec::len);
            if rows.iter().any(|r| r.len() != d) {
                return Err(WireError::Actions("action rows of unequal length".into()));
            }
            let a = NdArray::new(
                Dtype::F64,
                vec![rows.len(), d],
                flat.iter().flat_map(|x| x.to_le_bytes()).collect(),
            )?;
            super::actions_of(&a)
        }
        other => Err(WireError::Actions(format!(
            "the reply is not actions: {}",
            other.to_string().chars().take(120).collect::<String>()
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_body_is_json_with_numpy_objects() {
        let r = Request {
            fields: vec![
                (
                    "image".into(),
                    Field::Array(NdArray::u8(vec![1, 2, 3], vec![0, 1, 2, 3, 4, 255])),
                ),
                ("instruction".into(), Field::Text("pick \"it\" up".into())),
            ],
        };
        let v: Value = serde_json::from_slice(&pack(&r)).unwrap();
        assert_eq!(v["image"]["__numpy__"], "AAECAwT/");
        assert_eq!(v["image"]["dtype"], "|u1");
        assert_eq!(v["image"]["shape"], serde_json::json!([1, 2, 3]));
        assert_eq!(v["instruction"], "pick \"it\" up");
        let back = array_of(&v["image"]).unwrap().unwrap();
        assert_eq!(back.data, vec![0, 1, 2, 3, 4, 255]);
    }

    #[test]
    fn replies_in_every_shape_the_deploys_send() {
        let one = array_value(&NdArray::f64(&[0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 1.0]));
        assert_eq!(reply_actions(&one).unwrap().len(), 1);
        let chunk = array_value(&NdArray::f64_rows(&[[0.0; 7]; 8]));
        assert_eq!(reply_actions(&chunk).unwrap().len(), 8);
        let double = Value::String(one.to_string());
        assert_eq!(reply_actions(&double).unwrap().len(), 1);
        let list = serde_json::json!([[0, 0, 0, 0, 0, 0, 1], [0, 0, 0, 0, 0, 0, -1]]);
        assert_eq!(reply_actions(&list).unwrap()[1][6], -1.0);
        let e = reply_actions(&Value::String("error".into())).unwrap_err();
        assert!(e.to_string().contains("\"error\""), "{e}");
    }
}
