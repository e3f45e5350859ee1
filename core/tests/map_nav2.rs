//! Conformance of `core::map` with Nav2's map_server (docs/design.md §3 "Maps") on every
//! file of `tests/interop/nav2/`. Expected values come from the files' own
//! bytes, read here independently of the decoder, and from Nav2's own test
//! (nav2_map_server/test/test_constants.cpp).

#![allow(clippy::unwrap_used)] // tests fail loudly by design

use std::collections::BTreeSet;
use std::path::PathBuf;

use budde_core::geom::Vec2;
use budde_core::map::{ImageFormat, MapError, load_map, save_map};

/// The Nav2 sample files kept in the repository (`tests/interop/nav2/`).
fn nav2_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/interop/nav2")
}

/// A minimal independent P5 reader: (width, height, top-first pixels).
fn read_pgm(name: &str) -> (u32, u32, Vec<u8>) {
    let bytes = std::fs::read(nav2_dir().join(name)).unwrap();
    let mut tokens = Vec::new();
    let mut i = 0;
    while tokens.len() < 4 {
        if bytes[i] == b'#' {
            while bytes[i] != b'\n' {
                i += 1;
            }
        } else if bytes[i].is_ascii_whitespace() {
            i += 1;
        } else {
            let start = i;
            while !bytes[i].is_ascii_whitespace() {
                i += 1;
            }
            tokens.push(String::from_utf8(bytes[start..i].to_vec()).unwrap());
        }
    }
    assert_eq!(tokens[0], "P5");
    assert_eq!(tokens[3], "255");
    let (w, h): (u32, u32) = (tokens[1].parse().unwrap(), tokens[2].parse().unwrap());
    let pixels = bytes[i + 1..].to_vec();
    assert_eq!(pixels.len(), (w * h) as usize);
    (w, h, pixels)
}

/// Grid cell of the first image pixel with gray `g`: image row r is grid row h − 1 − r.
fn first_pixel(w: u32, h: u32, pixels: &[u8], g: u8) -> (u32, u32) {
    let i = pixels.iter().position(|&p| p == g).unwrap() as u32;
    (i % w, h - 1 - i / w)
}

fn count(pixels: &[u8], grays: &[u8]) -> usize {
    pixels.iter().filter(|p| grays.contains(p)).count()
}

#[test]
fn every_sample_file_is_covered() {
    let names: BTreeSet<String> = std::fs::read_dir(nav2_dir())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let maps: BTreeSet<&str> = names
        .iter()
        .filter(|n| n.ends_with(".yaml") || n.ends_with(".pgm") || n.ends_with(".png"))
        .map(String::as_str)
        .collect();
    // The map files tested below; route graphs (*.geojson) and README.md belong to
    // the planning module. A new map sample makes this fail until it is tested.
    let tested: BTreeSet<&str> = [
        "depot.yaml",
        "depot.pgm",
        "warehouse.yaml",
        "warehouse.pgm",
        "testmap.yaml",
        "testmap.png",
        "invalid_image.yaml",
    ]
    .into();
    assert_eq!(maps, tested);
}

#[test]
fn depot_loads_like_nav2() {
    let (w, h, px) = read_pgm("depot.pgm");
    assert_eq!((w, h), (604, 307));
    let g = load_map(&nav2_dir().join("depot.yaml")).unwrap();
    assert_eq!((g.width, g.height), (w, h));
    assert_eq!(g.resolution_m, 0.05);
    assert_eq!(
        (g.origin.x_m, g.origin.y_m, g.origin.yaw_rad),
        (0.0, 0.0, 0.0)
    );
    let occupied = first_pixel(w, h, &px, 0);
    let free = first_pixel(w, h, &px, 254);
    let gray205 = first_pixel(w, h, &px, 205);
    assert_eq!(g.get(occupied.0, occupied.1), Some(100));
    assert_eq!(g.get(free.0, free.1), Some(0));
    // depot.yaml has free_thresh 0.25: 205 (p = 0.196) is below it, so Nav2 loads
    // the depot's gray cells as free. The depot therefore has no unknown cells.
    assert_eq!(g.get(gray205.0, gray205.1), Some(0));
    assert_eq!(
        g.cells.iter().filter(|&&v| v == 100).count(),
        count(&px, &[0])
    );
    assert_eq!(
        g.cells.iter().filter(|&&v| v == 0).count(),
        count(&px, &[205, 254])
    );
    assert_eq!(g.cells.iter().filter(|&&v| v == 100).count(), 5947);
    assert!(g.cells.iter().all(|&v| v == 0 || v == 100));
}

