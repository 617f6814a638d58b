//! A local OpenAI-compatible test server speaking real HTTP/1.1 and chat-completions JSON.
//!
//! Tests script it with a handler that sees each request and chooses the reply: a normal answer, an
//! error status, a slow answer, a dropped connection or a chunked body. It binds `127.0.0.1:0`,
//! serves each connection on its own thread, and stops (joining its threads) when dropped.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{Shutdown, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use serde_json::json;

/// A request as the server received it.
#[derive(Debug, Clone)]
pub struct Request {
    /// 0-based arrival index.
    pub index: usize,
    /// `POST`, ...
    pub method: String,
    /// `/v1/chat/completions`, ...
    pub path: String,
    /// Header names (lower-case) and values.
    pub headers: Vec<(String, String)>,
    /// The body text.
    pub body: String,
}

impl Request {
    /// A header value by lower-case name.
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    /// The body parsed as JSON (`Null` when it is not JSON).
    pub fn json(&self) -> serde_json::Value {
        serde_json::from_str(&self.body).unwrap_or(serde_json::Value::Null)
    }
}

/// How to answer a request.
#[derive(Debug, Clone)]
pub enum Reply {
    /// A response with a status, extra headers and a body, sent after `delay_ms`.
    Http {
        /// Status code.
        status: u16,
        /// Extra headers.
        headers: Vec<(String, String)>,
        /// Body.
        body: String,
        /// Delay before answering.
        delay_ms: u64,
    },
    /// The body sent with `Transfer-Encoding: chunked`, in pieces of `chunk` bytes.
    Chunked {
        /// Body.
        body: String,
        /// Piece size.
        chunk: usize,
    },
    /// Close the connection without answering.
    Drop,
    /// Send the status line and headers promising more body than is sent, then close.
    Truncated {
        /// Body (only half is sent).
        body: String,
    },
}

impl Reply {
    /// A 200 chat-completions answer with `content` and token counts.
    pub fn chat(content: &str, prompt_tokens: u64, completion_tokens: u64) -> Reply {
        Reply::Http {
            status: 200,
            headers: vec![],
            body: chat_body(content, prompt_tokens, completion_tokens),
            delay_ms: 0,
        }
    }

    /// An error status with a JSON error body.
    pub fn status(status: u16) -> Reply {
        Reply::Http {
            status,
            headers: vec![("Retry-After".into(), "0".into())],
            body: json!({"error": {"message": format!("scripted {status}")}}).to_string(),
            delay_ms: 0,
        }
    }

    /// The same reply after a delay.
    pub fn delayed(self, ms: u64) -> Reply {
        match self {
            Reply::Http {
                status,
                headers,
                body,
                ..
            } => Reply::Http {
                status,
                headers,
                body,
                delay_ms: ms,
            },
            other => other,
        }
    }
}

/// A chat-completions response body.
pub fn chat_body(content: &str, prompt_tokens: u64, completion_tokens: u64) -> String {
    json!({
        "id": "chatcmpl-test",
        "object": "chat.completion",
        "created": 0,
        "model": "test",
        "choices": [{"index": 0, "message": {"role": "assistant", "content": content}, "finish_reason": "stop"}],
        "usage": {"prompt_tokens": prompt_tokens, "completion_tokens": completion_tokens,
                  "total_tokens": prompt_tokens + completion_tokens}
    })
    .to_string()
}

type Handler = dyn Fn(&Request) -> Reply + Send + Sync;

/// A running test server.
pub struct MockServer {
    port: u16,
    stop: Arc<AtomicBool>,
    count: Arc<AtomicUsize>,
    accept: Option<JoinHandle<()>>,
    workers: Arc<Mutex<Vec<JoinHandle<()>>>>,
    log: Arc<Mutex<Vec<Request>>>,
}

impl std::fmt::Debug for MockServer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MockServer")
            .field("port", &self.port)
            .finish()
    }
}

impl MockServer {
    /// Starts a server on a free loopback port.
    ///
    /// # Errors
    /// Binding errors.
    pub fn start(
        handler: impl Fn(&Request) -> Reply + Send + Sync + 'static,
    ) -> std::io::Result<MockServer> {
        let listener = TcpListener::bind("127.0.0.1:0")?;
        let port = listener.local_addr()?.port();
        let stop = Arc::new(AtomicBool::new(false));
        let count = Arc::new(AtomicUsize::new(0));
        let workers: Arc<Mutex<Vec<JoinHandle<()>>>> = Arc::new(Mutex::new(Vec::new()));
        let log = Arc::new(Mutex::new(Vec::new()));
        let handler: Arc<Handler> = Arc::new(handler);
        let (s2, c2, w2, l2) = (stop.clone(), count.clone(), workers.clone(), log.clone());
        let accept = std::thread::spawn(move || {
            for conn in listener.incoming() {
                if s2.load(Ordering::SeqCst) {
                    break;
                }
                let Ok(stream) = conn else { continue };
                let (h, c, l) = (handler.clone(), c2.clone(), l2.clone());
                let t = std::thread::spawn(move || serve(stream, &*h, &c, &l));
                w2.lock().unwrap_or_else(|p| p.into_inner()).push(t);
            }
        });
        Ok(MockServer {
            port,
            stop,
            count,
            accept: Some(accept),
            workers,
            log,
        })
    }

