//! Mission plans (docs/design.md §4.8): a mission's start POI and ordered stops joined
//! by shortest paths on the route graph into one polyline with stations
//! (arc length), POI stations and cue points; plus the path-geometry queries
//! the controller and local planner need (point, heading, projection).

use crate::geom::Vec2;

use super::routes::{CueKind, RouteGraph};

/// Points closer than this are the same point when edges are joined.
const DUPLICATE_POINT_M: f64 = 1e-9;

/// Half-width of the station window searched by [`MissionPlan::project`] with a hint.
pub const PROJECTION_WINDOW_M: f64 = 3.0;

/// One leg between consecutive mission POIs.
#[derive(Debug, Clone, PartialEq)]
pub struct Leg {
    pub from: String,
    pub to: String,
    pub node_ids: Vec<u64>,
    pub edge_ids: Vec<u64>,
    pub length_m: f64,
}

/// A cue placed on the plan (edge-relative station mapped to a plan station).
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedCue {
    pub kind: CueKind,
    pub station_m: f64,
    pub text: Option<String>,
    /// The edge the cue was annotated on.
    pub edge_id: u64,
}

/// The closest point of the plan to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    pub station_m: f64,
    /// Signed distance from the path, positive to the left of the direction of travel.
    pub lateral_m: f64,
    pub point: Vec2,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    #[error("unknown POI {name:?}; known POIs: {}", known.join(", "))]
    UnknownPoi { name: String, known: Vec<String> },
    #[error("leg {leg}: no route from {from:?} to {to:?}; reachable from {from:?}: {}", reachable.join(", "))]
    Unreachable {
        leg: usize,
        from: String,
        to: String,
        reachable: Vec<String>,
    },
    #[error("a mission needs at least one stop")]
    EmptyStops,
}

impl PlanError {
    pub fn code(&self) -> &'static str {
        match self {
            Self::UnknownPoi { .. } => "plan::unknown-poi",
            Self::Unreachable { .. } => "plan::unreachable",
            Self::EmptyStops => "plan::empty-stops",
        }
    }
}

/// A mission joined into one path.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionPlan {
    pub legs: Vec<Leg>,
    /// Joined polyline, consecutive duplicate points removed (never empty).
    pub polyline: Vec<Vec2>,
    /// Arc length at each polyline point; `stations_m[0] == 0`, strictly increasing.
    pub stations_m: Vec<f64>,
    /// Start POI and each stop with its station.
    pub pois: Vec<(String, f64)>,
    /// Cues in station order.
    pub cues: Vec<PlannedCue>,
}

/// Accumulates the joined polyline while legs are added.
struct Joiner {
    polyline: Vec<Vec2>,
    stations_m: Vec<f64>,
}

impl Joiner {
    fn push(&mut self, p: Vec2) {
        match (self.polyline.last(), self.stations_m.last()) {
            (Some(&last), Some(&s)) => {
                let step = (p - last).norm();
                if step > DUPLICATE_POINT_M {
                    self.polyline.push(p);
                    self.stations_m.push(s + step);
                }
            }
            _ => {
                self.polyline.push(p);
                self.stations_m.push(0.0);
            }
        }
    }

    fn station_m(&self) -> f64 {
        self.stations_m.last().copied().unwrap_or(0.0)
    }
}

