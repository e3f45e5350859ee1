//! A seeded generator of ordinary hospital floors (docs/floor-generator.md):
//! corridors with 90° turns and junctions, rooms behind doorways, waiting
//! areas with benches, sliding doors across corridors. It gives what a SLAM
//! run of the floor would give (a map_server map with unknown space outside),
//! named POIs, the simulation-only extras (doors, crowds) in `world.toml`
//! form and route hints a guided recording can drive.
//!
//! The same seed and parameters give the same floor, byte for byte.
//!
//! Beside it: [`world_toml_from_map`] (a simulator world extruded from any
//! occupancy map) and [`localization_grid_from_map`] (what the scan matcher
//! should see of a SLAM map).

mod extras;
mod hints;
mod layout;
mod localization;
mod pois;
mod raster;
mod rect;
mod world_text;
mod write;

#[cfg(test)]
mod tests;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::config::validate::poi::{PoiRule, check_poi};
use crate::geom::Pose2;
use crate::map::{MapError, OCC_GRID_UNKNOWN, OccupancyGrid};
use crate::sim::{CrowdConfig, CrowdFlowConfig, DoorConfig, WandererConfig};

pub use extras::extras_toml;
pub use localization::localization_grid_from_map;
pub use pois::{POI_CLEAR_RADIUS_M, ROUTE_CHECK_RADIUS_M, USER_BEHIND_M, USER_RADIUS_M};
pub use world_text::{WORLD_WALL_HEIGHT_M, world_toml_from_map};
pub use write::FloorFiles;

use layout::{Axis, CellSpec};
use pois::CellPoi;
#[cfg(test)]
use raster::Mask;
use rect::Rect;

/// What to generate. Ranges are `[min, max]`, drawn uniformly per floor
/// (docs/floor-generator.md, "Parameters").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloorParams {
    /// Building width (x), metres.
    pub width_m: [f64; 2],
    /// Building depth (y), metres.
    pub height_m: [f64; 2],
    /// Corridor clear width, metres.
    pub corridor_width_m: [f64; 2],
    /// Doorway clear width between the jambs, metres.
    pub door_width_m: [f64; 2],
    /// Interior wall thickness, metres (one value per floor).
    pub wall_thickness_m: [f64; 2],
    /// Outer wall thickness, metres.
    pub outer_wall_thickness_m: f64,
    /// Room width along its corridor, metres.
    pub room_width_m: [f64; 2],
    /// Room depth away from its corridor, metres.
    pub room_depth_m: [f64; 2],
    /// Number of POIs (the entrance and reception included).
    pub poi_count: [usize; 2],
    /// Number of sliding doors across corridors (the entrance door comes on top).
    pub sliding_doors: [usize; 2],
    /// Number of waiting areas besides the entrance hall.
    pub waiting_areas: [usize; 2],
    /// Unknown border around the building in the map, metres.
    pub margin_m: f64,
    /// Map resolution, metres per cell.
    pub resolution_m: f64,
}

impl Default for FloorParams {
    fn default() -> Self {
        FloorParams {
            width_m: [40.0, 100.0],
            height_m: [30.0, 70.0],
            corridor_width_m: [1.8, 4.0],
            door_width_m: [0.9, 1.6],
            wall_thickness_m: [0.1, 0.25],
            outer_wall_thickness_m: 0.3,
            room_width_m: [3.0, 6.5],
            room_depth_m: [3.5, 7.0],
            poi_count: [5, 8],
            sliding_doors: [1, 3],
            waiting_areas: [1, 2],
            margin_m: 2.0,
            resolution_m: 0.05,
        }
    }
}

fn range(r: [f64; 2], lo: f64, hi: f64, default: [f64; 2]) -> [f64; 2] {
    if !(r[0].is_finite() && r[1].is_finite()) {
        return default;
    }
    let a = r[0].clamp(lo, hi);
    let b = r[1].clamp(lo, hi);
    [a.min(b), a.max(b)]
}