    /// The base URL, `http://127.0.0.1:<port>/v1`.
    pub fn url(&self) -> String {
        format!("http://127.0.0.1:{}/v1", self.port)
    }

    /// Requests received so far.
    pub fn requests(&self) -> usize {
        self.count.load(Ordering::SeqCst)
    }

    /// The requests received so far.
    pub fn log(&self) -> Vec<Request> {
        self.log.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }
}

impl Drop for MockServer {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        let _ = TcpStream::connect(("127.0.0.1", self.port));
        if let Some(a) = self.accept.take() {
            let _ = a.join();
        }
        let ws: Vec<JoinHandle<()>> =
            std::mem::take(&mut *self.workers.lock().unwrap_or_else(|p| p.into_inner()));
        for w in ws {
            let _ = w.join();
        }
    }
}

fn serve(stream: TcpStream, handler: &Handler, count: &AtomicUsize, log: &Mutex<Vec<Request>>) {
    let _ = stream.set_read_timeout(Some(Duration::from_secs(10)));
    let Ok(read_half) = stream.try_clone() else {
        return;
    };
    let mut reader = BufReader::new(read_half);
    let mut line = String::new();
    if reader.read_line(&mut line).unwrap_or(0) == 0 {
        return;
    }
    let mut parts = line.split_whitespace();
    let method = parts.next().unwrap_or("").to_string();
    let path = parts.next().unwrap_or("").to_string();
    let mut headers = Vec::new();
    loop {
        let mut h = String::new();
        if reader.read_line(&mut h).unwrap_or(0) == 0 {
            return;
        }
        let h = h.trim_end();
        if h.is_empty() {
            break;
        }
        if let Some((k, v)) = h.split_once(':') {
            headers.push((k.trim().to_lowercase(), v.trim().to_string()));
        }
    }
    let len: usize = headers
        .iter()
        .find(|(k, _)| k == "content-length")
        .and_then(|(_, v)| v.parse().ok())
        .unwrap_or(0);
    let mut body = vec![0u8; len];
    if reader.read_exact(&mut body).is_err() {
        return;
    }
    let req = Request {
        index: count.fetch_add(1, Ordering::SeqCst),
        method,
        path,
        headers,
        body: String::from_utf8_lossy(&body).into_owned(),
    };
    log.lock()
        .unwrap_or_else(|p| p.into_inner())
        .push(req.clone());
    let reply = handler(&req);
    let mut out = stream;
    let reason = |s: u16| match s {
        200 => "OK",
        429 => "Too Many Requests",
        500 => "Internal Server Error",
        503 => "Service Unavailable",
        _ => "Status",
    };
    match reply {
        Reply::Http {
            status,
            headers,
            body,
            delay_ms,
        } => {
            if delay_ms > 0 {
                std::thread::sleep(Duration::from_millis(delay_ms));
            }
            let mut s = format!(
                "HTTP/1.1 {status} {}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n",
                reason(status),
                body.len()
            );
            for (k, v) in headers {
                s.push_str(&format!("{k}: {v}\r\n"));
            }
            s.push_str("\r\n");
            s.push_str(&body);
            let _ = out.write_all(s.as_bytes());
        }
        Reply::Chunked { body, chunk } => {
            let mut s = String::from(
                "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\nConnection: close\r\n\r\n",
            );
            let bytes = body.as_bytes();
            for piece in bytes.chunks(chunk.max(1)) {
                s.push_str(&format!("{:x}\r\n", piece.len()));
                s.push_str(&String::from_utf8_lossy(piece));
                s.push_str("\r\n");
            }
            s.push_str("0\r\n\r\n");
            let _ = out.write_all(s.as_bytes());
        }
        Reply::Drop => {}
        Reply::Truncated { body } => {
            let s = format!(
                "HTTP/1.1 200 OK\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{}",
                body.len(),
                &body[..body.len() / 2]
            );
            let _ = out.write_all(s.as_bytes());
        }
    }
    let _ = out.flush();
    let _ = out.shutdown(Shutdown::Both);
}
