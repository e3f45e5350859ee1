//! Image decoding for map_server maps (docs/design.md §3 "Maps"): PNG (any colour type and
//! bit depth, via the `png` crate) and Netpbm PGM/PPM (P5/P2, P6/P3, maxval up to
//! 65535). Pixels are returned as RGBA on GraphicsMagick's 16-bit quantum scale
//! (0..=65535), the scale Nav2's map_server computes on, so the value mapping in
//! `pixel.rs` can follow nav2_map_server/src/map_io.cpp operation by operation.
//! Other formats (BMP, JPEG, ...) are rejected with `UnsupportedImage`.

use std::io::Cursor;

/// Largest value of a quantum (GraphicsMagick Q16's `MaxRGB`).
pub const QUANTUM_MAX: u16 = u16::MAX;

/// A decoded image: row 0 is the top row, as in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Raster {
    pub width: u32,
    pub height: u32,
    /// Whether the file has an alpha channel (GraphicsMagick's `matte()`).
    pub has_alpha: bool,
    /// Row-major RGBA quanta; alpha is `QUANTUM_MAX` (opaque) when the file has none.
    pub pixels: Vec<[u16; 4]>,
}

/// Why an image could not be decoded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DecodeError {
    Unsupported(String),
    Corrupt(String),
}

/// Decodes PNG or PGM/PPM bytes, chosen by the file's magic number, not its name.
pub fn decode_image(bytes: &[u8]) -> Result<Raster, DecodeError> {
    const PNG_MAGIC: &[u8] = b"\x89PNG\r\n\x1a\n";
    if bytes.starts_with(PNG_MAGIC) {
        decode_png(bytes)
    } else if let [b'P', kind @ (b'2' | b'3' | b'5' | b'6'), ..] = bytes {
        decode_pnm(bytes, *kind)
    } else {
        Err(DecodeError::Unsupported(
            "not a PNG or a PGM/PPM (P2, P3, P5, P6) file".into(),
        ))
    }
}

/// Scales an 8-bit sample to a quantum exactly as GraphicsMagick does (×257).
fn q8(v: u8) -> u16 {
    u16::from(v) * 257
}

fn decode_png(bytes: &[u8]) -> Result<Raster, DecodeError> {
    let corrupt = |e: png::DecodingError| DecodeError::Corrupt(e.to_string());
    let mut decoder = png::Decoder::new(Cursor::new(bytes));
    // EXPAND: palette → RGB(A), gray < 8 bits → 8 bits, tRNS → alpha.
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().map_err(corrupt)?;
    let (w, h) = (reader.info().width, reader.info().height);
    crate::limits::check_map_pixels(u64::from(w), u64::from(h)).map_err(DecodeError::Corrupt)?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| DecodeError::Corrupt("image too large".into()))?;
    let mut buf = vec![0; size];
    let info = reader.next_frame(&mut buf).map_err(corrupt)?;
    let channels = match info.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Indexed => {
            return Err(DecodeError::Unsupported(
                "indexed PNG was not expanded".into(),
            ));
        }
    };
    if info.line_size == 0 {
        return Err(DecodeError::Corrupt("PNG has empty rows".into()));
    }
    let sixteen = info.bit_depth == png::BitDepth::Sixteen;
    let bytes_per_sample = if sixteen { 2 } else { 1 };
    let row_len = info.width as usize * channels * bytes_per_sample;
    let mut pixels = Vec::with_capacity(info.width as usize * info.height as usize);
    for row in buf.chunks(info.line_size).take(info.height as usize) {
        let row = row
            .get(..row_len)
            .ok_or_else(|| DecodeError::Corrupt("short PNG row".into()))?;
        for px in row.chunks_exact(channels * bytes_per_sample) {
            let sample = |i: usize| {
                if sixteen {
                    u16::from_be_bytes([px[2 * i], px[2 * i + 1]])
                } else {
                    q8(px[i])
                }
            };
            pixels.push(match channels {
                1 => [sample(0), sample(0), sample(0), QUANTUM_MAX],
                2 => [sample(0), sample(0), sample(0), sample(1)],
                3 => [sample(0), sample(1), sample(2), QUANTUM_MAX],
                _ => [sample(0), sample(1), sample(2), sample(3)],
            });
        }
    }
    Ok(Raster {
        width: info.width,
        height: info.height,
        has_alpha: channels == 2 || channels == 4,
        pixels,
    })
}

