//! Properties of the wire formats: requests round-trip through both encoders, and no reply, however
//! malformed, makes a decoder panic (a misbehaving server fails the query, never the run).

use cerebra_policies::wire::{Field, NdArray, Request, json_numpy, msgpack_numpy};
use proptest::prelude::*;

fn request() -> impl Strategy<Value = Request> {
    (
        1usize..6,
        1usize..6,
        proptest::collection::vec(any::<u8>(), 0..120),
        proptest::collection::vec(-1e6f64..1e6, 0..9),
        "[a-z ]{0,30}",
    )
        .prop_map(|(h, w, px, state, prompt)| {
            let mut data = px;
            data.resize(h * w * 3, 7);
            Request {
                fields: vec![
                    (
                        "observation/image".into(),
                        Field::Array(NdArray::u8(vec![h, w, 3], data)),
                    ),
                    (
                        "observation/state".into(),
                        Field::Array(NdArray::f64(&state)),
                    ),
                    ("prompt".into(), Field::Text(prompt)),
                ],
            }
        })
}

fn arrays_equal(a: &Field, b: &NdArray) -> bool {
    matches!(a, Field::Array(x) if x == b)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn msgpack_requests_round_trip(r in request()) {
        let v = msgpack_numpy::unpack(&msgpack_numpy::pack(&r)).unwrap();
        for (k, f) in &r.fields {
            let got = msgpack_numpy::get(&v, k).unwrap();
            match f {
                Field::Array(_) => {
                    let a = msgpack_numpy::array_of(got).unwrap().unwrap();
                    prop_assert!(arrays_equal(f, &a));
                }
                Field::Text(t) => prop_assert_eq!(got.as_str(), Some(t.as_str())),
                Field::Json(_) => {}
            }
        }
    }

    #[test]
    fn json_requests_round_trip(r in request()) {
        let v: serde_json::Value = serde_json::from_slice(&json_numpy::pack(&r)).unwrap();
        for (k, f) in &r.fields {
            match f {
                Field::Array(_) => {
                    let a = json_numpy::array_of(&v[k]).unwrap().unwrap();
                    prop_assert!(arrays_equal(f, &a));
                }
                Field::Text(t) => prop_assert_eq!(v[k].as_str(), Some(t.as_str())),
                Field::Json(_) => {}
            }
        }
    }

    #[test]
    fn garbage_replies_are_errors_not_panics(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        if let Ok(v) = msgpack_numpy::unpack(&bytes) {
            let _ = msgpack_numpy::reply_actions(&v);
            let _ = msgpack_numpy::array_of(&v);
        }
        if let Ok(v) = serde_json::from_slice::<serde_json::Value>(&bytes) {
            let _ = json_numpy::reply_actions(&v);
        }
    }

    #[test]
    fn lying_array_headers_are_errors_not_panics(
        dims in proptest::collection::vec(prop_oneof![0usize..1000, Just(usize::MAX / 3)], 0..4),
        data in proptest::collection::vec(any::<u8>(), 0..64),
        dtype in prop::sample::select(vec!["|u1", "<f4", "<f8", "<i8", ">f4", "|b1", "<c8"]),
    ) {
        let m = rmpv::Value::Map(vec![
            (rmpv::Value::from("actions"), rmpv::Value::Map(vec![
                (rmpv::Value::Binary(b"__ndarray__".to_vec()), rmpv::Value::Boolean(true)),
                (rmpv::Value::Binary(b"data".to_vec()), rmpv::Value::Binary(data.clone())),
                (rmpv::Value::Binary(b"dtype".to_vec()), rmpv::Value::from(dtype)),
                (rmpv::Value::Binary(b"shape".to_vec()),
                 rmpv::Value::Array(dims.iter().map(|&d| rmpv::Value::from(d as u64)).collect())),
            ])),
        ]);
        let _ = msgpack_numpy::reply_actions(&m);
        let j = serde_json::json!({"__numpy__": base64_of(&data), "dtype": dtype, "shape": dims});
        let _ = json_numpy::reply_actions(&j);
    }
}

fn base64_of(data: &[u8]) -> String {
    let v = json_numpy::array_value(&NdArray::u8(vec![data.len()], data.to_vec()));
    v["__numpy__"].as_str().unwrap_or("").to_string()
}
