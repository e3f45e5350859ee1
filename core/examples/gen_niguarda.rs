//! Generates the synthetic demo site `maps/niguarda/`, modelled
//! on the paper's final demo at Niguarda hospital (docs/design.md §7): the entrance
//! building with automatic double doors and a coffee bar, an outdoor stretch
//! with bollards and a grass-edged sidewalk, the Blocco Sud building with a
//! cashiers' area and descending stairs near its exit, and the cardiology ward.
//!
//! It writes the navigability map (map_server PNG + YAML, 0.05 m), the
//! simulator's `world.toml` and, with `--drawn-routes FILE`, the drawn route
//! graph (edges marked `provenance = "drawn by generator"`). The site's own
//! `routes.geojson` is recorded by teleop through the simulator
//! (`maps/niguarda/teleop/`), so it is never overwritten here.
//!
//! Run from the project root: `cargo run -p budde-core --example gen_niguarda
//! [-- [OUT_DIR] [--drawn-routes FILE]]`.

use budde_core::geom::{Pose2, Vec2};
use budde_core::map::{ImageFormat, OccupancyGrid, save_map};
use budde_core::planning::routes::RouteGraph;
use budde_core::sim::{
    CrowdConfig, CrowdFlowConfig, DoorConfig, GroundConfig, GroundKind, GroundRegionConfig,
    ObjectConfig, ObjectShape, WallConfig, WandererConfig, WorldConfig,
};
use serde_json::{Map, Value, json};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

const WIDTH_M: f64 = 150.0;
const HEIGHT_M: f64 = 100.0;
const RESOLUTION_M: f64 = 0.05;
const WALL_HEIGHT_M: f64 = 2.5;
const WALL_THICKNESS_M: f64 = 0.2;

type Rect = ([f64; 2], [f64; 2]);

/// Walkable areas: everything else is not navigable.
const FREE: [Rect; 4] = [
    ([5.0, 62.0], [45.0, 95.0]),  // entrance building
    ([26.0, 40.0], [30.0, 62.0]), // walkway from the doors
    ([26.0, 36.0], [96.0, 40.0]), // sidewalk to Blocco Sud
    ([96.0, 8.0], [146.0, 60.0]), // Blocco Sud
];

/// Grass beside the walkway and the sidewalk: ground the LiDAR sees as floor.
const GRASS: [Rect; 4] = [
    ([23.0, 33.0], [96.0, 36.0]),
    ([23.0, 36.0], [26.0, 62.0]),
    ([30.0, 40.0], [94.0, 43.0]),
    ([30.0, 43.0], [33.0, 62.0]),
];

/// Descending stairs near Blocco Sud's north exit: four 0.17 m steps.
const STAIRS: [(Rect, f64); 4] = [
    (([104.0, 56.0], [110.0, 57.0]), -0.17),
    (([104.0, 57.0], [110.0, 58.0]), -0.34),
    (([104.0, 58.0], [110.0, 59.0]), -0.51),
    (([104.0, 59.0], [110.0, 59.9]), -0.68),
];

fn walls() -> Vec<Vec<[f64; 2]>> {
    vec![
        // Entrance building, with the door gap x 26–30 on its south side.
        vec![
            [26.0, 62.0],
            [5.0, 62.0],
            [5.0, 95.0],
            [45.0, 95.0],
            [45.0, 62.0],
            [30.0, 62.0],
        ],
        // The vestibule between the outer and the inner automatic doors.
        vec![[26.0, 65.5], [22.0, 65.5], [22.0, 62.0]],
        vec![[30.0, 65.5], [34.0, 65.5], [34.0, 62.0]],
        // Blocco Sud, with its door gap y 36–40 on the west side.
        vec![
            [96.0, 40.0],
            [96.0, 60.0],
            [146.0, 60.0],
            [146.0, 8.0],
            [96.0, 8.0],
            [96.0, 36.0],
        ],
        // The wall between the cashiers' hall and the return corridor.
        vec![[102.0, 50.0], [134.0, 50.0]],
        // The cardiology ward, entered through an opening x 133–137.
        vec![[124.0, 8.0], [124.0, 28.0], [133.0, 28.0]],
        vec![[137.0, 28.0], [146.0, 28.0]],
    ]
}

