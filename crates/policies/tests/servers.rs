//! The clients against the replay servers of `tools/policy-servers/`, run in their own venvs
//! with the real `openpi-client` and `json-numpy` (skipped, with the reason printed, where the
//! venvs cannot be built). No simulator: requests are built by hand.

use std::path::Path;
use std::time::Duration;

use cerebra_policies::replay::{ReplayServer, ServerKind};
use cerebra_policies::wire::{Field, NdArray, Request};
use cerebra_policies::{OpenpiClient, RestClient, Transport, TransportError};

use cerebra_testkit::Scratch;

/// A demonstration file of its own for each test (they run in parallel).
fn demo(test: &str) -> Scratch {
    let p = Scratch::new(&format!(
        "cerebra-servers-demo-{test}-{}.json",
        std::process::id()
    ));
    let step = |name: &str, base: f64, n: usize| {
        serde_json::json!({
            "instruction": name,
            "actions": (0..n).map(|i| vec![base + i as f64, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]).collect::<Vec<_>>(),
        })
    };
    let d = serde_json::json!({"steps": [step("pick up the bowl", 0.0, 12), step("place it", 100.0, 3)]});
    std::fs::write(&p, d.to_string()).expect("demo");
    p
}

fn request(prompt: &str, key: &str) -> Request {
    Request {
        fields: vec![
            (
                "observation/image".into(),
                Field::Array(NdArray::u8(vec![224, 224, 3], vec![7; 224 * 224 * 3])),
            ),
            (
                "observation/state".into(),
                Field::Array(NdArray::f64(&[0.0; 8])),
            ),
            (key.into(), Field::Text(prompt.into())),
        ],
    }
}

fn start(kind: ServerKind, demo: &Path, args: &[&str]) -> Option<ReplayServer> {
    match ReplayServer::start(kind, demo, args) {
        Ok(s) => Some(s),
        Err(e) => {
            eprintln!("skipping: {e}");
            None
        }
    }
}

const T: Duration = Duration::from_secs(10);

#[test]
fn openpi_client_reads_metadata_chunks_and_switches() {
    let demo = demo("openpi");
    let Some(server) = start(
        ServerKind::Openpi,
        &demo,
        &["--horizon", "10", "--replan-steps", "5"],
    ) else {
        return;
    };
    let mut c = OpenpiClient::new(&server.url(), T, None).unwrap();
    c.connect().unwrap();
    let meta = c.metadata().unwrap();
    assert_eq!(
        cerebra_policies::wire::msgpack_numpy::get(meta, "server").and_then(|v| v.as_str()),
        Some("cerebra-replay")
    );
    let a = c.infer(&request("pick up the bowl", "prompt")).unwrap();
    assert_eq!(a.len(), 10);
    assert_eq!(a[0][0], 0.0);
    let b = c.infer(&request("pick up the bowl", "prompt")).unwrap();
    assert_eq!(
        (b.len(), b[0][0]),
        (7, 5.0),
        "advanced by replan_steps, cut at the step's end"
    );
    let s = c.infer(&request("place it", "prompt")).unwrap();
    assert_eq!(
        (s.len(), s[0][0]),
        (3, 100.0),
        "the prompt switched the step"
    );
    // A fresh connection starts the demonstration again.
    c.close();
    assert_eq!(
        c.infer(&request("pick up the bowl", "prompt")).unwrap()[0][0],
        0.0
    );
}

#[test]
fn openpi_server_errors_arrive_as_text_frames() {
    let demo = demo("errors");
    let Some(server) = start(ServerKind::Openpi, &demo, &["--error-prompt", "boom"]) else {
        return;
    };
    let mut c = OpenpiClient::new(&server.url(), T, None).unwrap();
    let e = c.infer(&request("boom", "prompt")).unwrap_err();
    match &e {
        TransportError::Server(m) => assert!(m.contains("asked to fail"), "{m}"),
        other => panic!("{other:?}"),
    }
    assert!(!e.retryable());
    // The server closed that connection (1011); the next query reconnects.
    assert!(c.infer(&request("pick up the bowl", "prompt")).is_ok());
}

#[test]
fn a_dead_or_absent_openpi_server_is_a_retryable_error() {
    let port = cerebra_policies::replay::free_port().unwrap();
    let mut c = OpenpiClient::new(&format!("127.0.0.1:{port}"), T, None).unwrap();
    let e = c.infer(&request("x", "prompt")).unwrap_err();
    assert!(
        matches!(e, TransportError::Connect(_)) && e.retryable(),
        "{e:?}"
    );
    let demo = demo("dead");
    let Some(mut server) = start(ServerKind::Openpi, &demo, &["--exit-after", "2"]) else {
        return;
    };
    let mut c = OpenpiClient::new(&server.url(), T, None).unwrap();
    assert!(c.infer(&request("pick up the bowl", "prompt")).is_ok());
    let e = c.infer(&request("pick up the bowl", "prompt")).unwrap_err();
    assert!(
        matches!(e, TransportError::Closed(_)) && e.retryable(),
        "{e:?}"
    );
    std::thread::sleep(Duration::from_millis(200));
    assert_eq!(server.exited(), Some(Some(9)));
}

#[test]
fn rest_client_posts_json_numpy_and_reads_actions() {
    let demo = demo("rest");
    let Some(server) = start(ServerKind::Rest, &demo, &["--error-prompt", "boom"]) else {
        return;
    };
    let mut c = RestClient::new(&server.url(), T).unwrap();
    for i in 0..3 {
        let a = c
            .infer(&request("pick up the bowl", "instruction"))
            .unwrap();
        assert_eq!(
            (a.len(), a[0][0]),
            (1, f64::from(i)),
            "one action per query, kept alive"
        );
    }
    let e = c.infer(&request("boom", "instruction")).unwrap_err();
    assert!(
        matches!(e, TransportError::Server(ref m) if m.contains("\"error\"")),
        "{e:?}"
    );
    let port = cerebra_policies::replay::free_port().unwrap();
    let mut dead = RestClient::new(&format!("http://127.0.0.1:{port}"), T).unwrap();
    assert!(matches!(
        dead.infer(&request("x", "instruction")),
        Err(TransportError::Connect(_))
    ));
}
