//! Writing a generated floor to a folder (docs/floor-generator.md, "Files").

use std::path::{Path, PathBuf};

use super::{
    FloorError, GeneratedFloor, extras_toml, localization_grid_from_map, world_toml_from_map,
};
use crate::map::{ImageFormat, save_map};

/// The files [`GeneratedFloor::write`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FloorFiles {
    /// `<name>.yaml` (its image `<name>.pgm` beside it).
    pub map_yaml: PathBuf,
    pub map_image: PathBuf,
    /// `<name>-localization.yaml` and its `.pgm`.
    pub localization_yaml: PathBuf,
    pub localization_image: PathBuf,
    /// `pois.json`.
    pub pois: PathBuf,
    /// `route_hints.json`.
    pub route_hints: PathBuf,
    /// `world-extras.toml`: the doors and crowds alone.
    pub world_extras: PathBuf,
    /// `world.toml`: the map extruded plus the extras.
    pub world: PathBuf,
}

impl FloorFiles {
    pub fn all(&self) -> [&Path; 8] {
        [
            &self.map_yaml,
            &self.map_image,
            &self.localization_yaml,
            &self.localization_image,
            &self.pois,
            &self.route_hints,
            &self.world_extras,
            &self.world,
        ]
    }
}

fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && !name.starts_with('.')
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'))
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<(), FloorError> {
    crate::atomic_write::write_atomic(path, bytes).map_err(|e| FloorError::Io {
        path: e.path().unwrap_or(path).to_path_buf(),
        source: e.into(),
    })
}

fn json<T: serde::Serialize>(what: &'static str, value: &T) -> Result<String, FloorError> {
    serde_json::to_string_pretty(value)
        .map(|s| s + "\n")
        .map_err(|e| FloorError::Encode {
            what,
            message: e.to_string(),
        })
}

impl GeneratedFloor {
    /// The simulation extras as `world.toml` tables.
    pub fn extras_toml(&self) -> Result<String, FloorError> {
        extras_toml(&self.doors, &self.crowd).map_err(|e| FloorError::Encode {
            what: "world extras",
            message: e.to_string(),
        })
    }

    /// The whole simulator world: the map extruded ([`world_toml_from_map`])
    /// with the doors and crowds appended.
    pub fn world_toml(&self, site_name: &str) -> Result<String, FloorError> {
        Ok(format!(
            "{}\n{}",
            world_toml_from_map(&self.grid, site_name),
            self.extras_toml()?
        ))
    }

    /// Writes the floor into `dir` (created if missing): `<name>.pgm` +
    /// `<name>.yaml` (the SLAM-style map, map_saver's format),
    /// `<name>-localization.pgm` + `.yaml`, `pois.json`, `route_hints.json`,
    /// `world-extras.toml` and `world.toml`.
    pub fn write(&self, dir: &Path, name: &str) -> Result<FloorFiles, FloorError> {
        if !valid_name(name) {
            return Err(FloorError::Name(name.to_string()));
        }
        std::fs::create_dir_all(dir).map_err(|source| FloorError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        let files = FloorFiles {
            map_yaml: dir.join(format!("{name}.yaml")),
            map_image: dir.join(format!("{name}.pgm")),
            localization_yaml: dir.join(format!("{name}-localization.yaml")),
            localization_image: dir.join(format!("{name}-localization.pgm")),
            pois: dir.join("pois.json"),
            route_hints: dir.join("route_hints.json"),
            world_extras: dir.join("world-extras.toml"),
            world: dir.join("world.toml"),
        };
        save_map(&self.grid, &files.map_yaml, ImageFormat::Pgm)?;
        save_map(
            &localization_grid_from_map(&self.grid),
            &files.localization_yaml,
            ImageFormat::Pgm,
        )?;
        write_file(&files.pois, json("pois", &self.pois)?.as_bytes())?;
        write_file(
            &files.route_hints,
            json("route hints", &self.route_hints)?.as_bytes(),
        )?;
        write_file(&files.world_extras, self.extras_toml()?.as_bytes())?;
        write_file(&files.world, self.world_toml(name)?.as_bytes())?;
        Ok(files)
    }
}
