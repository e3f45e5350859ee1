//! Tests of the floor generator: they read back the written files and measure
//! the map itself (docs/floor-generator.md, "What the tests check").
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a panic is the failure report

use std::collections::{HashSet, VecDeque};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::geom::Vec2;
use crate::map::{OCC_GRID_FREE, load_map};
use crate::sim::{World, WorldConfig};

const RES: f64 = 0.05;

fn is_free(g: &OccupancyGrid, x: i64, y: i64) -> bool {
    x >= 0
        && y >= 0
        && x < i64::from(g.width)
        && y < i64::from(g.height)
        && g.cells[(y * i64::from(g.width) + x) as usize] == OCC_GRID_FREE
}

fn value(g: &OccupancyGrid, x: i64, y: i64) -> Option<i8> {
    (x >= 0 && y >= 0 && x < i64::from(g.width) && y < i64::from(g.height))
        .then(|| g.cells[(y * i64::from(g.width) + x) as usize])
}

/// The cell under a map-frame point (the generated maps have yaw 0).
fn cell_of(g: &OccupancyGrid, p: [f64; 2]) -> (i64, i64) {
    (
        ((p[0] - g.origin.x_m) / g.resolution_m).floor() as i64,
        ((p[1] - g.origin.y_m) / g.resolution_m).floor() as i64,
    )
}

/// Whether every cell whose square comes closer than `r` to `p` is free (metres).
fn disc_free(g: &OccupancyGrid, p: [f64; 2], r: f64) -> bool {
    let res = g.resolution_m;
    let lx = (p[0] - g.origin.x_m) / res;
    let ly = (p[1] - g.origin.y_m) / res;
    let rc = r / res;
    for y in (ly - rc).floor() as i64 - 1..=(ly + rc).ceil() as i64 + 1 {
        for x in (lx - rc).floor() as i64 - 1..=(lx + rc).ceil() as i64 + 1 {
            let dx = (x as f64 - lx).max(lx - (x as f64 + 1.0)).max(0.0);
            let dy = (y as f64 - ly).max(ly - (y as f64 + 1.0)).max(0.0);
            if dx * dx + dy * dy < rc * rc && !is_free(g, x, y) {
                return false;
            }
        }
    }
    true
}

/// Cells whose centre is at least `r` from every non-free cell, by stamping a
/// disc around each non-free cell that borders free floor.
fn passable(g: &OccupancyGrid, r: f64) -> Vec<bool> {
    let (w, h) = (i64::from(g.width), i64::from(g.height));
    let mut ok: Vec<bool> = g.cells.iter().map(|&c| c == OCC_GRID_FREE).collect();
    let rc = r / g.resolution_m;
    let k = rc.ceil() as i64 + 1;
    let mut stencil = Vec::new();
    for dy in -k..=k {
        for dx in -k..=k {
            // Distance from a cell centre at offset (dx, dy) to the obstacle's square.
            let ex = (dx.abs() as f64 - 0.5).max(0.0);
            let ey = (dy.abs() as f64 - 0.5).max(0.0);
            if ex * ex + ey * ey < rc * rc {
                stencil.push((dx, dy));
            }
        }
    }
    for y in 0..h {
        for x in 0..w {
            if is_free(g, x, y) {
                continue;
            }
            let borders = [(1, 0), (-1, 0), (0, 1), (0, -1)]
                .iter()
                .any(|(dx, dy)| is_free(g, x + dx, y + dy));
            if !borders {
                continue;
            }
            for (dx, dy) in &stencil {
                let (nx, ny) = (x + dx, y + dy);
                if nx >= 0 && ny >= 0 && nx < w && ny < h {
                    ok[(ny * w + nx) as usize] = false;
                }
            }
        }
    }
    ok
}