impl FloorParams {
    /// The parameters brought into the generator's working domain: ranges
    /// ordered, non-finite values replaced by the defaults, every value
    /// clamped to what still makes a floor a robot can drive.
    pub fn sanitized(&self) -> FloorParams {
        let d = FloorParams::default();
        let count = |r: [usize; 2], hi: usize| {
            let (a, b) = (r[0].min(hi), r[1].min(hi));
            [a.min(b), a.max(b)]
        };
        let finite_or = |x: f64, lo: f64, hi: f64, def: f64| {
            if x.is_finite() { x.clamp(lo, hi) } else { def }
        };
        FloorParams {
            width_m: range(self.width_m, 25.0, 300.0, d.width_m),
            height_m: range(self.height_m, 25.0, 300.0, d.height_m),
            corridor_width_m: range(self.corridor_width_m, 1.5, 6.0, d.corridor_width_m),
            door_width_m: range(self.door_width_m, 0.8, 2.0, d.door_width_m),
            wall_thickness_m: range(self.wall_thickness_m, 0.1, 0.5, d.wall_thickness_m),
            outer_wall_thickness_m: finite_or(self.outer_wall_thickness_m, 0.1, 1.0, 0.3),
            room_width_m: range(self.room_width_m, 2.5, 15.0, d.room_width_m),
            room_depth_m: range(self.room_depth_m, 3.0, 15.0, d.room_depth_m),
            poi_count: count(self.poi_count, 40),
            sliding_doors: count(self.sliding_doors, 20),
            waiting_areas: count(self.waiting_areas, 10),
            margin_m: finite_or(self.margin_m, 0.0, 20.0, 2.0),
            resolution_m: finite_or(self.resolution_m, 0.02, 0.2, 0.05),
        }
    }

    fn cell_spec(&self) -> CellSpec {
        let per_m = 1.0 / self.resolution_m;
        let c = |m: f64| (m * per_m).round() as i32;
        let cr = |r: [f64; 2]| (c(r[0]), c(r[1]));
        // Room bands: one room deep by the outer wall, two back to back between corridors.
        let wall = c(self.wall_thickness_m[1]);
        let edge = (
            c(self.room_depth_m[0] + 1.0) + wall,
            c(self.room_depth_m[1] + 1.5) + wall,
        );
        let mid = (2 * edge.0 + wall, 2 * edge.1 + wall);
        CellSpec {
            width: cr(self.width_m),
            height: cr(self.height_m),
            corridor: cr(self.corridor_width_m),
            door: cr(self.door_width_m),
            wall: cr(self.wall_thickness_m),
            outer_wall: c(self.outer_wall_thickness_m).max(2),
            room_w: cr(self.room_width_m),
            room_d: cr(self.room_depth_m),
            edge_band: edge,
            mid_band: mid,
            waiting_areas: (self.waiting_areas[0], self.waiting_areas[1]),
            per_m,
        }
    }
}

/// A named point of interest: where the robot stands, heading the way out
/// (docs/floor-generator.md, "POIs").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Poi {
    pub name: String,
    pub x_m: f64,
    pub y_m: f64,
    /// The robot's heading at the POI: towards the way out (the doorway, or
    /// back along the corridor); the user stands [`USER_BEHIND_M`] behind.
    pub yaw_deg: f64,
}

/// Waypoints from one POI to another along corridor centrelines, through
/// doorway and sliding-door centres; consecutive waypoints differ in x or in
/// y only, so every turn is 90°.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RouteHint {
    pub from: String,
    pub to: String,
    pub length_m: f64,
    pub waypoints: Vec<[f64; 2]>,
}

/// An axis-aligned rectangle in the map frame, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Area {
    pub min: [f64; 2],
    pub max: [f64; 2],
}

/// A corridor of the plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CorridorInfo {
    pub area: Area,
    /// True when the corridor runs along x.
    pub along_x: bool,
    pub width_m: f64,
}

/// A doorway (or the entrance): the gap through a wall.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DoorwayInfo {
    /// The gap's cells.
    pub area: Area,
    /// True when the opening's width runs along x (the wall runs along x).
    pub along_x: bool,
    pub clear_width_m: f64,
}

/// The plan behind the map, for inspection and tests.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct FloorLayout {
    /// The building's outline including the outer wall.
    pub building: Option<Area>,
    pub corridors: Vec<CorridorInfo>,
    pub doorways: Vec<DoorwayInfo>,
    pub rooms: Vec<Area>,
    pub waiting_areas: Vec<Area>,
    /// Benches and the reception desk.
    pub furniture: Vec<Area>,
    pub entrance: Option<DoorwayInfo>,
    pub interior_wall_m: f64,
}

/// One generated floor.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratedFloor {
    pub seed: u64,
    /// The SLAM-style map: 0 free, 100 occupied, −1 unknown outside and in
    /// closed spaces.
    pub grid: OccupancyGrid,
    pub pois: Vec<Poi>,
    /// Automatic sliding doors: the entrance and some corridor crossings.
    pub doors: Vec<DoorConfig>,
    pub crowd: CrowdConfig,
    pub route_hints: Vec<RouteHint>,
    pub layout: FloorLayout,
}

