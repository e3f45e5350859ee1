//! Loading and checking a site: its file, navigability map, route graph and
//! world, and the clearance of every route edge against the map.

use super::Validator;
use super::clearance::check_edge;
use crate::config::diagnostic::Diagnostic;
use crate::config::{Robot, Site, Source};
use crate::map::{MapError, OccupancyGrid};
use crate::planning::routes::{RouteError, RouteGraph};
use std::path::{Path, PathBuf};

/// A site with its map and route graph loaded.
#[derive(Debug)]
pub struct LoadedSite {
    pub site: Site,
    pub src: Source,
    pub map: OccupancyGrid,
    pub map_path: PathBuf,
    /// The map the scan matcher uses, when the site has one.
    pub localization_map: Option<OccupancyGrid>,
    pub graph: RouteGraph,
    pub routes_src: Source,
    pub world_path: Option<PathBuf>,
}

pub(super) fn load_site(v: &mut Validator, src: Source) -> Option<LoadedSite> {
    let site: Site = match src.parse() {
        Ok(s) => s,
        Err(d) => {
            v.push(d);
            return None;
        }
    };
    let mut found = Vec::new();
    super::limits::check_rules(&src, crate::config::ConfigKind::Site, &site, &mut found);
    found.into_iter().for_each(|d| v.push(d));
    let map_path = v.reference(&src, "map", &site.map);
    let routes_path = v.reference(&src, "routes", &site.routes);
    let world_path = site
        .world
        .as_ref()
        .and_then(|w| v.reference(&src, "world", w));
    let loc_path = site
        .localization_map
        .as_ref()
        .and_then(|m| v.reference(&src, "localization_map", m));
    let localization_map = loc_path
        .as_ref()
        .and_then(|p| match crate::map::load_map(p) {
            Ok(m) => Some(m),
            Err(e) => {
                v.push(map_error(&e, &src, p));
                None
            }
        });
    if let Some(w) = &world_path
        && let Some(wsrc) = v.read(w)
    {
        check_world_file(v, &wsrc);
    }
    let map = map_path
        .as_ref()
        .and_then(|p| match crate::map::load_map(p) {
            Ok(m) => Some(m),
            Err(e) => {
                v.push(map_error(&e, &src, p));
                None
            }
        });
    let graph = routes_path.as_ref().and_then(|p| {
        let rsrc = v.read(p)?;
        match RouteGraph::from_str(&rsrc.text, &rsrc.path.display().to_string()) {
            Ok(g) => {
                for w in g.warnings() {
                    v.push(route_error(w, &rsrc));
                }
                if g.poi_names().next().is_none() {
                    v.push(
                        Diagnostic::error(
                            &rsrc.path,
                            "routes::no-poi",
                            "the route graph has no named POI",
                        )
                        .with_help("give nodes a `metadata.name` such as \"entrance\""),
                    );
                }
                Some((g, rsrc))
            }
            Err(e) => {
                v.push(route_error(&e, &rsrc));
                None
            }
        }
    });
    let (map, (graph, routes_src)) = (map?, graph?);
    Some(LoadedSite {
        site,
        src,
        map,
        map_path: map_path?,
        localization_map,
        graph,
        routes_src,
        world_path,
    })
}

fn map_error(e: &MapError, site: &Source, map_path: &Path) -> Diagnostic {
    let yaml_text =
        crate::limits::read_to_string_bounded(map_path, crate::limits::MAX_CONFIG_BYTES)
            .unwrap_or_default();
    let image_line = yaml_text
        .lines()
        .position(|l| l.trim_start().starts_with("image"))
        .map(|i| i + 1);
    let d = match (e.location(), image_line) {
        // A missing or unreadable image is the YAML's `image:` line's fault.
        (None, Some(line))
            if matches!(
                e.code(),
                "map::missing-image" | "map::corrupt-image" | "map::unsupported-image"
            ) =>
        {
            Diagnostic::error(map_path, e.code(), map_message(e)).at_line_col(&yaml_text, line, 1)
        }
        (loc, _) => match loc {
            Some((file, line, column)) => {
                let text =
                    crate::limits::read_to_string_bounded(&file, crate::limits::MAX_CONFIG_BYTES)
                        .unwrap_or_default();
                Diagnostic::error(&file, e.code(), map_message(e)).at_line_col(&text, line, column)
            }
            None => site.error_at("map", e.code(), e.to_string()),
        },
    };
    d.with_help(map_help(e.code()))
}

