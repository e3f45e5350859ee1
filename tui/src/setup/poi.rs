//! POIs as named nodes of the route graph, checked where they are made
//! (docs/site-setup.md, 2), for `budde site poi` and the TUI's POI editor.
//! Every edit re-reads the site, checks the place with
//! [`check_poi`] (footprint free, room for the user d0 behind the robot) and
//! writes the graph atomically through its own writer.

use std::path::{Path, PathBuf};

use budde_core::config::validate::poi::{PoiFit, PoiProblem, PoiRule, check_poi, nearest_fit};
use budde_core::config::{Profile, Robot, Site, Source};
use budde_core::geom::Vec2;
use budde_core::map::{OccupancyGrid, load_map};
use budde_core::planning::routes::RouteGraph;
use serde_json::Value;

use super::{SetupError, err, io_err};

/// The user's distance behind the robot when no profile is found, metres.
pub const DEFAULT_D0_M: f64 = 1.5;
/// The footprint checked when no robot file is at hand, metres.
pub const DEFAULT_FOOTPRINT_M: (f64, f64) = (0.6, 0.6);
/// How far from a rejected POI a fitting place is looked for, metres.
const HINT_SEARCH_M: f64 = 3.0;

/// Who asked, for the hints: the command line names its commands, the TUI
/// says what to do on the map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hints<'a> {
    /// `budde site poi <site> …`.
    Cli { site: &'a Path },
    /// The TUI's POI editor.
    Tui,
}

/// A site's files for POI editing, as read from disk.
#[derive(Debug, Clone)]
pub struct SiteFiles {
    pub site: Site,
    pub map: OccupancyGrid,
    pub routes_path: PathBuf,
    routes_text: String,
    pub graph: RouteGraph,
}

fn site_toml_path(site: &Path) -> PathBuf {
    if site.is_dir() {
        site.join("site.toml")
    } else {
        site.to_path_buf()
    }
}

/// Reads a site folder (or its `site.toml`): the site, its map and its route graph.
pub fn load_site(site: &Path) -> Result<SiteFiles, SetupError> {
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
    let routes_text = match budde_core::limits::read_to_string_bounded(
        &routes_path,
        budde_core::limits::MAX_ROUTES_BYTES,
    ) {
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
pub fn parse_at(text: &str) -> Result<(Vec2, Option<f64>), SetupError> {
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

/// The largest d0 among the profiles in `profiles_dir` (the user who needs
/// the most room), [`DEFAULT_D0_M`] if there are none.
pub fn project_d0_m(profiles_dir: &Path) -> f64 {
    let files = budde_core::config::validate::toml_files(profiles_dir);
    files
        .iter()
        .filter_map(|p| Source::read(p).ok()?.parse::<Profile>().ok())
        .map(|p| p.d0_m)
        .filter(|d| d.is_finite() && *d > 0.0)
        .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.max(d))))
        .unwrap_or(DEFAULT_D0_M)
}

/// The rule for `robot`'s footprint, the site's margin and the user's `d0_m`.
pub fn robot_rule(robot: &Path, d0_m: f64, files: &SiteFiles) -> Result<PoiRule, SetupError> {
    let robot_src = Source::read(robot).map_err(|d| {
        err(
            d.message,
            "name the robot file with --robot (default missions/robots/yape.toml, from the project root)",
        )
    })?;
    let robot: Robot = robot_src
        .parse()
        .map_err(|d| err(d.message, "run `budde validate` on the robot file"))?;
    Ok(PoiRule {
        length_m: robot.footprint.length_m,
        width_m: robot.footprint.width_m,
        margin_m: files.site.route_margin_m,
        d0_m,
    })
}

/// A POI name: letters, digits, '-' and '_', at most 64.
pub fn valid_name(name: &str) -> Result<(), SetupError> {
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
    hints: Hints<'_>,
) -> Result<PoiFit, SetupError> {
    check_poi(&files.map, at, yaw, rule)
        .map_err(|problem| refusal(files, rule, name, at, yaw, &problem, hints))
}

/// The error for a POI that does not fit at `at`: the problem, and where the
/// nearest place that fits is (searched within 3 m on a 0.05 m lattice).
pub fn refusal(
    files: &SiteFiles,
    rule: &PoiRule,
    name: &str,
    at: Vec2,
    yaw: Option<f64>,
    problem: &PoiProblem,
    hints: Hints<'_>,
) -> SetupError {
    let help = match nearest_fit(&files.map, at, yaw, rule, HINT_SEARCH_M) {
        Some((p, _)) => {
            let how = match hints {
                Hints::Cli { site } => format!(
                    "`budde site poi {} add {name} --at {:.2},{:.2}{}`",
                    site.display(),
                    p.x,
                    p.y,
                    yaw.map(|y| format!(",{:.0}", y.to_degrees()))
                        .unwrap_or_default()
                ),
                Hints::Tui => "move the cursor there".to_string(),
            };
            format!(
                "the nearest place that fits is ({:.2}, {:.2}) m, {:.2} m away: {how}",
                p.x,
                p.y,
                (p - at).norm(),
            )
        }
        None => format!(
            "no place within {HINT_SEARCH_M} m fits a {:.2} × {:.2} m robot with {:.2} m behind it for the user; choose open floor",
            rule.length_m, rule.width_m, rule.d0_m
        ),
    };
    err(
        format!(
            "POI `{name}` at ({:.2}, {:.2}) m does not fit: {problem}",
            at.x, at.y
        ),
        help,
    )
}

