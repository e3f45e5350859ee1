//! `budde site new` and `budde site poi`: a facility set up from its SLAM map
//! with the tool's own commands (docs/site-setup.md).
//!
//! - `site new maps/<name> --map <slam.yaml> [--datum LAT,LON,H]` writes the
//!   site folder: the map as it came (PGM or PNG, its YAML values kept), a
//!   localization map derived from it, an empty route graph, a `world.toml`
//!   extruded from the map, and `site.toml` naming them. The folder is built
//!   beside its final place and renamed into it, so a failure leaves nothing.
//! - `site poi maps/<name> add|move|remove|list`: POIs are named nodes of the
//!   route graph, checked where they are made (footprint free, room for the
//!   user d0 behind the robot), written atomically.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use budde_core::config::validate::poi::{PoiFit, PoiRule, check_poi, nearest_fit};
use budde_core::config::{Profile, Robot, Site, Source};
use budde_core::geom::Vec2;
use budde_core::localization::Datum;
use budde_core::map::{ImageFormat, OccupancyGrid, load_map, save_map};
use budde_core::planning::routes::RouteGraph;
use serde_json::Value;

/// The user's distance behind the robot when no profile is found, metres.
const DEFAULT_D0_M: f64 = 1.5;
/// How far from a rejected POI a fitting place is looked for, metres.
const HINT_SEARCH_M: f64 = 3.0;

fn fail_with_help(message: impl std::fmt::Display, help: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {message}");
    eprintln!("  help: {help}");
    ExitCode::from(1)
}

/// What `budde site new` was asked.
#[derive(Debug, Clone)]
pub struct NewArgs {
    pub dir: PathBuf,
    pub map: PathBuf,
    pub datum: Option<String>,
}

/// `budde site new`.
pub fn new_site(args: &NewArgs) -> ExitCode {
    match build_site(args) {
        Ok(summary) => {
            print!("{summary}");
            ExitCode::SUCCESS
        }
        Err(e) => fail_with_help(e.message, e.help),
    }
}

#[derive(Debug)]
struct SiteError {
    message: String,
    help: String,
}

fn err(message: impl Into<String>, help: impl Into<String>) -> SiteError {
    SiteError {
        message: message.into(),
        help: help.into(),
    }
}

fn io_err(what: &str, path: &Path, e: &std::io::Error) -> SiteError {
    err(
        format!("cannot {what} {}: {e}", path.display()),
        "check the path and its permissions",
    )
}

