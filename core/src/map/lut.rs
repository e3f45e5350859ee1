//! The fast path of `load_map` (docs/design.md §3 "Maps"): a map image whose samples are
//! single bytes (8-bit gray PNG, with or without alpha, after the png crate's
//! EXPAND; binary PGM with maxval ≤ 255) goes straight from the decoded bytes
//! to cells through a table of every possible sample value.
//!
//! The table is filled by the same [`PixelRule::cell_value`] on the same
//! quanta that [`decode_image`](super::decode_image) would produce, so the
//! cells are identical to the general path; it only skips the 8-bytes-a-pixel
//! RGBA raster in between, which cost ~40 ms on a 3000 × 2000 map. Anything
//! else returns `None` and takes the general path.

use super::image::{DecodeError, QUANTUM_MAX};
use super::meta::MapMeta;
use super::pixel::PixelRule;
use std::io::Cursor;

/// Width, height and cells (y = 0 the image's bottom row) of a map image.
pub(super) type Cells = (u32, u32, Vec<i8>);

/// The cells of `bytes` when its samples are single bytes; `None` when the
/// general path must decode it (other formats, or anything it should report).
pub(super) fn byte_sample_cells(
    bytes: &[u8],
    meta: &MapMeta,
) -> Option<Result<Cells, DecodeError>> {
    const PNG_MAGIC: &[u8] = b"\x89PNG\r\n\x1a\n";
    if bytes.starts_with(PNG_MAGIC) {
        gray_png(bytes, meta)
    } else if bytes.starts_with(b"P5") {
        binary_pgm(bytes, meta).map(Ok)
    } else {
        None
    }
}

/// Scales an 8-bit sample to a quantum exactly as GraphicsMagick does (×257).
fn q8(v: u8) -> u16 {
    u16::from(v) * 257
}

fn gray_png(bytes: &[u8], meta: &MapMeta) -> Option<Result<Cells, DecodeError>> {
    let corrupt = |e: png::DecodingError| DecodeError::Corrupt(e.to_string());
    let mut decoder = png::Decoder::new(Cursor::new(bytes));
    // The same transformation as the general path: palette → RGB(A), gray
    // below 8 bits → 8 bits, tRNS → alpha.
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = match decoder.read_info() {
        Ok(r) => r,
        // The general path reports it with the same text.
        Err(_) => return None,
    };
    let channels = match reader.output_color_type() {
        (png::ColorType::Grayscale, png::BitDepth::Eight) => 1,
        (png::ColorType::GrayscaleAlpha, png::BitDepth::Eight) => 2,
        _ => return None,
    };
    let (w, h) = (reader.info().width, reader.info().height);
    // Too large: the general path reports it.
    crate::limits::check_map_pixels(u64::from(w), u64::from(h)).ok()?;
    let size = reader.output_buffer_size()?;
    let mut buf = vec![0; size];
    let info = match reader.next_frame(&mut buf) {
        Ok(i) => i,
        Err(e) => return Some(Err(corrupt(e))),
    };
    let (w, h) = (info.width as usize, info.height as usize);
    let row_len = w * channels;
    if info.line_size < row_len || buf.len() < info.line_size * h {
        return None;
    }
    let rule = PixelRule::from(meta);
    let mut cells = Vec::with_capacity(w * h);
    if channels == 1 {
        let table: Vec<i8> = (0..=255u8)
            .map(|g| rule.cell_value([q8(g), q8(g), q8(g), QUANTUM_MAX], false))
            .collect();
        // Image row 0 is the top; grid row 0 the bottom.
        for row in buf.chunks(info.line_size).take(h).rev() {
            cells.extend(row[..row_len].iter().map(|&g| table[usize::from(g)]));
        }
    } else {
        let table: Vec<i8> = (0..=u16::MAX)
            .map(|ga| {
                let [g, a] = ga.to_be_bytes();
                rule.cell_value([q8(g), q8(g), q8(g), q8(a)], true)
            })
            .collect();
        for row in buf.chunks(info.line_size).take(h).rev() {
            cells.extend(
                row[..row_len]
                    .chunks_exact(2)
                    .map(|ga| table[usize::from(u16::from_be_bytes([ga[0], ga[1]]))]),
            );
        }
    }
    Some(Ok((info.width, info.height, cells)))
}