fn circle(center: [f64; 2], radius_m: f64, height_m: f64, label: &str) -> ObjectConfig {
    ObjectConfig {
        shape: ObjectShape::Circle,
        center: Some(center),
        radius_m: Some(radius_m),
        polygon: Vec::new(),
        height_m,
        label: label.into(),
    }
}

fn rect_polygon(r: Rect) -> Vec<[f64; 2]> {
    let ([x0, y0], [x1, y1]) = r;
    vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
}

fn block(r: Rect, height_m: f64, label: &str) -> ObjectConfig {
    ObjectConfig {
        shape: ObjectShape::Polygon,
        center: None,
        radius_m: None,
        polygon: rect_polygon(r),
        height_m,
        label: label.into(),
    }
}

fn objects() -> Vec<ObjectConfig> {
    let mut out = vec![
        // Two bollards across the walkway, 1.8 m clear between them.
        circle([27.0, 44.0], 0.1, 0.9, "bollard"),
        circle([29.0, 44.0], 0.1, 0.9, "bollard"),
        // Pillars of the entrance hall.
        circle([38.0, 75.0], 0.3, WALL_HEIGHT_M, "pillar"),
        circle([38.0, 85.0], 0.3, WALL_HEIGHT_M, "pillar"),
        circle([20.0, 90.0], 0.3, WALL_HEIGHT_M, "pillar"),
        circle([36.0, 90.0], 0.3, WALL_HEIGHT_M, "pillar"),
        block(([6.0, 86.0], [10.0, 90.0]), 1.1, "coffee bar counter"),
        // Cashiers' desks along the north side of the hall.
        block(([100.0, 46.0], [103.0, 47.5]), 1.1, "cashier desk"),
        block(([105.0, 46.0], [108.0, 47.5]), 1.1, "cashier desk"),
        block(([110.0, 46.0], [113.0, 47.5]), 1.1, "cashier desk"),
        // Waiting chairs in cardiology.
        block(([126.0, 10.0], [132.0, 11.0]), 0.5, "chairs"),
        block(([138.0, 10.0], [144.0, 11.0]), 0.5, "chairs"),
    ];
    // Bollards along the grass edge of the sidewalk, every 6 m.
    let mut x = 36.0;
    while x <= 90.0 {
        out.push(circle([x, 39.7], 0.1, 0.9, "bollard"));
        x += 6.0;
    }
    out
}

fn door(name: &str, a: [f64; 2], b: [f64; 2]) -> DoorConfig {
    DoorConfig {
        name: name.into(),
        a,
        b,
        height_m: 2.2,
        trigger_radius_m: 2.5,
        open_time_s: 1.0,
        hold_open_s: 2.0,
    }
}

fn world() -> WorldConfig {
    let mut regions: Vec<GroundRegionConfig> = GRASS
        .iter()
        .map(|r| GroundRegionConfig {
            kind: GroundKind::Grass,
            polygon: rect_polygon(*r),
            height_m: 0.0,
        })
        .collect();
    regions.extend(STAIRS.iter().map(|(r, h)| GroundRegionConfig {
        kind: GroundKind::StepDown,
        polygon: rect_polygon(*r),
        height_m: *h,
    }));
    let flow = |name: &str, from: Rect, to: Rect, rate: f64| CrowdFlowConfig {
        name: name.into(),
        from: [from.0, from.1],
        to: [to.0, to.1],
        rate_per_min: rate,
        speed_mps: [0.8, 1.4],
    };
    WorldConfig {
        name: "niguarda".into(),
        ground: GroundConfig {
            height_m: 0.0,
            regions,
        },
        walls: walls()
            .into_iter()
            .map(|polyline| WallConfig {
                polyline,
                height_m: WALL_HEIGHT_M,
                thickness_m: WALL_THICKNESS_M,
            })
            .collect(),
        objects: objects(),
        doors: vec![
            door("entrance-outer", [26.0, 62.0], [30.0, 62.0]),
            door("entrance-inner", [26.0, 65.5], [30.0, 65.5]),
            door("blocco-sud", [96.0, 36.0], [96.0, 40.0]),
        ],
        crowd: CrowdConfig {
            flows: vec![
                flow(
                    "cashiers-queue",
                    ([99.0, 43.0], [101.0, 45.0]),
                    ([113.0, 43.0], [115.0, 45.0]),
                    6.0,
                ),
                flow(
                    "hall-crossing",
                    ([108.0, 30.0], [110.0, 31.0]),
                    ([108.0, 44.0], [110.0, 45.0]),
                    3.0,
                ),
                flow(
                    "sidewalk-east",
                    ([40.0, 36.5], [42.0, 39.0]),
                    ([88.0, 36.5], [90.0, 39.0]),
                    2.0,
                ),
                flow(
                    "sidewalk-west",
                    ([88.0, 36.5], [90.0, 39.0]),
                    ([40.0, 36.5], [42.0, 39.0]),
                    2.0,
                ),
            ],
            wanderers: vec![
                WandererConfig {
                    area: [[100.0, 30.0], [118.0, 45.0]],
                    count: 8,
                    speed_mps: [0.3, 1.0],
                },
                WandererConfig {
                    area: [[8.0, 66.0], [44.0, 93.0]],
                    count: 6,
                    speed_mps: [0.3, 1.0],
                },
            ],
        },
    }
}