/// Reads the next whitespace-separated header token, skipping `#` comments.
pub(super) fn next_token<'a>(bytes: &'a [u8], pos: &mut usize) -> Option<&'a [u8]> {
    loop {
        while bytes.get(*pos).is_some_and(u8::is_ascii_whitespace) {
            *pos += 1;
        }
        if bytes.get(*pos) == Some(&b'#') {
            while bytes.get(*pos).is_some_and(|&b| b != b'\n') {
                *pos += 1;
            }
        } else {
            break;
        }
    }
    let start = *pos;
    while bytes.get(*pos).is_some_and(|b| !b.is_ascii_whitespace()) {
        *pos += 1;
    }
    (*pos > start).then(|| &bytes[start..*pos])
}

fn header_number(bytes: &[u8], pos: &mut usize, what: &str) -> Result<u32, DecodeError> {
    let token = next_token(bytes, pos)
        .ok_or_else(|| DecodeError::Corrupt(format!("PNM header ends before the {what}")))?;
    std::str::from_utf8(token)
        .ok()
        .and_then(|s| s.parse::<u32>().ok())
        .ok_or_else(|| DecodeError::Corrupt(format!("PNM {what} is not a number")))
}

/// GraphicsMagick's ScaleAnyToQuantum: round(v · MaxRGB / maxval), for
/// `v ≤ maxval` and `maxval` in 1..=65535.
pub(super) fn scale_to_quantum(v: u32, maxval: u32) -> u16 {
    if maxval == 255 {
        // Exact; also the common case.
        return u16::from(v as u8) * 257;
    }
    let q = (f64::from(v) * f64::from(QUANTUM_MAX) / f64::from(maxval) + 0.5).floor();
    q as u16 // in 0..=65535 because v ≤ maxval
}