fn bfs(g: &OccupancyGrid, ok: &[bool], start: (i64, i64)) -> Vec<bool> {
    let w = i64::from(g.width);
    let h = i64::from(g.height);
    let mut seen = vec![false; ok.len()];
    let idx = |x: i64, y: i64| (y * w + x) as usize;
    if !ok[idx(start.0, start.1)] {
        return seen;
    }
    seen[idx(start.0, start.1)] = true;
    let mut q = VecDeque::from([start]);
    while let Some((x, y)) = q.pop_front() {
        for (nx, ny) in [(x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)] {
            if nx >= 0 && ny >= 0 && nx < w && ny < h && ok[idx(nx, ny)] && !seen[idx(nx, ny)] {
                seen[idx(nx, ny)] = true;
                q.push_back((nx, ny));
            }
        }
    }
    seen
}

/// Length of the run of free cells through `(x, y)` along `(dx, dy)`, and
/// the values just past both ends.
fn free_run(g: &OccupancyGrid, x: i64, y: i64, dx: i64, dy: i64) -> (i64, Option<i8>, Option<i8>) {
    if !is_free(g, x, y) {
        return (0, value(g, x, y), value(g, x, y));
    }
    let mut a = 0;
    while is_free(g, x - (a + 1) * dx, y - (a + 1) * dy) {
        a += 1;
    }
    let mut b = 0;
    while is_free(g, x + (b + 1) * dx, y + (b + 1) * dy) {
        b += 1;
    }
    (
        a + b + 1,
        value(g, x - (a + 1) * dx, y - (a + 1) * dy),
        value(g, x + (b + 1) * dx, y + (b + 1) * dy),
    )
}

/// Measures every corridor's clear width across its centreline on the map,
/// away from junctions, doorways and waiting areas; returns how many
/// stations were measured.
fn check_corridor_widths(f: &GeneratedFloor, g: &OccupancyGrid) -> usize {
    let l = &f.layout;
    let mut measured = 0;
    for (ci, c) in l.corridors.iter().enumerate() {
        assert!(
            (1.8 - 1e-9..=4.0 + 1e-9).contains(&c.width_m),
            "corridor {ci} width {}",
            c.width_m
        );
        let (lo, hi) = if c.along_x {
            (c.area.min[0], c.area.max[0])
        } else {
            (c.area.min[1], c.area.max[1])
        };
        let mid = if c.along_x {
            0.5 * (c.area.min[1] + c.area.max[1])
        } else {
            0.5 * (c.area.min[0] + c.area.max[0])
        };
        let mut s = lo + 0.5 * RES;
        while s < hi {
            let p = if c.along_x { [s, mid] } else { [mid, s] };
            s += 0.25;
            // The cross-section through p, 0.5 m past both walls.
            let cross = if c.along_x {
                Area {
                    min: [p[0] - 0.05, c.area.min[1] - 0.5],
                    max: [p[0] + 0.05, c.area.max[1] + 0.5],
                }
            } else {
                Area {
                    min: [c.area.min[0] - 0.5, p[1] - 0.05],
                    max: [c.area.max[0] + 0.5, p[1] + 0.05],
                }
            };
            let meets = |a: &Area| {
                a.min[0] < cross.max[0]
                    && cross.min[0] < a.max[0]
                    && a.min[1] < cross.max[1]
                    && cross.min[1] < a.max[1]
            };
            let near_other = l
                .corridors
                .iter()
                .enumerate()
                .any(|(j, o)| j != ci && meets(&o.area));
            let near_opening = l.doorways.iter().any(|d| meets(&d.area))
                || l.waiting_areas.iter().any(meets)
                || l.entrance.as_ref().is_some_and(|e| meets(&e.area));
            if near_other || near_opening {
                continue;
            }
            let (x, y) = cell_of(g, p);
            let (dx, dy) = if c.along_x { (0, 1) } else { (1, 0) };
            let (run, a, b) = free_run(g, x, y, dx, dy);
            let width = run as f64 * RES;
            assert!(
                (width - c.width_m).abs() < 1e-6,
                "seed {}: corridor {ci} at {p:?} measures {width} m, planned {}",
                f.seed,
                c.width_m
            );
            assert_eq!(
                (a, b),
                (Some(100), Some(100)),
                "walls on both sides at {p:?}"
            );
            measured += 1;
        }
    }
    measured
}

