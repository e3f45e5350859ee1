//! `budde site poi`: POIs as named nodes of the route graph, checked where
//! they are made (docs/site-setup.md, 2).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use budde_core::config::validate::poi::{PoiFit, PoiRule, check_poi, nearest_fit};
use budde_core::config::{Profile, Robot, Site, Source};
use budde_core::geom::Vec2;
use budde_core::map::{OccupancyGrid, load_map};
use budde_core::planning::routes::RouteGraph;
use serde_json::Value;

use super::{SiteError, err, fail_with_help, io_err};

/// The user's distance behind the robot when no profile is found, metres.
const DEFAULT_D0_M: f64 = 1.5;
/// How far from a rejected POI a fitting place is looked for, metres.
const HINT_SEARCH_M: f64 = 3.0;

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
    fn places_are_parsed_with_their_ranges() {
        assert_eq!(parse_at("1.5,2").unwrap().0, Vec2::new(1.5, 2.0));
        let (_, yaw) = parse_at("1,2,90").unwrap();
        assert!((yaw.unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(parse_at("1").is_err());
        assert!(parse_at("1,nan").is_err());
    }
}
