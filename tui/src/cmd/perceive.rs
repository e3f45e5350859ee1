//! `budde perceive --range-image FILE --meta FILE.json [--json] [--labels-out FILE]
//! [--repeat N]` and
//! `budde sim scan --site DIR --at X,Y,YAW [--people X,Y;…] [--json]`:
//! the perception pipeline on a range image from elsewhere, or on one scan of
//! the simulated RS16 in a site's world, with per-stage times and clusters.

use budde_core::config::{Robot, Site, Source};
use budde_core::geom::Pose2;
use budde_core::perception::{
    PerceiveReport, Perception, PerceptionParams, RangeImage, StageTimings,
    load_range_image_noting, perceive_with_timings,
};
use budde_core::sim::robot::RobotSample;
use budde_core::sim::{PersonShape, Rs16Sim, World, WorldConfig, sensors};
use rand::SeedableRng;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

fn print_report(r: &PerceiveReport, json: bool, extra: Option<&ScanStats>) {
    if json {
        #[derive(Serialize)]
        struct Out<'a> {
            #[serde(flatten)]
            report: &'a PerceiveReport,
            #[serde(skip_serializing_if = "Option::is_none")]
            scan: Option<&'a ScanStats>,
        }
        println!(
            "{}",
            serde_json::to_string_pretty(&Out {
                report: r,
                scan: extra
            })
            .unwrap_or_default()
        );
        return;
    }
    if let Some(s) = extra {
        println!(
            "scan {}×{}: {} returns ({} no return); hits: ground {}, grass {}, step-down {}, walls {}, objects {}, doors {}, people {}",
            r.rows,
            r.cols,
            s.returns,
            s.no_return,
            s.ground,
            s.grass,
            s.step_down,
            s.walls,
            s.objects,
            s.doors,
            s.people
        );
    } else {
        println!("range image {}×{}", r.rows, r.cols);
    }
    if let Some(e) = &r.input_error {
        println!("  the image is unusable: {e}");
    }
    println!(
        "  ground points {}, obstacle points {}, clusters {}, people {}",
        r.ground_points,
        r.obstacle_points,
        r.clusters.len(),
        r.humans
    );
    let t = &r.timings;
    println!(
        "  stage times: repair {} µs, ground {} µs, segmentation {} µs, boxes {} µs",
        t.repair_us, t.ground_us, t.segment_us, t.boxes_us
    );
    for c in &r.clusters {
        println!(
            "  {} at ({:6.2}, {:6.2}) m  box {:.2} × {:.2} m, yaw {:5.2}, height {:.2} m, {} points",
            if c.is_human { "person " } else { "cluster" },
            c.box_center_m[0],
            c.box_center_m[1],
            c.box_size_m[0],
            c.box_size_m[1],
            c.box_yaw_rad,
            c.height_m,
            c.point_count
        );
    }
}

/// What `budde perceive` was asked.
#[derive(Debug, Clone)]
pub struct PerceiveArgs {
    pub range_image: PathBuf,
    pub meta: PathBuf,
    pub json: bool,
    /// One little-endian u32 per pixel: 0 none, 1 ground, k + 2 cluster k.
    pub labels_out: Option<PathBuf>,
    /// Runs of the pipeline on the same image (the first one cold).
    pub repeat: usize,
}

/// Most runs `--repeat` takes.
pub const MAX_REPEAT: usize = 100_000;

/// Median and 99th percentile of each stage's time over the repeated runs
/// (nearest rank), microseconds.
#[derive(Debug, Default, Serialize, PartialEq)]
pub struct RepeatTimings {
    pub runs: usize,
    pub median_us: StageTimingsF,
    pub p99_us: StageTimingsF,
}

/// Per-stage times, microseconds (and their sum).
#[derive(Debug, Default, Serialize, PartialEq, Clone, Copy)]
pub struct StageTimingsF {
    pub repair: u64,
    pub ground: u64,
    pub segment: u64,
    pub boxes: u64,
    pub total: u64,
}

fn nearest_rank(sorted: &[u64], q: f64) -> u64 {
    let n = sorted.len();
    sorted[((q * n as f64).ceil() as usize).clamp(1, n) - 1]
}

