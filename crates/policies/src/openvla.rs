//! A client of OpenVLA's REST deploy (`vla-scripts/deploy.py`): `POST /act` with a
//! [`crate::wire::json_numpy`] body (`{"image": <uint8 array>, "instruction": str, ...}`); the
//! reply is the action (`[7]`) or a chunk (`[n, 7]`) in `json_numpy`, or the string `"error"`
//! (sent with status 200) when the server failed.
//!
//! The connection is kept alive between queries (HTTP/1.1), so a query costs one round trip; a
//! kept connection the server has closed meanwhile is reopened once at no cost to the retries.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::time::Duration;

use crate::transport::{Transport, TransportError, connect, io_error, split_url};
use crate::wire::{Request, json_numpy};

/// A connection to one REST policy server.
pub struct RestClient {
    url: String,
    host: String,
    port: u16,
    path: String,
    timeout: Duration,
    conn: Option<BufReader<TcpStream>>,
}

impl std::fmt::Debug for RestClient {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RestClient")
            .field("url", &self.url)
            .field("connected", &self.conn.is_some())
            .finish_non_exhaustive()
    }
}

impl RestClient {
    /// A client of `url` (`http://host:port`, posting to `/act`; a URL with a path posts there).
    ///
    /// # Errors
    /// [`TransportError::Url`] for a malformed URL.
    pub fn new(url: &str, timeout: Duration) -> Result<RestClient, TransportError> {
        let (host, port, path) = split_url(url, &["http"], 80)?;
        Ok(RestClient {
            url: url.trim().to_string(),
            host,
            port,
            path: if path.is_empty() { "/act".into() } else { path },
            timeout,
            conn: None,
        })
    }

    fn exchange(&mut self, body: &[u8]) -> Result<(u16, Vec<u8>, bool), TransportError> {
        let reused = self.conn.is_some();
        if self.conn.is_none() {
            self.conn = Some(BufReader::new(connect(
                &self.host,
                self.port,
                self.timeout,
            )?));
        }
        let Some(conn) = self.conn.as_mut() else {
            return Err(TransportError::Closed("not connected".into()));
        };
        let head = format!(
            "POST {} HTTP/1.1\r\nHost: {}:{}\r\nContent-Type: application/json\r\nAccept: \
             application/json\r\nContent-Length: {}\r\n\r\n",
            self.path,
            self.host,
            self.port,
            body.len()
        );
        let t = self.timeout;
        let sent = conn
            .get_mut()
            .write_all(head.as_bytes())
            .and_then(|()| conn.get_mut().write_all(body))
            .and_then(|()| conn.get_mut().flush());
        if let Err(e) = sent {
            self.conn = None;
            return Err(if reused {
                TransportError::Closed(format!("stale: {e}"))
            } else {
                io_error(&e, t)
            });
        }
        match read_response(conn, t) {
            Ok((status, body, close)) => {
                if close {
                    self.conn = None;
                }
                Ok((status, body, reused))
            }
            Err((e, nothing_read)) => {
                self.conn = None;
                if reused && nothing_read {
                    Err(TransportError::Closed("stale".into()))
                } else {
                    Err(e)
                }
            }
        }
    }
}

/// Reads one response: status, headers, a `Content-Length` or chunked body. The error says
/// whether nothing at all was read (a kept connection the server had closed).
fn read_response(
    conn: &mut BufReader<TcpStream>,
    t: Duration,
) -> Result<(u16, Vec<u8>, bool), (TransportError, bool)> {
    let mut line = String::new();
    match conn.read_line(&mut line) {
        Ok(0) => {
            return Err((
                TransportError::Closed("the server closed the connection".into()),
                true,
            ));
        }
        Ok(_) => {}
        Err(e) => return Err((io_error(&e, t), true)),
    }
    let status: u16 = line
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| {
            (
                TransportError::Protocol(format!("status line {line:?}")),
                false,
            )
        })?;
    let mut length: Option<usize> = None;
    let mut chunked = false;
    let mut close = line.starts_with("HTTP/1.0");
    loop {
        let mut h = String::new();
        match conn.read_line(&mut h) {
            Ok(0) => return Err((TransportError::Closed("inside the headers".into()), false)),
            Ok(_) => {}
            Err(e) => return Err((io_error(&e, t), false)),
        }
        let h = h.trim_end();
        if h.is_empty() {
            break;
        }
        if let Some((k, v)) = h.split_once(':') {
            let (k, v) = (k.trim().to_ascii_lowercase(), v.trim().to_ascii_lowercase());
            match k.as_str() {
                "content-length" => length = v.parse().ok(),
                "transfer-encoding" => chunked = v.contains("chunked"),
                "connection" => close = v.contains("close"),
                _ => {}
            }
        }
    }
    let io = |e: std::io::Error| (io_error(&e, t), false);
    let mut body = Vec::new();
    if chunked {
        loop {
            let mut size = String::new();
            conn.read_line(&mut size).map_err(io)?;
            let n = usize::from_str_radix(size.trim().split(';').next().unwrap_or(""), 16)
                .map_err(|_| {
                    (
                        TransportError::Protocol(format!("chunk size {size:?}")),
                        false,
                    )
                })?;
            let mut chunk = vec![0; n + 2];
            conn.read_exact(&mut chunk).map_err(io)?;
            if n == 0 {
                break;
            }
            body.extend_from_slice(&chunk[..n]);
        }
    } else if let Some(n) = length {
        body.resize(n, 0);
        conn.read_exact(&mut body).map_err(io)?;
    } else {
        conn.read_to_end(&mut body).map_err(io)?;
        close = true;
    }
    Ok((status, body, close))
}

impl Transport for RestClient {
    fn url(&self) -> &str {
        &self.url
    }

    fn protocol(&self) -> &'static str {
        "openvla-rest"
    }

    fn infer(&mut self, request: &Request) -> Result<Vec<[f64; 7]>, TransportError> {
        let body = json_numpy::pack(request);
        let (status, reply, _) = match self.exchange(&body) {
            // A kept connection the server had dropped: one fresh try.
            Err(TransportError::Closed(m)) if m.starts_with("stale") => self.exchange(&body)?,
            other => other?,
        };
        if status != 200 {
            let text = String::from_utf8_lossy(&reply);
            return Err(TransportError::Server(format!(
                "HTTP {status}: {}",
                text.chars().take(200).collect::<String>()
            )));
        }
        let v: serde_json::Value = serde_json::from_slice(&reply).map_err(|e| {
            TransportError::Protocol(format!("the body is not JSON ({e}): {:?}", {
                String::from_utf8_lossy(&reply)
                    .chars()
                    .take(80)
                    .collect::<String>()
            }))
        })?;
        json_numpy::reply_actions(&v).map_err(|e| match e {
            crate::wire::WireError::Actions(m) if m.contains("\"error\"") => {
                TransportError::Server(m)
            }
            other => TransportError::Protocol(other.to_string()),
        })
    }

    fn close(&mut self) {
        self.conn = None;
    }
}
