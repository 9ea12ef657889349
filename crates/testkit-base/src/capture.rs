//! A stand-in server that records one client's bytes (tev's end of its IPC protocol).

use std::io::Read;
use std::net::{SocketAddr, TcpListener};
use std::thread;

/// Listens on a free loopback port, runs `send(address)`, and returns every byte the one
/// client that connected sent until it closed the connection.
pub fn capture(send: impl FnOnce(SocketAddr)) -> Vec<u8> {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = listener.local_addr().unwrap();
    let reader = thread::spawn(move || {
        let (mut stream, _) = listener.accept().unwrap();
        let mut bytes = Vec::new();
        stream.read_to_end(&mut bytes).unwrap();
        bytes
    });
    send(addr);
    reader.join().unwrap()
}
