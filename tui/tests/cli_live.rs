//! `budde run --live` (docs/design.md §6): with the `live` feature a short dry run
//! serves its channels over Foxglove's WebSocket protocol on the address it
//! prints (a client on loopback completes the handshake and is told of the
//! run's topics); without it the option parses and exits 1 with a clear
//! message. Only loopback traffic.

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

const MISSION: &str = "missions/sites/niguarda/entrance-to-cardiology.toml";

#[cfg(not(feature = "live"))]
#[test]
fn live_without_the_feature_exits_1_and_says_how_to_build_it() {
    let out = Command::new(env!("CARGO_BIN_EXE_budde"))
        .args(["run", MISSION, "--live", "127.0.0.1:0"])
        .current_dir(root())
        .output()
        .expect("run budde");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("built without the live feature: cargo run --features budde-tui/live"),
        "{stderr}"
    );
    // The bare option (default address) parses too and fails the same way.
    let out = Command::new(env!("CARGO_BIN_EXE_budde"))
        .args(["run", MISSION, "--live"])
        .current_dir(root())
        .output()
        .expect("run budde");
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("built without the live feature"));
}

#[test]
fn a_bad_live_address_is_a_usage_error() {
    let out = Command::new(env!("CARGO_BIN_EXE_budde"))
        .args(["run", MISSION, "--live", "not-an-address"])
        .current_dir(root())
        .output()
        .expect("run budde");
    // A usage error is bad input like any other: exit 1, naming the option.
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--live"));
}

#[cfg(feature = "live")]
mod live {
    use super::*;
    use std::io::{BufRead, BufReader, Read, Write};
    use std::net::{SocketAddr, TcpStream};
    use std::process::Stdio;
    use std::time::Duration;

    /// Reads one unmasked server frame (RFC 6455 §5.2): opcode and payload.
    fn read_frame(s: &mut TcpStream) -> (u8, Vec<u8>) {
        let mut head = [0u8; 2];
        s.read_exact(&mut head).expect("frame header");
        assert_eq!(head[1] & 0x80, 0, "server frames are not masked");
        let len = match head[1] & 0x7f {
            126 => {
                let mut b = [0u8; 2];
                s.read_exact(&mut b).expect("len16");
                u64::from(u16::from_be_bytes(b))
            }
            127 => {
                let mut b = [0u8; 8];
                s.read_exact(&mut b).expect("len64");
                u64::from_be_bytes(b)
            }
            n => u64::from(n),
        };
        let mut payload = vec![0u8; usize::try_from(len).expect("frame fits")];
        s.read_exact(&mut payload).expect("payload");
        (head[0] & 0x0f, payload)
    }

    #[test]
    fn a_live_run_serves_foxglove_websocket_on_the_printed_address() {
        // Port 0: the OS picks a free port; the printed address must be the real one.
        // --live implies real time, so 6 s of mission last about 6 s of wall time.
        let mut child = Command::new(env!("CARGO_BIN_EXE_budde"))
            .args(["run", MISSION, "--live", "127.0.0.1:0", "--max-time", "6"])
            .current_dir(root())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("spawn budde");
        let mut lines = BufReader::new(child.stdout.take().expect("stdout")).lines();
        let line = lines
            .by_ref()
            .map_while(Result::ok)
            .find(|l| l.starts_with("live view on ws://"))
            .expect("the address is printed");
        let addr: SocketAddr = line["live view on ws://".len()..]
            .split(':')
            .take(2)
            .collect::<Vec<_>>()
            .join(":")
            .parse()
            .expect("a socket address");
        assert!(addr.ip().is_loopback(), "{line}");
        assert_ne!(addr.port(), 0, "{line}");
        // Drain the rest (cues, summary) so the child never blocks on the pipe.
        let drain = std::thread::spawn(move || lines.map_while(Result::ok).collect::<Vec<_>>());

        let mut s = TcpStream::connect(addr).expect("connect to the live view");
        s.set_read_timeout(Some(Duration::from_secs(20)))
            .expect("timeout");
        write!(
            s,
            "GET / HTTP/1.1\r\nHost: {addr}\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n\
             Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\
             Sec-WebSocket-Protocol: foxglove.sdk.v1\r\n\r\n"
        )
        .expect("handshake");
        let mut response = Vec::new();
        let mut byte = [0u8; 1];
        while !response.ends_with(b"\r\n\r\n") {
            s.read_exact(&mut byte).expect("handshake response");
            response.push(byte[0]);
        }
        let response = String::from_utf8_lossy(&response).to_lowercase();
        assert!(response.starts_with("http/1.1 101"), "{response}");
        // RFC 6455's worked example: this key's accept value.
        assert!(
            response.contains("sec-websocket-accept: s3pplmbitxaq9kygzzhzrbk+xoo="),
            "{response}"
        );
        assert!(response.contains("foxglove.sdk.v1"), "{response}");

        // The server introduces itself, then advertises the run's channels.
        let mut texts = String::new();
        for _ in 0..50 {
            let (opcode, payload) = read_frame(&mut s);
            if opcode == 1 {
                texts.push_str(&String::from_utf8_lossy(&payload));
            }
            if texts.contains("\"advertise\"") && texts.contains("/robot/pose") {
                break;
            }
        }
        assert!(texts.contains("\"serverInfo\""), "{texts}");
        assert!(texts.contains("BUDD-e"), "{texts}");
        for topic in ["/robot/pose", "/map", "/lidar/points", "/fsm/state"] {
            assert!(texts.contains(topic), "{topic} advertised: {texts}");
        }
        drop(s);

        let status = child.wait().expect("budde ends");
        let rest = drain.join().expect("drain");
        assert!(
            matches!(status.code(), Some(0 | 3)),
            "{status:?}: {}",
            rest.join("\n")
        );
    }
}
