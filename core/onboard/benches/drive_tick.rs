//! One tick of `budde drive` with its drivers' decoding, on one core
//! (docs/onboard.md; target ≤ 5 ms): the bytes a tick's worth of devices
//! send (a LiDAR rotation as 75 MSOP datagrams, five VCU feedback groups of
//! odometry, IMU and state as SLCAN lines, ten tether MCU reports, the NMEA
//! sentences) are decoded by the drivers' own decoders into the stack's
//! inputs, `Stack::tick` runs on them, and the commands are encoded for the
//! wires. The frames come from a dry run of the demo site with the dense
//! crowd, taken where eight pedestrians are within 10 m, as `stack_tick`
//! takes them; each iteration ticks a fresh copy of the stack as it stood
//! before its frame (the copy is made outside the timing).
//!
//! What is not timed: the reader threads' wake-ups and the system calls of
//! the sockets and serial lines (they run on the other threads of the
//! process, off the tick).

#![allow(clippy::unwrap_used)] // benchmark setup fails loudly

#[path = "../../benches/common/demo_site.rs"]
mod demo_site;

use std::hint::black_box;
use std::path::PathBuf;

use budde_core::perception::rs16::{default_laser_elevation_rad, encode_difop, encode_scan};
use budde_core::sim::CrowdLevel;
use budde_core::stack::{Imu, Inputs, Odometry, Stack, TetherReport};
use budde_onboard::lidar::RotationAssembler;
use budde_onboard::links::{NmeaLines, command_of, reading_of, wire_report_of};
use budde_wire::slcan::{self, SlcanDecoder, SlcanItem};
use budde_wire::tether::{self as wire, TetherDownlink, TetherUplink, UplinkDecoder};
use budde_wire::vcu::{
    self, Heartbeat, RequestedMode, VcuDbc, VcuFaults, VcuMessage, VcuMode, VcuState, VelocityRef,
};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};

/// A tick's bytes, per wire, and the stack as it stood before them.
struct Frame {
    stack: Stack,
    inputs: Inputs,
    msop: Vec<Vec<u8>>,
    can: Vec<u8>,
    tether: Vec<u8>,
    nmea: Vec<u8>,
}

fn wire_bytes(inputs: &Inputs, dbc: &VcuDbc, k: u8) -> (Vec<Vec<u8>>, Vec<u8>, Vec<u8>, Vec<u8>) {
    let msop = inputs
        .scan
        .as_ref()
        .map(|s| {
            encode_scan(s, 100)
                .unwrap()
                .into_iter()
                .map(|p| p.to_vec())
                .collect()
        })
        .unwrap_or_default();
    let mut can = Vec::new();
    for j in 0..5u8 {
        let c = (k.wrapping_mul(5) + j) % 16;
        let frames = [
            vcu::Odometry {
                v_meas_mps: inputs.odometry.v_mps,
                yaw_rate_meas_radps: inputs.odometry.yaw_rate_rps,
                counter: c,
            }
            .encode(dbc),
            vcu::Imu {
                pitch_rad: inputs.imu.pitch_rad,
                roll_rad: inputs.imu.roll_rad,
                yaw_rate_radps: inputs.imu.yaw_rate_rps,
                accel_x_mps2: inputs.imu.accel_x_mps2,
                counter: c,
            }
            .encode(dbc),
            VcuState {
                mode: VcuMode::Driving,
                faults: VcuFaults::default(),
                bad_frames: 0,
                counter: c,
            }
            .encode(dbc),
        ];
        for f in frames {
            can.extend(slcan::encode_frame(&f, None));
        }
    }
    let report = wire_report_of(
        &inputs.tether,
        false,
        budde_core::control::TetherMode::Normal,
    );
    let mut tether = Vec::new();
    for j in 0..10u8 {
        tether.extend(wire::encode(
            &TetherUplink::Report(report),
            k.wrapping_mul(10).wrapping_add(j),
        ));
    }
    let mut nmea = Vec::new();
    for s in &inputs.nmea {
        nmea.extend(s.as_bytes());
        nmea.extend(b"\r\n");
    }
    (msop, can, tether, nmea)
}

fn frames(dbc: &VcuDbc) -> Option<Vec<Frame>> {
    let mut run = demo_site::dry_run(5, CrowdLevel::Dense)?;
    let robot_near = |run: &budde_core::run::DryRun| {
        let robot = run.world.robot().pose().position();
        run.world
            .crowd()
            .people
            .iter()
            .filter(|p| (p.position - robot).norm() < 10.0)
            .count()
    };
    while run.step(&mut []) {
        if robot_near(&run) >= 8 || run.last_outputs().is_some_and(|o| o.t_s >= 300.0) {
            break;
        }
    }
    let mut out = Vec::new();
    for k in 0..10u8 {
        let inputs = run.world.sense();
        let stack = run.stack.clone();
        let outputs = run.stack.tick(&inputs, 0.1);
        run.world.actuate(&outputs);
        run.world.step(0.1);
        let (msop, can, tether, nmea) = wire_bytes(&inputs, dbc, k);
        out.push(Frame {
            stack,
            inputs,
            msop,
            can,
            tether,
            nmea,
        });
    }
    Some(out)
}

