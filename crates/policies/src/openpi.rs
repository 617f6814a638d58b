//! A client of openpi's websocket policy server (`openpi-client`'s
//! `WebsocketClientPolicy`, `serve_policy.py`), over a blocking socket.
//!
//! # The protocol
//! - A plain WebSocket (`ws://host:port`), no compression and no message size limit. An optional
//!   `Authorization: Api-Key <key>` header.
//! - Right after the handshake the server sends one binary frame: msgpack of its metadata dict.
//! - Each query: client → binary msgpack of the observation dict; server → binary msgpack of the
//!   reply dict, whose `"actions"` is an ndarray `[horizon, dim]` (plus `server_timing` and the
//!   like, ignored here). Arrays travel as [`crate::wire::msgpack_numpy`] maps.
//! - On an exception the server sends a text frame with the traceback and closes with 1011; any
//!   text frame is an error.
//!
//! One server answers one query at a time: parallel workers need one server each.

use std::net::TcpStream;
use std::time::Duration;

use tungstenite::protocol::WebSocketConfig;
use tungstenite::{Message, WebSocket};

use crate::transport::{Transport, TransportError, connect, io_error, split_url};
use crate::wire::{Request, msgpack_numpy};

/// A connection to one openpi server.
pub struct OpenpiClient {
    url: String,
    host: String,
    port: u16,
    timeout: Duration,
    api_key: Option<String>,
    ws: Option<WebSocket<TcpStream>>,
    metadata: Option<rmpv::Value>,
}

impl std::fmt::Debug for OpenpiClient {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OpenpiClient")
            .field("url", &self.url)
            .field("connected", &self.ws.is_some())
            .finish_non_exhaustive()
    }
}

impl OpenpiClient {
    /// A client of `url` (`ws://host:port`; `host:port` alone means `ws://`). Connects lazily.
    ///
    /// # Errors
    /// [`TransportError::Url`] for a malformed URL (`wss://` is not supported).
    pub fn new(
        url: &str,
        timeout: Duration,
        api_key: Option<String>,
    ) -> Result<OpenpiClient, TransportError> {
        let full = if url.contains("://") {
            url.trim().to_string()
        } else {
            format!("ws://{}", url.trim())
        };
        let (host, port, _) = split_url(&full, &["ws"], 80)?;
        Ok(OpenpiClient {
            url: full,
            host,
            port,
            timeout,
            api_key,
            ws: None,
            metadata: None,
        })
    }

    /// The metadata the server sent on the last connection.
    pub fn metadata(&self) -> Option<&rmpv::Value> {
        self.metadata.as_ref()
    }

    /// Connects now (the handshake and the metadata frame).
    ///
    /// # Errors
    /// [`TransportError`].
    pub fn connect(&mut self) -> Result<(), TransportError> {
        if self.ws.is_some() {
            return Ok(());
        }
        let stream = connect(&self.host, self.port, self.timeout)?;
        let mut req =
            tungstenite::client::IntoClientRequest::into_client_request(self.url.as_str())
                .map_err(|e| TransportError::Url(format!("'{}': {e}", self.url)))?;
        if let Some(k) = &self.api_key {
            let v = tungstenite::http::HeaderValue::from_str(&format!("Api-Key {k}"))
                .map_err(|_| TransportError::Url("the API key is not a valid header".into()))?;
            req.headers_mut().insert("Authorization", v);
        }
        let cfg = WebSocketConfig::default()
            .max_message_size(None)
            .max_frame_size(None);
        let (mut ws, _) = tungstenite::client::client_with_config(req, stream, Some(cfg)).map_err(
            |e| match e {
                tungstenite::HandshakeError::Failure(e) => {
                    TransportError::Connect(format!("websocket handshake: {e}"))
                }
                tungstenite::HandshakeError::Interrupted(_) => {
                    TransportError::Timeout(self.timeout)
                }
            },
        )?;
        let first = read_binary(&mut ws, self.timeout)?;
        self.metadata = Some(
            msgpack_numpy::unpack(&first)
                .map_err(|e| TransportError::Protocol(format!("metadata frame: {e}")))?,
        );
        self.ws = Some(ws);
        Ok(())
    }

    fn query(&mut self, request: &Request) -> Result<Vec<[f64; 7]>, TransportError> {
        self.connect()?;
        let timeout = self.timeout;
        let Some(ws) = self.ws.as_mut() else {
            return Err(TransportError::Closed("not connected".into()));
        };
        ws.send(Message::binary(msgpack_numpy::pack(request)))
            .map_err(|e| ws_error(e, timeout))?;
        let reply = read_binary(ws, timeout)?;
        let v =
            msgpack_numpy::unpack(&reply).map_err(|e| TransportError::Protocol(e.to_string()))?;
        msgpack_numpy::reply_actions(&v).map_err(|e| TransportError::Protocol(e.to_string()))
    }
}

fn ws_error(e: tungstenite::Error, timeout: Duration) -> TransportError {
    match e {
        tungstenite::Error::Io(e) => io_error(&e, timeout),
        tungstenite::Error::ConnectionClosed | tungstenite::Error::AlreadyClosed => {
            TransportError::Closed("the server closed the connection".into())
        }
        other => TransportError::Closed(other.to_string()),
    }
}

/// Reads frames until a binary one; a text frame is the server's error, a close frame ends it.
fn read_binary(
    ws: &mut WebSocket<TcpStream>,
    timeout: Duration,
) -> Result<Vec<u8>, TransportError> {
    loop {
        match ws.read().map_err(|e| ws_error(e, timeout))? {
            Message::Binary(b) => return Ok(b.to_vec()),
            Message::Text(t) => {
                let text = t.as_str().trim();
                let last = text.lines().last().unwrap_or(text);
                return Err(TransportError::Server(format!(
                    "{last} (traceback of {} lines in the text frame)",
                    text.lines().count()
                )));
            }
            Message::Close(f) => {
                return Err(TransportError::Closed(match f {
                    Some(f) => format!("closed by the server ({}: {})", f.code, f.reason),
                    None => "closed by the server".into(),
                }));
            }
            Message::Ping(_) | Message::Pong(_) | Message::Frame(_) => {}
        }
    }
}

impl Transport for OpenpiClient {
    fn url(&self) -> &str {
        &self.url
    }

    fn protocol(&self) -> &'static str {
        "openpi"
    }

    fn infer(&mut self, request: &Request) -> Result<Vec<[f64; 7]>, TransportError> {
        let r = self.query(request);
        if r.is_err() {
            self.close();
        }
        r
    }

    fn close(&mut self) {
        if let Some(mut ws) = self.ws.take() {
            let _ = ws.close(None);
            let _ = ws.flush();
        }
    }
}