/// A map error for a map YAML validated on its own: at the YAML's line, or
/// at the file the error names.
pub(super) fn map_error_alone(e: &MapError, yaml: &Source) -> Diagnostic {
    let d = match e.location() {
        Some((file, line, column)) => {
            let text = if file == yaml.path {
                yaml.text.clone()
            } else {
                crate::limits::read_to_string_bounded(&file, crate::limits::MAX_CONFIG_BYTES)
                    .unwrap_or_default()
            };
            Diagnostic::error(&file, e.code(), map_message(e)).at_line_col(&text, line, column)
        }
        None => {
            let line = yaml
                .text
                .lines()
                .position(|l| l.trim_start().starts_with("image"))
                .map_or(1, |i| i + 1);
            Diagnostic::error(&yaml.path, e.code(), map_message(e)).at_line_col(&yaml.text, line, 1)
        }
    };
    d.with_help(map_help(e.code()))
}

/// The map error's text without the `file[:line:col]: ` it starts with: the
/// diagnostic prints its own location, once.
fn map_message(e: &MapError) -> String {
    let text = e.to_string();
    if let Some((file, line, column)) = e.location()
        && let Some(rest) = text.strip_prefix(&format!("{}:{line}:{column}: ", file.display()))
    {
        return rest.to_string();
    }
    match text.split_once(": ") {
        Some((head, rest)) if std::path::Path::new(head).extension().is_some() => rest.to_string(),
        _ => text,
    }
}

fn map_help(code: &str) -> String {
    match code {
        "map::missing-image" => "the image path is relative to the map's YAML".to_string(),
        "map::corrupt-image" => "re-export the image named by the YAML's `image:` key".to_string(),
        _ => {
            "see the ROS map_server map format (image, resolution, origin, thresholds)".to_string()
        }
    }
}

pub(super) fn route_error(e: &RouteError, src: &Source) -> Diagnostic {
    // The error's text starts with its own `file:line:col: `; ours carries that.
    let text = e.to_string();
    let message = e
        .location()
        .and_then(|l| text.strip_prefix(&format!("{l}: ")))
        .unwrap_or(&text)
        .to_string();
    let mut d = if e.is_warning() {
        Diagnostic::warning(&src.path, e.code(), message)
    } else {
        Diagnostic::error(&src.path, e.code(), message)
    };
    if let Some(loc) = e.location() {
        d = d.at_line_col(&src.text, loc.line, loc.column);
    }
    d
}

/// The world file: parsed with our diagnostics, then checked by the
/// simulator's own domain rules, each issue placed at its field.
pub(super) fn check_world_file(v: &mut Validator, src: &Source) {
    let world: crate::sim::WorldConfig = match src.parse() {
        Ok(w) => w,
        Err(d) => return v.push(d),
    };
    if let Err(issues) = world.validate() {
        for issue in issues {
            // `walls[2].polyline` → `walls.2.polyline` for the locator.
            let dotted = issue.field.replace('[', ".").replace(']', "");
            v.push(src.error_at(&dotted, "world::invalid-field", issue.to_string()));
        }
    }
}

/// One edge's narrowest gap, for the validator's report.
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeGapRow {
    pub routes: std::path::PathBuf,
    pub edge_id: u64,
    /// The edge's end node names (or `node <id>`).
    pub from: String,
    pub to: String,
    /// The footprint it was swept with, length × width, metres.
    pub footprint_m: (f64, f64),
    /// The site's margin: a gap under it breaks the rule.
    pub margin_m: f64,
    pub gap: super::EdgeGap,
}

/// Gaps wider than this are reported as "≥" it, metres.
const GAP_SEARCH_M: f64 = 1.0;

