//! openpi's `msgpack_numpy`: msgpack in which a numpy array is a map with *bin* keys
//! `{b"__ndarray__": true, b"data": <bin>, b"dtype": <str>, b"shape": [..]}` and a numpy scalar
//! is `{b"__npgeneric__": true, b"data": <value>, b"dtype": <str>}`; every other key (the
//! observation's `"observation/image"`, the reply's `"actions"`) is a str.
//!
//! [`pack`] writes a [`Request`] byte for byte as `msgpack.packb(obs, default=pack_array)` does
//! for the same dict (checked against bytes made by the real module: `tests/golden/`).

use rmpv::Value;

use super::{Dtype, Field, NdArray, Request, WireError};

fn bin(s: &str) -> Value {
    Value::Binary(s.as_bytes().to_vec())
}

/// The msgpack value of an array.
pub fn array_value(a: &NdArray) -> Value {
    Value::Map(vec![
        (bin("__ndarray__"), Value::Boolean(true)),
        (bin("data"), Value::Binary(a.data.clone())),
        (bin("dtype"), Value::from(a.dtype.descr())),
        (
            bin("shape"),
            Value::Array(a.shape.iter().map(|&d| Value::from(d as u64)).collect()),
        ),
    ])
}

/// A JSON value as msgpack (integers stay integers, floats are float64).
pub fn json_value(v: &serde_json::Value) -> Value {
    match v {
        serde_json::Value::Null => Value::Nil,
        serde_json::Value::Bool(b) => Value::Boolean(*b),
        serde_json::Value::Number(n) => {
            if let Some(u) = n.as_u64() {
                Value::from(u)
            } else if let Some(i) = n.as_i64() {
                Value::from(i)
            } else {
                Value::F64(n.as_f64().unwrap_or(0.0))
            }
        }
        serde_json::Value::String(s) => Value::from(s.as_str()),
        serde_json::Value::Array(a) => Value::Array(a.iter().map(json_value).collect()),
        serde_json::Value::Object(m) => Value::Map(
            m.iter()
                .map(|(k, v)| (Value::from(k.as_str()), json_value(v)))
                .collect(),
        ),
    }
}

/// The msgpack value of a request (a map with str keys, in field order).
pub fn request_value(r: &Request) -> Value {
    Value::Map(
        r.fields
            .iter()
            .map(|(k, f)| {
                let v = match f {
                    Field::Array(a) => array_value(a),
                    Field::Text(t) => Value::from(t.as_str()),
                    Field::Json(j) => json_value(j),
                };
                (Value::from(k.as_str()), v)
            })
            .collect(),
    )
}

/// Encodes a request, writing array bytes straight into the output (no intermediate value),
/// byte for byte as [`request_value`] would encode.
pub fn pack(r: &Request) -> Vec<u8> {
    use rmpv::encode::write_value;
    let mut out = Vec::with_capacity(r.payload_bytes() + 64 * r.fields.len() + 16);
    // Writes into a Vec cannot fail.
    write_map_len(&mut out, r.fields.len());
    for (k, f) in &r.fields {
        let _ = write_value(&mut out, &Value::from(k.as_str()));
        match f {
            Field::Array(a) => {
                write_map_len(&mut out, 4);
                let _ = write_value(&mut out, &bin("__ndarray__"));
                let _ = write_value(&mut out, &Value::Boolean(true));
                let _ = write_value(&mut out, &bin("data"));
                write_bin_header(&mut out, a.data.len());
                out.extend_from_slice(&a.data);
                let _ = write_value(&mut out, &bin("dtype"));
                let _ = write_value(&mut out, &Value::from(a.dtype.descr()));
                let _ = write_value(&mut out, &bin("shape"));
                let _ = write_value(
                    &mut out,
                    &Value::Array(a.shape.iter().map(|&d| Value::from(d as u64)).collect()),
                );
            }
            Field::Text(t) => {
                let _ = write_value(&mut out, &Value::from(t.as_str()));
            }
            Field::Json(j) => {
                let _ = write_value(&mut out, &json_value(j));
            }
        }
    }
    out
}

