//! The chat-completions client: request building, retries with backoff, timeouts, the cache and
//! token/latency accounting.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use super::cache::{Cache, CachedReply};
use super::http::{self, HttpError, Url};
use crate::{PlannerError, Usage};

/// An API key that never prints.
#[derive(Clone, Default, PartialEq, Eq)]
pub struct Secret(pub Option<String>);

impl std::fmt::Debug for Secret {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "Secret(***)"
        } else {
            "Secret(None)"
        })
    }
}

/// Settings of an OpenAI-compatible planner. Everything but the key is recorded with results.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LlmConfig {
    /// Base URL, e.g. `http://127.0.0.1:8000/v1` (`OPENAI_BASE_URL`).
    pub base_url: String,
    /// Model name (`OPENAI_MODEL`).
    pub model: String,
    /// API key (`OPENAI_API_KEY`); never serialised or logged.
    #[serde(skip)]
    pub api_key: Secret,
    /// Send camera images when the backend has them (vision); off = blind. Default on.
    pub vision: bool,
    /// Per-request timeout in milliseconds. Default 60 000.
    pub timeout_ms: u64,
    /// Retries after connection errors, timeouts, dropped connections, 429 and 5xx. Default 3.
    pub retries: u32,
    /// First backoff in milliseconds, doubled after each retry (a `Retry-After` header wins, capped
    /// at 30 s). Default 500.
    pub backoff_ms: u64,
    /// Sampling temperature. Default 0.
    pub temperature: f64,
    /// Completion token limit. Default 512.
    pub max_tokens: u32,
    /// Ask for `response_format: {"type": "json_object"}`. Default on.
    pub json_mode: bool,
    /// Response cache directory; none by default.
    pub cache_dir: Option<PathBuf>,
    /// Keep out-of-sight facts in the memory bank. Default on.
    pub memory: bool,
}

impl Default for LlmConfig {
    fn default() -> Self {
        LlmConfig {
            base_url: "http://127.0.0.1:8000/v1".into(),
            model: "gpt-4o".into(),
            api_key: Secret(None),
            vision: true,
            timeout_ms: 60_000,
            retries: 3,
            backoff_ms: 500,
            temperature: 0.0,
            max_tokens: 512,
            json_mode: true,
            cache_dir: None,
            memory: true,
        }
    }
}

impl LlmConfig {
    /// Fills unset fields from `OPENAI_BASE_URL`, `OPENAI_MODEL` and `OPENAI_API_KEY`.
    pub fn from_env(mut self) -> LlmConfig {
        if let Ok(u) = std::env::var("OPENAI_BASE_URL") {
            self.base_url = u;
        }
        if let Ok(m) = std::env::var("OPENAI_MODEL") {
            self.model = m;
        }
        if self.api_key.0.is_none() {
            self.api_key = Secret(
                std::env::var("OPENAI_API_KEY")
                    .ok()
                    .filter(|k| !k.is_empty()),
            );
        }
        self
    }
}

/// One answer.
#[derive(Debug, Clone)]
pub struct Answer {
    /// The message content.
    pub content: String,
}

/// The client.
#[derive(Debug, Clone)]
pub struct ChatClient {
    cfg: LlmConfig,
    url: Url,
    cache: Option<Cache>,
    /// Usage so far.
    pub usage: Usage,
}

