//! `budde run --live [ADDR]` (docs/design.md §6, §8): the run's channels — the same as
//! `--mcap` writes — served over Foxglove's WebSocket protocol while the run
//! goes, on 127.0.0.1:8765 unless the user names another address. The server
//! is the recorder's [`LiveView`](budde_recorder::log::LiveView), compiled in
//! only with the tui feature `live` (it pulls tokio); without it `--live`
//! still parses and the command says how to build it.

use std::net::{IpAddr, Ipv4Addr, SocketAddr};

/// The default live address: loopback, Foxglove's usual port.
pub const DEFAULT_LIVE_ADDR: &str = "127.0.0.1:8765";

/// What `--live` says when the binary was built without the feature.
#[cfg(not(feature = "live"))]
pub const BUILT_WITHOUT_LIVE: &str = "built without the live feature: cargo run --features budde-tui/live -- run <mission.toml> --live [ADDR]";

/// Parses `--live`'s value: `HOST:PORT`, or a bare `PORT` on loopback (the
/// robot's data stays off the hospital network unless the user names an
/// address).
pub fn parse_live_addr(s: &str) -> Result<SocketAddr, String> {
    if let Ok(addr) = s.parse::<SocketAddr>() {
        return Ok(addr);
    }
    s.parse::<u16>()
        .map(|port| SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), port))
        .map_err(|_| format!("`{s}` is not HOST:PORT (e.g. {DEFAULT_LIVE_ADDR}) nor a port"))
}

/// Whether the run is paced to the wall clock: `--realtime`, or `--live`
/// (a viewer needs time to watch) unless `--fast` asks otherwise.
pub fn paced(realtime: bool, live: bool, fast: bool) -> bool {
    realtime || (live && !fast)
}

/// Starts the live view of a run of `prepared` on `bind`.
#[cfg(feature = "live")]
pub fn start(
    bind: SocketAddr,
    prepared: &super::run::Prepared,
) -> Result<budde_recorder::log::LiveView, budde_recorder::log::LogError> {
    let plan = super::logs::plan_of(prepared);
    budde_recorder::log::LiveView::start(bind, super::logs::context(prepared, plan.as_ref()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn addresses_default_to_loopback() {
        assert_eq!(
            parse_live_addr(DEFAULT_LIVE_ADDR),
            Ok(SocketAddr::from((Ipv4Addr::LOCALHOST, 8765)))
        );
        assert_eq!(
            parse_live_addr("9000"),
            Ok(SocketAddr::from((Ipv4Addr::LOCALHOST, 9000)))
        );
        assert_eq!(
            parse_live_addr("0.0.0.0:9001"),
            Ok(SocketAddr::from((Ipv4Addr::UNSPECIFIED, 9001)))
        );
        assert!(parse_live_addr("localhost:99999").is_err());
        assert!(parse_live_addr("").is_err());
    }

    #[test]
    fn live_paces_the_run_unless_fast() {
        assert!(!paced(false, false, false));
        assert!(paced(true, false, false));
        assert!(paced(false, true, false));
        assert!(!paced(false, true, true));
        assert!(paced(true, true, true), "an explicit --realtime wins");
    }
}
