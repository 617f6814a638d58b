//! What a learned policy's client needs from a connection to its server.

use std::time::Duration;

use crate::wire::Request;

/// Why a query got no actions.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum TransportError {
    /// The URL is not usable.
    #[error("bad policy URL: {0}")]
    Url(String),
    /// No connection could be made (refused, unreachable, handshake refused).
    #[error("cannot connect: {0}")]
    Connect(String),
    /// No answer within the deadline.
    #[error("no answer within {0:?}")]
    Timeout(Duration),
    /// The connection went away during the query.
    #[error("connection lost: {0}")]
    Closed(String),
    /// The server reported an error (openpi: a text frame with its traceback; REST: an error
    /// status or the deploy's `"error"` reply).
    #[error("the server failed: {0}")]
    Server(String),
    /// The reply is not what the protocol allows.
    #[error("bad reply: {0}")]
    Protocol(String),
}

impl TransportError {
    /// Whether a reconnect may help (connect failures, timeouts, lost connections).
    pub fn retryable(&self) -> bool {
        matches!(
            self,
            TransportError::Connect(_) | TransportError::Timeout(_) | TransportError::Closed(_)
        )
    }
}

/// A connection to one policy server.
pub trait Transport {
    /// The server's URL (named in every failure).
    fn url(&self) -> &str;
    /// The protocol's name (`openpi`, `openvla-rest`).
    fn protocol(&self) -> &'static str;
    /// One query: the request in, a chunk of 7-D actions out. Connects first when needed.
    ///
    /// # Errors
    /// [`TransportError`]; after one the connection is dropped and the next query reconnects.
    fn infer(&mut self, request: &Request) -> Result<Vec<[f64; 7]>, TransportError>;
    /// Drops the connection (the next query opens a new one).
    fn close(&mut self);
}

/// Splits `scheme://host:port/path` into `(host, port, path)`; the path is `""` or starts with
/// `/`.
///
/// # Errors
/// [`TransportError::Url`] naming the URL.
pub fn split_url(
    url: &str,
    schemes: &[&str],
    default_port: u16,
) -> Result<(String, u16, String), TransportError> {
    let u = url.trim();
    let rest = schemes
        .iter()
        .find_map(|s| u.strip_prefix(&format!("{s}://")))
        .ok_or_else(|| {
            TransportError::Url(format!(
                "'{u}': expected {}://host:port",
                schemes.first().copied().unwrap_or("ws")
            ))
        })?;
    let (hostport, path) = match rest.find('/') {
        Some(i) => (&rest[..i], rest[i..].trim_end_matches('/').to_string()),
        None => (rest, String::new()),
    };
    let (host, port) = match hostport.rsplit_once(':') {
        Some((h, p)) if !h.ends_with(']') || h.starts_with('[') => {
            let port = p
                .parse::<u16>()
                .map_err(|_| TransportError::Url(format!("'{u}': bad port '{p}'")))?;
            (
                h.trim_start_matches('[').trim_end_matches(']').to_string(),
                port,
            )
        }
        _ => (hostport.to_string(), default_port),
    };
    if host.is_empty() {
        return Err(TransportError::Url(format!("'{u}': no host")));
    }
    Ok((host, port, path))
}

/// Connects to `host:port` within `timeout`, trying every resolved address; sets the read and
/// write timeouts and disables Nagle's algorithm (small request/response exchanges).
///
/// # Errors
/// [`TransportError::Connect`] with the last cause.
pub fn connect(
    host: &str,
    port: u16,
    timeout: Duration,
) -> Result<std::net::TcpStream, TransportError> {
    use std::net::ToSocketAddrs;
    let addrs: Vec<_> = (host, port)
        .to_socket_addrs()
        .map_err(|e| TransportError::Connect(format!("{host}:{port}: {e}")))?
        .collect();
    let mut last = format!("{host}:{port}: no address");
    for a in addrs {
        match std::net::TcpStream::connect_timeout(&a, timeout) {
            Ok(s) => {
                let _ = s.set_nodelay(true);
                let _ = s.set_read_timeout(Some(timeout));
                let _ = s.set_write_timeout(Some(timeout));
                return Ok(s);
            }
            Err(e) => last = format!("{a}: {e}"),
        }
    }
    Err(TransportError::Connect(last))
}

/// Maps an I/O error of a query to a transport error.
pub fn io_error(e: &std::io::Error, timeout: Duration) -> TransportError {
    use std::io::ErrorKind;
    match e.kind() {
        ErrorKind::WouldBlock | ErrorKind::TimedOut => TransportError::Timeout(timeout),
        _ => TransportError::Closed(e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urls_split_into_host_port_and_path() {
        assert_eq!(
            split_url("ws://10.0.0.2:8000", &["ws"], 80).unwrap(),
            ("10.0.0.2".into(), 8000, String::new())
        );
        assert_eq!(
            split_url("http://localhost:8777/act/", &["http"], 80).unwrap(),
            ("localhost".into(), 8777, "/act".into())
        );
        assert_eq!(split_url("ws://h", &["ws"], 80).unwrap().1, 80);
        assert!(split_url("tcp://h:1", &["ws"], 80).is_err());
        assert!(split_url("ws://h:x", &["ws"], 80).is_err());
    }
}