impl MissionPlan {
    /// Joins `start_poi` → `stops[0]` → … by shortest paths on edge length.
    ///
    /// If an edge's polyline does not begin where the previous one ended (an
    /// endpoint mismatch the loader warns about), the join inserts a straight
    /// connector, so the plan is then slightly longer than the sum of its legs.
    pub fn build(graph: &RouteGraph, start_poi: &str, stops: &[&str]) -> Result<Self, PlanError> {
        if stops.is_empty() {
            return Err(PlanError::EmptyStops);
        }
        let known = || graph.poi_names().map(|(n, _)| n.to_owned()).collect();
        let lookup = |name: &str| {
            graph
                .node_by_name(name)
                .map(|n| (n.id, n.position))
                .ok_or_else(|| PlanError::UnknownPoi {
                    name: name.to_owned(),
                    known: known(),
                })
        };
        let (start_id, start_position) = lookup(start_poi)?;
        let stop_ids = stops
            .iter()
            .map(|s| lookup(s).map(|(id, _)| id))
            .collect::<Result<Vec<_>, _>>()?;

        let mut joiner = Joiner {
            polyline: Vec::new(),
            stations_m: Vec::new(),
        };
        let mut legs = Vec::with_capacity(stops.len());
        let mut pois = vec![(start_poi.to_owned(), 0.0)];
        let mut cues = Vec::new();
        let (mut from_name, mut from_id) = (start_poi, start_id);
        for (leg_index, (&to_name, &to_id)) in stops.iter().zip(&stop_ids).enumerate() {
            let route =
                graph
                    .shortest_path(from_id, to_id)
                    .ok_or_else(|| PlanError::Unreachable {
                        leg: leg_index,
                        from: from_name.to_owned(),
                        to: to_name.to_owned(),
                        reachable: reachable_pois(graph, from_id),
                    })?;
            for edge in route
                .edge_indices
                .iter()
                .filter_map(|&e| graph.graph().edge_weight(e))
            {
                // Its first point either repeats the previous end (dropped) or starts a connector.
                let mut points = edge.polyline.iter();
                if let Some(&first) = points.next() {
                    joiner.push(first);
                }
                let edge_start_m = joiner.station_m();
                for &p in points {
                    joiner.push(p);
                }
                cues.extend(edge.cues().into_iter().map(|c| PlannedCue {
                    kind: c.kind,
                    station_m: edge_start_m + c.station_m,
                    text: c.text,
                    edge_id: edge.id,
                }));
            }
            if joiner.polyline.is_empty() {
                // A mission whose stops are all the start: the plan is that point.
                joiner.push(start_position);
            }
            pois.push((to_name.to_owned(), joiner.station_m()));
            legs.push(Leg {
                from: from_name.to_owned(),
                to: to_name.to_owned(),
                node_ids: route.node_ids,
                edge_ids: route.edge_ids,
                length_m: route.length_m,
            });
            (from_name, from_id) = (to_name, to_id);
        }
        cues.sort_by(|a, b| a.station_m.total_cmp(&b.station_m));
        Ok(Self {
            legs,
            polyline: joiner.polyline,
            stations_m: joiner.stations_m,
            pois,
            cues,
        })
    }

    /// The same plan along another polyline (a local change of the path, as
    /// a pivot makes: `docs/clearance.md`): stations are measured again, the
    /// start stays at 0 and the last stop at the new length, and each cue
    /// keeps its place on the ground (its point is projected on the new path).
    /// `None` if the polyline is empty or has a non-finite point.
    pub fn with_polyline(&self, polyline: Vec<Vec2>) -> Option<Self> {
        if polyline.is_empty() || !polyline.iter().all(|p| p.x.is_finite() && p.y.is_finite()) {
            return None;
        }
        let mut joiner = Joiner {
            polyline: Vec::with_capacity(polyline.len()),
            stations_m: Vec::with_capacity(polyline.len()),
        };
        for p in polyline {
            joiner.push(p);
        }
        let mut plan = Self {
            legs: self.legs.clone(),
            polyline: joiner.polyline,
            stations_m: joiner.stations_m,
            pois: Vec::new(),
            cues: Vec::new(),
        };
        let old_length = self.length_m();
        let new_length = plan.length_m();
        let moved = |station_m: f64| {
            plan.project(self.point_at(station_m), Some(station_m))
                .map_or(station_m.min(new_length), |p| p.station_m)
        };
        let pois = self
            .pois
            .iter()
            .map(|(name, s)| {
                let s = if *s <= 0.0 {
                    0.0
                } else if *s >= old_length {
                    new_length
                } else {
                    moved(*s)
                };
                (name.clone(), s)
            })
            .collect();
        let mut cues: Vec<PlannedCue> = self
            .cues
            .iter()
            .map(|c| PlannedCue {
                station_m: moved(c.station_m),
                ..c.clone()
            })
            .collect();
        cues.sort_by(|a, b| a.station_m.total_cmp(&b.station_m));
        plan.pois = pois;
        plan.cues = cues;
        if let [leg] = plan.legs.as_mut_slice() {
            leg.length_m = new_length;
        }
        Some(plan)
    }

    /// Total arc length of the joined polyline.
    pub fn length_m(&self) -> f64 {
        self.stations_m.last().copied().unwrap_or(0.0)
    }

