//! The wire formats against bytes written by the real Python modules (`tests/golden/`, made by
//! `tools/policy-servers/make_golden.py` with PyPI openpi-client 0.1.2 and json-numpy 2.1.1).

use cerebra_policies::wire::{Field, NdArray, Request, json_numpy, msgpack_numpy};

fn golden(name: &str) -> Vec<u8> {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(name);
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn request() -> Request {
    Request {
        fields: vec![
            (
                "observation/image".into(),
                Field::Array(NdArray::u8(vec![2, 3, 3], (0..18).collect())),
            ),
            (
                "observation/wrist_image".into(),
                Field::Array(NdArray::u8(vec![2, 3, 3], (100..118).collect())),
            ),
            (
                "observation/state".into(),
                Field::Array(NdArray::f64(&[
                    0.1, -0.2, 1.25, 3.0, -0.5, 0.001, 0.04, -0.04,
                ])),
            ),
            (
                "prompt".into(),
                Field::Text("put the bowl on the plate".into()),
            ),
        ],
    }
}

fn expected_chunk() -> Vec<[f64; 7]> {
    (0..10)
        .map(|r| {
            let mut a = [0.0; 7];
            for (c, x) in a.iter_mut().enumerate() {
                *x = f64::from(((r * 7 + c) as f32 - 35.0) / 40.0);
            }
            a
        })
        .collect()
}

#[test]
fn openpi_requests_are_byte_identical_to_msgpack_numpy() {
    assert_eq!(
        msgpack_numpy::pack(&request()),
        golden("openpi_request.msgpack")
    );
}

#[test]
fn openpi_replies_from_msgpack_numpy_decode() {
    let v = msgpack_numpy::unpack(&golden("openpi_reply.msgpack")).unwrap();
    assert_eq!(msgpack_numpy::reply_actions(&v).unwrap(), expected_chunk());
    // The numpy scalar (`__npgeneric__`) decodes too.
    let reward = msgpack_numpy::get(&v, "reward").unwrap();
    let r = msgpack_numpy::array_of(reward).unwrap().unwrap();
    assert_eq!((r.dtype.descr(), r.to_f64()), ("<f4", vec![0.5]));
    // And a request decodes back to its arrays.
    let back = msgpack_numpy::unpack(&golden("openpi_request.msgpack")).unwrap();
    let img = msgpack_numpy::array_of(msgpack_numpy::get(&back, "observation/image").unwrap())
        .unwrap()
        .unwrap();
    assert_eq!(img.shape, vec![2, 3, 3]);
}

#[test]
fn rest_requests_are_byte_identical_to_json_numpy() {
    let r = request();
    let body = Request {
        fields: vec![
            ("image".into(), r.get("observation/image").unwrap().clone()),
            ("instruction".into(), r.get("prompt").unwrap().clone()),
        ],
    };
    assert_eq!(
        String::from_utf8(json_numpy::pack(&body)).unwrap(),
        String::from_utf8(golden("rest_request.json")).unwrap()
    );
}

#[test]
fn rest_replies_from_json_numpy_decode() {
    let v: serde_json::Value = serde_json::from_slice(&golden("rest_reply.json")).unwrap();
    assert_eq!(
        json_numpy::reply_actions(&v).unwrap(),
        vec![expected_chunk()[0]]
    );
}