/// A map header (fixmap, map 16 or map 32).
fn write_map_len(out: &mut Vec<u8>, n: usize) {
    if n < 16 {
        out.push(0x80 | n as u8);
    } else if n <= 0xffff {
        out.push(0xde);
        out.extend_from_slice(&(n as u16).to_be_bytes());
    } else {
        out.push(0xdf);
        out.extend_from_slice(&(n as u32).to_be_bytes());
    }
}

/// A bin header (bin 8, bin 16 or bin 32).
fn write_bin_header(out: &mut Vec<u8>, n: usize) {
    if n <= 0xff {
        out.push(0xc4);
        out.push(n as u8);
    } else if n <= 0xffff {
        out.push(0xc5);
        out.extend_from_slice(&(n as u16).to_be_bytes());
    } else {
        out.push(0xc6);
        out.extend_from_slice(&(n as u32).to_be_bytes());
    }
}

/// Encodes any msgpack value.
pub fn pack_value(v: &Value) -> Vec<u8> {
    let mut out = Vec::with_capacity(256);
    // Writing into a Vec cannot fail.
    let _ = rmpv::encode::write_value(&mut out, v);
    out
}

/// Decodes one message.
///
/// # Errors
/// [`WireError::Malformed`] when the bytes are not one complete msgpack value.
pub fn unpack(bytes: &[u8]) -> Result<Value, WireError> {
    let mut rd = bytes;
    let v = rmpv::decode::read_value(&mut rd).map_err(|e| WireError::Malformed {
        format: "msgpack",
        message: e.to_string(),
    })?;
    if !rd.is_empty() {
        return Err(WireError::Malformed {
            format: "msgpack",
            message: format!("{} trailing bytes after the value", rd.len()),
        });
    }
    Ok(v)
}

/// `map[key]` for a map with str (or bin) keys.
pub fn get<'a>(map: &'a Value, key: &str) -> Option<&'a Value> {
    let Value::Map(m) = map else { return None };
    m.iter()
        .find(|(k, _)| match k {
            Value::String(s) => s.as_str() == Some(key),
            Value::Binary(b) => b.as_slice() == key.as_bytes(),
            _ => false,
        })
        .map(|(_, v)| v)
}

/// `map[key]` for bin keys only (how `msgpack_numpy` marks its own maps).
fn get_bin<'a>(map: &'a Value, key: &str) -> Option<&'a Value> {
    let Value::Map(m) = map else { return None };
    m.iter()
        .find(|(k, _)| matches!(k, Value::Binary(b) if b.as_slice() == key.as_bytes()))
        .map(|(_, v)| v)
}

/// The array a value encodes: `Some(Ok)` for an `__ndarray__` or `__npgeneric__` map (bin keys,
/// as the Python decoder requires), `Some(Err)` when such a map is malformed, `None` otherwise.
pub fn array_of(v: &Value) -> Option<Result<NdArray, WireError>> {
    let bad = |m: &str| {
        Some(Err(WireError::Malformed {
            format: "msgpack",
            message: m.to_string(),
        }))
    };
    let dtype = || -> Result<Dtype, WireError> {
        let s = get_bin(v, "dtype").and_then(Value::as_str).unwrap_or("");
        Dtype::parse(s).ok_or_else(|| super::ArrayError::Dtype(s.to_string()).into())
    };
    if get_bin(v, "__ndarray__").is_some() {
        let Some(Value::Binary(data)) = get_bin(v, "data") else {
            return bad("__ndarray__ without bin data");
        };
        let Some(Value::Array(shape)) = get_bin(v, "shape") else {
            return bad("__ndarray__ without a shape array");
        };
        let shape: Option<Vec<usize>> = shape
            .iter()
            .map(|d| d.as_u64().map(|d| d as usize))
            .collect();
        let Some(shape) = shape else {
            return bad("__ndarray__ shape holds a non-integer");
        };
        return Some(
            dtype().and_then(|d| NdArray::new(d, shape, data.clone()).map_err(Into::into)),
        );
    }
    if get_bin(v, "__npgeneric__").is_some() {
        let d = match dtype() {
            Ok(d) => d,
            Err(e) => return Some(Err(e)),
        };
        let x = match get_bin(v, "data") {
            Some(Value::F32(x)) => f64::from(*x),
            Some(Value::F64(x)) => *x,
            Some(Value::Boolean(b)) => f64::from(u8::from(*b)),
            Some(Value::Integer(i)) => i.as_f64().unwrap_or(0.0),
            _ => return bad("__npgeneric__ without a scalar"),
        };
        let bytes = match d {
            Dtype::Bool | Dtype::U8 => vec![x as u8],
            Dtype::I8 => vec![(x as i8) as u8],
            Dtype::I32 => (x as i32).to_le_bytes().to_vec(),
            Dtype::I64 => (x as i64).to_le_bytes().to_vec(),
            Dtype::F32 => (x as f32).to_le_bytes().to_vec(),
            Dtype::F64 => x.to_le_bytes().to_vec(),
        };
        return Some(NdArray::new(d, vec![], bytes).map_err(Into::into));
    }
    None
}