/// Scans across every doorway along its wall: the clear width between the
/// jambs, and jambs of wall on both sides.
fn check_doorways(f: &GeneratedFloor, g: &OccupancyGrid) {
    for (k, d) in f.layout.doorways.iter().enumerate() {
        let c = [
            0.5 * (d.area.min[0] + d.area.max[0]),
            0.5 * (d.area.min[1] + d.area.max[1]),
        ];
        let (x, y) = cell_of(g, c);
        let (dx, dy) = if d.along_x { (1, 0) } else { (0, 1) };
        let (run, a, b) = free_run(g, x, y, dx, dy);
        let width = run as f64 * RES;
        assert!(
            (0.9 - 1e-9..=1.6 + 1e-9).contains(&width),
            "seed {}: doorway {k} clear width {width}",
            f.seed
        );
        assert!(
            (width - d.clear_width_m).abs() < 1e-6,
            "doorway {k}: {width} vs {}",
            d.clear_width_m
        );
        assert_eq!((a, b), (Some(100), Some(100)), "doorway {k} jambs");
    }
}

/// No wall is thinner than 0.1 m: no single non-free cell between two free
/// cells along a row or a column.
fn check_wall_thickness(g: &OccupancyGrid) {
    let (w, h) = (i64::from(g.width), i64::from(g.height));
    for y in 0..h {
        for x in 1..w - 1 {
            if !is_free(g, x, y) {
                assert!(
                    !(is_free(g, x - 1, y) && is_free(g, x + 1, y)),
                    "1-cell wall at ({x}, {y})"
                );
                assert!(
                    !(y > 0 && y < h - 1 && is_free(g, x, y - 1) && is_free(g, x, y + 1)),
                    "1-cell wall at ({x}, {y})"
                );
            }
        }
    }
}

fn heading(p: &Poi) -> [f64; 2] {
    let a = p.yaw_deg.to_radians();
    [a.cos(), a.sin()]
}

fn check_pois(f: &GeneratedFloor, g: &OccupancyGrid, pois: &[Poi]) {
    assert!(
        (5..=8).contains(&pois.len()),
        "seed {}: {} POIs",
        f.seed,
        pois.len()
    );
    assert_eq!(pois[0].name, "entrance");
    assert!(
        pois.iter().any(|p| p.name == "reception"),
        "seed {}",
        f.seed
    );
    let names: HashSet<&str> = pois.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names.len(), pois.len(), "unique names");
    for p in pois {
        let at = [p.x_m, p.y_m];
        assert!(
            disc_free(g, at, 0.6),
            "seed {}: {} footprint + 0.3 m",
            f.seed,
            p.name
        );
        let h = heading(p);
        let user = [p.x_m - 1.5 * h[0], p.y_m - 1.5 * h[1]];
        assert!(
            disc_free(g, user, 0.3),
            "seed {}: user behind {}",
            f.seed,
            p.name
        );
        for k in 1..=6 {
            let s = 1.5 * f64::from(k) / 6.0;
            assert!(disc_free(g, [p.x_m - s * h[0], p.y_m - s * h[1]], 0.3));
        }
    }
    // Reachability of every POI from the entrance for the robot's disc plus 0.05 m.
    let ok = passable(g, 0.35);
    let seen = bfs(g, &ok, cell_of(g, [pois[0].x_m, pois[0].y_m]));
    for p in pois {
        let (x, y) = cell_of(g, [p.x_m, p.y_m]);
        assert!(
            seen[(y * i64::from(g.width) + x) as usize],
            "seed {}: {} not reachable for a 0.6 m disc",
            f.seed,
            p.name
        );
    }
}

