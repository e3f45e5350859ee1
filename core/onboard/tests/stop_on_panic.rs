//! A panic inside `budde drive`'s loop still ends with a stop on the wires
//! (docs/onboard.md, "However it ends"): the loop runs the bundled mission's
//! stack on pseudo-terminals standing in for the tether MCU and the SLCAN
//! adapter, a tick sink panics at the fourth tick, and what the devices
//! received is decoded. The loop's own frames ask the VCU for standby or
//! drive; only the stop sender asks it to brake, so the three BrakeToStop
//! heartbeats at the end are the drop guard's, sent during the unwinding.
//! The tether line carries one command a tick and three STOPs after them.

use std::io::Read;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use budde_core::config::validate::Validator;
use budde_core::stack::{SiteMaps, Stack, TickRecord, TickSink};
use budde_onboard::drive::{Devices, DriveOptions, Operator, drive};
use budde_onboard::lidar::LidarDriver;
use budde_onboard::links::TetherLink;
use budde_onboard::speech::Speech;
use budde_onboard::vcu_link::VcuLink;
use budde_onboard::wirelog::WireTap;
use budde_wire::slcan::{Bitrate, SlcanDecoder, SlcanItem};
use budde_wire::tether::{DownlinkDecoder, TetherDownlink, TetherMode};
use budde_wire::vcu::{RequestedMode, VcuDbc, VcuMessage};
use serialport::{SerialPort, TTYPort};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Panics when it is handed its `at`-th record.
struct PanicAt {
    at: u64,
}

impl TickSink for PanicAt {
    fn record(&mut self, r: &TickRecord<'_>) {
        assert!(r.tick < self.at, "injected panic at tick {}", r.tick);
    }
}

/// Collects what a pseudo-terminal's master end receives, until `stop`.
fn collect(
    mut master: TTYPort,
    stop: Arc<AtomicBool>,
) -> (Arc<Mutex<Vec<u8>>>, std::thread::JoinHandle<()>) {
    master
        .set_timeout(Duration::from_millis(20))
        .expect("timeout");
    let got = Arc::new(Mutex::new(Vec::new()));
    let sink = Arc::clone(&got);
    let h = std::thread::spawn(move || {
        let mut buf = [0u8; 4096];
        while !stop.load(Ordering::Relaxed) {
            if let Ok(n) = master.read(&mut buf) {
                sink.lock().expect("lock").extend_from_slice(&buf[..n]);
            }
        }
    });
    (got, h)
}

#[test]
fn a_panic_in_the_loop_sends_a_stop_to_the_wheels_and_the_tether() {
    let mut v = Validator::default();
    let b = v
        .load_mission(&root().join("missions/sites/niguarda/entrance-to-cardiology.toml"))
        .expect("the bundled mission is valid");
    let maps = SiteMaps::new(b.site.map.clone(), b.site.localization_map.as_ref()).expect("maps");
    let mut stack = Stack::new(
        &b.mission,
        &b.site.graph,
        &maps,
        &b.robot,
        &b.profile,
        b.site.site.gnss_datum,
    )
    .expect("stack");
    let dbc_text =
        std::fs::read_to_string(root().join("missions/robots/yape-vcu.dbc")).expect("dbc");
    let dbc = VcuDbc::parse(&dbc_text).expect("the bundled DBC parses");

    let (tether_master, tether_slave) = TTYPort::pair().expect("pty");
    let (can_master, can_slave) = TTYPort::pair().expect("pty");
    let stop = Arc::new(AtomicBool::new(false));
    let (tether_bytes, tether_reader) = collect(tether_master, Arc::clone(&stop));
    let (can_bytes, can_reader) = collect(can_master, Arc::clone(&stop));
    let any = "127.0.0.1:0".parse().expect("addr");
    let mut devices = Devices {
        lidar: LidarDriver::start(any, any, b.robot.lidar.z_m, &WireTap::default()).expect("udp"),
        tether: TetherLink::open(
            &tether_slave.name().expect("name"),
            115_200,
            &WireTap::default(),
        )
        .expect("tether"),
        vcu: VcuLink::open_slcan(
            &can_slave.name().expect("name"),
            115_200,
            Bitrate::from_bits_per_s(500_000).expect("bitrate"),
            dbc.clone(),
            &WireTap::default(),
        )
        .expect("slcan"),
        gnss: None,
        speech: Speech::start(&[]).expect("no speech"),
        joystick: None,
        operator: Operator::default(),
        tap: WireTap::default(),
    };
    let stops: Vec<String> = b.mission.stops.iter().map(|s| s.poi.clone()).collect();
    let interrupted = AtomicBool::new(false);
    let panic_at = 3;
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut sink = PanicAt { at: panic_at };
        let mut sinks: Vec<&mut dyn TickSink> = vec![&mut sink];
        drive(
            &mut stack,
            &stops,
            &mut devices,
            &DriveOptions::default(),
            &interrupted,
            &mut sinks,
            None,
        )
    }));
    assert!(result.is_err(), "the sink's panic unwinds out of the loop");
    // The lines drain; then the readers stop.
    std::thread::sleep(Duration::from_millis(300));
    stop.store(true, Ordering::Relaxed);
    tether_reader.join().expect("reader");
    can_reader.join().expect("reader");
    drop((tether_slave, can_slave));

    // The VCU: the loop's heartbeats ask for standby (the mission waits for
    // its start), then three ask to brake, each with a zero reference.
    let mut slcan = SlcanDecoder::new();
    let mut modes = Vec::new();
    let mut refs = Vec::new();
    for item in slcan.push(&can_bytes.lock().expect("lock")) {
        let SlcanItem::Frame { frame, .. } = item else {
            continue;
        };
        match VcuMessage::decode(&frame, &dbc).expect("the host's frames decode") {
            VcuMessage::Heartbeat(h) => modes.push(h.mode),
            VcuMessage::VelocityRef(r) => refs.push((r.v_ref_mps, r.omega_ref_radps)),
            other => panic!("the host sent a VCU frame: {other:?}"),
        }
    }
    let ticks = (panic_at + 1) as usize;
    assert_eq!(
        modes.len(),
        ticks + 3,
        "one heartbeat a tick, three at the end"
    );
    assert!(
        modes[..ticks]
            .iter()
            .all(|m| *m != RequestedMode::BrakeToStop),
        "{modes:?}"
    );
    assert!(
        modes[ticks..]
            .iter()
            .all(|m| *m == RequestedMode::BrakeToStop),
        "{modes:?}"
    );
    assert_eq!(refs.len(), modes.len());
    assert!(refs[ticks..].iter().all(|&(v, w)| v == 0.0 && w == 0.0));

    // The tether: one command a tick, then three STOPs.
    let mut down = DownlinkDecoder::new();
    let commands: Vec<TetherMode> = down
        .push(&tether_bytes.lock().expect("lock"))
        .into_iter()
        .map(|f| match f.msg {
            TetherDownlink::Command(c) => c.mode,
        })
        .collect();
    assert_eq!(commands.len(), ticks + 3, "{commands:?}");
    assert!(
        commands[ticks..].iter().all(|m| *m == TetherMode::Stop),
        "{commands:?}"
    );
}
