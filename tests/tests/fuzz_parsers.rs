//! Structure-aware fuzzing of every parser and decoder the binary runs on
//! files from elsewhere (docs/limits.md "Fuzzing"): each
//! starts from a valid bundled input and mutates it the way broken files are
//! broken: numbers swapped for extreme ones (NaN, 1e300, 2³²−1, −0, 1e-300),
//! lines dropped, repeated or swapped, the text cut short, bytes inserted.
//! Each case must end in `Ok` or a typed error: no panic (proptest reports
//! one as a failing case, shrunk), and no unbounded work (a case that hung
//! would hold the test up; CI's time limit is the backstop, as tests assert no
//! wall-clock times).
//!
//! `BUDDE_FUZZ_CASES` sets the cases per parser: 256 by default (CI), and
//! the long run is
//! `BUDDE_FUZZ_CASES=1000000 cargo test --release -p budde-tests --test fuzz_parsers`.
//!
//! Seeds are copies of the bundled files (`include_str!`), so the test reads
//! nothing at run time but its own temporary files.

use std::path::{Path, PathBuf};

use budde_core::config::Source;
use budde_core::config::validate::validate_paths;
use budde_core::localization::nmea;
use budde_core::map::{MapMeta, decode_image};
use budde_core::planning::routes::RouteGraph;
use budde_core::sim::WorldConfig;
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};

/// Cases per parser (`BUDDE_FUZZ_CASES`, default 256).
fn cases() -> u32 {
    std::env::var("BUDDE_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(256)
}

/// Numbers broken files carry.
const EXTREMES: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "1e300",
    "-1e300",
    "1e-300",
    "0",
    "-0",
    "-1",
    "4294967295",
    "18446744073709551615",
    "9223372036854775807",
    "1e9",
    "0.0000001",
    "\"\"",
    "[]",
    "{}",
    "true",
    "NaN",
    "null",
    ".nan",
];

/// One edit of a seed text.
#[derive(Debug, Clone)]
enum Edit {
    /// The `n`-th number (counted modulo how many there are) becomes an extreme.
    Number { n: usize, extreme: usize },
    /// The `n`-th line is dropped.
    DropLine { n: usize },
    /// The `n`-th line is written twice.
    RepeatLine { n: usize },
    /// Lines `a` and `b` change places.
    SwapLines { a: usize, b: usize },
    /// The text ends at this fraction of its length (per mille).
    Truncate { per_mille: u16 },
    /// These bytes go in at this fraction of the length (per mille).
    Insert { per_mille: u16, bytes: Vec<u8> },
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        4 => (any::<usize>(), 0..EXTREMES.len()).prop_map(|(n, extreme)| Edit::Number { n, extreme }),
        1 => any::<usize>().prop_map(|n| Edit::DropLine { n }),
        1 => any::<usize>().prop_map(|n| Edit::RepeatLine { n }),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::SwapLines { a, b }),
        1 => (0u16..1000).prop_map(|per_mille| Edit::Truncate { per_mille }),
        1 => (0u16..1000, proptest::collection::vec(any::<u8>(), 1..8))
            .prop_map(|(per_mille, bytes)| Edit::Insert { per_mille, bytes }),
    ]
}

fn edits() -> impl Strategy<Value = Vec<Edit>> {
    proptest::collection::vec(edit(), 1..6)
}