fn check_hints(f: &GeneratedFloor, g: &OccupancyGrid, pois: &[Poi], hints: &[RouteHint]) {
    let n = pois.len();
    assert_eq!(hints.len(), n * (n - 1), "a hint for every ordered pair");
    let mask = Mask::of_grid(g);
    let to_cells = |p: [f64; 2]| {
        [
            (p[0] - g.origin.x_m) / g.resolution_m,
            (p[1] - g.origin.y_m) / g.resolution_m,
        ]
    };
    for h in hints {
        let from = pois.iter().find(|p| p.name == h.from).unwrap();
        let to = pois.iter().find(|p| p.name == h.to).unwrap();
        assert_eq!(h.waypoints.first(), Some(&[from.x_m, from.y_m]));
        assert_eq!(h.waypoints.last(), Some(&[to.x_m, to.y_m]));
        let mut length = 0.0;
        for w in h.waypoints.windows(2) {
            let (a, b) = (w[0], w[1]);
            assert!(
                a[0] == b[0] || a[1] == b[1],
                "seed {}: {a:?} → {b:?} not axis-aligned",
                f.seed
            );
            assert!(
                mask.capsule_free(to_cells(a), to_cells(b), 0.3 / g.resolution_m),
                "seed {}: {} → {}: {a:?} → {b:?} leaves the floor",
                f.seed,
                h.from,
                h.to
            );
            length += (b[0] - a[0]).abs() + (b[1] - a[1]).abs();
        }
        assert!(
            (length - h.length_m).abs() < 1e-3,
            "length {length} vs {}",
            h.length_m
        );
        let back = hints
            .iter()
            .find(|r| r.from == h.to && r.to == h.from)
            .unwrap();
        assert!(
            (back.length_m - h.length_m).abs() < 1e-3,
            "both ways equally long"
        );
    }
}

fn check_doors(f: &GeneratedFloor, g: &OccupancyGrid) {
    assert!(
        f.doors.len() >= 2,
        "seed {}: entrance and a corridor door",
        f.seed
    );
    for d in &f.doors {
        let mid = [0.5 * (d.a[0] + d.b[0]), 0.5 * (d.a[1] + d.b[1])];
        let (x, y) = cell_of(g, mid);
        // The door line spans the opening: free across, wall (or the outside) past both ends.
        let along_x = d.a[1] == d.b[1];
        let (dx, dy) = if along_x { (1, 0) } else { (0, 1) };
        let (run, a, b) = free_run(g, x, y, dx, dy);
        let len = (d.b[0] - d.a[0]).abs() + (d.b[1] - d.a[1]).abs();
        assert!(
            (run as f64 * RES - len).abs() < 1e-6,
            "{}: {run} cells for {len} m",
            d.name
        );
        assert_eq!((a, b), (Some(100), Some(100)), "{}", d.name);
    }
}

fn check_header(yaml: &str, pgm: &[u8], g: &OccupancyGrid) {
    for key in [
        "mode: trinary",
        "resolution: 0.05",
        "negate: 0",
        "occupied_thresh: 0.65",
        "free_thresh: 0.196",
    ] {
        assert!(yaml.contains(key), "{key} in {yaml}");
    }
    assert!(g.origin.x_m < 0.0 && g.origin.y_m < 0.0 && g.origin.yaw_rad == 0.0);
    let header = format!("P5\n{} {}\n255\n", g.width, g.height);
    assert!(pgm.starts_with(header.as_bytes()));
    let px = &pgm[header.len()..];
    assert_eq!(px.len(), g.cells.len());
    assert!(px.iter().all(|v| [0u8, 205, 254].contains(v)));
    // Unknown all around, and the outside of the building too.
    assert_eq!(px[0], 205);
    assert_eq!(px[px.len() - 1], 205);
    let counts = |v: u8| px.iter().filter(|&&p| p == v).count();
    assert!(counts(254) > 0 && counts(0) > 0 && counts(205) > 0);
}

