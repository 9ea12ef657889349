//! A real `lumen serve` for the serve benchmarks: started on a scene with `--port 0`, its
//! event stream open (Server-Sent Events, read line by line), killed when dropped.

use std::io::{BufRead, BufReader, Write};
use std::net::TcpStream;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use serde_json::Value;

/// A running `lumen serve` with its event stream open.
pub struct Served {
    /// The process.
    pub child: Child,
    /// The port it listens on (127.0.0.1).
    pub port: u16,
    events: BufReader<TcpStream>,
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Served {
    /// Starts `lumen serve SCENE --port 0` and opens `/events`.
    pub fn start(lumen: &Path, scene: &Path) -> Result<Served, String> {
        let mut child = Command::new(lumen)
            .args(["serve", &scene.display().to_string(), "--port", "0"])
            .stdout(Stdio::piped())
            .spawn()
            .map_err(|e| format!("{}: {e}", lumen.display()))?;
        let mut line = String::new();
        let stdout = child.stdout.take().ok_or("no stdout")?;
        BufReader::new(stdout)
            .read_line(&mut line)
            .map_err(|e| e.to_string())?;
        let port: u16 = line
            .trim()
            .trim_end_matches('/')
            .rsplit(':')
            .next()
            .and_then(|p| p.parse().ok())
            .ok_or(format!("not a URL: {line:?}"))?;
        let mut s = TcpStream::connect(("127.0.0.1", port)).map_err(|e| e.to_string())?;
        s.set_read_timeout(Some(Duration::from_secs(120)))
            .map_err(|e| e.to_string())?;
        write!(s, "GET /events HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n")
            .map_err(|e| e.to_string())?;
        Ok(Served {
            child,
            port,
            events: BufReader::new(s),
        })
    }

    /// The next event: its name and its JSON (other lines, such as chunk sizes, are skipped).
    pub fn next_event(&mut self) -> Result<(String, Value), String> {
        let mut event = String::new();
        loop {
            let mut line = String::new();
            if self
                .events
                .read_line(&mut line)
                .map_err(|e| e.to_string())?
                == 0
            {
                return Err("the event stream ended".into());
            }
            if let Some(name) = line.strip_prefix("event: ") {
                event = name.trim().to_string();
            } else if let Some(data) = line.strip_prefix("data: ") {
                let value = serde_json::from_str(data).map_err(|e| e.to_string())?;
                return Ok((std::mem::take(&mut event), value));
            }
        }
    }
}