impl ChatClient {
    /// A client for `cfg`.
    ///
    /// # Errors
    /// [`PlannerError::Config`] for an unusable base URL.
    pub fn new(cfg: LlmConfig) -> Result<ChatClient, PlannerError> {
        let url = Url::parse(&cfg.base_url).map_err(|e| match e {
            HttpError::Url(m) => PlannerError::Config(m),
            other => PlannerError::Config(format!("{other:?}")),
        })?;
        let cache = cfg.cache_dir.as_deref().map(Cache::new);
        Ok(ChatClient {
            cfg,
            url,
            cache,
            usage: Usage::default(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &LlmConfig {
        &self.cfg
    }

    /// The request body for `messages`.
    pub fn request(&self, messages: &[Value]) -> Value {
        let mut r = json!({
            "model": self.cfg.model,
            "messages": messages,
            "temperature": self.cfg.temperature,
            "max_tokens": self.cfg.max_tokens,
        });
        if self.cfg.json_mode {
            r["response_format"] = json!({"type": "json_object"});
        }
        r
    }

    /// Sends a chat completion, from the cache when possible, retrying transient failures.
    ///
    /// # Errors
    /// [`PlannerError`] after the last retry.
    pub fn complete(&mut self, messages: &[Value]) -> Result<Answer, PlannerError> {
        let body = self.request(messages);
        if let Some(c) = &self.cache
            && let Some(hit) = c.get(&body)
        {
            self.usage.cache_hits += 1;
            return Ok(Answer {
                content: hit.content,
            });
        }
        let bytes = body.to_string().into_bytes();
        let mut headers: Vec<(&str, String)> = Vec::new();
        if let Some(k) = &self.cfg.api_key.0 {
            headers.push(("Authorization", format!("Bearer {k}")));
        }
        let timeout = Duration::from_millis(self.cfg.timeout_ms.max(1));
        let mut attempt = 0u32;
        loop {
            let started = Instant::now();
            self.usage.requests += 1;
            let res = http::post(&self.url, "/chat/completions", &headers, &bytes, timeout);
            self.usage.latency_ms += started.elapsed().as_millis() as u64;
            let (err, retry_after) = match res {
                Ok(r) if r.status == 200 => match parse_reply(&r.body) {
                    Ok(reply) => {
                        self.usage.prompt_tokens += reply.prompt_tokens;
                        self.usage.completion_tokens += reply.completion_tokens;
                        if let Some(c) = &self.cache {
                            let _ = c.put(&body, &reply);
                        }
                        return Ok(Answer {
                            content: reply.content,
                        });
                    }
                    Err(e) => (PlannerError::Transport(e), None),
                },
                Ok(r) => {
                    let text: String = String::from_utf8_lossy(&r.body).chars().take(200).collect();
                    let e = PlannerError::Status {
                        status: r.status,
                        body: text,
                    };
                    if r.status == 429 || r.status >= 500 {
                        let ra = r
                            .header("retry-after")
                            .and_then(|v| v.trim().parse::<f64>().ok());
                        (e, ra)
                    } else {
                        return Err(e);
                    }
                }
                Err(HttpError::Url(m)) => return Err(PlannerError::Config(m)),
                Err(HttpError::Timeout) => (PlannerError::Timeout(self.cfg.timeout_ms), None),
                Err(HttpError::Connect(m)) | Err(HttpError::Dropped(m)) => {
                    (PlannerError::Transport(m), None)
                }
            };
            if attempt >= self.cfg.retries {
                return Err(err);
            }
            attempt += 1;
            self.usage.retries += 1;
            let wait = match retry_after {
                Some(s) => Duration::from_secs_f64(s.clamp(0.0, 30.0)),
                None => Duration::from_millis(
                    self.cfg
                        .backoff_ms
                        .saturating_mul(1 << (attempt - 1).min(10)),
                ),
            };
            std::thread::sleep(wait);
        }
    }
}

fn parse_reply(body: &[u8]) -> Result<CachedReply, String> {
    let v: Value =
        serde_json::from_slice(body).map_err(|e| format!("response is not JSON: {e}"))?;
    let msg = &v["choices"][0]["message"]["content"];
    let content = match msg {
        Value::String(s) => s.clone(),
        Value::Array(parts) => parts
            .iter()
            .filter_map(|p| p["text"].as_str())
            .collect::<Vec<_>>()
            .join(""),
        _ => return Err("response has no choices[0].message.content".into()),
    };
    Ok(CachedReply {
        content,
        prompt_tokens: v["usage"]["prompt_tokens"].as_u64().unwrap_or(0),
        completion_tokens: v["usage"]["completion_tokens"].as_u64().unwrap_or(0),
    })
}