#[test]
fn same_seed_same_bytes_other_seed_other_floor() {
    let params = FloorParams::default();
    let (d1, d2, d3) = (
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
        tempfile::tempdir().unwrap(),
    );
    let files1 = generate(11, &params).write(d1.path(), "floor").unwrap();
    let files2 = generate(11, &params).write(d2.path(), "floor").unwrap();
    let files3 = generate(12, &params).write(d3.path(), "floor").unwrap();
    for (a, (b, c)) in files1
        .all()
        .iter()
        .zip(files2.all().iter().zip(files3.all()))
    {
        let (x, y) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
        assert!(!x.is_empty(), "{}", a.display());
        assert_eq!(x, y, "{} differs between runs", a.display());
        if a.extension().is_some_and(|e| e == "pgm") {
            assert_ne!(
                x,
                std::fs::read(c).unwrap(),
                "seeds 11 and 12 give the same map"
            );
        }
    }
}

#[test]
fn fifty_floors_keep_their_properties() {
    let params = FloorParams::default();
    let dir = tempfile::tempdir().unwrap();
    let mut stations = 0;
    for seed in 0..50u64 {
        let f = generate(seed, &params);
        let sub = dir.path().join(format!("s{seed}"));
        let files = f.write(&sub, "floor").unwrap();
        let g = load_map(&files.map_yaml).unwrap();
        assert_eq!(
            g, f.grid,
            "seed {seed}: the map round-trips through load_map"
        );
        let yaml = std::fs::read_to_string(&files.map_yaml).unwrap();
        check_header(&yaml, &std::fs::read(&files.map_image).unwrap(), &g);
        let b = f.layout.building.unwrap();
        let (bw, bh) = (b.max[0] - b.min[0], b.max[1] - b.min[1]);
        assert!((40.0 - 1e-9..=100.0 + 1e-9).contains(&bw), "width {bw}");
        assert!((30.0 - 1e-9..=70.0 + 1e-9).contains(&bh), "depth {bh}");
        assert!(f.layout.interior_wall_m >= 0.1 - 1e-9);
        stations += check_corridor_widths(&f, &g);
        check_doorways(&f, &g);
        check_wall_thickness(&g);
        let pois: Vec<Poi> =
            serde_json::from_str(&std::fs::read_to_string(&files.pois).unwrap()).unwrap();
        assert_eq!(pois, f.pois);
        check_pois(&f, &g, &pois);
        let hints: Vec<RouteHint> =
            serde_json::from_str(&std::fs::read_to_string(&files.route_hints).unwrap()).unwrap();
        check_hints(&f, &g, &pois, &hints);
        check_doors(&f, &g);
        assert!(!f.crowd.flows.is_empty() || !f.crowd.wanderers.is_empty());
    }
    assert!(
        stations > 50 * 100,
        "only {stations} corridor stations measured"
    );
}

#[test]
fn every_seen_free_cell_is_connected_to_the_entrance() {
    for seed in [3u64, 4] {
        let f = generate(seed, &FloorParams::default());
        let g = &f.grid;
        let ok: Vec<bool> = g.cells.iter().map(|&c| c == OCC_GRID_FREE).collect();
        let seen = bfs(g, &ok, cell_of(g, [f.pois[0].x_m, f.pois[0].y_m]));
        assert_eq!(ok, seen, "seed {seed}");
    }
}

#[test]
fn world_file_of_a_floor_parses_and_matches_the_map() {
    let f = generate(5, &FloorParams::default());
    let text = f.world_toml("gen").unwrap();
    let config = WorldConfig::from_toml_str(&text).unwrap();
    assert_eq!(config.doors.len(), f.doors.len());
    assert_eq!(config.crowd, f.crowd);
    // The doors stand closed in a fresh world; the map has them open.
    let mut walls_only = config.clone();
    walls_only.doors.clear();
    let world = World::from_config(&walls_only).unwrap();
    let g = &f.grid;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    // Occupancy at random cell centres and near their corners.
    let mut occupied_seen = 0;
    for _ in 0..20_000 {
        let (x, y) = (rng.random_range(0..g.width), rng.random_range(0..g.height));
        let occ = g.get(x, y).unwrap() >= 65;
        occupied_seen += usize::from(occ);
        let c = g.cell_center(x, y);
        for off in [[0.0, 0.0], [0.02, 0.02], [-0.02, 0.015], [0.015, -0.02]] {
            let p = c + Vec2::new(off[0], off[1]);
            assert_eq!(world.is_blocked_2d(p, 0.0), occ, "cell ({x}, {y}) at {p:?}");
        }
    }
    assert!(occupied_seen > 100);
    check_rays(&world, g, &mut rng, 1500);
}

