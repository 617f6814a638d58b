//! A small blocking HTTP/1.1 client over `std::net`: one POST per connection, `Content-Length` or
//! chunked bodies, and a deadline covering connect, write and read. Plain `http://` only: point it at
//! a local model server, or at a local TLS-terminating proxy for remote APIs.

use std::io::{Read, Write};
use std::net::{TcpStream, ToSocketAddrs};
use std::time::{Duration, Instant};

/// Why a request got no complete response.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum HttpError {
    /// The URL is not usable.
    Url(String),
    /// The connection could not be made.
    Connect(String),
    /// The deadline passed.
    Timeout,
    /// The server closed the connection before a complete response.
    Dropped(String),
}

/// A parsed `http://host:port/prefix` URL.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Url {
    /// Host name or address.
    pub host: String,
    /// Port (80 when absent).
    pub port: u16,
    /// Path prefix without a trailing slash (`/v1`).
    pub path: String,
}

impl Url {
    /// Parses a base URL.
    ///
    /// # Errors
    /// [`HttpError::Url`] for `https://` and malformed URLs.
    pub fn parse(s: &str) -> Result<Url, HttpError> {
        let s = s.trim();
        if s.starts_with("https://") {
            return Err(HttpError::Url(format!(
                "'{s}': https is not supported by the built-in client; use an http endpoint (a local server or a TLS-terminating proxy)"
            )));
        }
        let rest = s
            .strip_prefix("http://")
            .ok_or_else(|| HttpError::Url(format!("'{s}': expected http://host:port/path")))?;
        let (hostport, path) = match rest.find('/') {
            Some(i) => (&rest[..i], &rest[i..]),
            None => (rest, ""),
        };
        let (host, port) = match hostport.rsplit_once(':') {
            Some((h, p)) => (
                h.to_string(),
                p.parse()
                    .map_err(|_| HttpError::Url(format!("'{s}': bad port '{p}'")))?,
            ),
            None => (hostport.to_string(), 80),
        };
        if host.is_empty() {
            return Err(HttpError::Url(format!("'{s}': no host")));
        }
        Ok(Url {
            host,
            port,
            path: path.trim_end_matches('/').to_string(),
        })
    }
}

/// A response.
#[derive(Debug, Clone)]
pub struct Response {
    /// Status code.
    pub status: u16,
    /// Headers (lower-case names).
    pub headers: Vec<(String, String)>,
    /// Body bytes.
    pub body: Vec<u8>,
}

impl Response {
    /// A header by lower-case name.
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
}

/// POSTs `body` to `url.path + path` with extra headers, within `timeout`.
///
/// # Errors
/// [`HttpError`].
pub fn post(
    url: &Url,
    path: &str,
    headers: &[(&str, String)],
    body: &[u8],
    timeout: Duration,
) -> Result<Response, HttpError> {
    let deadline = Instant::now() + timeout;
    let left = || deadline.saturating_duration_since(Instant::now());
    let addr = (url.host.as_str(), url.port)
        .to_socket_addrs()
        .map_err(|e| HttpError::Connect(format!("{}:{}: {e}", url.host, url.port)))?
        .next()
        .ok_or_else(|| HttpError::Connect(format!("{}: no address", url.host)))?;
    let mut stream = TcpStream::connect_timeout(&addr, left().max(Duration::from_millis(1)))
        .map_err(|e| {
            if e.kind() == std::io::ErrorKind::TimedOut {
                HttpError::Timeout
            } else {
                HttpError::Connect(format!("{addr}: {e}"))
            }
        })?;
    let _ = stream.set_nodelay(true);
    let mut req = format!(
        "POST {}{} HTTP/1.1\r\nHost: {}:{}\r\nContent-Type: application/json\r\nAccept: application/json\r\nContent-Length: {}\r\nConnection: close\r\n",
        url.path,
        path,
        url.host,
        url.port,
        body.len()
    );
    for (k, v) in headers {
        req.push_str(&format!("{k}: {v}\r\n"));
    }
    req.push_str("\r\n");
    stream
        .set_write_timeout(Some(left().max(Duration::from_millis(1))))
        .map_err(|e| HttpError::Connect(e.to_string()))?;
    stream
        .write_all(req.as_bytes())
        .and_then(|()| stream.write_all(body))
        .map_err(|e| io_err(&e))?;
    let mut buf = Vec::new();
    let mut chunk = [0u8; 8192];
    let header_end = loop {
        if let Some(i) = find(&buf, b"\r\n\r\n") {
            break i;
        }
        read_some(&mut stream, &mut buf, &mut chunk, left())?
            .then_some(())
            .ok_or_else(|| {
                HttpError::Dropped("connection closed before the response headers".into())
            })?;
    };
    let head = String::from_utf8_lossy(&buf[..header_end]).into_owned();
    let mut lines = head.split("\r\n");
    let status_line = lines.next().unwrap_or("");
    let status: u16 = status_line
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| HttpError::Dropped(format!("bad status line '{status_line}'")))?;
    let headers: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_lowercase(), v.trim().to_string()))
        .collect();
    let mut body = buf[header_end + 4..].to_vec();
    let get = |n: &str| headers.iter().find(|(k, _)| k == n).map(|(_, v)| v.clone());
    if get("transfer-encoding").is_some_and(|v| v.to_lowercase().contains("chunked")) {
        loop {
            if let Some(decoded) = dechunk(&body)? {
                body = decoded;
                break;
            }
            if !read_some(&mut stream, &mut body, &mut chunk, left())? {
                return Err(HttpError::Dropped(
                    "connection closed inside a chunked body".into(),
                ));
            }
        }
    } else if let Some(n) = get("content-length").and_then(|v| v.parse::<usize>().ok()) {
        while body.len() < n {
            if !read_some(&mut stream, &mut body, &mut chunk, left())? {
                return Err(HttpError::Dropped(format!(
                    "connection closed after {} of {n} body bytes",
                    body.len()
                )));
            }
        }
        body.truncate(n);
    } else {
        while read_some(&mut stream, &mut body, &mut chunk, left())? {}
    }
    Ok(Response {
        status,
        headers,
        body,
    })
}