/// Sweeps every edge with the robot's footprint plus the site's margin
/// (errors for the edges that break the rule) and measures each edge's
/// narrowest gap.
pub(super) fn check_clearance(
    site: &LoadedSite,
    robot: &Robot,
    out: &mut Vec<Diagnostic>,
    gaps: &mut Vec<EdgeGapRow>,
) {
    let name = |id: u64| {
        site.graph
            .node_by_id(id)
            .and_then(|n| n.name().map(str::to_string))
            .unwrap_or_else(|| format!("node {id}"))
    };
    let (length_m, width_m) = (robot.footprint.length_m, robot.footprint.width_m);
    if !crate::config::rules::sweepable_sizes(length_m, width_m, site.site.route_margin_m) {
        return;
    }
    for edge in site.graph.edges() {
        gaps.push(EdgeGapRow {
            routes: site.routes_src.path.clone(),
            edge_id: edge.id,
            from: name(edge.start_id),
            to: name(edge.end_id),
            footprint_m: (length_m, width_m),
            margin_m: site.site.route_margin_m,
            gap: super::narrowest_gap(&site.map, edge, length_m, width_m, GAP_SEARCH_M),
        });
    }
    for edge in site.graph.edges() {
        let Some(v) = check_edge(
            &site.map,
            edge,
            robot.footprint.length_m,
            robot.footprint.width_m,
            site.site.route_margin_m,
        ) else {
            continue;
        };
        let msg = format!(
            "edge {} ({} → {}) sweeps {} at ({:.2}, {:.2}) m, {:.2} m along the edge (robot at ({:.2}, {:.2}) m)",
            edge.id,
            name(edge.start_id),
            name(edge.end_id),
            v.cell,
            v.cell_at.x,
            v.cell_at.y,
            v.station_m,
            v.robot_at.x,
            v.robot_at.y,
        );
        let mut d = Diagnostic::error(&site.routes_src.path, "routes::clearance", msg).with_help(format!(
            "re-record the edge away from obstacles, grass and stairs (footprint {:.2} × {:.2} m plus {:.2} m margin)",
            robot.footprint.length_m, robot.footprint.width_m, site.site.route_margin_m
        ));
        if let Some(off) = edge_offset(&site.routes_src.text, edge.id) {
            d = d.at_span(&site.routes_src.text, off..off);
        }
        out.push(d);
    }
}

/// Byte offset of the `"id"` of the edge feature with this id: the occurrence
/// of `"id": <id>` whose feature (the text between two `"Feature"` markers)
/// also holds a `startid`.
fn edge_offset(text: &str, id: u64) -> Option<usize> {
    let needle = format!("\"id\": {id}");
    let mut from = 0;
    while let Some(i) = text[from..].find(&needle) {
        let at = from + i;
        let end_of_number = at + needle.len();
        let whole = !text
            .as_bytes()
            .get(end_of_number)
            .is_some_and(u8::is_ascii_digit);
        let start = text[..at].rfind("\"Feature\"").unwrap_or(0);
        let end = text[end_of_number..]
            .find("\"Feature\"")
            .map_or(text.len(), |n| end_of_number + n);
        if whole && text[start..end].contains("\"startid\"") {
            return Some(at);
        }
        from = end_of_number;
    }
    None
}

#[cfg(test)]
mod tests {
    use super::edge_offset;

    #[test]
    fn finds_the_edge_not_the_node_with_the_same_id() {
        let text = r#"{"features": [
 {"type": "Feature", "properties": {"id": 1}},
 {"type": "Feature", "properties": {"id": 1, "startid": 0, "endid": 2}},
 {"type": "Feature", "properties": {"id": 12, "startid": 1, "endid": 2}}
]}"#;
        let at = edge_offset(text, 1).expect("edge 1");
        assert_eq!(crate::config::diagnostic::line_col(text, at).0, 3);
        let at = edge_offset(text, 12).expect("edge 12");
        assert_eq!(crate::config::diagnostic::line_col(text, at).0, 4);
        assert_eq!(edge_offset(text, 7), None);
    }
}