/// The median and p99 of each stage over `timings`.
pub fn repeat_timings(timings: &[StageTimings]) -> RepeatTimings {
    if timings.is_empty() {
        return RepeatTimings::default();
    }
    let column = |f: fn(&StageTimings) -> u64| {
        let mut v: Vec<u64> = timings.iter().map(f).collect();
        v.sort_unstable();
        v
    };
    let cols = [
        column(|t| t.repair_us),
        column(|t| t.ground_us),
        column(|t| t.segment_us),
        column(|t| t.boxes_us),
        column(|t| t.repair_us + t.ground_us + t.segment_us + t.boxes_us),
    ];
    let at = |q: f64| StageTimingsF {
        repair: nearest_rank(&cols[0], q),
        ground: nearest_rank(&cols[1], q),
        segment: nearest_rank(&cols[2], q),
        boxes: nearest_rank(&cols[3], q),
        total: nearest_rank(&cols[4], q),
    };
    RepeatTimings {
        runs: timings.len(),
        median_us: at(0.5),
        p99_us: at(0.99),
    }
}

pub fn perceive(args: &PerceiveArgs) -> ExitCode {
    if args.repeat == 0 || args.repeat > MAX_REPEAT {
        eprintln!(
            "error: --repeat takes 1 to {MAX_REPEAT} runs, got {}",
            args.repeat
        );
        return ExitCode::from(1);
    }
    let (image, ignored) = match load_range_image_noting(&args.range_image, &args.meta) {
        Ok(i) => i,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    if !ignored.is_empty() {
        eprintln!(
            "note: {}: fields not used by perception, ignored: {}",
            args.meta.display(),
            ignored.join(", ")
        );
    }
    let mut p = Perception::new(PerceptionParams::default());
    let (mut out, mut timings) = perceive_with_timings(&mut p, &image);
    let mut all = vec![timings];
    for _ in 1..args.repeat {
        // Warm runs: the same buffers, the same image, the same result.
        (out, timings) = perceive_with_timings(&mut p, &image);
        all.push(timings);
    }
    if let Some(path) = &args.labels_out {
        let mut labels = p.pixel_labels(&out);
        labels.resize(image.rows * image.cols, 0);
        let bytes: Vec<u8> = labels.iter().flat_map(|l| l.to_le_bytes()).collect();
        if let Err(e) = budde_core::atomic_write::write_atomic(path, &bytes) {
            eprintln!("error: cannot write {}: {e}", path.display());
            return ExitCode::from(1);
        }
    }
    let repeat = (args.repeat > 1).then(|| repeat_timings(&all[1..]));
    let report = PerceiveReport::new(&image, &out, timings);
    if args.json {
        #[derive(Serialize)]
        struct Out<'a> {
            #[serde(flatten)]
            report: &'a PerceiveReport,
            ignored_meta_fields: &'a [String],
            #[serde(skip_serializing_if = "Option::is_none")]
            repeat: Option<&'a RepeatTimings>,
        }
        println!(
            "{}",
            serde_json::to_string_pretty(&Out {
                report: &report,
                ignored_meta_fields: &ignored,
                repeat: repeat.as_ref(),
            })
            .unwrap_or_default()
        );
    } else {
        print_report(&report, false, None);
        if let Some(r) = &repeat {
            for (name, t) in [("median", r.median_us), ("p99", r.p99_us)] {
                println!(
                    "  {} warm runs, {name}: repair {} µs, ground {} µs, segmentation {} µs, boxes {} µs, total {} µs",
                    r.runs, t.repair, t.ground, t.segment, t.boxes, t.total
                );
            }
        }
    }
    ExitCode::SUCCESS
}

/// What the simulated rays hit (ground truth of the scan).
#[derive(Debug, Default, Serialize)]
pub struct ScanStats {
    returns: usize,
    no_return: usize,
    ground: usize,
    grass: usize,
    step_down: usize,
    walls: usize,
    objects: usize,
    doors: usize,
    people: usize,
}

fn parse_xy_list(text: &str) -> Option<Vec<(f64, f64)>> {
    text.split(';')
        .filter(|s| !s.trim().is_empty())
        .map(|p| {
            let mut it = p.split(',').map(|v| v.trim().parse::<f64>());
            match (it.next(), it.next(), it.next()) {
                (Some(Ok(x)), Some(Ok(y)), None) if x.is_finite() && y.is_finite() => Some((x, y)),
                _ => None,
            }
        })
        .collect()
}

