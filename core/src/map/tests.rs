//! Loader tests on small hand-made files: row flip, modes end to end, errors,
//! and hostile bytes.

use std::fs;
use std::path::Path;

use proptest::prelude::*;

use super::*;

const YAML: &str = "image: img.pgm\nresolution: 0.5\norigin: [1.0, -2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

fn write(dir: &Path, name: &str, bytes: &[u8]) {
    fs::write(dir.join(name), bytes).unwrap();
}

#[test]
fn image_row_zero_becomes_the_top_grid_row() {
    let dir = tempfile::tempdir().unwrap();
    // 2×3 image, top row black (occupied), middle 205 (unknown), bottom 254 (free).
    write(
        dir.path(),
        "img.pgm",
        b"P5\n2 3\n255\n\x00\x00\xcd\xcd\xfe\xfe",
    );
    write(dir.path(), "m.yaml", YAML.as_bytes());
    let g = load_map(&dir.path().join("m.yaml")).unwrap();
    assert_eq!((g.width, g.height), (2, 3));
    assert_eq!(g.cells, vec![0, 0, -1, -1, 100, 100]);
    assert_eq!(g.resolution_m, 0.5);
    assert_eq!(g.origin, crate::geom::Pose2::new(1.0, -2.0, 0.0));
    // The bottom-left cell sits at the origin.
    assert_eq!(
        g.world_to_cell(crate::geom::Vec2::new(1.1, -1.9)),
        Some((0, 0))
    );
}

#[test]
fn modes_end_to_end_on_a_png() {
    let dir = tempfile::tempdir().unwrap();
    let mut png_bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut png_bytes, 4, 1);
        enc.set_color(png::ColorType::GrayscaleAlpha);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().unwrap();
        // (gray, alpha): opaque 0, opaque 40, opaque 128, transparent white.
        w.write_image_data(&[0, 255, 40, 255, 128, 255, 255, 0])
            .unwrap();
        w.finish().unwrap();
    }
    write(dir.path(), "img.png", &png_bytes);
    let yaml = YAML.replace("img.pgm", "img.png");
    let load = |mode: &str| {
        write(
            dir.path(),
            "m.yaml",
            format!("{yaml}mode: {mode}\n").as_bytes(),
        );
        load_map(&dir.path().join("m.yaml")).unwrap().cells
    };
    // Trinary averages alpha in (Nav2): black → mean(0, 0, 0, 255) = 63.75 → p = 0.75
    // occupied; 40 → mean 93.75 → p = 0.632 unknown (not occupied, as it would be
    // without an alpha channel); 128 → p = 0.374 unknown; white alpha 0 → mean 191.25
    // → p = 0.25 unknown.
    assert_eq!(load("trinary"), vec![100, -1, -1, -1]);
    // Scale ignores alpha in p: 40 → p = 0.843 occupied; 128 → p = 0.498039 →
    // (0.498039 − 0.196)/(0.65 − 0.196)·100 = 66.528 → 67; not opaque → −1.
    assert_eq!(load("scale"), vec![100, 100, 67, -1]);
    // Raw: the gray value if ≤ 100, else −1; alpha ignored.
    assert_eq!(load("raw"), vec![0, 40, -1, -1]);
}

#[test]
fn negate_end_to_end() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "img.pgm", b"P2 2 1 255 0 254");
    write(
        dir.path(),
        "m.yaml",
        YAML.replace("negate: 0", "negate: true").as_bytes(),
    );
    assert_eq!(
        load_map(&dir.path().join("m.yaml")).unwrap().cells,
        vec![0, 100]
    );
}

#[test]
fn missing_image_names_it() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "m.yaml", YAML.as_bytes());
    let err = load_map(&dir.path().join("m.yaml")).unwrap_err();
    assert_eq!(err.code(), "map::missing-image");
    assert!(err.to_string().contains("img.pgm"), "{err}");
}

#[test]
fn missing_yaml_is_io() {
    let dir = tempfile::tempdir().unwrap();
    let err = load_map(&dir.path().join("none.yaml")).unwrap_err();
    assert_eq!(err.code(), "map::io");
}

#[test]
fn corrupt_and_unsupported_images() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "m.yaml", YAML.as_bytes());
    write(
        dir.path(),
        "img.pgm",
        b"\x89PNG\r\n\x1a\n\x00\x00\x00\x0dIHDRjunk",
    );
    assert_eq!(
        load_map(&dir.path().join("m.yaml")).unwrap_err().code(),
        "map::corrupt-image"
    );
    write(dir.path(), "img.pgm", b"P5 10 10 255\n\x00");
    assert_eq!(
        load_map(&dir.path().join("m.yaml")).unwrap_err().code(),
        "map::corrupt-image"
    );
    write(dir.path(), "img.pgm", b"\xff\xd8\xff\xe0 a jpeg");
    assert_eq!(
        load_map(&dir.path().join("m.yaml")).unwrap_err().code(),
        "map::unsupported-image"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn random_bytes_never_panic(body in proptest::collection::vec(any::<u8>(), 0..512), kind in 0u8..4) {
        let prefix: &[u8] = match kind {
            0 => b"\x89PNG\r\n\x1a\n",
            1 => b"P5",
            2 => b"P2",
            _ => b"",
        };
        let bytes = [prefix, &body].concat();
        // Ok or Err are both fine; a panic fails the test.
        let _ = decode_image(&bytes);
    }

    #[test]
    fn plausible_pgm_headers_never_panic(w in 0u32..64, h in 0u32..64, maxval in 0u32..70000, body in proptest::collection::vec(any::<u8>(), 0..256)) {
        let bytes = [format!("P5\n{w} {h}\n{maxval}\n").into_bytes(), body].concat();
        if let Ok(r) = decode_image(&bytes) {
            prop_assert_eq!(r.pixels.len(), (r.width * r.height) as usize);
        }
    }

    #[test]
    fn truncated_pngs_never_panic(cut in 0usize..200) {
        let mut bytes = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut bytes, 7, 5);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc.write_header().unwrap();
            w.write_image_data(&[99; 7 * 5 * 3]).unwrap();
            w.finish().unwrap();
        }
        bytes.truncate(cut.min(bytes.len()));
        let _ = decode_image(&bytes);
    }
}