/// Where the numbers of a text are (byte ranges of `-?digits[.digits][e±digits]`).
fn numbers(text: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let starts = text[i].is_ascii_digit()
            || (text[i] == b'-' && text.get(i + 1).is_some_and(u8::is_ascii_digit));
        let after_word = i > 0 && (text[i - 1].is_ascii_alphanumeric() || text[i - 1] == b'_');
        if starts && !after_word {
            let start = i;
            i += 1;
            while i < text.len()
                && (text[i].is_ascii_digit()
                    || matches!(text[i], b'.' | b'e' | b'E')
                    || (matches!(text[i], b'-' | b'+') && matches!(text[i - 1], b'e' | b'E')))
            {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

/// The seed with the edits applied, in order.
fn apply(seed: &[u8], edits: &[Edit]) -> Vec<u8> {
    let mut text = seed.to_vec();
    for e in edits {
        match e {
            Edit::Number { n, extreme } => {
                let spots = numbers(&text);
                if let Some(&(a, b)) = spots.get(n % spots.len().max(1)) {
                    text.splice(a..b, EXTREMES[*extreme].bytes());
                }
            }
            Edit::DropLine { n } | Edit::RepeatLine { n } => {
                let mut lines: Vec<Vec<u8>> =
                    text.split(|&c| c == b'\n').map(<[u8]>::to_vec).collect();
                let k = n % lines.len();
                if matches!(e, Edit::DropLine { .. }) {
                    lines.remove(k);
                } else {
                    let l = lines[k].clone();
                    lines.insert(k, l);
                }
                text = lines.join(&b'\n');
            }
            Edit::SwapLines { a, b } => {
                let mut lines: Vec<Vec<u8>> =
                    text.split(|&c| c == b'\n').map(<[u8]>::to_vec).collect();
                let len = lines.len();
                lines.swap(a % len, b % len);
                text = lines.join(&b'\n');
            }
            Edit::Truncate { per_mille } => {
                let at = text.len() * usize::from(*per_mille) / 1000;
                text.truncate(at);
            }
            Edit::Insert { per_mille, bytes } => {
                let at = text.len() * usize::from(*per_mille) / 1000;
                text.splice(at..at, bytes.iter().copied());
            }
        }
    }
    text
}

/// Runs `check` on `cases()` mutations of `seed`.
fn fuzz(name: &str, seed: &[u8], check: impl Fn(&[u8])) {
    let mut runner = TestRunner::new(Config {
        cases: cases(),
        failure_persistence: None,
        ..Config::default()
    });
    let result = runner.run(&edits(), |e| {
        check(&apply(seed, &e));
        Ok(())
    });
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
}

/// A scratch project (`missions/` and `maps/`) to write a case into, so that
/// every file-level rule (paths, links, limits) runs as in the field.
struct Scratch {
    _dir: tempfile::TempDir,
    root: PathBuf,
}

impl Scratch {
    fn new() -> Scratch {
        let dir = tempfile::tempdir().expect("tempdir");
        let root = dir.path().to_path_buf();
        for d in ["missions/robots", "missions/profiles", "maps/site"] {
            std::fs::create_dir_all(root.join(d)).expect("mkdir");
        }
        Scratch { _dir: dir, root }
    }

    fn write(&self, rel: &str, bytes: &[u8]) -> PathBuf {
        let p = self.root.join(rel);
        std::fs::write(&p, bytes).expect("write case");
        p
    }
}

/// Validates one file as `budde validate` would; any outcome but a panic passes.
fn validate_file(path: &Path) {
    let report = validate_paths(&[path.to_path_buf()]);
    // Every error names the file it is about.
    for d in &report.diagnostics {
        assert!(!d.message.is_empty(), "{d:?}");
    }
}

const ROBOT: &str = include_str!("../../missions/robots/yape.toml");
const HARDWARE: &str = include_str!("../../missions/robots/yape-hw.toml");
const PROFILE: &str = include_str!("../../missions/profiles/blind.toml");
const WORLD: &str = include_str!("../../maps/niguarda/world.toml");
const SITE: &str = include_str!("../../maps/niguarda/site.toml");
const MISSION: &str = include_str!("../../missions/sites/niguarda/entrance-bar-cardiology.toml");
const MAP_YAML: &str = include_str!("../../maps/niguarda/navigability.yaml");
const ROUTES: &str = include_str!("../../maps/niguarda/routes.geojson");
const TELEOP: &str = include_str!("../../maps/niguarda/teleop/edge-00-0-1.toml");
const PNG: &[u8] = include_bytes!("../interop/nav2/testmap.png");
const PGM: &[u8] = include_bytes!("../interop/nav2/depot.pgm");

#[test]
fn robot_files_never_panic_the_validator() {
    let s = Scratch::new();
    let seed = validate_paths(&[s.write("missions/robots/seed.toml", ROBOT.as_bytes())]);
    assert_eq!(
        seed.error_count(),
        0,
        "the seed is valid: {:?}",
        seed.diagnostics
    );
    fuzz("robot", ROBOT.as_bytes(), |bytes| {
        validate_file(&s.write("missions/robots/case.toml", bytes));
    });
}

#[test]
fn hardware_files_never_panic_the_validator() {
    let s = Scratch::new();
    s.write("missions/robots/yape.toml", ROBOT.as_bytes());
    fuzz("hardware", HARDWARE.as_bytes(), |bytes| {
        validate_file(&s.write("missions/robots/case-hw.toml", bytes));
    });
}

#[test]
fn profiles_never_panic_the_validator() {
    let s = Scratch::new();
    fuzz("profile", PROFILE.as_bytes(), |bytes| {
        validate_file(&s.write("missions/profiles/case.toml", bytes));
    });
}

#[test]
fn worlds_never_panic_the_parser_or_its_checks() {
    assert!(
        WorldConfig::parse(WORLD).is_ok_and(|w| w.validate().is_ok()),
        "the seed is valid"
    );
    fuzz("world", WORLD.as_bytes(), |bytes| {
        if let Ok(text) = std::str::from_utf8(bytes)
            && let Ok(cfg) = WorldConfig::parse(text)
        {
            let _ = cfg.validate();
        }
    });
}

/// Sites and missions name other files (a map, a graph, a robot): fuzzed
/// here as TOML into their types, the rules then checked by the validator
/// on the bundled files in the other tests.
#[test]
fn sites_and_missions_never_panic_the_parser() {
    for (name, seed) in [("site", SITE), ("mission", MISSION)] {
        fuzz(name, seed.as_bytes(), |bytes| {
            let src = Source {
                path: PathBuf::from(format!("{name}.toml")),
                text: String::from_utf8_lossy(bytes).into_owned(),
            };
            let _ = src.parse::<budde_core::config::Site>();
            let _ = src.parse::<budde_core::config::Mission>();
        });
    }
}

#[test]
fn map_yamls_never_panic_the_parser() {
    assert!(
        MapMeta::parse(MAP_YAML, Path::new("seed.yaml")).is_ok(),
        "the seed is valid"
    );
    fuzz("map yaml", MAP_YAML.as_bytes(), |bytes| {
        let _ = MapMeta::parse(&String::from_utf8_lossy(bytes), Path::new("case.yaml"));
    });
}

/// Images are mutated in their headers (the first 64 bytes, where sizes and
/// depths are) and anywhere; a header claiming more pixels than the budget
/// is refused before a pixel buffer is made.
#[test]
fn map_images_never_panic_the_decoder() {
    for (name, seed) in [("png", PNG), ("pgm", PGM)] {
        assert!(decode_image(seed).is_ok(), "the {name} seed decodes");
        let mut runner = TestRunner::new(Config {
            cases: cases(),
            failure_persistence: None,
            ..Config::default()
        });
        let flips = proptest::collection::vec((0usize..64, any::<u8>(), any::<bool>()), 1..8);
        let result = runner.run(&(flips, edits()), |(flips, e)| {
            let mut bytes = seed.to_vec();
            for (at, b, header) in flips {
                let i = if header { at } else { at * 7919 % bytes.len() };
                if let Some(x) = bytes.get_mut(i) {
                    *x = b;
                }
            }
            let bytes = if e.iter().any(|e| matches!(e, Edit::Truncate { .. })) {
                apply(&bytes, &e)
            } else {
                bytes
            };
            let _ = decode_image(&bytes);
            Ok(())
        });
        if let Err(e) = result {
            panic!("{name}: {e}");
        }
    }
}

#[test]
fn route_graphs_never_panic_the_loader() {
    assert!(
        RouteGraph::from_str(ROUTES, "seed.geojson").is_ok(),
        "the seed is valid"
    );
    fuzz("geojson", ROUTES.as_bytes(), |bytes| {
        let _ = RouteGraph::from_str(&String::from_utf8_lossy(bytes), "case.geojson");
    });
}

#[test]
fn nmea_sentences_never_panic_the_parser() {
    let seeds = [
        "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47",
        "$GNGGA,101010.00,4530.636,N,00911.280,E,4,12,0.7,140.0,M,47.0,M,1.0,0000*5C",
        "$GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A",
    ];
    for seed in seeds {
        fuzz("nmea", seed.as_bytes(), |bytes| {
            let _ = nmea::parse(&String::from_utf8_lossy(bytes));
        });
    }
}

/// The range image's metadata (JSON) and its binary, as `budde perceive`
/// reads them: the sizes the metadata claims are checked before the ranges
/// are read.
#[test]
fn range_image_files_never_panic_the_loader() {
    let dir = tempfile::tempdir().expect("tempdir");
    let lasers = 16usize;
    let columns = 32usize;
    let azimuths: Vec<String> = (0..columns)
        .map(|c| format!("{:.2}", c as f64 * 11.25 - 180.0))
        .collect();
    let elevations: Vec<String> = (0..lasers)
        .map(|l| format!("{:.1}", 15.0 - 2.0 * l as f64))
        .collect();
    let meta = format!(
        "{{\n  \"rows\": {lasers},\n  \"cols\": {columns},\n  \"row_angles_deg\": [{}],\n  \"col_angles_deg\": [{}],\n  \"pitch_deg\": 0.0,\n  \"sensor_height_m\": 1.0\n}}\n",
        elevations.join(", "),
        azimuths.join(", ")
    );
    let bin = dir.path().join("case.bin");
    std::fs::write(&bin, vec![0u8; lasers * columns * 4]).expect("write bin");
    let meta_path = dir.path().join("case.json");
    std::fs::write(&meta_path, &meta).expect("write meta");
    let seed = budde_core::perception::file_io::load_range_image(&bin, &meta_path);
    assert!(seed.is_ok(), "the seed loads: {:?}", seed.err());
    fuzz("range image meta", meta.as_bytes(), |bytes| {
        std::fs::write(&meta_path, bytes).expect("write meta");
        let _ = budde_core::perception::file_io::load_range_image(&bin, &meta_path);
    });
}

#[test]
fn teleop_scripts_never_panic_the_parser() {
    use budde_recorder::route::TeleopScript;
    assert!(
        TeleopScript::parse(TELEOP, "seed.toml").is_ok(),
        "the seed is valid"
    );
    fuzz("teleop script", TELEOP.as_bytes(), |bytes| {
        let _ = TeleopScript::parse(&String::from_utf8_lossy(bytes), "case.toml");
    });
}

/// A drive log as `budde drive --mcap` writes its wires and ticks (without
/// the views, which replay does not read): a DIFOP datagram, one rotation of
/// MSOP datagrams and two tick records, the second taking the rotation. With
/// `compression` `None` the mutations reach the records themselves; with
/// zstd (what the drive writes) they reach the compressed stream.
fn drive_log_seed(compression: Option<mcap::Compression>) -> Vec<u8> {
    use budde_core::perception::RangeImage;
    use budde_core::perception::rs16::{default_laser_elevation_rad, encode_difop, encode_scan};
    use budde_onboard::wirelog::{DRIVE_TICK_TOPIC, DriveTick, LoggedTether, Wire};
    let mut w = mcap::WriteOptions::new()
        .compression(compression)
        .create(std::io::Cursor::new(Vec::new()))
        .expect("writer");
    let none = std::collections::BTreeMap::new();
    let difop = w
        .add_channel(0, Wire::LidarDifop.topic(), "rs16", &none)
        .expect("channel");
    let msop = w
        .add_channel(0, Wire::LidarMsop.topic(), "rs16", &none)
        .expect("channel");
    let ticks = w
        .add_channel(0, DRIVE_TICK_TOPIC, "json", &none)
        .expect("channel");
    let mut seq = 0;
    let mut put = |w: &mut mcap::Writer<_>, channel_id, t_ns, data: &[u8]| {
        seq += 1;
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id,
                sequence: seq,
                log_time: t_ns,
                publish_time: t_ns,
            },
            data,
        )
        .expect("message");
    };
    put(
        &mut w,
        difop,
        1,
        &encode_difop(600, &std::array::from_fn(default_laser_elevation_rad)),
    );
    let mut img = RangeImage::empty_rs16(1.0);
    img.ranges_m.iter_mut().for_each(|r| *r = 4.0);
    let packets = encode_scan(&img, 9).expect("encodes");
    let last = packets.len() as u64 + 1;
    for (k, p) in packets.iter().enumerate() {
        put(&mut w, msop, 2 + k as u64, p);
    }
    for (k, scan_at_ns) in [(0u64, None), (1, Some(last))] {
        let t = DriveTick {
            tick: k,
            t_s: k as f64 * 0.1,
            dt_s: 0.1,
            begun_ns: 100_000_000 * k + 1000,
            scan_at_ns,
            v_meas_mps: 0.5,
            yaw_rate_meas_rps: 0.01,
            imu_yaw_rate_rps: 0.01,
            imu_pitch_rad: 0.02,
            imu_roll_rad: -0.01,
            imu_accel_x_mps2: 0.1,
            tether: LoggedTether {
                force_n: Some(4.9),
                cable_length_m: Some(1.2),
                at_full_travel: false,
                fault: None,
            },
            nmea: vec!["$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47".into()],
            acknowledge: k == 1,
            manual_stop: false,
            tripped: false,
            state: "STOPPED HUMAN".into(),
            v_ref_mps: 0.0,
            omega_ref_rps: 0.0,
            tether_stop: true,
            force_ref_n: 4.9,
            v_sent_mps: 0.0,
            omega_sent_rps: 0.0,
        };
        let json = serde_json::to_vec(&t).expect("json");
        put(&mut w, ticks, t.begun_ns, &json);
    }
    w.finish().expect("finish");
    w.into_inner().into_inner()
}

/// `budde replay`'s reader of drive logs (MCAP, the LiDAR datagrams, the
/// tick records): the bytes are flipped, cut and grown anywhere.
#[test]
fn drive_logs_never_panic_the_reader() {
    use budde_onboard::replay::{LogEvent, read_log};
    use std::ops::ControlFlow;
    for compression in [None, Some(mcap::Compression::Zstd)] {
        let seed = drive_log_seed(compression);
        let mut events = (0, 0);
        let ticks = read_log(&seed, 1.0, |e| {
            match e {
                LogEvent::Rotation { .. } => events.0 += 1,
                LogEvent::Tick(_) => events.1 += 1,
            }
            ControlFlow::Continue(())
        });
        assert_eq!(ticks, Ok(2), "the seed reads ({compression:?})");
        assert_eq!(events, (1, 2), "one rotation and two ticks");
        let mut runner = TestRunner::new(Config {
            cases: cases(),
            failure_persistence: None,
            ..Config::default()
        });
        let flips = proptest::collection::vec((any::<usize>(), any::<u8>()), 0..8);
        let result = runner.run(&(flips, edits()), |(flips, e)| {
            let mut bytes = seed.clone();
            for (at, b) in flips {
                let i = at % bytes.len();
                bytes[i] = b;
            }
            let bytes = apply(&bytes, &e);
            let _ = read_log(&bytes, 1.0, |_| ControlFlow::Continue(()));
            Ok(())
        });
        if let Err(e) = result {
            panic!("drive log ({compression:?}): {e}");
        }
    }
}