fn decode_pnm(bytes: &[u8], kind: u8) -> Result<Raster, DecodeError> {
    let mut pos = 2;
    let width = header_number(bytes, &mut pos, "width")?;
    let height = header_number(bytes, &mut pos, "height")?;
    let maxval = header_number(bytes, &mut pos, "maxval")?;
    if width == 0 || height == 0 {
        return Err(DecodeError::Corrupt("PNM image has no pixels".into()));
    }
    crate::limits::check_map_pixels(u64::from(width), u64::from(height))
        .map_err(DecodeError::Corrupt)?;
    if maxval == 0 || maxval > 65535 {
        return Err(DecodeError::Corrupt(format!(
            "PNM maxval {maxval} outside 1..=65535"
        )));
    }
    let channels: usize = if matches!(kind, b'2' | b'5') { 1 } else { 3 };
    let n_pixels = (width as usize)
        .checked_mul(height as usize)
        .ok_or_else(|| DecodeError::Corrupt("PNM dimensions overflow".into()))?;
    let n_samples = n_pixels
        .checked_mul(channels)
        .ok_or_else(|| DecodeError::Corrupt("PNM dimensions overflow".into()))?;
    // GraphicsMagick's ScaleAnyToQuantum: round(v · MaxRGB / maxval).
    let scale = |v: u32| -> Result<u16, DecodeError> {
        if v > maxval {
            return Err(DecodeError::Corrupt(format!(
                "PNM sample {v} exceeds maxval {maxval}"
            )));
        }
        Ok(scale_to_quantum(v, maxval))
    };
    let samples: Vec<u16> = if matches!(kind, b'5' | b'6') {
        // Binary: exactly one whitespace byte after maxval, then the raster.
        let start = pos + 1;
        let bytes_per_sample = if maxval > 255 { 2 } else { 1 };
        let len = n_samples
            .checked_mul(bytes_per_sample)
            .ok_or_else(|| DecodeError::Corrupt("PNM dimensions overflow".into()))?;
        let data = bytes
            .get(start..)
            .and_then(|d| d.get(..len))
            .ok_or_else(|| {
                DecodeError::Corrupt(format!(
                    "PNM raster truncated: expected {len} bytes for {width}×{height}"
                ))
            })?;
        if bytes_per_sample == 1 {
            data.iter()
                .map(|&b| scale(u32::from(b)))
                .collect::<Result<_, _>>()?
        } else {
            data.chunks_exact(2)
                .map(|c| scale(u32::from(u16::from_be_bytes([c[0], c[1]]))))
                .collect::<Result<_, _>>()?
        }
    } else {
        // Plain (ASCII) samples; stop at n_samples so a lying header cannot make us allocate.
        let mut out = Vec::new();
        while out.len() < n_samples {
            let token = next_token(bytes, &mut pos).ok_or_else(|| {
                DecodeError::Corrupt(format!(
                    "plain PNM has {} of {n_samples} samples",
                    out.len()
                ))
            })?;
            let v = std::str::from_utf8(token)
                .ok()
                .and_then(|s| s.parse::<u32>().ok())
                .ok_or_else(|| DecodeError::Corrupt("plain PNM sample is not a number".into()))?;
            out.push(scale(v)?);
        }
        out
    };
    let pixels = if channels == 1 {
        samples.iter().map(|&g| [g, g, g, QUANTUM_MAX]).collect()
    } else {
        samples
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2], QUANTUM_MAX])
            .collect()
    };
    Ok(Raster {
        width,
        height,
        has_alpha: false,
        pixels,
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests fail loudly by design
mod tests {
    use super::*;

    fn png_bytes(
        color: png::ColorType,
        depth: png::BitDepth,
        w: u32,
        h: u32,
        data: &[u8],
    ) -> Vec<u8> {
        let mut out = Vec::new();
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(color);
        enc.set_depth(depth);
        let mut writer = enc.write_header().unwrap();
        writer.write_image_data(data).unwrap();
        writer.finish().unwrap();
        out
    }

    /// Headers that claim 100 000 × 100 000 pixels (RGBA16 for the PNG: 80 GB
    /// decoded) are refused from the header, before any pixel buffer exists.
    #[test]
    fn a_huge_header_is_refused_before_allocating() {
        let mut out = Vec::new();
        let mut enc = png::Encoder::new(&mut out, 100_000, 100_000);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(png::BitDepth::Sixteen);
        let mut writer = enc.write_header().unwrap();
        writer.write_chunk(png::chunk::IDAT, &[]).unwrap();
        drop(writer);
        let err = decode_image(&out).unwrap_err();
        assert!(
            matches!(&err, DecodeError::Corrupt(m) if m.contains("above the limit")),
            "{err:?}"
        );
        let err = decode_image(b"P5 100000 100000 255\n").unwrap_err();
        assert!(
            matches!(&err, DecodeError::Corrupt(m) if m.contains("above the limit")),
            "{err:?}"
        );
        // Just within the budget, the PGM's own check speaks: truncated.
        let err = decode_image(b"P5 8192 8192 255\n").unwrap_err();
        assert!(
            matches!(&err, DecodeError::Corrupt(m) if m.contains("truncated")),
            "{err:?}"
        );
    }

    #[test]
    fn binary_pgm_with_comment() {
        let mut bytes = b"P5\n# made by hand\n3 2\n255\n".to_vec();
        bytes.extend_from_slice(&[0, 205, 254, 255, 1, 2]);
        let r = decode_image(&bytes).unwrap();
        assert_eq!((r.width, r.height, r.has_alpha), (3, 2, false));
        assert_eq!(r.pixels[1], [205 * 257, 205 * 257, 205 * 257, 65535]);
        assert_eq!(r.pixels[5][0], 2 * 257);
    }

    #[test]
    fn plain_pgm_matches_binary() {
        let plain = decode_image(b"P2 3 2 255\n0 205 254\n255 1 2\n").unwrap();
        let mut bin = b"P5 3 2 255\n".to_vec();
        bin.extend_from_slice(&[0, 205, 254, 255, 1, 2]);
        assert_eq!(plain, decode_image(&bin).unwrap());
    }

    #[test]
    fn pgm_maxval_scaling_is_graphicsmagick_rounding() {
        // maxval 15: 7 → round(7·65535/15) = round(30583.0) = 30583.
        let r = decode_image(b"P2 2 1 15 7 15").unwrap();
        assert_eq!(r.pixels[0][0], 30583);
        assert_eq!(r.pixels[1][0], 65535);
        // 16-bit binary, big-endian.
        let r = decode_image(b"P5 1 1 65535\n\x12\x34").unwrap();
        assert_eq!(r.pixels[0][0], 0x1234);
    }

    #[test]
    fn truncated_and_bad_pgm_are_corrupt() {
        for bytes in [
            &b"P5 3 2 255\n\x00\x01"[..],
            b"P5 3",
            b"P2 2 2 255 1 2 3",
            b"P2 1 1 255 300",
            b"P5 0 4 255\n",
            b"P5 99999999999 1 255\n",
            b"P5 4000000000 4000000000 255\n",
        ] {
            assert!(
                matches!(decode_image(bytes), Err(DecodeError::Corrupt(_))),
                "{:?}",
                String::from_utf8_lossy(bytes)
            );
        }
    }

    #[test]
    fn png_gray_rgba_and_16_bit() {
        let g = decode_image(&png_bytes(
            png::ColorType::Grayscale,
            png::BitDepth::Eight,
            2,
            1,
            &[10, 200],
        ))
        .unwrap();
        assert_eq!(
            g.pixels,
            vec![[2570, 2570, 2570, 65535], [51400, 51400, 51400, 65535]]
        );
        assert!(!g.has_alpha);
        let rgba = decode_image(&png_bytes(
            png::ColorType::Rgba,
            png::BitDepth::Eight,
            1,
            1,
            &[1, 2, 3, 4],
        ))
        .unwrap();
        assert_eq!(rgba.pixels, vec![[257, 514, 771, 1028]]);
        assert!(rgba.has_alpha);
        let g16 = decode_image(&png_bytes(
            png::ColorType::Grayscale,
            png::BitDepth::Sixteen,
            1,
            1,
            &[0xAB, 0xCD],
        ))
        .unwrap();
        assert_eq!(g16.pixels[0][0], 0xABCD);
        // 1-bit gray expands to 0/255.
        let g1 = decode_image(&png_bytes(
            png::ColorType::Grayscale,
            png::BitDepth::One,
            2,
            1,
            &[0b0100_0000],
        ))
        .unwrap();
        assert_eq!((g1.pixels[0][0], g1.pixels[1][0]), (0, 65535));
    }

    #[test]
    fn corrupt_png_and_unknown_format() {
        let mut bytes = png_bytes(
            png::ColorType::Grayscale,
            png::BitDepth::Eight,
            4,
            4,
            &[7; 16],
        );
        bytes.truncate(bytes.len() - 20);
        assert!(matches!(decode_image(&bytes), Err(DecodeError::Corrupt(_))));
        assert!(matches!(
            decode_image(b"BM\x00\x00"),
            Err(DecodeError::Unsupported(_))
        ));
        assert!(matches!(
            decode_image(b""),
            Err(DecodeError::Unsupported(_))
        ));
    }
}