/// `LAT,LON,H` in degrees, degrees and metres.
fn parse_datum(text: &str) -> Result<Datum, SiteError> {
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
pub(crate) fn image_of(yaml_text: &str) -> Option<String> {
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

fn build_site(args: &NewArgs) -> Result<String, SiteError> {
    let dir = &args.dir;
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
    let datum = args.datum.as_deref().map(parse_datum).transpose()?;
    let grid = load_map(&args.map).map_err(|e| {
        err(
            e.to_string(),
            "name the map_server YAML your SLAM tool saved (e.g. `ros2 run nav2_map_server map_saver_cli -f clinic` writes clinic.yaml and clinic.pgm)",
        )
    })?;
    let yaml_text =
        std::fs::read_to_string(&args.map).map_err(|e| io_err("read", &args.map, &e))?;
    let image_written = image_of(&yaml_text).ok_or_else(|| {
        err(
            format!("{} has no `image:` key", args.map.display()),
            "a map_server YAML names its image",
        )
    })?;
    let image_src = args
        .map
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
    let yaml_file = args
        .map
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
    let written = (|| -> Result<(), SiteError> {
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
    Ok(format!(
        "created site `{name}` in {}\n  map {yaml_file} + {image_file}: {} × {} cells of {:.3} m ({:.0} × {:.0} m, {:.0} m² free)\n  localization.yaml + localization.pgm: the map's occupied cells\n  world.toml: the map's walls extruded to 2.5 m (doors and crowds: see its comments)\n  routes.geojson: empty\nnext: budde site poi {} add NAME --at X,Y[,YAW_DEG]\n",
        dir.display(),
        grid.width,
        grid.height,
        grid.resolution_m,
        grid.width_m(),
        grid.height_m(),
        free as f64 * grid.resolution_m * grid.resolution_m,
        dir.display()
    ))
}

// ---------------------------------------------------------------- POIs

/// `budde site poi` actions.
#[derive(Debug, Clone)]
pub enum PoiAction {
    Add { name: String, at: String },
    Move { name: String, at: String },
    Remove { name: String },
    List { json: bool },
}

/// What `budde site poi` was asked.
#[derive(Debug, Clone)]
pub struct PoiArgs {
    pub site: PathBuf,
    pub action: PoiAction,
    pub robot: PathBuf,
    pub d0_m: Option<f64>,
}

/// A site's files for POI editing.
struct SiteFiles {
    site: Site,
    map: OccupancyGrid,
    routes_path: PathBuf,
    routes_text: String,
    graph: RouteGraph,
}

fn site_toml_path(site: &Path) -> PathBuf {
    if site.is_dir() {
        site.join("site.toml")
    } else {
        site.to_path_buf()
    }
}

fn load_site(site: &Path) -> Result<SiteFiles, SiteError> {
    let toml_path = site_toml_path(site);
    let src = Source::read(&toml_path).map_err(|d| {
        err(
            d.message,
            "name a site folder made by `budde site new`, e.g. maps/clinic",
        )
    })?;
    let parsed: Site = src.parse().map_err(|d| {
        err(
            format!(
                "{}:{}:{}: {}",
                toml_path.display(),
                d.line,
                d.column,
                d.message
            ),
            d.help.unwrap_or_else(|| "fix site.toml".into()),
        )
    })?;
    let dir = toml_path.parent().unwrap_or(Path::new("."));
    let map_path = dir.join(&parsed.map);
    let map =
        load_map(&map_path).map_err(|e| err(e.to_string(), "check the map named by site.toml"))?;
    let routes_path = dir.join(&parsed.routes);
    let routes_text = match std::fs::read_to_string(&routes_path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            RouteGraph::new(&parsed.name).to_string()
        }
        Err(e) => return Err(io_err("read", &routes_path, &e)),
    };
    let graph =
        RouteGraph::from_str(&routes_text, &routes_path.display().to_string()).map_err(|e| {
            err(
                e.to_string(),
                "fix the route graph, or undo the last recording",
            )
        })?;
    Ok(SiteFiles {
        site: parsed,
        map,
        routes_path,
        routes_text,
        graph,
    })
}

/// `X,Y` or `X,Y,YAW_DEG`.
fn parse_at(text: &str) -> Result<(Vec2, Option<f64>), SiteError> {
    let numbers: Option<Vec<f64>> = text
        .split(',')
        .map(|p| p.trim().parse::<f64>().ok())
        .collect();
    let hint = "write the place as X,Y in metres in the map frame, or X,Y,YAW_DEG with the heading the robot leaves along";
    match numbers.as_deref() {
        Some([x, y]) if x.is_finite() && y.is_finite() => Ok((Vec2::new(*x, *y), None)),
        Some([x, y, yaw]) if x.is_finite() && y.is_finite() && yaw.is_finite() => {
            Ok((Vec2::new(*x, *y), Some(yaw.to_radians())))
        }
        _ => Err(err(
            format!("`--at {text}` is not X,Y or X,Y,YAW_DEG"),
            hint,
        )),
    }
}

/// The largest d0 among the project's profiles (the user who needs the most room).
fn project_d0_m() -> f64 {
    let files = budde_core::config::validate::toml_files(Path::new("missions/profiles"));
    files
        .iter()
        .filter_map(|p| Source::read(p).ok()?.parse::<Profile>().ok())
        .map(|p| p.d0_m)
        .filter(|d| d.is_finite() && *d > 0.0)
        .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.max(d))))
        .unwrap_or(DEFAULT_D0_M)
}

fn poi_rule(args: &PoiArgs, files: &SiteFiles) -> Result<PoiRule, SiteError> {
    let robot_src = Source::read(&args.robot).map_err(|d| {
        err(
            d.message,
            "name the robot file with --robot (default missions/robots/yape.toml, from the project root)",
        )
    })?;
    let robot: Robot = robot_src
        .parse()
        .map_err(|d| err(d.message, "run `budde validate` on the robot file"))?;
    let d0_m = args.d0_m.unwrap_or_else(project_d0_m);
    Ok(PoiRule {
        length_m: robot.footprint.length_m,
        width_m: robot.footprint.width_m,
        margin_m: files.site.route_margin_m,
        d0_m,
    })
}

fn valid_name(name: &str) -> Result<(), SiteError> {
    let ok = !name.is_empty()
        && name.len() <= 64
        && name
            .chars()
            .all(|c| c.is_alphanumeric() || c == '-' || c == '_');
    if ok {
        Ok(())
    } else {
        Err(err(
            format!("`{name}` is not a POI name"),
            "use letters, digits, '-' and '_' (at most 64), e.g. radiology or room-12",
        ))
    }
}

