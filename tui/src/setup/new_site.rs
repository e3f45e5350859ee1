//! The site folder from a SLAM map (docs/site-setup.md, 1), for
//! `budde site new` and the TUI's new-site form.

use std::path::Path;

use budde_core::localization::Datum;
use budde_core::map::{ImageFormat, load_map, save_map};
use budde_core::planning::routes::RouteGraph;

use super::{SetupError, err, io_err};

/// A site folder made by [`create_site`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NewSite {
    /// The site's name (the folder's name).
    pub name: String,
    /// What was written, several lines for a terminal.
    pub summary: String,
}

/// `LAT,LON,H` in degrees, degrees and metres.
pub fn parse_datum(text: &str) -> Result<Datum, SetupError> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let numbers: Option<Vec<f64>> = parts.iter().map(|p| p.parse::<f64>().ok()).collect();
    let hint = "write the datum as LAT,LON,H: degrees north, degrees east, metres above the WGS-84 ellipsoid, e.g. 45.5106,9.1880,140";
    let Some(n) = numbers.filter(|n| n.len() == 3) else {
        return Err(err(format!("`--datum {text}` is not three numbers"), hint));
    };
    let (lat, lon, h) = (n[0], n[1], n[2]);
    if !(lat.is_finite() && (-90.0..=90.0).contains(&lat)) {
        return Err(err(format!("latitude {lat} is outside −90..90°"), hint));
    }
    if !(lon.is_finite() && (-180.0..=180.0).contains(&lon)) {
        return Err(err(format!("longitude {lon} is outside −180..180°"), hint));
    }
    if !(h.is_finite() && (-500.0..=9000.0).contains(&h)) {
        return Err(err(format!("height {h} m is outside −500..9000 m"), hint));
    }
    Ok(Datum {
        lat0_deg: lat,
        lon0_deg: lon,
        height0_m: h,
        map_from_enu_x_m: 0.0,
        map_from_enu_y_m: 0.0,
        map_from_enu_yaw_rad: 0.0,
    })
}

/// The value of the YAML's `image:` key, as written (quotes removed).
pub fn image_of(yaml_text: &str) -> Option<String> {
    yaml_text.lines().find_map(|l| {
        let rest = l.trim_start().strip_prefix("image")?.trim_start();
        let value = rest.strip_prefix(':')?.trim();
        let value = value.split(" #").next().unwrap_or(value).trim();
        Some(value.trim_matches(['"', '\'']).to_string())
    })
}