/// A binary PGM with maxval ≤ 255 whose every sample is within maxval; any
/// other PGM (16-bit, truncated, bad header) goes to the general path, which
/// says what is wrong.
fn binary_pgm(bytes: &[u8], meta: &MapMeta) -> Option<Cells> {
    let mut pos = 2;
    let mut number = || -> Option<u32> {
        let token = super::image::next_token(bytes, &mut pos)?;
        std::str::from_utf8(token).ok()?.parse().ok()
    };
    let (width, height, maxval) = (number()?, number()?, number()?);
    if width == 0 || height == 0 || maxval == 0 || maxval > 255 {
        return None;
    }
    let (w, h) = (width as usize, height as usize);
    let n = w.checked_mul(h)?;
    // Exactly one whitespace byte after maxval, then the raster.
    let data = bytes.get(pos + 1..)?.get(..n)?;
    if data.iter().any(|&v| u32::from(v) > maxval) {
        return None;
    }
    let rule = PixelRule::from(meta);
    let table: Vec<i8> = (0..=255u8)
        .map(|v| {
            let q = super::image::scale_to_quantum(u32::from(v).min(maxval), maxval);
            rule.cell_value([q, q, q, QUANTUM_MAX], false)
        })
        .collect();
    let mut cells = Vec::with_capacity(n);
    for row in data.chunks_exact(w).rev() {
        cells.extend(row.iter().map(|&v| table[usize::from(v)]));
    }
    Some((width, height, cells))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests fail loudly by design
mod tests {
    use super::*;
    use crate::map::{decode_image, grid_from_raster};
    use proptest::prelude::*;
    use std::path::Path;

    /// The reference: the general path, through the RGBA raster.
    fn general(bytes: &[u8], meta: &MapMeta) -> Result<Cells, DecodeError> {
        let g = grid_from_raster(&decode_image(bytes)?, meta);
        Ok((g.width, g.height, g.cells))
    }

    fn meta(mode: &str, negate: u8) -> MapMeta {
        let yaml = format!(
            "image: m.png\nmode: {mode}\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: {negate}\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"
        );
        MapMeta::parse(&yaml, Path::new("m.yaml")).unwrap()
    }

    fn metas() -> Vec<MapMeta> {
        ["trinary", "scale", "raw"]
            .iter()
            .flat_map(|m| [meta(m, 0), meta(m, 1)])
            .collect()
    }

    fn png(color: png::ColorType, depth: png::BitDepth, w: u32, h: u32, data: &[u8]) -> Vec<u8> {
        let mut out = Vec::new();
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(color);
        enc.set_depth(depth);
        let mut writer = enc.write_header().unwrap();
        writer.write_image_data(data).unwrap();
        writer.finish().unwrap();
        out
    }

    /// Asserts that the fast path takes `bytes` and agrees with the general
    /// path exactly (cell for cell) under every mode and negate.
    fn assert_same(bytes: &[u8]) {
        for m in metas() {
            let fast = byte_sample_cells(bytes, &m).expect("fast path taken");
            assert_eq!(
                fast,
                general(bytes, &m),
                "mode {:?} negate {}",
                m.mode,
                m.negate
            );
        }
    }

    fn every_gray() -> Vec<u8> {
        (0..=255u8).collect()
    }

    #[test]
    fn gray_png_every_value_matches_the_general_path() {
        // 16 × 16: every gray once, rows so the flip is checked too.
        assert_same(&png(
            png::ColorType::Grayscale,
            png::BitDepth::Eight,
            16,
            16,
            &every_gray(),
        ));
    }

    #[test]
    fn gray_alpha_png_matches_the_general_path() {
        // Every gray against alpha 0, 1, 128, 254, 255.
        let mut data = Vec::new();
        for a in [0u8, 1, 128, 254, 255] {
            for g in every_gray() {
                data.extend([g, a]);
            }
        }
        assert_same(&png(
            png::ColorType::GrayscaleAlpha,
            png::BitDepth::Eight,
            256,
            5,
            &data,
        ));
    }

    #[test]
    fn low_bit_gray_pngs_are_expanded_then_match() {
        // 1-bit: 0b1011_0010 over 8 px in each of 3 rows; 4-bit: 0..=15 twice.
        assert_same(&png(
            png::ColorType::Grayscale,
            png::BitDepth::One,
            8,
            3,
            &[0xB2, 0x0F, 0xF0],
        ));
        let nibbles: Vec<u8> = (0..16u8).map(|i| (i << 4) | (15 - i)).collect();
        assert_same(&png(
            png::ColorType::Grayscale,
            png::BitDepth::Four,
            4,
            8,
            &nibbles,
        ));
    }

    #[test]
    fn binary_pgm_matches_the_general_path() {
        let mut pgm = b"P5\n# a comment\n16 16\n255\n".to_vec();
        pgm.extend(every_gray());
        assert_same(&pgm);
        // maxval 15: the GraphicsMagick rounding of each value goes into the table.
        let mut pgm15 = b"P5 4 4 15\n".to_vec();
        pgm15.extend(0..16u8);
        assert_same(&pgm15);
    }

    #[test]
    fn what_the_fast_path_does_not_take_goes_to_the_general_path() {
        let m = meta("trinary", 0);
        // A sample above maxval: the general path reports it.
        let bad = b"P5 2 1 15\n\x03\x10";
        assert!(byte_sample_cells(bad, &m).is_none());
        assert!(matches!(general(bad, &m), Err(DecodeError::Corrupt(_))));
        // Truncated PGM, 16-bit PGM, RGB and 16-bit PNG, plain PGM.
        assert!(byte_sample_cells(b"P5 3 2 255\n\x00\x01", &m).is_none());
        assert!(byte_sample_cells(b"P5 1 1 65535\n\x12\x34", &m).is_none());
        assert!(byte_sample_cells(b"P2 1 1 255 7", &m).is_none());
        let rgb = png(png::ColorType::Rgb, png::BitDepth::Eight, 1, 1, &[1, 2, 3]);
        assert!(byte_sample_cells(&rgb, &m).is_none());
        let g16 = png(
            png::ColorType::Grayscale,
            png::BitDepth::Sixteen,
            1,
            1,
            &[1, 2],
        );
        assert!(byte_sample_cells(&g16, &m).is_none());
        // A corrupt gray PNG is an error with the general path's text.
        let mut cut = png(
            png::ColorType::Grayscale,
            png::BitDepth::Eight,
            16,
            16,
            &every_gray(),
        );
        cut.truncate(cut.len() - 20);
        // Its header reads, so the fast path decodes it and fails in the data.
        let fast = byte_sample_cells(&cut, &m).expect("header read");
        assert_eq!(fast, general(&cut, &m));
        assert!(fast.is_err());
    }

    #[test]
    fn the_demo_site_map_matches_the_general_path() {
        let yaml = Path::new(env!("CARGO_MANIFEST_DIR")).join("../maps/niguarda/navigability.yaml");
        let m = MapMeta::parse(&std::fs::read_to_string(&yaml).unwrap(), &yaml).unwrap();
        let bytes = std::fs::read(m.image_path(&yaml)).unwrap();
        let fast = byte_sample_cells(&bytes, &m)
            .expect("fast path taken")
            .unwrap();
        assert_eq!(Ok(fast), general(&bytes, &m));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn random_gray_images_match(w in 1u32..20, h in 1u32..20, seed in any::<u64>(), alpha in any::<bool>()) {
            use rand::{Rng, SeedableRng};
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let channels = if alpha { 2 } else { 1 };
            let data: Vec<u8> = (0..w * h * channels).map(|_| rng.random()).collect();
            let color = if alpha { png::ColorType::GrayscaleAlpha } else { png::ColorType::Grayscale };
            let bytes = png(color, png::BitDepth::Eight, w, h, &data);
            for m in metas() {
                let fast = byte_sample_cells(&bytes, &m);
                prop_assert!(fast.is_some());
                prop_assert_eq!(fast.unwrap(), general(&bytes, &m));
            }
        }
    }
}
