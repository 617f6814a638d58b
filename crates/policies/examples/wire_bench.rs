//! The client's overhead per query against the observation size: encode, the round trip on
//! localhost to the openpi replay server (which answers a 10×7 chunk), decode, with Cerebra's
//! client and with PyPI `openpi-client`'s `WebsocketClientPolicy` against the same server.
//!
//! ```text
//! cargo run --release -p cerebra-policies --example wire_bench [-- QUERIES]
//! ```
//! Observations are openpi's LIBERO layout: two uint8 `S×S×3` images, an 8-D state, a prompt.
//! Prints a markdown table (median milliseconds per query) and the Python/Rust ratio.

use std::process::Command;
use std::time::{Duration, Instant};

use cerebra_policies::replay::{ReplayServer, ServerKind, tools_dir, venv_python};
use cerebra_policies::wire::{Field, NdArray, Request, msgpack_numpy};
use cerebra_policies::{OpenpiClient, Transport};

fn request(side: usize) -> Request {
    let img = |seed: u8| {
        let data = (0..side * side * 3)
            .map(|i| (i as u8).wrapping_mul(31).wrapping_add(seed))
            .collect();
        Field::Array(NdArray::u8(vec![side, side, 3], data))
    };
    Request {
        fields: vec![
            ("observation/image".into(), img(1)),
            ("observation/wrist_image".into(), img(2)),
            (
                "observation/state".into(),
                Field::Array(NdArray::f64(&[0.1; 8])),
            ),
            (
                "prompt".into(),
                Field::Text("put the bowl on the plate".into()),
            ),
        ],
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let queries: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(200);
    let dir = std::env::temp_dir().join(format!("cerebra-wire-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let demo = dir.join("demo.json");
    std::fs::write(
        &demo,
        serde_json::json!({"steps": [{"instruction": "", "actions": vec![[0.0f64; 7]; 10]}]})
            .to_string(),
    )
    .expect("demo");
    let server = match ReplayServer::start(ServerKind::Openpi, &demo, &["--ignore-prompt"]) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let py = venv_python(ServerKind::Openpi).expect("venv");
    println!(
        "| image side | payload KiB | Rust encode ms | Rust decode ms | Rust round trip ms | Python openpi-client round trip ms | Python / Rust |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    for side in [64usize, 128, 224, 448] {
        let req = request(side);
        let mut c = OpenpiClient::new(&server.url(), Duration::from_secs(30), None).expect("url");
        for _ in 0..10 {
            c.infer(&req).expect("warm-up");
        }
        let (mut enc, mut rt, mut dec) = (Vec::new(), Vec::new(), Vec::new());
        let reply = msgpack_numpy::pack_value(&rmpv_reply());
        for _ in 0..queries {
            let t = Instant::now();
            let bytes = msgpack_numpy::pack(&req);
            enc.push(t.elapsed().as_secs_f64() * 1e3);
            std::hint::black_box(bytes);
            let t = Instant::now();
            let v = msgpack_numpy::unpack(&reply).expect("reply");
            std::hint::black_box(msgpack_numpy::reply_actions(&v).expect("actions"));
            dec.push(t.elapsed().as_secs_f64() * 1e3);
            let t = Instant::now();
            c.infer(&req).expect("query");
            rt.push(t.elapsed().as_secs_f64() * 1e3);
        }
        let out = Command::new(&py)
            .arg(tools_dir().join("bench_client.py"))
            .arg(server.port().to_string())
            .arg(side.to_string())
            .arg(queries.to_string())
            .output()
            .expect("bench_client.py");
        let py_ms: f64 = String::from_utf8_lossy(&out.stdout)
            .trim()
            .parse()
            .unwrap_or(f64::NAN);
        let rust = median(rt);
        println!(
            "| {side} | {:.0} | {:.3} | {:.3} | {:.3} | {:.3} | {:.2} |",
            req.payload_bytes() as f64 / 1024.0,
            median(enc),
            median(dec),
            rust,
            py_ms,
            py_ms / rust
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The reply the replay server sends: a float64 `10 × 7` chunk and its timing.
fn rmpv_reply() -> rmpv::Value {
    let chunk = NdArray::f64_rows(&[[0.0; 7]; 10]);
    rmpv::Value::Map(vec![
        (
            rmpv::Value::from("actions"),
            msgpack_numpy::array_value(&chunk),
        ),
        (
            rmpv::Value::from("server_timing"),
            rmpv::Value::Map(vec![(rmpv::Value::from("infer_ms"), rmpv::Value::F64(0.1))]),
        ),
    ])
}