/// The YAML with its `image:` line naming `file` (every other line kept).
fn with_image(yaml_text: &str, file: &str) -> String {
    let mut out = String::with_capacity(yaml_text.len());
    for line in yaml_text.lines() {
        if line.trim_start().starts_with("image") && line.contains(':') {
            out.push_str(&format!("image: {file}"));
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    out
}

fn site_toml(name: &str, map_yaml: &str, datum: Option<&Datum>) -> String {
    let mut s = format!(
        "#:schema ../../schemas/site.schema.json\n\
         # Site `{name}`, made by `budde site new` from a SLAM map. The map is\n\
         # kept as it came; add POIs with `budde site poi maps/{name} add NAME --at X,Y`\n\
         # and record routes with `budde record --site maps/{name} --from A --to B`.\n\
         name = \"{name}\"\n\
         # The navigability map (map_server YAML): free cells are where the robot may go.\n\
         map = \"{map_yaml}\"\n\
         # What the LiDAR sees, for scan matching: the SLAM map's occupied cells.\n\
         localization_map = \"localization.yaml\"\n\
         routes = \"routes.geojson\"\n\
         # The simulator's world, extruded from the map; add doors and crowds there.\n\
         world = \"world.toml\"\n\
         route_margin_m = 0.05\n"
    );
    match datum {
        Some(d) => s.push_str(&format!(
            "# The map frame's origin on the Earth, for GNSS (map x east, map y north).\n\
             gnss_datum = {{ lat0_deg = {}, lon0_deg = {}, height0_m = {}, map_from_enu_x_m = 0.0, map_from_enu_y_m = 0.0, map_from_enu_yaw_rad = 0.0 }}\n",
            d.lat0_deg, d.lon0_deg, d.height0_m
        )),
        None => s.push_str(
            "# Outdoors, give the map frame's origin on the Earth for GNSS, e.g.\n\
             # gnss_datum = { lat0_deg = 45.5106, lon0_deg = 9.1880, height0_m = 140.0, map_from_enu_x_m = 0.0, map_from_enu_y_m = 0.0, map_from_enu_yaw_rad = 0.0 }\n",
        ),
    }
    s
}

/// Writes the site folder `dir` from the map_server YAML `map`, with the
/// GNSS datum `LAT,LON,H` if given. The folder is built beside its final
/// place and renamed into it, so a failure leaves nothing.
pub fn create_site(dir: &Path, map: &Path, datum: Option<&str>) -> Result<NewSite, SetupError> {
    let name = dir
        .file_name()
        .and_then(|n| n.to_str())
        .filter(|n| !n.is_empty() && !n.starts_with('.'))
        .ok_or_else(|| {
            err(
                format!("{} does not end in a site name", dir.display()),
                "name the new folder, e.g. maps/clinic",
            )
        })?
        .to_string();
    if dir.exists() {
        return Err(err(
            format!("{} exists already", dir.display()),
            "choose a new folder, or remove the old one first",
        ));
    }
    let datum = datum.map(parse_datum).transpose()?;
    let grid = load_map(map).map_err(|e| {
        err(
            e.to_string(),
            "name the map_server YAML your SLAM tool saved (e.g. `ros2 run nav2_map_server map_saver_cli -f clinic` writes clinic.yaml and clinic.pgm)",
        )
    })?;
    let yaml_text =
        budde_core::limits::read_to_string_bounded(map, budde_core::limits::MAX_CONFIG_BYTES)
            .map_err(|e| io_err("read", map, &e))?;
    let image_written = image_of(&yaml_text).ok_or_else(|| {
        err(
            format!("{} has no `image:` key", map.display()),
            "a map_server YAML names its image",
        )
    })?;
    let image_src = map
        .parent()
        .unwrap_or_else(|| Path::new("."))
        .join(&image_written);
    let image_file = Path::new(&image_written)
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| {
            err(
                "the map's image has no file name",
                "check the YAML's `image:`",
            )
        })?
        .to_string();
    let yaml_file = map
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("map.yaml")
        .to_string();
    let reserved = [
        "localization.yaml",
        "localization.pgm",
        "site.toml",
        "world.toml",
        "routes.geojson",
    ];
    if reserved.contains(&yaml_file.as_str()) || reserved.contains(&image_file.as_str()) {
        return Err(err(
            format!(
                "the map's files ({yaml_file}, {image_file}) clash with the site's own file names"
            ),
            "rename the map's YAML and image (and its `image:` key) first",
        ));
    }

    // Built beside the final folder, then renamed into place.
    let parent = dir
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).map_err(|e| io_err("create", parent, &e))?;
    let staging = parent.join(format!(".{name}.new"));
    if staging.exists() {
        std::fs::remove_dir_all(&staging)
            .map_err(|e| io_err("remove the leftover", &staging, &e))?;
    }
    std::fs::create_dir(&staging).map_err(|e| io_err("create", &staging, &e))?;
    let written = (|| -> Result<(), SetupError> {
        std::fs::copy(&image_src, staging.join(&image_file))
            .map_err(|e| io_err("copy", &image_src, &e))?;
        let yaml_out = staging.join(&yaml_file);
        std::fs::write(&yaml_out, with_image(&yaml_text, &image_file))
            .map_err(|e| io_err("write", &yaml_out, &e))?;
        save_map(
            &budde_core::sim::floorgen::localization_grid_from_map(&grid),
            &staging.join("localization.yaml"),
            ImageFormat::Pgm,
        )
        .map_err(|e| err(e.to_string(), "check the folder's permissions"))?;
        RouteGraph::new(&name)
            .save(staging.join("routes.geojson"))
            .map_err(|e| err(e.to_string(), "check the folder's permissions"))?;
        let world = budde_core::sim::floorgen::world_toml_from_map(&grid, &name);
        let world_out = staging.join("world.toml");
        std::fs::write(&world_out, world).map_err(|e| io_err("write", &world_out, &e))?;
        let site_out = staging.join("site.toml");
        std::fs::write(&site_out, site_toml(&name, &yaml_file, datum.as_ref()))
            .map_err(|e| io_err("write", &site_out, &e))?;
        std::fs::rename(&staging, dir).map_err(|e| io_err("move the site into", dir, &e))
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_dir_all(&staging);
        return Err(e);
    }
    let free = grid.cells.iter().filter(|v| (0..=20).contains(*v)).count();
    let summary = format!(
        "created site `{name}` in {}\n  map {yaml_file} + {image_file}: {} × {} cells of {:.3} m ({:.0} × {:.0} m, {:.0} m² free)\n  localization.yaml + localization.pgm: the map's occupied cells\n  world.toml: the map's walls extruded to 2.5 m (doors and crowds: see its comments)\n  routes.geojson: empty\nnext: budde site poi {} add NAME --at X,Y[,YAW_DEG]\n",
        dir.display(),
        grid.width,
        grid.height,
        grid.resolution_m,
        grid.width_m(),
        grid.height_m(),
        free as f64 * grid.resolution_m * grid.resolution_m,
        dir.display()
    );
    Ok(NewSite { name, summary })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests fail loudly by design
mod tests {
    use super::*;

    #[test]
    fn the_image_line_is_rewritten_and_nothing_else() {
        let yaml = "image: ../maps/clinic.pgm # from slam\nmode: trinary\nresolution: 0.05\norigin: [-12.5, -8.0, 0.0]\n";
        assert_eq!(image_of(yaml).as_deref(), Some("../maps/clinic.pgm"));
        let out = with_image(yaml, "clinic.pgm");
        assert_eq!(
            out,
            "image: clinic.pgm\nmode: trinary\nresolution: 0.05\norigin: [-12.5, -8.0, 0.0]\n"
        );
        assert_eq!(image_of("image: \"a b.png\"\n").as_deref(), Some("a b.png"));
    }

    #[test]
    fn datums_are_parsed_with_their_ranges() {
        assert!(parse_datum("45.5,9.2,140").is_ok());
        assert!(parse_datum("1000,9.2,140").is_err());
        assert!(parse_datum("45,9").is_err());
    }
}
