//! From accepted poses to the recorded edge(s): decimation, Douglas–Peucker,
//! snapping the ends, cue stations and metadata (docs/design.md §3 "Route graph", §4.8).

use budde_core::geom::Vec2;
use budde_core::planning::routes::{CueAnnotation, LocalizationQuality, cues_value};
use serde_json::{Map, Value, json};

use super::decimate::decimate;
use super::polyline::{closest_on_segment, length_m};
use super::session::RecordingSession;
use super::simplify::douglas_peucker;
use super::snap::{NodeChoice, resolve_end, resolve_start};
use super::{EndPoint, RecorderError};

/// Written in every recorded edge's `metadata.provenance`.
pub const PROVENANCE: &str = "recorded by teleop";

/// A node the commit creates.
#[derive(Debug, Clone, PartialEq)]
pub struct NewNode {
    pub id: u64,
    pub position: Vec2,
    /// `Some` for a POI, `None` for a junction.
    pub name: Option<String>,
}

/// One directional edge ready to commit.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedEdge {
    pub id: u64,
    pub start_id: u64,
    pub end_id: u64,
    pub polyline: Vec<Vec2>,
    /// Our edge metadata (environment, cues, provenance, recorded_at, map_sha256, localization_quality).
    pub metadata: Map<String, Value>,
}

impl RecordedEdge {
    pub fn length_m(&self) -> f64 {
        length_m(&self.polyline)
    }
}

/// What a finished recording adds to the graph.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedRoute {
    pub new_nodes: Vec<NewNode>,
    /// The recorded direction first; for two-way, the reverse second.
    pub edges: Vec<RecordedEdge>,
    pub stats: RecordingStats,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordingStats {
    pub accepted_poses: usize,
    pub rejected_poses: usize,
    pub decimated_points: usize,
    pub polyline_points: usize,
    pub driven_length_m: f64,
}