/// The navigability map (`for_localization = false`): walkable areas free,
/// then walls, objects, grass and stairs marked not navigable. The
/// localization map (`true`) is what a SLAM run would give: walls and fixed
/// objects occupied, everything else free (grass and stairs are floor to a LiDAR).
fn rasterize(world: &WorldConfig, for_localization: bool) -> OccupancyGrid {
    let w = (WIDTH_M / RESOLUTION_M).round() as u32;
    let h = (HEIGHT_M / RESOLUTION_M).round() as u32;
    let background = if for_localization { 0 } else { 100 };
    let mut grid = OccupancyGrid::filled(w, h, RESOLUTION_M, Pose2::new(0.0, 0.0, 0.0), background);
    let paint = |grid: &mut OccupancyGrid,
                 lo: [f64; 2],
                 hi: [f64; 2],
                 inside: &dyn Fn(Vec2) -> bool,
                 v: i8| {
        let cx0 = ((lo[0] / RESOLUTION_M).floor().max(0.0)) as u32;
        let cy0 = ((lo[1] / RESOLUTION_M).floor().max(0.0)) as u32;
        let cx1 = ((hi[0] / RESOLUTION_M).ceil() as u32).min(w);
        let cy1 = ((hi[1] / RESOLUTION_M).ceil() as u32).min(h);
        for cy in cy0..cy1 {
            for cx in cx0..cx1 {
                if inside(grid.cell_center(cx, cy)) {
                    grid.set(cx, cy, v);
                }
            }
        }
    };
    let in_rect =
        |r: Rect| move |p: Vec2| p.x >= r.0[0] && p.x <= r.1[0] && p.y >= r.0[1] && p.y <= r.1[1];
    if !for_localization {
        for r in FREE {
            paint(&mut grid, r.0, r.1, &in_rect(r), 0);
        }
    }
    for wall in &world.walls {
        for seg in wall.polyline.windows(2) {
            let (a, b) = (
                Vec2::new(seg[0][0], seg[0][1]),
                Vec2::new(seg[1][0], seg[1][1]),
            );
            let half = wall.thickness_m / 2.0 + RESOLUTION_M / 2.0;
            let lo = [a.x.min(b.x) - half, a.y.min(b.y) - half];
            let hi = [a.x.max(b.x) + half, a.y.max(b.y) + half];
            paint(
                &mut grid,
                lo,
                hi,
                &|p| distance_to_segment(p, a, b) <= half,
                100,
            );
        }
    }
    for o in &world.objects {
        match (o.shape, o.center, o.radius_m) {
            (ObjectShape::Circle, Some(c), Some(r)) => {
                let r = r + RESOLUTION_M / 2.0;
                let c = Vec2::new(c[0], c[1]);
                paint(
                    &mut grid,
                    [c.x - r, c.y - r],
                    [c.x + r, c.y + r],
                    &|p| (p - c).norm() <= r,
                    100,
                );
            }
            _ => {
                let xs = o.polygon.iter().map(|p| p[0]);
                let ys = o.polygon.iter().map(|p| p[1]);
                let lo = [
                    xs.clone().fold(f64::MAX, f64::min),
                    ys.clone().fold(f64::MAX, f64::min),
                ];
                let hi = [xs.fold(f64::MIN, f64::max), ys.fold(f64::MIN, f64::max)];
                paint(&mut grid, lo, hi, &in_rect((lo, hi)), 100);
            }
        }
    }
    if !for_localization {
        for r in GRASS.iter().copied().chain(STAIRS.iter().map(|(r, _)| *r)) {
            paint(&mut grid, r.0, r.1, &in_rect(r), 100);
        }
    }
    grid
}

