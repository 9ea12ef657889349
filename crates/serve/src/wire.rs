//! HTTP/1.1 on a `std` TCP stream, as much of it as the page and scripts use: one request per
//! connection (every answer says `Connection: close`), the head and the body bounded, and
//! every read and write under [`IO_TIMEOUT`], so that a client that stops sending or reading
//! holds only its own thread, and only for that long. Heads are parsed by `httparse`.

use std::io::{self, Read, Write};
use std::net::TcpStream;
use std::time::Duration;

/// Longest request head (request line and headers) read.
pub const MAX_HEAD: usize = 16 << 10;
/// Most headers a request may have.
const MAX_HEADERS: usize = 64;
/// How long a read or a write on a connection may wait for the client.
pub const IO_TIMEOUT: Duration = Duration::from_secs(10);

/// One request, read whole, with the connection to answer on.
pub struct Request {
    method: String,
    target: String,
    headers: Vec<(String, String)>,
    body: Vec<u8>,
    stream: TcpStream,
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
    /// Reads one request from `stream`, its body up to `max_body` bytes. On a refusal the
    /// stream comes back, to answer on.
    pub fn read(mut stream: TcpStream, max_body: usize) -> Result<Request, (TcpStream, Refusal)> {
        let timeouts = stream
            .set_read_timeout(Some(IO_TIMEOUT))
            .and_then(|()| stream.set_write_timeout(Some(IO_TIMEOUT)));
        if let Err(e) = timeouts {
            return Err((stream, Refusal::new(0, e.to_string())));
        }
        match read_parts(&mut stream, max_body) {
            Ok((method, target, headers, body)) => Ok(Request {
                method,
                target,
                headers,
                body,
                stream,
            }),
            Err(refusal) => Err((stream, refusal)),
        }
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

    /// The connection, to stream an answer on (Server-Sent Events); writes time out.
    pub fn into_stream(self) -> TcpStream {
        self.stream
    }

    /// Answers with `status`, `headers` and `body` (for `HEAD`, the head only).
    pub fn respond(self, status: u16, headers: &[(&str, &str)], body: &[u8]) {
        let head_only = self.method == "HEAD";
        respond(self.stream, status, headers, body, head_only);
    }
}

/// Writes a whole answer and closes; a client that went away is no one's problem.
pub fn respond(
    mut stream: TcpStream,
    status: u16,
    headers: &[(&str, &str)],
    body: &[u8],
    head_only: bool,
) {
    let mut head = format!("HTTP/1.1 {status} {}\r\n", reason(status));
    for (name, value) in headers {
        // Values are ours, but a line break in one would split the head.
        if !value.contains(['\r', '\n']) {
            head.push_str(&format!("{name}: {value}\r\n"));
        }
    }
    head.push_str(&format!(
        "Content-Length: {}\r\nConnection: close\r\n\r\n",
        body.len()
    ));
    let _ = stream
        .write_all(head.as_bytes())
        .and_then(|()| {
            if head_only {
                Ok(())
            } else {
                stream.write_all(body)
            }
        })
        .and_then(|()| stream.flush());
    let _ = stream.shutdown(std::net::Shutdown::Write);
}

/// Answers a request that could not be read with `status` and `message`, then reads what the
/// client still sends (up to 1 MiB, for a second): closing with unread data would reset the
/// connection, and the client could lose the answer (a 413 while it still sends its body).
pub fn refuse(mut stream: TcpStream, status: u16, message: &str) {
    let body = format!("{message}\n");
    let text = [("Content-Type", "text/plain; charset=utf-8")];
    let Ok(keep) = stream.try_clone() else {
        return respond(stream, status, &text, body.as_bytes(), false);
    };
    respond(keep, status, &text, body.as_bytes(), false);
    let _ = stream.set_read_timeout(Some(Duration::from_secs(1)));
    let _ = io::copy(&mut (&mut stream).take(1 << 20), &mut io::sink());
}

type Parts = (String, String, Vec<(String, String)>, Vec<u8>);

fn read_parts(stream: &mut TcpStream, max_body: usize) -> Result<Parts, Refusal> {
    let (mut buf, head_len) = read_head(stream)?;
    let mut slots = [httparse::EMPTY_HEADER; MAX_HEADERS];
    let mut parsed = httparse::Request::new(&mut slots);
    match parsed.parse(&buf[..head_len]) {
        Ok(httparse::Status::Complete(_)) => {}
        Ok(httparse::Status::Partial) => return Err(Refusal::new(400, "an incomplete head")),
        Err(httparse::Error::TooManyHeaders) => {
            return Err(Refusal::new(
                431,
                format!("more than {MAX_HEADERS} headers"),
            ))
        }
        Err(e) => return Err(Refusal::new(400, format!("not an HTTP request: {e}"))),
    }
    let method = parsed.method.unwrap_or_default().to_string();
    let target = parsed.path.unwrap_or_default().to_string();
    let mut headers = Vec::with_capacity(parsed.headers.len());
    for h in parsed.headers.iter() {
        let value = std::str::from_utf8(h.value)
            .map_err(|_| Refusal::new(400, format!("header {} is not UTF-8", h.name)))?;
        headers.push((h.name.to_string(), value.trim().to_string()));
    }
    let find = |name: &str| {
        headers
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    };
    if find("Transfer-Encoding").is_some() {
        return Err(Refusal::new(411, "send the body with a Content-Length"));
    }
    let length = match find("Content-Length") {
        None => 0,
        Some(v) => v
            .parse::<usize>()
            .map_err(|_| Refusal::new(400, format!("Content-Length {v:?} is not a number")))?,
    };
    if length > max_body {
        return Err(Refusal::new(
            413,
            format!("the body is over {max_body} bytes"),
        ));
    }
    let mut body = buf.split_off(head_len);
    if body.len() < length {
        let missing = length - body.len();
        let read = stream
            .take(missing as u64)
            .read_to_end(&mut body)
            .map_err(|e| Refusal::new(0, e.to_string()))?;
        if read < missing {
            return Err(Refusal::new(
                400,
                "the body is shorter than its Content-Length",
            ));
        }
    }
    body.truncate(length);
    Ok((method, target, headers, body))
}

/// Reads until the blank line that ends the head: the bytes read and the head's length.
fn read_head(stream: &mut TcpStream) -> Result<(Vec<u8>, usize), Refusal> {
    let mut buf = Vec::with_capacity(1024);
    let mut chunk = [0u8; 4096];
    loop {
        let n = match stream.read(&mut chunk) {
            Ok(0) => return Err(Refusal::new(0, "the client closed the connection")),
            Ok(n) => n,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            // Timed out or broken: nothing can be answered.
            Err(e) => return Err(Refusal::new(0, e.to_string())),
        };
        // The end may straddle two reads: look again from three bytes back.
        let from = buf.len().saturating_sub(3);
        buf.extend_from_slice(&chunk[..n]);
        let end = buf[from..].windows(4).position(|w| w == b"\r\n\r\n");
        match end.map(|at| from + at + 4) {
            Some(len) if len <= MAX_HEAD => return Ok((buf, len)),
            _ => {}
        }
        if buf.len() > MAX_HEAD {
            return Err(Refusal::new(
                431,
                format!("the head is over {MAX_HEAD} bytes"),
            ));
        }
    }
}

fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        202 => "Accepted",
        400 => "Bad Request",
        403 => "Forbidden",
        404 => "Not Found",
        405 => "Method Not Allowed",
        411 => "Length Required",
        413 => "Content Too Large",
        431 => "Request Header Fields Too Large",
        500 => "Internal Server Error",
        503 => "Service Unavailable",
        _ => "",
    }
}