pub(crate) fn build_route(
    session: &RecordingSession,
    end: &EndPoint,
    two_way: bool,
    recorded_at: String,
    map_sha256: String,
) -> Result<RecordedRoute, RecorderError> {
    let params = &session.params;
    let poses: Vec<_> = session.poses.iter().map(|p| p.pose).collect();
    let positions: Vec<Vec2> = poses.iter().map(|p| p.position()).collect();
    let driven_length_m = length_m(&positions);
    let (Some(&first), Some(&last)) = (positions.first(), positions.last()) else {
        return Err(RecorderError::TooShort {
            accepted: 0,
            length_m: 0.0,
        });
    };
    if positions.len() < 2 || driven_length_m <= params.simplify_tolerance_m {
        return Err(RecorderError::TooShort {
            accepted: positions.len(),
            length_m: driven_length_m,
        });
    }
    let kept = decimate(
        &poses,
        params.decimate_distance_m,
        params.decimate_heading_rad,
    );
    let kept_points: Vec<Vec2> = kept.iter().map(|&i| positions[i]).collect();
    // Pose index of each simplified vertex: cue stations are found from it.
    let mut vertex_pose: Vec<usize> = douglas_peucker(&kept_points, params.simplify_tolerance_m)
        .into_iter()
        .map(|j| kept[j])
        .collect();
    let mut polyline: Vec<Vec2> = vertex_pose.iter().map(|&i| positions[i]).collect();

    let graph = &session.graph;
    let start_node = resolve_start(graph, &session.start, first, params.snap_radius_m)?;
    let end_node = resolve_end(graph, end, last, params.snap_radius_m)?;
    let mut next_id = graph.next_free_node_id().max(graph.next_free_edge_id());
    let mut new_nodes = Vec::new();
    let mut node_id = |choice: &NodeChoice, new_nodes: &mut Vec<NewNode>| match choice {
        NodeChoice::Existing { id, .. } => *id,
        NodeChoice::New { position, name } => {
            let id = next_id;
            next_id += 1;
            new_nodes.push(NewNode {
                id,
                position: *position,
                name: name.clone(),
            });
            id
        }
    };
    // Two new nodes within the snap radius of each other would be one place
    // recorded twice: a loop, refused like a snapped one.
    if let (NodeChoice::New { position: a, .. }, NodeChoice::New { position: b, .. }) =
        (&start_node, &end_node)
        && (a - b).norm() <= params.snap_radius_m
    {
        return Err(RecorderError::SameStartAndEnd { id: next_id });
    }
    let start_id = node_id(&start_node, &mut new_nodes);
    let end_id = node_id(&end_node, &mut new_nodes);
    if start_id == end_id {
        return Err(RecorderError::SameStartAndEnd { id: start_id });
    }
    attach_end(
        &mut polyline,
        &mut vertex_pose,
        start_node.position(),
        true,
        params.simplify_tolerance_m,
    );
    attach_end(
        &mut polyline,
        &mut vertex_pose,
        end_node.position(),
        false,
        params.simplify_tolerance_m,
    );

    let length = length_m(&polyline);
    let mut cues: Vec<CueAnnotation> = session
        .cues
        .iter()
        .map(|c| CueAnnotation {
            kind: c.kind,
            station_m: station_of_pose(
                &polyline,
                &vertex_pose,
                positions[c.pose_index.min(positions.len() - 1)],
                c.pose_index,
            )
            .clamp(0.0, length),
            text: c.text.clone(),
        })
        .collect();
    cues.sort_by(|a, b| a.station_m.total_cmp(&b.station_m));

    let n = session.poses.len() as f64;
    let quality = LocalizationQuality {
        min: session
            .poses
            .iter()
            .map(|p| p.quality)
            .fold(f64::INFINITY, f64::min),
        mean: session.poses.iter().map(|p| p.quality).sum::<f64>() / n,
    };
    let metadata = |cues: &[CueAnnotation]| -> Map<String, Value> {
        let mut m = Map::new();
        m.insert("environment".into(), json!(session.environment));
        if !cues.is_empty() {
            m.insert("cues".into(), cues_value(cues));
        }
        m.insert("provenance".into(), PROVENANCE.into());
        m.insert("recorded_at".into(), recorded_at.clone().into());
        m.insert("map_sha256".into(), map_sha256.clone().into());
        m.insert("localization_quality".into(), json!(quality));
        m
    };
    let mut edges = vec![RecordedEdge {
        id: next_id,
        start_id,
        end_id,
        polyline: polyline.clone(),
        metadata: metadata(&cues),
    }];
    if two_way {
        // The reverse edge: same corridor walked the other way, so a cue at
        // station s is at L - s.
        let mut reverse_cues: Vec<CueAnnotation> = cues
            .iter()
            .map(|c| CueAnnotation {
                station_m: (length - c.station_m).max(0.0),
                ..c.clone()
            })
            .collect();
        reverse_cues.sort_by(|a, b| a.station_m.total_cmp(&b.station_m));
        edges.push(RecordedEdge {
            id: next_id + 1,
            start_id: end_id,
            end_id: start_id,
            polyline: polyline.iter().rev().copied().collect(),
            metadata: metadata(&reverse_cues),
        });
    }
    let route = RecordedRoute {
        new_nodes,
        stats: RecordingStats {
            accepted_poses: session.poses.len(),
            rejected_poses: session.rejected().total(),
            decimated_points: kept.len(),
            polyline_points: polyline.len(),
            driven_length_m,
        },
        edges,
    };
    // Validate now (ids, geometry, metadata such as the map hash) so the
    // technician hears about it before the commit.
    super::store::apply_to_clone(graph, &route)?;
    Ok(route)
}

/// Makes the polyline start (or end) exactly at the node: the recorded end
/// point moves onto the node if within `tolerance_m`, else the node is added.
fn attach_end(
    polyline: &mut Vec<Vec2>,
    vertex_pose: &mut Vec<usize>,
    node: Vec2,
    at_start: bool,
    tolerance_m: f64,
) {
    let (end_point, pose) = if at_start {
        (polyline[0], vertex_pose[0])
    } else {
        (
            polyline[polyline.len() - 1],
            vertex_pose[vertex_pose.len() - 1],
        )
    };
    if (end_point - node).norm() <= tolerance_m {
        let i = if at_start { 0 } else { polyline.len() - 1 };
        polyline[i] = node;
    } else if at_start {
        polyline.insert(0, node);
        vertex_pose.insert(0, pose);
    } else {
        polyline.push(node);
        vertex_pose.push(pose);
    }
}

/// Arc length along `polyline` of the pose with index `pose_index` at `p`:
/// projected onto the segment whose vertices bracket that pose in time, so a
/// route that passes the same place twice still gets the right station.
fn station_of_pose(polyline: &[Vec2], vertex_pose: &[usize], p: Vec2, pose_index: usize) -> f64 {
    let mut station_m = 0.0;
    for (w, idx) in polyline.windows(2).zip(vertex_pose.windows(2)) {
        let seg_m = (w[1] - w[0]).norm();
        if idx[1] >= pose_index && seg_m > 0.0 {
            let (_, t) = closest_on_segment(p, w[0], w[1]);
            return station_m + t * seg_m;
        }
        station_m += seg_m;
    }
    station_m
}