fn io_err(e: &std::io::Error) -> HttpError {
    match e.kind() {
        std::io::ErrorKind::TimedOut | std::io::ErrorKind::WouldBlock => HttpError::Timeout,
        _ => HttpError::Dropped(e.to_string()),
    }
}

/// Reads more bytes; `Ok(false)` at end of stream.
fn read_some(
    s: &mut TcpStream,
    buf: &mut Vec<u8>,
    chunk: &mut [u8],
    left: Duration,
) -> Result<bool, HttpError> {
    if left.is_zero() {
        return Err(HttpError::Timeout);
    }
    s.set_read_timeout(Some(left)).map_err(|e| io_err(&e))?;
    match s.read(chunk) {
        Ok(0) => Ok(false),
        Ok(n) => {
            buf.extend_from_slice(&chunk[..n]);
            Ok(true)
        }
        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => Ok(true),
        Err(e) => Err(io_err(&e)),
    }
}

fn find(h: &[u8], n: &[u8]) -> Option<usize> {
    h.windows(n.len()).position(|w| w == n)
}

/// Decodes a complete chunked body; `Ok(None)` when more bytes are needed.
fn dechunk(b: &[u8]) -> Result<Option<Vec<u8>>, HttpError> {
    let mut out = Vec::new();
    let mut i = 0;
    loop {
        let Some(e) = find(&b[i..], b"\r\n") else {
            return Ok(None);
        };
        let size_s = String::from_utf8_lossy(&b[i..i + e]).into_owned();
        let size = usize::from_str_radix(size_s.split(';').next().unwrap_or("").trim(), 16)
            .map_err(|_| HttpError::Dropped(format!("bad chunk size '{size_s}'")))?;
        i += e + 2;
        if size == 0 {
            return Ok(Some(out));
        }
        if b.len() < i + size + 2 {
            return Ok(None);
        }
        out.extend_from_slice(&b[i..i + size]);
        i += size + 2;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urls() {
        let u = Url::parse("http://127.0.0.1:8000/v1/").unwrap();
        assert_eq!(
            (u.host.as_str(), u.port, u.path.as_str()),
            ("127.0.0.1", 8000, "/v1")
        );
        assert_eq!(Url::parse("http://localhost").unwrap().port, 80);
        assert!(
            matches!(Url::parse("https://api.example/v1"), Err(HttpError::Url(m)) if m.contains("https"))
        );
        assert!(Url::parse("localhost:8000").is_err());
    }

    #[test]
    fn chunks() {
        assert_eq!(
            dechunk(b"3\r\nabc\r\n2\r\nde\r\n0\r\n\r\n").unwrap(),
            Some(b"abcde".to_vec())
        );
        assert_eq!(dechunk(b"3\r\nab").unwrap(), None);
    }
}