/// Writes the route graph's JSON after a feature-level edit, checked by the
/// graph's own reader first, then saved atomically.
fn save_features(files: &SiteFiles, root: Value) -> Result<(), SetupError> {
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

fn features_mut(root: &mut Value) -> Result<&mut Vec<Value>, SetupError> {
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
pub fn edges_of(graph: &RouteGraph, id: u64) -> Vec<String> {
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

/// Adds POI `name` at `at` (heading `yaw`, or any that fits), checked by
/// `rule`; returns what was done, one line.
pub fn add_poi(
    files: &SiteFiles,
    rule: &PoiRule,
    name: &str,
    at: Vec2,
    yaw: Option<f64>,
    hints: Hints<'_>,
) -> Result<String, SetupError> {
    valid_name(name)?;
    if files.graph.node_by_name(name).is_some() {
        return Err(err(
            format!("POI `{name}` exists already"),
            match hints {
                Hints::Cli { site } => format!(
                    "move it with `budde site poi {} move {name} --at X,Y`",
                    site.display()
                ),
                Hints::Tui => {
                    "choose another name, or select that POI (Tab) and move it (Enter)".into()
                }
            },
        ));
    }
    let fit = check_place(files, rule, name, at, yaw, hints)?;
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
    save_features(files, root)?;
    Ok(format!(
        "added POI `{name}` (node {id}) at ({:.2}, {:.2}) m; the user stands at ({:.2}, {:.2}) m when the robot leaves along {:.0}°",
        at.x,
        at.y,
        fit.user_at.x,
        fit.user_at.y,
        fit.heading_rad.to_degrees()
    ))
}

/// Refuses to change POI `name` if edges use it, naming them.
fn refuse_if_used(files: &SiteFiles, name: &str, id: u64, help: &str) -> Result<(), SetupError> {
    let edges = edges_of(&files.graph, id);
    if edges.is_empty() {
        return Ok(());
    }
    Err(err(
        format!("POI `{name}` is used by edges {}", edges.join(", ")),
        help,
    ))
}

/// Moves POI `name` (no edge may use it) to `at`, checked by `rule`; a
/// `yaw` replaces its heading, `None` keeps it.
pub fn move_poi(
    files: &SiteFiles,
    rule: &PoiRule,
    name: &str,
    at: Vec2,
    yaw: Option<f64>,
    hints: Hints<'_>,
) -> Result<String, SetupError> {
    let node = files
        .graph
        .node_by_name(name)
        .ok_or_else(|| unknown_poi(files, name))?;
    refuse_if_used(
        files,
        name,
        node.id,
        match hints {
            Hints::Cli { .. } => {
                "an edge ends where it was recorded: remove those edges (`budde record --undo`, or re-record them with --replace after the move) first"
            }
            Hints::Tui => {
                "an edge ends where it was recorded: undo those edges in the record screen (u) first"
            }
        },
    )?;
    check_place(files, rule, name, at, yaw, hints)?;
    let id = node.id;
    let mut root: Value = serde_json::from_str(&files.routes_text)
        .map_err(|e| err(e.to_string(), "fix the route graph"))?;
    for f in features_mut(&mut root)?.iter_mut() {
        if is_point(f) && f.pointer("/properties/id").and_then(Value::as_u64) == Some(id) {
            f["geometry"]["coordinates"] = serde_json::json!([at.x, at.y]);
            if let Some(y) = yaw {
                f["properties"]["metadata"]["yaw_deg"] = serde_json::json!(round3(y.to_degrees()));
            }
        }
    }
    save_features(files, root)?;
    Ok(format!(
        "moved POI `{name}` to ({:.2}, {:.2}) m",
        at.x, at.y
    ))
}

/// Removes POI `name`; refused, naming them, if edges use it.
pub fn remove_poi(files: &SiteFiles, name: &str) -> Result<String, SetupError> {
    let node = files
        .graph
        .node_by_name(name)
        .ok_or_else(|| unknown_poi(files, name))?;
    refuse_if_used(
        files,
        name,
        node.id,
        "remove those edges first; a route graph keeps no edge without its ends",
    )?;
    let id = node.id;
    let mut root: Value = serde_json::from_str(&files.routes_text)
        .map_err(|e| err(e.to_string(), "fix the route graph"))?;
    features_mut(&mut root)?.retain(|f| {
        !(is_point(f) && f.pointer("/properties/id").and_then(Value::as_u64) == Some(id))
    });
    save_features(files, root)?;
    Ok(format!("removed POI `{name}` (node {id})"))
}

/// The heading a POI was given (`yaw_deg` in its metadata), radians.
pub fn poi_yaw_rad(graph: &RouteGraph, name: &str) -> Option<f64> {
    graph
        .node_by_name(name)?
        .properties
        .get("metadata")
        .and_then(|m| m.get("yaw_deg"))
        .and_then(Value::as_f64)
        .filter(|y| y.is_finite())
        .map(f64::to_radians)
}

fn round3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

fn unknown_poi(files: &SiteFiles, name: &str) -> SetupError {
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

/// The POIs with their places and edges: a table for a terminal, or JSON.
pub fn list(files: &SiteFiles, json: bool) -> String {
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
    fn places_are_parsed_with_their_ranges() {
        assert_eq!(parse_at("1.5,2").unwrap().0, Vec2::new(1.5, 2.0));
        let (_, yaw) = parse_at("1,2,90").unwrap();
        assert!((yaw.unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(parse_at("1").is_err());
        assert!(parse_at("1,nan").is_err());
    }
}