/// Errors writing a floor.
#[derive(Debug, thiserror::Error)]
pub enum FloorError {
    #[error(transparent)]
    Map(#[from] MapError),
    #[error("cannot write {path}: {source}")]
    Io {
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot encode {what}: {message}")]
    Encode { what: &'static str, message: String },
    #[error("invalid floor name {0:?}: use letters, digits, '-', '_' or '.'")]
    Name(String),
}

/// Attempts per seed before giving up on reaching the POI count.
const MAX_ATTEMPTS: u64 = 40;

/// Generates the floor of `seed` (docs/floor-generator.md). Parameters are
/// first [`FloorParams::sanitized`]. Layouts whose POIs or route hints fail
/// the checks are drawn again from the same seed's next stream, so the
/// result is the same for the same seed.
pub fn generate(seed: u64, params: &FloorParams) -> GeneratedFloor {
    let p = params.sanitized();
    let spec = p.cell_spec();
    let mut best: Option<GeneratedFloor> = None;
    for attempt in 0..MAX_ATTEMPTS {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(attempt);
        let Some(floor) = attempt_floor(&mut rng, seed, &p, &spec) else {
            continue;
        };
        if floor.pois.len() >= p.poi_count[0] {
            return floor;
        }
        if best
            .as_ref()
            .is_none_or(|b| b.pois.len() < floor.pois.len())
        {
            best = Some(floor);
        }
    }
    best.unwrap_or_else(|| GeneratedFloor {
        seed,
        grid: OccupancyGrid::filled(1, 1, p.resolution_m, Pose2::default(), OCC_GRID_UNKNOWN),
        pois: Vec::new(),
        doors: Vec::new(),
        crowd: CrowdConfig::default(),
        route_hints: Vec::new(),
        layout: FloorLayout::default(),
    })
}

/// Metres in output files are rounded to 0.1 mm.
fn round_m(x: f64) -> f64 {
    let r = (x * 1e4).round() / 1e4;
    if r == 0.0 { 0.0 } else { r }
}

fn attempt_floor(
    rng: &mut ChaCha8Rng,
    seed: u64,
    p: &FloorParams,
    spec: &CellSpec,
) -> Option<GeneratedFloor> {
    use rand::Rng;
    let plan = layout::lay_out(rng, spec)?;
    let mask = raster::building_mask(&plan);
    let per_m = spec.per_m;
    let door_count = rng.random_range(p.sliding_doors[0]..=p.sliding_doors[1]);
    let doors = extras::sliding_doors(rng, &plan, &mask, per_m, door_count);
    let poi_count = rng.random_range(p.poi_count[0]..=p.poi_count[1]);
    let pois = pois::choose_pois(rng, &plan, &mask, per_m, poi_count);
    if pois.len() < 2.min(poi_count) {
        return None;
    }
    let hints = hints::route_hints(&plan, &pois, &doors);
    let radii = pois::Radii::new(per_m);
    let n = pois.len();
    if hints.len() != n * (n - 1)
        || !hints.iter().all(|h| {
            h.points
                .windows(2)
                .all(|w| mask.capsule_free(w[0], w[1], radii.route))
        })
    {
        return None;
    }
    let crowd = extras::crowd(rng, &plan, &mask, per_m);

    // The map frame: origin at the cell corner under the entrance POI, as a
    // SLAM run started there would have it; the grid's corner is negative.
    let margin = (p.margin_m * per_m).round() as i32;
    let e = [pois[0].p[0].floor(), pois[0].p[1].floor()];
    let to_m = |q: [f64; 2]| {
        [
            round_m((q[0] - e[0]) / per_m),
            round_m((q[1] - e[1]) / per_m),
        ]
    };
    let origin = Pose2::new(
        -(e[0] + f64::from(margin)) / per_m,
        -(e[1] + f64::from(margin)) / per_m,
        0.0,
    );
    let grid = raster::slam_grid(&plan, &mask, margin, p.resolution_m, origin);
    let area = |r: &Rect| Area {
        min: to_m([f64::from(r.x0), f64::from(r.y0)]),
        max: to_m([f64::from(r.x1), f64::from(r.y1)]),
    };

    // Each POI is held to the validator's own rule on the written map (the
    // bundled 0.6 m robot, the default route margin, the largest bundled
    // d0): one the cell plan's discs let through is dropped, with its hints.
    let rule = PoiRule {
        length_m: 0.6,
        width_m: 0.6,
        margin_m: 0.05,
        d0_m: USER_BEHIND_M,
    };
    let keep: Vec<bool> = pois
        .iter()
        .map(|c| {
            let poi = to_poi(c, &to_m);
            let at = crate::geom::Vec2::new(poi.x_m, poi.y_m);
            check_poi(&grid, at, Some(poi.yaw_deg.to_radians()), &rule).is_ok()
        })
        .collect();
    let out_pois: Vec<Poi> = pois
        .iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(c, _)| to_poi(c, &to_m))
        .collect();
    let route_hints = hints
        .iter()
        .filter(|h| keep[h.from] && keep[h.to])
        .map(|h| {
            let waypoints: Vec<[f64; 2]> = h.points.iter().map(|q| to_m(*q)).collect();
            let length_m = h
                .points
                .windows(2)
                .map(|w| (w[1][0] - w[0][0]).abs() + (w[1][1] - w[0][1]).abs())
                .sum::<f64>()
                / per_m;
            RouteHint {
                from: pois[h.from].name.clone(),
                to: pois[h.to].name.clone(),
                length_m: round_m(length_m),
                waypoints,
            }
        })
        .collect();

    let mut door_configs = Vec::with_capacity(doors.len() + 1);
    let o = &plan.opening;
    let mid_wall = 0.5 * f64::from(o.y0 + o.y1);
    door_configs.push(extras::door_config(
        "entrance".into(),
        to_m([f64::from(o.x0), mid_wall]),
        to_m([f64::from(o.x1), mid_wall]),
        3.0,
    ));
    for (k, &(ci, along)) in doors.iter().enumerate() {
        let (a, b) = extras::door_ends(&plan, ci, along);
        door_configs.push(extras::door_config(
            format!("corridor-door-{}", k + 1),
            to_m(a),
            to_m(b),
            2.0,
        ));
    }
    let box_m = |r: &Rect| {
        let a = area(r);
        [a.min, a.max]
    };
    let crowd = CrowdConfig {
        flows: crowd
            .flows
            .iter()
            .map(|(name, from, to, rate)| CrowdFlowConfig {
                name: name.clone(),
                from: box_m(from),
                to: box_m(to),
                rate_per_min: *rate,
                speed_mps: [0.8, 1.4],
            })
            .collect(),
        wanderers: crowd
            .wanderers
            .iter()
            .map(|(r, count)| WandererConfig {
                area: box_m(r),
                count: *count,
                speed_mps: [0.3, 1.0],
            })
            .collect(),
    };
    let layout = FloorLayout {
        building: Some(area(&Rect::new(0, 0, plan.w, plan.h))),
        corridors: plan
            .corridors
            .iter()
            .map(|c| CorridorInfo {
                area: area(&c.rect),
                along_x: c.axis == Axis::X,
                width_m: round_m(f64::from(c.width()) / per_m),
            })
            .collect(),
        doorways: plan
            .doorways
            .iter()
            .map(|d| DoorwayInfo {
                area: area(&d.rect),
                along_x: d.normal[0] == 0,
                clear_width_m: round_m(f64::from(d.clear) / per_m),
            })
            .collect(),
        rooms: plan.rooms.iter().map(|r| area(&r.rect)).collect(),
        waiting_areas: plan.waiting.iter().map(|a| area(&a.rect)).collect(),
        furniture: plan
            .waiting
            .iter()
            .flat_map(|a| a.furniture.iter().map(area))
            .collect(),
        entrance: Some(DoorwayInfo {
            area: area(o),
            along_x: true,
            clear_width_m: round_m(f64::from(o.w()) / per_m),
        }),
        interior_wall_m: round_m(f64::from(plan.t) / per_m),
    };
    Some(GeneratedFloor {
        seed,
        grid,
        pois: out_pois,
        doors: door_configs,
        crowd,
        route_hints,
        layout,
    })
}

fn to_poi(c: &CellPoi, to_m: &dyn Fn([f64; 2]) -> [f64; 2]) -> Poi {
    let [x_m, y_m] = to_m(c.p);
    let yaw_deg = c.yaw[1].atan2(c.yaw[0]).to_degrees().round();
    Poi {
        name: c.name.clone(),
        x_m,
        y_m,
        yaw_deg: if yaw_deg == -180.0 {
            180.0
        } else {
            yaw_deg + 0.0
        },
    }
}
