//! ROS map_server maps (docs/design.md §3 "Maps"): load a YAML + PGM/PNG into an
//! [`OccupancyGrid`] with the values Nav2's map_server gives, and save a grid as
//! Nav2's map_saver does. Behaviour follows nav2_map_server/src/map_io.cpp
//! (ros-navigation/navigation2); where we differ it is said where it happens.

mod error;
mod grid;
mod image;
mod lut;
mod meta;
mod pixel;
mod save;

use std::path::Path;

pub use error::MapError;
pub use grid::{FREE_CELL_MAX, OccupancyGrid};
pub use image::{DecodeError, QUANTUM_MAX, Raster, decode_image};
pub use meta::{MapMeta, MapMode};
pub use pixel::{OCC_GRID_FREE, OCC_GRID_OCCUPIED, OCC_GRID_UNKNOWN, PixelRule};
pub use save::{
    ImageFormat, PIXEL_FREE, PIXEL_OCCUPIED, PIXEL_UNKNOWN, SAVE_FREE_THRESH, SAVE_OCCUPIED_THRESH,
    save_map, trinary_pixel,
};

/// Loads a map_server map: the YAML at `yaml_path` and the image it names
/// (relative to the YAML's folder, or absolute).
pub fn load_map(yaml_path: &Path) -> Result<OccupancyGrid, MapError> {
    let text = crate::limits::read_to_string_bounded(yaml_path, crate::limits::MAX_CONFIG_BYTES)
        .map_err(|source| MapError::Io {
            path: yaml_path.to_path_buf(),
            source,
        })?;
    let meta = MapMeta::parse(&text, yaml_path)?;
    let image_path = meta.image_path(yaml_path);
    // Inside a project the image stays inside it (a SLAM map imported from
    // elsewhere names what it likes).
    if let Some(root) = crate::config::paths::project_of(yaml_path)
        && let Err(crate::config::paths::PathError::OutsideProject { .. }) =
            crate::config::paths::resolve(yaml_path, &meta.image.to_string_lossy(), &root)
    {
        return Err(MapError::ImageOutsideProject {
            yaml_path: yaml_path.to_path_buf(),
            image_path: meta.image.clone(),
        });
    }
    let bytes = crate::limits::read_bounded(&image_path, crate::limits::MAX_IMAGE_BYTES).map_err(
        |source| {
            if source.kind() == std::io::ErrorKind::NotFound {
                MapError::MissingImage {
                    yaml_path: yaml_path.to_path_buf(),
                    image_path: image_path.clone(),
                }
            } else {
                MapError::Io {
                    path: image_path.clone(),
                    source,
                }
            }
        },
    )?;
    // Byte-sample images (the usual 8-bit gray map) go straight to cells.
    if let Some(fast) = lut::byte_sample_cells(&bytes, &meta) {
        let (width, height, cells) = fast.map_err(|e| decode_error(e, &image_path))?;
        return Ok(OccupancyGrid {
            width,
            height,
            resolution_m: meta.resolution_m,
            origin: meta.origin,
            cells,
        });
    }
    let raster = decode_image(&bytes).map_err(|e| decode_error(e, &image_path))?;
    Ok(grid_from_raster(&raster, &meta))
}

fn decode_error(e: DecodeError, image_path: &Path) -> MapError {
    match e {
        DecodeError::Unsupported(message) => MapError::UnsupportedImage {
            path: image_path.to_path_buf(),
            message,
        },
        DecodeError::Corrupt(message) => MapError::CorruptImage {
            path: image_path.to_path_buf(),
            message,
        },
    }
}

/// Converts a decoded image to a grid: values by [`PixelRule`], rows flipped so
/// that y = 0 is the image's bottom row.
pub fn grid_from_raster(raster: &Raster, meta: &MapMeta) -> OccupancyGrid {
    let rule = PixelRule::from(meta);
    let w = raster.width as usize;
    let mut cells = Vec::with_capacity(raster.pixels.len());
    if w > 0 {
        for row in raster.pixels.chunks(w).rev() {
            cells.extend(row.iter().map(|&px| rule.cell_value(px, raster.has_alpha)));
        }
    }
    OccupancyGrid {
        width: raster.width,
        height: raster.height,
        resolution_m: meta.resolution_m,
        origin: meta.origin,
        cells,
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests fail loudly by design
mod tests;