/// The first occupied cell along a ray through the grid (cell-exact
/// traversal), as a distance from `p`.
fn grid_ray(g: &OccupancyGrid, p: Vec2, d: Vec2, max: f64) -> Option<f64> {
    let res = g.resolution_m;
    let lx = (p.x - g.origin.x_m) / res;
    let ly = (p.y - g.origin.y_m) / res;
    let (mut x, mut y) = (lx.floor() as i64, ly.floor() as i64);
    let step_x = if d.x > 0.0 { 1 } else { -1 };
    let step_y = if d.y > 0.0 { 1 } else { -1 };
    let next = |l: f64, c: i64, s: i64, dv: f64| {
        if dv == 0.0 {
            f64::INFINITY
        } else {
            let b = if s > 0 { c as f64 + 1.0 } else { c as f64 };
            (b - l) / dv
        }
    };
    let (mut tx, mut ty) = (next(lx, x, step_x, d.x), next(ly, y, step_y, d.y));
    let (dtx, dty) = (1.0 / d.x.abs(), 1.0 / d.y.abs());
    let max_c = max / res;
    loop {
        let t = if tx < ty {
            x += step_x;
            let t = tx;
            tx += dtx;
            t
        } else {
            y += step_y;
            let t = ty;
            ty += dty;
            t
        };
        if t > max_c {
            return None;
        }
        if value(g, x, y).is_some_and(|v| v >= 65) {
            return Some(t * res);
        }
    }
}

fn check_rays(world: &World, g: &OccupancyGrid, rng: &mut ChaCha8Rng, n: usize) {
    let free: Vec<(u32, u32)> = (0..g.height)
        .flat_map(|y| (0..g.width).map(move |x| (x, y)))
        .filter(|&(x, y)| g.get(x, y) == Some(OCC_GRID_FREE))
        .collect();
    let mut hits = 0;
    for _ in 0..n {
        let (x, y) = free[rng.random_range(0..free.len())];
        let p = g.cell_center(x, y)
            + Vec2::new(rng.random_range(-0.02..0.02), rng.random_range(-0.02..0.02));
        let a: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let d = Vec2::new(a.cos(), a.sin());
        let expect = grid_ray(g, p, d, 25.0);
        let got = world
            .raycast([p.x, p.y, 1.0], [d.x, d.y, 0.0], 25.0, &[])
            .map(|h| h.range_m);
        match (expect, got) {
            (Some(e), Some(r)) => {
                assert!(
                    (e - r).abs() < 1e-6,
                    "ray from {p:?} at {a}: grid {e}, world {r}"
                );
                hits += 1;
            }
            (None, None) => {}
            other => panic!("ray from {p:?} at {a}: {other:?}"),
        }
    }
    assert!(hits > n / 2, "{hits} hits");
}