    /// Station clamped to the plan; NaN reads as the start (a degraded, safe answer).
    fn clamp_station(&self, station_m: f64) -> f64 {
        if station_m.is_nan() {
            0.0
        } else {
            station_m.clamp(0.0, self.length_m())
        }
    }

    /// Index `i` of the segment `[i, i + 1]` holding `station_m` (the following
    /// one at a vertex, the last one at the end); `None` for a one-point plan.
    fn segment_at(&self, station_m: f64) -> Option<usize> {
        let segments = self.polyline.len().checked_sub(1).filter(|&n| n > 0)?;
        let after = self.stations_m.partition_point(|&s| s <= station_m);
        Some(after.saturating_sub(1).min(segments - 1))
    }

    /// Point at a station (clamped to `[0, length]`).
    pub fn point_at(&self, station_m: f64) -> Vec2 {
        let s = self.clamp_station(station_m);
        let Some(i) = self.segment_at(s) else {
            return self.polyline.first().copied().unwrap_or_else(Vec2::zeros);
        };
        let (a, b) = (self.polyline[i], self.polyline[i + 1]);
        let (s0, s1) = (self.stations_m[i], self.stations_m[i + 1]);
        a + (b - a) * ((s - s0) / (s1 - s0))
    }

    /// Heading (rad, from +x) of the path at a station; at a vertex, the outgoing
    /// segment's; 0 for a one-point plan.
    pub fn heading_at(&self, station_m: f64) -> f64 {
        let Some(i) = self.segment_at(self.clamp_station(station_m)) else {
            return 0.0;
        };
        let d = self.polyline[i + 1] - self.polyline[i];
        d.y.atan2(d.x)
    }

    /// Closest point of the plan to `p`. With `hint_station`, only the stations
    /// within [`PROJECTION_WINDOW_M`] of it are searched, so a route that passes
    /// near itself (a corridor walked out and back) keeps the right side.
    /// `None` if `p` is not finite.
    pub fn project(&self, p: Vec2, hint_station: Option<f64>) -> Option<Projection> {
        self.project_in_window(p, hint_station, PROJECTION_WINDOW_M)
    }

    /// [`Self::project`] with an explicit window half-width.
    pub fn project_in_window(
        &self,
        p: Vec2,
        hint_station: Option<f64>,
        window_m: f64,
    ) -> Option<Projection> {
        if !(p.x.is_finite() && p.y.is_finite()) {
            return None;
        }
        let first = *self.polyline.first()?;
        let segments = self.polyline.len() - 1;
        if segments == 0 {
            return Some(Projection {
                station_m: 0.0,
                lateral_m: (p - first).norm(),
                point: first,
            });
        }
        let (lo, hi) = match hint_station.filter(|h| h.is_finite()) {
            Some(h) => {
                let h = self.clamp_station(h);
                let w = window_m.max(0.0);
                // Segments whose span meets [h - w, h + w].
                let lo = self
                    .stations_m
                    .partition_point(|&s| s < h - w)
                    .saturating_sub(1);
                let hi = self
                    .stations_m
                    .partition_point(|&s| s <= h + w)
                    .min(segments);
                (lo, hi.max(lo + 1))
            }
            None => (0, segments),
        };
        let mut best: Option<(f64, Projection)> = None;
        for i in lo..hi {
            let (a, b) = (self.polyline[i], self.polyline[i + 1]);
            let d = b - a;
            let len = d.norm();
            let t = ((p - a).dot(&d) / (len * len)).clamp(0.0, 1.0);
            let q = a + d * t;
            let distance = (p - q).norm();
            if best.as_ref().is_none_or(|(bd, _)| distance < *bd) {
                let cross = d.x * (p - a).y - d.y * (p - a).x;
                best = Some((
                    distance,
                    Projection {
                        station_m: self.stations_m[i] + t * len,
                        lateral_m: if cross < 0.0 { -distance } else { distance },
                        point: q,
                    },
                ));
            }
        }
        best.map(|(_, proj)| proj)
    }
}

/// Names of the POIs reachable from node `from_id`, sorted (for error messages).
fn reachable_pois(graph: &RouteGraph, from_id: u64) -> Vec<String> {
    let reachable = graph.reachable_from(from_id);
    graph
        .poi_names()
        .filter(|(_, id)| reachable.binary_search(id).is_ok())
        .map(|(n, _)| n.to_owned())
        .collect()
}

#[cfg(test)]
#[path = "plan_tests.rs"]
mod tests;
