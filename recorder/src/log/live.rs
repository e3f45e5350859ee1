//! The live view (`--live`, cargo feature `live`; docs/design.md §6, §8): the run's
//! channels served over Foxglove's WebSocket protocol by the foxglove crate's
//! server, bound to 127.0.0.1:8765 unless told otherwise. Open Foxglove and
//! connect to `ws://127.0.0.1:8765`.
//!
//! A WebSocket client that connects late would never see messages published
//! once, so the map and the mission plan are repeated every
//! [`STATIC_REPEAT_S`] of run time.

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::sync::Arc;

use budde_core::stack::{TickRecord, TickSink};
use foxglove::{Context, WebSocketServerHandle};

use super::channels::RunChannels;
use super::{LogContext, LogError};

/// Loopback only: the robot's data is not for the hospital network unless a
/// technician asks for it.
pub const DEFAULT_LIVE_BIND: SocketAddr = SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), 8765);

/// Run time between repeats of the map and the mission plan, s.
pub const STATIC_REPEAT_S: f64 = 2.0;

/// A running Foxglove WebSocket server fed by the ticks.
#[derive(Debug)]
pub struct LiveView {
    _context: Arc<Context>,
    server: WebSocketServerHandle,
    channels: RunChannels,
    local_addr: SocketAddr,
    last_static_ns: Option<u64>,
}

impl LiveView {
    /// Starts the server on `bind` (port 0 picks a free port; see
    /// [`LiveView::local_addr`]). Spawns the SDK's own tokio runtime: call it
    /// from synchronous code, not from inside an async runtime.
    pub fn start(bind: SocketAddr, context: LogContext<'_>) -> Result<LiveView, LogError> {
        let ctx = Context::new();
        let channels = RunChannels::new(&ctx, &context)?;
        let server = ctx
            .websocket_server()
            .name(format!("BUDD-e {} ({})", context.mission, context.profile))
            .bind(bind.ip().to_string(), bind.port())
            .start_blocking()
            .map_err(|source| LogError::Live { bind, source })?;
        let local_addr = SocketAddr::new(bind.ip(), server.port());
        Ok(LiveView {
            _context: ctx,
            server,
            channels,
            local_addr,
            last_static_ns: None,
        })
    }

    /// The address the server listens on.
    pub fn local_addr(&self) -> SocketAddr {
        self.local_addr
    }

    /// Stops the server and waits for its tasks to end.
    pub fn stop(self) {
        self.server.stop().wait_blocking();
    }
}

impl TickSink for LiveView {
    fn record(&mut self, tick: &TickRecord<'_>) {
        // Publishing the first tick also publishes the static messages.
        let first = !self.channels.has_published();
        let Some(t_ns) = self.channels.publish_tick(tick) else {
            return;
        };
        let repeat_ns = (STATIC_REPEAT_S * 1e9) as u64;
        match self.last_static_ns {
            Some(last) if t_ns.saturating_sub(last) >= repeat_ns => {
                self.channels.publish_static(t_ns);
                self.last_static_ns = Some(t_ns);
            }
            None if first => self.last_static_ns = Some(t_ns),
            _ => {}
        }
    }
}
