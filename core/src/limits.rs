//! Input bounds that hold before any work starts (docs/limits.md): every file
//! the tool reads goes through a bounded reader, so that a device that never
//! ends (`/dev/zero`) or a file far larger than its kind ever is gives a clear
//! error instead of eating the machine's memory.

use std::io::Read;
use std::path::Path;

/// A TOML configuration (site, mission, profile, robot, world, scenario),
/// a map YAML or a teleop script: the largest bundled one is a few kB.
pub const MAX_CONFIG_BYTES: u64 = 4 << 20;

/// A route graph (GeoJSON): 100 000 nodes and edges with their cues take
/// about 30 MB.
pub const MAX_ROUTES_BYTES: u64 = 64 << 20;

/// The most features (nodes and edges) of a route graph, counted on the
/// text before it is parsed: a large hospital has a few hundred.
pub const MAX_ROUTE_FEATURES: usize = 100_000;

/// A map image (PGM or PNG): a 10 000 × 10 000 8-bit map is 100 MB as PGM.
pub const MAX_IMAGE_BYTES: u64 = 256 << 20;

/// The largest drive log `budde replay` reads, bytes: it is read whole. An
/// hour of a drive's wires is about 3.5 GB before compression (the LiDAR's
/// datagrams, about 0.95 MB/s), and the log is zstd-compressed.
pub const MAX_DRIVE_LOG_BYTES: u64 = 4 << 30;

/// A map image's pixels (width × height), checked from its header before
/// any pixel buffer is allocated: 8192 × 8192, 410 m a side at 5 cm.
pub const MAX_MAP_PIXELS: u64 = 64 << 20;

/// The header's size against [`MAX_MAP_PIXELS`], as the reason it is refused.
pub fn check_map_pixels(width: u64, height: u64) -> Result<(), String> {
    let pixels = u128::from(width) * u128::from(height);
    if pixels > u128::from(MAX_MAP_PIXELS) {
        Err(format!(
            "{width} × {height} = {pixels} pixels, above the limit of {MAX_MAP_PIXELS} (8192 × 8192); \
             a map that large is several maps, or a coarser resolution"
        ))
    } else {
        Ok(())
    }
}

/// Reads at most `limit` bytes of `path`; a longer file (or a device that
/// never ends) is an [`std::io::ErrorKind::InvalidData`] error naming the
/// limit. Only `limit + 1` bytes are ever read.
pub fn read_bounded(path: &Path, limit: u64) -> std::io::Result<Vec<u8>> {
    let file = std::fs::File::open(path)?;
    let too_large = || {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "larger than {} bytes ({} MiB), the limit for this kind of file",
                limit,
                limit >> 20
            ),
        )
    };
    // A regular file's size is known before it is read.
    if file
        .metadata()
        .is_ok_and(|m| m.is_file() && m.len() > limit)
    {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_large());
    }
    Ok(bytes)
}

/// As [`read_bounded`], as UTF-8 text.
pub fn read_to_string_bounded(path: &Path, limit: u64) -> std::io::Result<String> {
    String::from_utf8(read_bounded(path, limit)?)
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e.utf8_error()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_within_the_limit_reads_whole_and_one_past_it_is_refused() {
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("f.toml");
        std::fs::write(&path, b"0123456789").expect("write");
        assert_eq!(read_bounded(&path, 10).expect("fits").len(), 10);
        let err = read_bounded(&path, 9).expect_err("one byte too many");
        assert_eq!(err.kind(), std::io::ErrorKind::InvalidData);
        assert!(err.to_string().contains("larger than 9 bytes"), "{err}");
        std::fs::write(&path, [0xff, 0xfe]).expect("write");
        assert!(read_to_string_bounded(&path, 10).is_err(), "not UTF-8");
    }

    #[cfg(unix)]
    #[test]
    fn a_device_that_never_ends_is_refused_at_the_limit() {
        let err = read_bounded(Path::new("/dev/zero"), MAX_CONFIG_BYTES).expect_err("endless");
        assert_eq!(err.kind(), std::io::ErrorKind::InvalidData);
        // Every configuration goes through it: a located error, no allocation
        // beyond the limit.
        let d = crate::config::Source::read(Path::new("/dev/zero")).expect_err("endless");
        assert!(
            d.message.contains("larger than 4194304 bytes"),
            "{}",
            d.message
        );
    }
}