#[test]
fn warehouse_loads_like_nav2() {
    let (w, h, px) = read_pgm("warehouse.pgm");
    assert_eq!((w, h), (1006, 1674));
    let g = load_map(&nav2_dir().join("warehouse.yaml")).unwrap();
    assert_eq!((g.width, g.height), (w, h));
    assert_eq!(g.resolution_m, 0.03);
    assert_eq!(
        (g.origin.x_m, g.origin.y_m, g.origin.yaw_rad),
        (-15.1, -25.0, 0.0)
    );
    for (gray, value) in [(0u8, 100i8), (254, 0), (255, 0), (205, -1)] {
        let (x, y) = first_pixel(w, h, &px, gray);
        assert_eq!(g.get(x, y), Some(value), "first pixel of gray {gray}");
        // The last one too: checks the flip over the whole height.
        let i = px.iter().rposition(|&p| p == gray).unwrap() as u32;
        assert_eq!(
            g.get(i % w, h - 1 - i / w),
            Some(value),
            "last pixel of gray {gray}"
        );
    }
    // Every cell, by class, against the raw bytes (free_thresh 0.1: 205 is unknown).
    assert_eq!(
        g.cells.iter().filter(|&&v| v == -1).count(),
        count(&px, &[205])
    );
    assert_eq!(
        g.cells.iter().filter(|&&v| v == 0).count(),
        count(&px, &[254, 255])
    );
    assert_eq!(
        g.cells.iter().filter(|&&v| v == 100).count(),
        count(&px, &[0])
    );
    assert_eq!(g.width_m(), 1006.0 * 0.03);
    // The map frame's origin (0, 0) is 15.1 m / 0.03 = cell 503, 25 m / 0.03 = cell 833.
    assert_eq!(g.world_to_cell(Vec2::new(0.001, 0.001)), Some((503, 833)));
}

/// Nav2's expected content for testmap.png (test_constants.cpp), bottom row first.
#[rustfmt::skip]
const NAV2_TESTMAP: [i8; 100] = [
    0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    100, 100, 100, 100, 0, 0, 100, 100, 100, 0,
    100, 100, 100, 100, 0, 0, 100, 100, 100, 0,
    100, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    100, 0, 0, 0, 0, 0, 0, 0, 0, 0,
    100, 0, 0, 0, 0, 0, 100, 100, 0, 0,
    100, 0, 0, 0, 0, 0, 100, 100, 0, 0,
    100, 0, 0, 0, 0, 0, 100, 100, 0, 0,
    100, 0, 0, 0, 0, 0, 100, 100, 0, 0,
    100, 0, 0, 0, 0, 0, 0, 0, 0, 0,
];

#[test]
fn testmap_matches_nav2_map_server_test() {
    let g = load_map(&nav2_dir().join("testmap.yaml")).unwrap();
    assert_eq!((g.width, g.height), (10, 10));
    assert_eq!(g.resolution_m, 0.1);
    assert_eq!(
        (g.origin.x_m, g.origin.y_m, g.origin.yaw_rad),
        (2.0, 3.0, 1.0)
    );
    assert_eq!(g.cells, NAV2_TESTMAP);
    // Yaw 1.0 rad: cell (0, 0)'s centre is origin + R(1.0)·(0.05, 0.05), by hand;
    // tolerance 1e-12 m (a few ulps of the rotation).
    let (s, c) = 1.0f64.sin_cos();
    let expected = Vec2::new(2.0 + 0.05 * c - 0.05 * s, 3.0 + 0.05 * s + 0.05 * c);
    assert!((g.cell_center(0, 0) - expected).norm() < 1e-12);
    // Cell (9, 0) is 0.9 m along the rotated x axis.
    let far = Vec2::new(2.0 + 0.95 * c - 0.05 * s, 3.0 + 0.95 * s + 0.05 * c);
    assert_eq!(g.world_to_cell(far), Some((9, 0)));
    // Ignoring the yaw (as Nav2's costmaps do), (2.95, 3.05) would be cell (9, 0);
    // with it, the point lies off the rotated map.
    assert_eq!(g.world_to_cell(Vec2::new(2.95, 3.05)), None);
}

#[test]
fn invalid_image_yaml_fails_with_missing_image() {
    let err = load_map(&nav2_dir().join("invalid_image.yaml")).unwrap_err();
    assert_eq!(err.code(), "map::missing-image");
    match &err {
        MapError::MissingImage { image_path, .. } => {
            assert_eq!(image_path.file_name().unwrap(), "invalid.png");
        }
        other => panic!("expected MissingImage, got {other}"),
    }
    assert!(err.to_string().contains("invalid.png"), "{err}");
}

#[test]
fn nav2_maps_round_trip_through_save() {
    let dir = tempfile::tempdir().unwrap();
    for (name, format) in [
        ("depot", ImageFormat::Pgm),
        ("warehouse", ImageFormat::Png),
        ("testmap", ImageFormat::Pgm),
    ] {
        let g = load_map(&nav2_dir().join(format!("{name}.yaml"))).unwrap();
        let out = dir.path().join(format!("{name}.yaml"));
        save_map(&g, &out, format).unwrap();
        assert_eq!(load_map(&out).unwrap(), g, "{name}");
    }
}