/// The action chunk of an openpi reply (`{"actions": ndarray, ...}`).
///
/// # Errors
/// [`WireError`] when the reply is not a map with an `actions` array of usable shape.
pub fn reply_actions(v: &Value) -> Result<Vec<[f64; 7]>, WireError> {
    let a = get(v, "actions").ok_or_else(|| {
        let keys: Vec<String> = match v {
            Value::Map(m) => m.iter().map(|(k, _)| k.to_string()).collect(),
            other => vec![format!("not a map but {other}")],
        };
        WireError::Actions(format!(
            "the reply has no 'actions' (keys: {})",
            keys.join(", ")
        ))
    })?;
    match array_of(a) {
        Some(a) => super::actions_of(&a?),
        None => Err(WireError::Actions(
            "'actions' is not an ndarray (a map with bin keys __ndarray__, data, dtype, shape)"
                .into(),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_direct_encoder_equals_the_value_encoder() {
        for n in [3usize, 300, 70_000] {
            let r = Request {
                fields: vec![
                    ("a".into(), Field::Array(NdArray::u8(vec![n], vec![9; n]))),
                    ("p".into(), Field::Text("x".repeat(n % 40))),
                    (
                        "k".into(),
                        Field::Json(serde_json::json!({"unnorm_key": "libero", "n": 3})),
                    ),
                ],
            };
            assert_eq!(pack(&r), pack_value(&request_value(&r)), "{n}");
        }
    }

    #[test]
    fn arrays_round_trip() {
        let a = NdArray::f64_rows(&[[0.5; 7], [-1.0; 7]]);
        let v = Value::Map(vec![(Value::from("actions"), array_value(&a))]);
        let back = unpack(&pack_value(&v)).unwrap();
        assert_eq!(reply_actions(&back).unwrap(), vec![[0.5; 7], [-1.0; 7]]);
    }

    #[test]
    fn str_keyed_ndarray_maps_are_not_arrays() {
        // The Python decoder looks for the bin key; a str-keyed look-alike stays a dict.
        let v = Value::Map(vec![(Value::from("__ndarray__"), Value::Boolean(true))]);
        assert!(array_of(&v).is_none());
    }

    #[test]
    fn bad_replies_name_what_is_wrong() {
        let v = Value::Map(vec![(Value::from("state"), Value::from(1))]);
        assert!(
            reply_actions(&v)
                .unwrap_err()
                .to_string()
                .contains("no 'actions'")
        );
        assert!(unpack(&[0x92, 0x01]).is_err());
        assert!(unpack(&[0x01, 0x02]).is_err());
        let short = NdArray::f64(&[0.0; 3]);
        let v = Value::Map(vec![(Value::from("actions"), array_value(&short))]);
        assert!(reply_actions(&v).is_err());
    }
}