#[test]
fn world_from_a_rotated_hand_made_map_matches_cell_by_cell() {
    // Random blobs, single cells and squares on a grid rotated by 0.7 rad.
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let (w, h) = (41u32, 29u32);
    let mut g = OccupancyGrid::filled(w, h, 0.1, Pose2::new(-3.2, 1.7, 0.7), 0);
    for c in g.cells.iter_mut() {
        *c = match rng.random_range(0..10) {
            0..=2 => 100,
            3 => -1,
            4 => 70,
            5 => 50,
            _ => 0,
        };
    }
    for (x, y) in [(2, 2), (3, 3)] {
        g.set(x, y, 100);
    }
    for y in 10..14 {
        for x in 20..24 {
            g.set(x, y, 100); // a 4 × 4 square block
        }
    }
    let text = world_toml_from_map(&g, "hand \"made\"");
    let config = WorldConfig::from_toml_str(&text).unwrap();
    assert_eq!(config.name, "hand \"made\"");
    assert!(
        config
            .walls
            .iter()
            .all(|w| w.height_m == WORLD_WALL_HEIGHT_M)
    );
    let world = World::from_config(&config).unwrap();
    for y in 0..h {
        for x in 0..w {
            let occ = g.get(x, y).unwrap() >= 65;
            let c = g.cell_center(x, y);
            for off in [[0.0, 0.0], [0.045, 0.045], [-0.045, 0.04], [0.04, -0.045]] {
                let local = Vec2::new(off[0], off[1]);
                let p = c + nalgebra::Rotation2::new(0.7) * local;
                if world.is_blocked_2d(p, 0.0) != occ {
                    let near: Vec<_> = config
                        .walls
                        .iter()
                        .filter(|w| {
                            let m = Vec2::new(
                                0.5 * (w.polyline[0][0] + w.polyline[1][0]),
                                0.5 * (w.polyline[0][1] + w.polyline[1][1]),
                            );
                            (m - p).norm() < 0.6
                        })
                        .collect();
                    let mut cells = Vec::new();
                    for yy in y.saturating_sub(2)..(y + 3).min(h) {
                        for xx in x.saturating_sub(2)..(x + 3).min(w) {
                            cells.push(((xx, yy), g.get(xx, yy)));
                        }
                    }
                    panic!(
                        "cell ({x}, {y}) at {p:?} off {off:?}: map {occ}; walls near: {near:?}; cells {cells:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn the_commented_examples_are_valid_when_uncommented() {
    let g = OccupancyGrid::filled(4, 4, 0.05, Pose2::new(-1.0, -1.0, 0.0), 0);
    let text = world_toml_from_map(&g, "empty");
    assert!(text.starts_with("#:schema "));
    assert!(text.contains("# [[doors]]") && text.contains("# [[crowd.flows]]"));
    let empty = WorldConfig::from_toml_str(&text).unwrap();
    assert!(empty.walls.is_empty() && empty.doors.is_empty());
    let uncommented: String = text
        .lines()
        .map(|l| match l.strip_prefix("# ") {
            Some(rest) if rest.starts_with('[') || rest.contains(" = ") => rest,
            _ => l,
        })
        .collect::<Vec<_>>()
        .join("\n");
    let config = WorldConfig::from_toml_str(&uncommented).unwrap();
    assert_eq!(config.doors.len(), 1);
    assert_eq!(config.crowd.flows.len(), 1);
    assert_eq!(config.crowd.wanderers.len(), 1);
}

#[test]
fn localization_map_keeps_what_the_lidar_sees() {
    let f = generate(2, &FloorParams::default());
    let loc = localization_grid_from_map(&f.grid);
    assert_eq!(
        (loc.width, loc.height, loc.origin),
        (f.grid.width, f.grid.height, f.grid.origin)
    );
    let mut unknown = 0;
    for (a, b) in f.grid.cells.iter().zip(&loc.cells) {
        match *a {
            100 => assert_eq!(*b, 100),
            -1 => {
                unknown += 1;
                assert_eq!(*b, 0);
            }
            _ => assert_eq!(*b, 0),
        }
    }
    assert!(unknown > 0);
    // The stack builds its likelihood field from the pair, and the file reloads unchanged.
    crate::stack::SiteMaps::new(f.grid.clone(), Some(&loc)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let files = f.write(dir.path(), "site").unwrap();
    assert_eq!(load_map(&files.localization_yaml).unwrap(), loc);
}

#[test]
fn bad_names_are_refused_and_nothing_is_written() {
    let f = generate(1, &FloorParams::default());
    let dir = tempfile::tempdir().unwrap();
    for name in ["", "../x", "a b", ".hidden"] {
        assert!(
            matches!(f.write(dir.path(), name), Err(FloorError::Name(_))),
            "{name:?}"
        );
    }
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