fn distance_to_segment(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let d = b - a;
    let t = ((p - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
    (a + d * t - p).norm()
}

/// Samples a polyline through `corners` every metre, as a recording would.
fn sampled(corners: &[[f64; 2]]) -> Vec<Vec2> {
    let mut out = vec![Vec2::new(corners[0][0], corners[0][1])];
    for seg in corners.windows(2) {
        let (a, b) = (
            Vec2::new(seg[0][0], seg[0][1]),
            Vec2::new(seg[1][0], seg[1][1]),
        );
        let n = (b - a).norm().ceil().max(1.0) as usize;
        for k in 1..=n {
            out.push(a + (b - a) * (k as f64 / n as f64));
        }
    }
    out
}

struct EdgeSpec {
    from: u64,
    to: u64,
    corners: Vec<[f64; 2]>,
    environment: &'static str,
    two_way: bool,
    /// (kind, station from the start of the forward edge, text)
    cues: Vec<(&'static str, f64, &'static str)>,
}

fn edge(from: u64, to: u64, corners: &[[f64; 2]], env: &'static str, two_way: bool) -> EdgeSpec {
    EdgeSpec {
        from,
        to,
        corners: corners.to_vec(),
        environment: env,
        two_way,
        cues: Vec::new(),
    }
}

fn routes(map_sha256: &str) -> Result<RouteGraph, Box<dyn std::error::Error>> {
    let nodes: [(u64, [f64; 2], Option<&str>); 12] = [
        (0, [28.0, 72.0], Some("entrance")),
        (1, [12.0, 84.0], Some("bar")),
        (2, [28.0, 68.0], None),
        (3, [28.0, 58.0], None),
        (4, [28.0, 38.0], None),
        (5, [92.0, 38.0], None),
        (6, [100.0, 38.0], None),
        (7, [120.0, 38.0], None),
        (8, [135.0, 38.0], None),
        (9, [135.0, 18.0], Some("cardiology")),
        (10, [137.0, 53.0], None),
        (11, [99.0, 53.0], None),
    ];
    let mut specs = vec![
        edge(
            0,
            1,
            &[[28.0, 72.0], [14.0, 82.0], [12.0, 84.0]],
            "indoor",
            true,
        ),
        edge(0, 2, &[[28.0, 72.0], [28.0, 68.0]], "indoor", true),
        EdgeSpec {
            cues: vec![
                ("door", 2.5, "automatic double doors"),
                ("door", 6.0, "second door, then outside"),
            ],
            ..edge(2, 3, &[[28.0, 68.0], [28.0, 58.0]], "indoor", true)
        },
        edge(3, 4, &[[28.0, 58.0], [28.0, 38.0]], "outdoor", true),
        EdgeSpec {
            cues: vec![("crossing", 32.0, "a driveway crosses the sidewalk")],
            ..edge(4, 5, &[[28.0, 38.0], [92.0, 38.0]], "outdoor", true)
        },
        EdgeSpec {
            cues: vec![("door", 4.0, "automatic door of Blocco Sud")],
            ..edge(5, 6, &[[92.0, 38.0], [100.0, 38.0]], "outdoor", true)
        },
        // The cashiers' hall is one-way eastwards; the return corridor westwards.
        edge(6, 7, &[[100.0, 38.0], [120.0, 38.0]], "indoor", false),
        edge(7, 8, &[[120.0, 38.0], [135.0, 38.0]], "indoor", false),
        edge(8, 9, &[[135.0, 38.0], [135.0, 18.0]], "indoor", true),
        edge(
            8,
            10,
            &[[135.0, 38.0], [137.0, 40.0], [137.0, 53.0]],
            "indoor",
            false,
        ),
        EdgeSpec {
            cues: vec![("stairs", 27.0, "descending stairs on your right")],
            ..edge(10, 11, &[[137.0, 53.0], [99.0, 53.0]], "indoor", false)
        },
        edge(
            11,
            6,
            &[[99.0, 53.0], [99.0, 40.0], [100.0, 38.0]],
            "indoor",
            false,
        ),
    ];
    let mut graph = RouteGraph::new("niguarda");
    for (id, p, name) in nodes {
        graph.add_node(id, Vec2::new(p[0], p[1]), name)?;
    }
    let mut next_id = 100;
    let mut add = |graph: &mut RouteGraph, from, to, polyline: Vec<Vec2>, env, cues: Vec<Value>| {
        let mut meta = Map::new();
        meta.insert("environment".into(), json!(env));
        meta.insert("provenance".into(), json!("drawn by generator"));
        meta.insert("map_sha256".into(), json!(map_sha256));
        if !cues.is_empty() {
            meta.insert("cues".into(), Value::Array(cues));
        }
        let id = next_id;
        next_id += 1;
        graph.add_edge(id, from, to, polyline, meta)
    };
    for s in specs.drain(..) {
        let forward = sampled(&s.corners);
        let length: f64 = forward.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        let cue = |kind: &str, st: f64, text: &str| json!({ "kind": kind, "station_m": st, "text": text });
        let fwd_cues = s.cues.iter().map(|(k, st, t)| cue(k, *st, t)).collect();
        add(
            &mut graph,
            s.from,
            s.to,
            forward.clone(),
            s.environment,
            fwd_cues,
        )?;
        if s.two_way {
            let back: Vec<Vec2> = forward.iter().rev().copied().collect();
            let back_cues = s
                .cues
                .iter()
                .map(|(k, st, t)| cue(k, length - st, t))
                .collect();
            add(&mut graph, s.to, s.from, back, s.environment, back_cues)?;
        }
    }
    Ok(graph)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let drawn_at = args.iter().position(|a| a == "--drawn-routes");
    let drawn_routes: Option<PathBuf> = drawn_at.and_then(|i| args.get(i + 1)).map(PathBuf::from);
    if drawn_at.is_some() && drawn_routes.is_none() {
        return Err("--drawn-routes needs a file".into());
    }
    let out: PathBuf = args
        .iter()
        .enumerate()
        .find(|(i, a)| !a.starts_with("--") && drawn_at.is_none_or(|d| *i != d + 1))
        .map_or_else(|| PathBuf::from("maps/niguarda"), |(_, a)| PathBuf::from(a));
    std::fs::create_dir_all(&out)?;
    let world = world();
    world
        .validate()
        .map_err(|issues| format!("generated world is invalid: {issues:?}"))?;
    let grid = rasterize(&world, false);
    save_map(&grid, &out.join("navigability.yaml"), ImageFormat::Png)?;
    save_map(
        &rasterize(&world, true),
        &out.join("localization.yaml"),
        ImageFormat::Png,
    )?;
    let png = std::fs::read(out.join("navigability.png"))?;
    let sha = format!("{:x}", Sha256::digest(&png));
    let header = "#:schema ../../schemas/world.schema.json\n\
        # The simulator's world of the demo site niguarda (synthetic, modelled on the\n\
        # paper's final demo). Generated by `cargo run -p budde-core --example gen_niguarda`.\n\n";
    write(
        &out.join("world.toml"),
        &format!("{header}{}", toml::to_string(&world)?),
    )?;
    println!(
        "wrote {} ({}×{} cells), localization.yaml, world.toml",
        out.join("navigability.yaml").display(),
        grid.width,
        grid.height,
    );
    if let Some(path) = drawn_routes {
        let graph = routes(&sha)?;
        graph.save(&path)?;
        println!(
            "wrote the drawn routes {} ({} nodes, {} edges)",
            path.display(),
            graph.node_count(),
            graph.edge_count()
        );
    }
    Ok(())
}

fn write(path: &Path, text: &str) -> std::io::Result<()> {
    Ok(budde_core::atomic_write::write_atomic(
        path,
        text.as_bytes(),
    )?)
}