/// Checks a place for a POI, with the nearest fitting place as the hint.
fn check_place(
    files: &SiteFiles,
    rule: &PoiRule,
    name: &str,
    at: Vec2,
    yaw: Option<f64>,
    site_arg: &Path,
) -> Result<PoiFit, SiteError> {
    check_poi(&files.map, at, yaw, rule).map_err(|problem| {
        let help = match nearest_fit(&files.map, at, yaw, rule, HINT_SEARCH_M) {
            Some((p, _)) => format!(
                "the nearest place that fits is ({:.2}, {:.2}) m, {:.2} m away: `budde site poi {} add {name} --at {:.2},{:.2}{}`",
                p.x,
                p.y,
                (p - at).norm(),
                site_arg.display(),
                p.x,
                p.y,
                yaw.map(|y| format!(",{:.0}", y.to_degrees())).unwrap_or_default()
            ),
            None => format!(
                "no place within {HINT_SEARCH_M} m fits a {:.2} × {:.2} m robot with {:.2} m behind it for the user; choose open floor",
                rule.length_m, rule.width_m, rule.d0_m
            ),
        };
        err(format!("POI `{name}` at ({:.2}, {:.2}) m does not fit: {problem}", at.x, at.y), help)
    })
}

/// Writes the route graph's JSON after a feature-level edit, checked by the
/// graph's own reader first, then saved atomically.
fn save_features(files: &SiteFiles, root: Value) -> Result<(), SiteError> {
    let text = serde_json::to_string(&root).map_err(|e| err(e.to_string(), "report this"))?;
    let graph =
        RouteGraph::from_str(&text, &files.routes_path.display().to_string()).map_err(|e| {
            err(
                e.to_string(),
                "the edit would break the route graph; nothing was written",
            )
        })?;
    graph
        .save(&files.routes_path)
        .map_err(|e| err(e.to_string(), "check the folder's permissions"))
}

fn features_mut(root: &mut Value) -> Result<&mut Vec<Value>, SiteError> {
    root.get_mut("features")
        .and_then(Value::as_array_mut)
        .ok_or_else(|| {
            err(
                "the route graph has no `features` list",
                "fix the route graph",
            )
        })
}

fn is_point(feature: &Value) -> bool {
    feature.pointer("/geometry/type").and_then(Value::as_str) == Some("Point")
}

/// The edges that start or end at node `id`, as "id (from → to)".
fn edges_of(graph: &RouteGraph, id: u64) -> Vec<String> {
    let name = |n: u64| {
        graph
            .node_by_id(n)
            .and_then(|x| x.name().map(str::to_string))
            .unwrap_or_else(|| format!("node {n}"))
    };
    graph
        .edges()
        .filter(|e| e.start_id == id || e.end_id == id)
        .map(|e| format!("{} ({} → {})", e.id, name(e.start_id), name(e.end_id)))
        .collect()
}

/// `budde site poi`.
pub fn poi(args: &PoiArgs) -> ExitCode {
    match poi_inner(args) {
        Ok(out) => {
            print!("{out}");
            ExitCode::SUCCESS
        }
        Err(e) => fail_with_help(e.message, e.help),
    }
}

