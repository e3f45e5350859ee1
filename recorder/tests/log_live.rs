//! The live view starts on a free loopback port, takes ticks and stops; no
//! client connects (no traffic leaves the test).
#![cfg(feature = "live")]

mod log_fixtures;

use std::net::{Ipv4Addr, SocketAddr};

use budde_core::stack::{TickRecord, TickSink};
use budde_recorder::log::{DEFAULT_LIVE_BIND, LiveView, LogContext};
use log_fixtures as fx;

#[test]
fn default_bind_is_loopback_8765() {
    assert_eq!(
        DEFAULT_LIVE_BIND,
        SocketAddr::from((Ipv4Addr::LOCALHOST, 8765))
    );
}

#[test]
fn starts_on_port_zero_records_and_stops() {
    let (plan, map) = (fx::plan(), fx::grid());
    let context = LogContext {
        mission: "m".to_string(),
        profile: "p".to_string(),
        plan: Some(&plan),
        map: Some(&map),
    };
    let mut live =
        LiveView::start(SocketAddr::from((Ipv4Addr::LOCALHOST, 0)), context).expect("start");
    let addr = live.local_addr();
    assert!(addr.ip().is_loopback());
    assert_ne!(addr.port(), 0, "port 0 resolves to the real port");
    for i in 0..fx::TICKS {
        let (inputs, outputs, truth) = (fx::inputs(i), fx::outputs(i), fx::truth(i));
        live.record(&TickRecord {
            tick: i as u64,
            inputs: &inputs,
            outputs: &outputs,
            truth: Some(&truth),
        });
    }
    // The server holds the port (binding it again fails) without any client.
    assert!(std::net::TcpListener::bind(addr).is_err());
    live.stop();
}
