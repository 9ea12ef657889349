//! Between hyper's types and the routes: a request read whole (its body bounded and under a
//! timeout) into a plain [`Request`], and an [`Answer`](crate::http::Answer) turned into a
//! response. The head's limits (size, header count, read timeout) are hyper's, set in
//! [`crate::conn`].

use std::time::Duration;

use http_body_util::{BodyExt, Full, Limited};
use hyper::body::{Bytes, Incoming};
use hyper::header::{HeaderName, HeaderValue};
use hyper::Response;

/// Longest request head (request line and headers) read.
pub const MAX_HEAD: usize = 16 << 10;
/// Most headers a request may have.
pub const MAX_HEADERS: usize = 64;
/// How long the client may take to send a head or a body, or to take an answer's bytes.
pub const IO_TIMEOUT: Duration = Duration::from_secs(10);

/// One request, read whole.
#[derive(Clone, Debug)]
pub struct Request {
    method: String,
    target: String,
    headers: Vec<(String, String)>,
    body: Vec<u8>,
}

/// Why a request could not be read: the status to answer with (0: answer nothing, the
/// connection is gone or stalled) and the message.
#[derive(Debug)]
pub struct Refusal {
    /// The HTTP status, or 0 when the client cannot be answered.
    pub status: u16,
    /// What was wrong.
    pub message: String,
}

impl Refusal {
    fn new(status: u16, message: impl Into<String>) -> Refusal {
        Refusal {
            status,
            message: message.into(),
        }
    }
}

impl Request {
    /// A request from its parts (for tests and other transports).
    pub fn new(method: &str, target: &str, headers: &[(&str, &str)], body: &[u8]) -> Request {
        Request {
            method: method.to_string(),
            target: target.to_string(),
            headers: headers
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
            body: body.to_vec(),
        }
    }

    /// Reads `request`'s body, up to `max_body` bytes and within [`IO_TIMEOUT`].
    pub async fn read(
        request: hyper::Request<Incoming>,
        max_body: usize,
    ) -> Result<Request, Refusal> {
        let (parts, body) = request.into_parts();
        let mut headers = Vec::with_capacity(parts.headers.len());
        for (name, value) in &parts.headers {
            let value = value
                .to_str()
                .map_err(|_| Refusal::new(400, format!("header {name} is not UTF-8")))?;
            headers.push((name.as_str().to_string(), value.trim().to_string()));
        }
        let target = parts
            .uri
            .path_and_query()
            .map_or_else(|| parts.uri.path().to_string(), |p| p.as_str().to_string());
        let mut request = Request {
            method: parts.method.as_str().to_string(),
            target,
            headers,
            body: Vec::new(),
        };
        if request.header("Transfer-Encoding").is_some() {
            return Err(Refusal::new(411, "send the body with a Content-Length"));
        }
        let too_big = || Refusal::new(413, format!("the body is over {max_body} bytes"));
        let declared = match request.header("Content-Length") {
            None => 0,
            Some(v) => v
                .parse::<usize>()
                .map_err(|_| Refusal::new(400, format!("Content-Length {v:?} is not a number")))?,
        };
        if declared > max_body {
            // Read what the client still sends (up to 1 MiB, for a second) before answering:
            // closing with unread data would reset the connection, and the answer be lost.
            let drain = Limited::new(body, 1 << 20).collect();
            let _ = tokio::time::timeout(Duration::from_secs(1), drain).await;
            return Err(too_big());
        }
        if declared > 0 {
            let collect = Limited::new(body, max_body).collect();
            let bytes = match tokio::time::timeout(IO_TIMEOUT, collect).await {
                Ok(Ok(collected)) => collected.to_bytes(),
                // A shorter body than announced and a client gone look alike here.
                Ok(Err(e)) => return Err(Refusal::new(0, e.to_string())),
                Err(_) => return Err(Refusal::new(0, "the body did not come in time")),
            };
            request.body = bytes.to_vec();
        }
        Ok(request)
    }

    /// `GET`, `POST`, ... as sent.
    pub fn method(&self) -> &str {
        &self.method
    }

    /// The request target: path and query.
    pub fn target(&self) -> &str {
        &self.target
    }

    /// The first header called `name` (any case).
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }

    /// The body (empty without one).
    pub fn body(&self) -> &[u8] {
        &self.body
    }
}

/// A response of `status` with `headers` and `body` (hyper leaves the body out for `HEAD`
/// and adds `Content-Length`).
pub fn response(status: u16, headers: &[(&str, &str)], body: Vec<u8>) -> Response<Full<Bytes>> {
    let mut r = Response::new(Full::new(Bytes::from(body)));
    // Every status we send is a valid code.
    *r.status_mut() =
        hyper::StatusCode::from_u16(status).unwrap_or(hyper::StatusCode::INTERNAL_SERVER_ERROR);
    let map = r.headers_mut();
    for (name, value) in headers {
        // Names and values are ours; one that is not a valid header is left out.
        if let (Ok(n), Ok(v)) = (
            HeaderName::from_bytes(name.as_bytes()),
            HeaderValue::from_str(value),
        ) {
            map.insert(n, v);
        }
    }
    r
}

/// A plain-text refusal of a request that could not be read.
pub fn refusal(refusal: &Refusal) -> Response<Full<Bytes>> {
    let body = format!("{}\n", refusal.message).into_bytes();
    response(
        refusal.status,
        &[("Content-Type", "text/plain; charset=utf-8")],
        body,
    )
}