pub fn sim_scan(
    site_dir: &Path,
    robot_path: &Path,
    at: &[f64],
    people: Option<&str>,
    seed: u64,
    json: bool,
) -> ExitCode {
    let [x, y, yaw] = at else {
        eprintln!("error: --at takes X,Y,YAW (metres, metres, radians), e.g. --at 28,70,-1.57");
        return ExitCode::FAILURE;
    };
    if !at
        .iter()
        .all(|v| v.is_finite() && v.abs() <= budde_core::config::rules::COORDINATE_MAX_M)
    {
        eprintln!(
            "error: --at takes finite X,Y,YAW within ±10 km of the map origin (docs/limits.md), e.g. --at 28,70,-1.57"
        );
        return ExitCode::FAILURE;
    }
    let people: Vec<(f64, f64)> = match people.map(parse_xy_list) {
        None => Vec::new(),
        Some(Some(p)) => p,
        Some(None) => {
            eprintln!(
                "error: --people takes X,Y pairs separated by ';', e.g. --people \"28,73;29,73\""
            );
            return ExitCode::FAILURE;
        }
    };
    // The site (its map, routes and world, each inside the project) and the
    // robot are validated first: a LiDAR of 10⁹ columns is refused, not cast.
    let report = budde_core::config::validate::validate_paths(&[
        site_dir.join("site.toml"),
        robot_path.to_path_buf(),
    ]);
    if report.error_count() > 0 {
        for d in report.diagnostics.iter().filter(|d| d.is_error()) {
            eprintln!("{}", crate::render::render(d));
        }
        eprintln!(
            "error: the site or the robot is invalid: fix the errors above (see `budde validate`)"
        );
        return ExitCode::FAILURE;
    }
    let load = |p: &Path| Source::read(p).map_err(|d| eprintln!("{}", crate::render::render(&d)));
    let Ok(site_src) = load(&site_dir.join("site.toml")) else {
        return ExitCode::from(1);
    };
    let Ok(robot_src) = load(robot_path) else {
        return ExitCode::from(1);
    };
    let (site, robot): (Site, Robot) = match (site_src.parse(), robot_src.parse()) {
        (Ok(s), Ok(r)) => (s, r),
        (Err(d), _) | (_, Err(d)) => {
            eprintln!("{}", crate::render::render(&d));
            return ExitCode::from(1);
        }
    };
    let world = match site
        .world
        .as_ref()
        .map(|w| WorldConfig::load(&site_dir.join(w)))
    {
        Some(Ok(cfg)) => World::from_config(&cfg),
        Some(Err(e)) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
        None => {
            eprintln!("error: site {} has no world file to simulate", site.name);
            return ExitCode::from(1);
        }
    };
    let world = match world {
        Ok(w) => w,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let pose = Pose2::new(*x, *y, *yaw);
    let shapes: Vec<PersonShape> = people
        .iter()
        .map(|&(px, py)| PersonShape {
            position: budde_core::geom::Vec2::new(px, py),
            radius_m: 0.25,
            height_m: 1.7,
        })
        .collect();
    let lidar = Rs16Sim::new(sensors::rs16_params(&robot));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let samples = [
        RobotSample {
            t_s: 0.0,
            pose,
            pitch_rad: 0.0,
        },
        RobotSample {
            t_s: 0.1,
            pose,
            pitch_rad: 0.0,
        },
    ];
    let truth_scan = lidar.scan(
        &world,
        &shapes,
        |_| budde_core::sim::SensorPose {
            x_m: pose.x_m,
            y_m: pose.y_m,
            yaw_rad: pose.yaw_rad,
            pitch_rad: 0.0,
            roll_rad: 0.0,
            ground_z_m: world.ground_height_at(pose.position()),
        },
        &mut rand_chacha::ChaCha8Rng::seed_from_u64(seed),
    );
    let image: RangeImage = sensors::lidar_scan(&lidar, &world, &shapes, &samples, &mut rng);
    let mut stats = ScanStats::default();
    for hit in &truth_scan.truth {
        use budde_core::sim::HitKind;
        match hit {
            None => stats.no_return += 1,
            Some(k) => {
                stats.returns += 1;
                match k {
                    HitKind::Ground => stats.ground += 1,
                    HitKind::GroundGrass => stats.grass += 1,
                    HitKind::StepDown => stats.step_down += 1,
                    HitKind::Wall => stats.walls += 1,
                    HitKind::Object => stats.objects += 1,
                    HitKind::Door => stats.doors += 1,
                    HitKind::Person(_) => stats.people += 1,
                }
            }
        }
    }
    let mut p = Perception::new(PerceptionParams::default());
    let (out, timings) = perceive_with_timings(&mut p, &image);
    print_report(
        &PerceiveReport::new(&image, &out, timings),
        json,
        Some(&stats),
    );
    ExitCode::SUCCESS
}