/// What the drivers and the loop do with one tick's bytes.
struct Drivers {
    lidar: RotationAssembler,
    slcan: SlcanDecoder,
    tether: UplinkDecoder,
    nmea: NmeaLines,
}

fn tick(stack: &mut Stack, d: &mut Drivers, f: &Frame, dbc: &VcuDbc) -> (Vec<u8>, Vec<u8>) {
    let mut scan = None;
    for p in &f.msop {
        if let Some(s) = d.lidar.push_msop(p) {
            scan = Some(s);
        }
    }
    let (mut odometry, mut imu) = (Odometry::default(), Imu::default());
    for item in d.slcan.push(&f.can) {
        if let SlcanItem::Frame { frame, .. } = item {
            match VcuMessage::decode(&frame, dbc) {
                Ok(VcuMessage::Odometry(m)) => {
                    odometry = Odometry {
                        v_mps: m.v_meas_mps,
                        yaw_rate_rps: m.yaw_rate_meas_radps,
                    };
                }
                Ok(VcuMessage::Imu(m)) => {
                    imu = Imu {
                        yaw_rate_rps: m.yaw_rate_radps,
                        pitch_rad: m.pitch_rad,
                        roll_rad: m.roll_rad,
                        accel_x_mps2: m.accel_x_mps2,
                    };
                }
                _ => {}
            }
        }
    }
    let mut tether = TetherReport::default();
    for frame in d.tether.push(&f.tether) {
        if let TetherUplink::Report(r) = frame.msg {
            tether = reading_of(&r).report;
        }
    }
    let mut nmea = Vec::new();
    d.nmea.push(&f.nmea, |line| nmea.push(line));
    if let Some(s) = scan.as_mut() {
        s.col_pitch_rad.fill(imu.pitch_rad);
        s.col_roll_rad.fill(imu.roll_rad);
    }
    let inputs = Inputs {
        t_s: f.inputs.t_s,
        scan,
        odometry,
        imu,
        nmea,
        tether,
        buttons: f.inputs.buttons,
    };
    let outputs = stack.tick(&inputs, 0.1);
    let vref = VelocityRef {
        v_ref_mps: outputs.v_ref_mps,
        omega_ref_radps: outputs.omega_ref_rps,
        counter: 0,
    }
    .encode(dbc);
    let hb = Heartbeat {
        mode: RequestedMode::Drive,
        counter: 0,
    }
    .encode(dbc);
    let mut can = slcan::encode_frame(&vref, None);
    can.extend(slcan::encode_frame(&hb, None));
    let tether_cmd = wire::encode(&TetherDownlink::Command(command_of(&outputs.tether)), 0);
    (can, tether_cmd)
}

fn bench(c: &mut Criterion) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let Ok(text) = std::fs::read_to_string(root.join("missions/robots/yape-vcu.dbc")) else {
        eprintln!("the bundled DBC is not found: skipping drive_tick");
        return;
    };
    let dbc = VcuDbc::parse(&text).unwrap();
    let Some(frames) = frames(&dbc) else {
        eprintln!("demo site not found: skipping drive_tick");
        return;
    };
    let sensor_height_m = budde_core::config::validate::Validator::default()
        .load_mission(&root.join("missions/sites/niguarda/entrance-to-cardiology.toml"))
        .unwrap()
        .robot
        .lidar
        .z_m;
    let difop = encode_difop(600, &std::array::from_fn(default_laser_elevation_rad));
    let drivers = || {
        let mut lidar = RotationAssembler::new(sensor_height_m);
        lidar.push_difop(&difop);
        Drivers {
            lidar,
            slcan: SlcanDecoder::new(),
            tether: UplinkDecoder::new(),
            nmea: NmeaLines::default(),
        }
    };
    // The decoded rotation is the one sent (a check that the bench times
    // the real path, not an empty one).
    {
        let mut d = drivers();
        let mut got = None;
        for p in &frames[0].msop {
            got = d.lidar.push_msop(p).or(got);
        }
        assert!(
            got.is_some(),
            "a rotation assembles from the frame's datagrams"
        );
    }
    let one_core = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut k = 0;
    c.bench_function("drive_tick_with_decoding_niguarda_dense_crowd", |b| {
        b.iter_batched(
            || {
                k = (k + 1) % frames.len();
                (frames[k].stack.clone(), drivers(), k)
            },
            |(mut stack, mut d, k)| {
                one_core.install(|| black_box(tick(&mut stack, &mut d, &frames[k], &dbc)))
            },
            BatchSize::LargeInput,
        )
    });
    // The decoding alone, for the share of the tick it takes.
    let mut k = 0;
    c.bench_function("drive_decoding_only", |b| {
        b.iter_batched(
            || {
                k = (k + 1) % frames.len();
                (drivers(), k)
            },
            |(mut d, k)| {
                let f = &frames[k];
                let mut n = 0usize;
                for p in &f.msop {
                    n += usize::from(d.lidar.push_msop(p).is_some());
                }
                n += d.slcan.push(&f.can).len();
                n += d.tether.push(&f.tether).len();
                d.nmea.push(&f.nmea, |_| n += 1);
                black_box(n)
            },
            BatchSize::SmallInput,
        )
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