fn poi_inner(args: &PoiArgs) -> Result<String, SiteError> {
    let files = load_site(&args.site)?;
    match &args.action {
        PoiAction::List { json } => Ok(list(&files, *json)),
        PoiAction::Add { name, at } => {
            valid_name(name)?;
            let (at, yaw) = parse_at(at)?;
            if files.graph.node_by_name(name).is_some() {
                return Err(err(
                    format!("POI `{name}` exists already"),
                    format!(
                        "move it with `budde site poi {} move {name} --at X,Y`",
                        args.site.display()
                    ),
                ));
            }
            let rule = poi_rule(args, &files)?;
            let fit = check_place(&files, &rule, name, at, yaw, &args.site)?;
            let mut root: Value = serde_json::from_str(&files.routes_text)
                .map_err(|e| err(e.to_string(), "fix the route graph"))?;
            let id = files.graph.next_free_node_id();
            let mut metadata = serde_json::json!({ "name": name });
            if let Some(y) = yaw {
                metadata["yaw_deg"] = serde_json::json!(round3(y.to_degrees()));
            }
            let feature = serde_json::json!({
                "type": "Feature",
                "properties": { "id": id, "metadata": metadata },
                "geometry": { "type": "Point", "coordinates": [at.x, at.y] },
            });
            // Nodes before edges, as the writer orders them.
            let features = features_mut(&mut root)?;
            let first_edge = features
                .iter()
                .position(|f| !is_point(f))
                .unwrap_or(features.len());
            features.insert(first_edge, feature);
            save_features(&files, root)?;
            Ok(format!(
                "added POI `{name}` (node {id}) at ({:.2}, {:.2}) m; the user stands at ({:.2}, {:.2}) m when the robot leaves along {:.0}°\n",
                at.x,
                at.y,
                fit.user_at.x,
                fit.user_at.y,
                fit.heading_rad.to_degrees()
            ))
        }
        PoiAction::Move { name, at } => {
            let (at, yaw) = parse_at(at)?;
            let node = files
                .graph
                .node_by_name(name)
                .ok_or_else(|| unknown_poi(&files, name))?;
            let edges = edges_of(&files.graph, node.id);
            if !edges.is_empty() {
                return Err(err(
                    format!("POI `{name}` is used by edges {}", edges.join(", ")),
                    "an edge ends where it was recorded: remove those edges (`budde record --undo`, or re-record them with --replace after the move) first",
                ));
            }
            let rule = poi_rule(args, &files)?;
            check_place(&files, &rule, name, at, yaw, &args.site)?;
            let id = node.id;
            let mut root: Value = serde_json::from_str(&files.routes_text)
                .map_err(|e| err(e.to_string(), "fix the route graph"))?;
            for f in features_mut(&mut root)?.iter_mut() {
                if is_point(f) && f.pointer("/properties/id").and_then(Value::as_u64) == Some(id) {
                    f["geometry"]["coordinates"] = serde_json::json!([at.x, at.y]);
                    if let Some(y) = yaw {
                        f["properties"]["metadata"]["yaw_deg"] =
                            serde_json::json!(round3(y.to_degrees()));
                    }
                }
            }
            save_features(&files, root)?;
            Ok(format!(
                "moved POI `{name}` to ({:.2}, {:.2}) m\n",
                at.x, at.y
            ))
        }
        PoiAction::Remove { name } => {
            let node = files
                .graph
                .node_by_name(name)
                .ok_or_else(|| unknown_poi(&files, name))?;
            let edges = edges_of(&files.graph, node.id);
            if !edges.is_empty() {
                return Err(err(
                    format!("POI `{name}` is used by edges {}", edges.join(", ")),
                    "remove those edges first; a route graph keeps no edge without its ends",
                ));
            }
            let id = node.id;
            let mut root: Value = serde_json::from_str(&files.routes_text)
                .map_err(|e| err(e.to_string(), "fix the route graph"))?;
            features_mut(&mut root)?.retain(|f| {
                !(is_point(f) && f.pointer("/properties/id").and_then(Value::as_u64) == Some(id))
            });
            save_features(&files, root)?;
            Ok(format!("removed POI `{name}` (node {id})\n"))
        }
    }
}

fn round3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

fn unknown_poi(files: &SiteFiles, name: &str) -> SiteError {
    let names: Vec<&str> = files.graph.poi_names().map(|(n, _)| n).collect();
    err(
        format!("`{name}` is not a POI of site `{}`", files.site.name),
        if names.is_empty() {
            "the site has no POI yet".to_string()
        } else {
            format!("its POIs: {}", names.join(", "))
        },
    )
}

/// A POI as listed: name, node id, place, heading and the edges using it.
type PoiRow = (String, u64, Vec2, Option<f64>, Vec<String>);

fn list(files: &SiteFiles, json: bool) -> String {
    let mut rows: Vec<PoiRow> = files
        .graph
        .nodes()
        .filter_map(|n| {
            let name = n.name()?.to_string();
            let yaw = n
                .properties
                .get("metadata")
                .and_then(|m| m.get("yaw_deg"))
                .and_then(Value::as_f64);
            Some((name, n.id, n.position, yaw, edges_of(&files.graph, n.id)))
        })
        .collect();
    rows.sort_by(|a, b| a.0.cmp(&b.0));
    if json {
        let list: Vec<Value> = rows
            .iter()
            .map(|(name, id, p, yaw, edges)| {
                serde_json::json!({ "name": name, "id": id, "x_m": p.x, "y_m": p.y, "yaw_deg": yaw, "edges": edges })
            })
            .collect();
        return format!(
            "{}\n",
            serde_json::to_string_pretty(&list).unwrap_or_else(|_| "[]".into())
        );
    }
    let mut out = format!("POIs of site `{}` ({}):\n", files.site.name, rows.len());
    for (name, id, p, yaw, edges) in rows {
        out.push_str(&format!(
            "  {name:<20} node {id:<4} ({:8.2}, {:8.2}) m{}  {} edges\n",
            p.x,
            p.y,
            yaw.map(|y| format!("  yaw {y:.0}°")).unwrap_or_default(),
            edges.len()
        ));
    }
    out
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
    fn places_and_datums_are_parsed_with_their_ranges() {
        assert_eq!(parse_at("1.5,2").unwrap().0, Vec2::new(1.5, 2.0));
        let (_, yaw) = parse_at("1,2,90").unwrap();
        assert!((yaw.unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(parse_at("1").is_err());
        assert!(parse_at("1,nan").is_err());
        assert!(parse_datum("45.5,9.2,140").is_ok());
        assert!(parse_datum("1000,9.2,140").is_err());
        assert!(parse_datum("45,9").is_err());
    }
}
