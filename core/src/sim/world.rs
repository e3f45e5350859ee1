//! The simulator's 2.5-D world (docs/design.md §3 "World", §5): static solids (walls with
//! thickness, objects as cylinders or prisms, each with a height), automatic
//! doors, and the piecewise-flat ground; plan-view queries for the robot, the
//! user and the crowd (blocking, clearance, line of sight). Ray casting is in
//! `raycast.rs`, door dynamics in `doors.rs`, grid extrusion in `extrude.rs`.

use crate::geom::Vec2;

use super::doors::DoorState;
use super::error::WorldError;
use super::ground::{Ground, GroundRegion};
use super::primitives::{Aabb2, OrientedBox, Ray, prism_first_hit};
use super::raycast::{HitKind, Solids, UniformGrid};
use super::world_config::{GroundKind, ObjectShape, WorldConfig, polygon_area};

/// What the ground is made of at a point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Surface {
    Floor,
    Grass,
    StepDown,
}

/// A door panel in plan (a thin rectangle) with its top.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DoorPanel {
    pub corners: [Vec2; 4],
    pub top_z_m: f64,
}

/// The world: built once from a [`WorldConfig`] or an occupancy grid; only the
/// doors change in time ([`World::step_doors`]).
#[derive(Debug, Clone)]
pub struct World {
    pub(crate) solids: Solids,
    pub(crate) grid: UniformGrid,
    pub(crate) ground: Ground,
    pub(crate) doors: Vec<DoorState>,
    pub(crate) door_panels: Vec<DoorPanel>,
}

fn v(p: [f64; 2]) -> Vec2 {
    Vec2::new(p[0], p[1])
}

impl World {
    /// Builds the world from a validated-here configuration.
    pub fn from_config(config: &WorldConfig) -> Result<World, WorldError> {
        config
            .validate()
            .map_err(|issues| WorldError::Invalid { path: None, issues })?;
        let regions = config
            .ground
            .regions
            .iter()
            .map(|r| {
                let polygon: Vec<Vec2> = r.polygon.iter().copied().map(v).collect();
                GroundRegion {
                    surface: match r.kind {
                        GroundKind::Grass => Surface::Grass,
                        GroundKind::StepDown => Surface::StepDown,
                        GroundKind::Floor => Surface::Floor,
                    },
                    bbox: Aabb2::of_points(&polygon),
                    polygon,
                    height_m: r.height_m,
                }
            })
            .collect();
        let ground = Ground::new(config.ground.height_m, regions);
        let mut solids = Solids::default();
        for w in &config.walls {
            for seg in w.polyline.windows(2) {
                let (a, b) = (v(seg[0]), v(seg[1]));
                let base = ground.at((a + b) * 0.5).0;
                if let Some(b) = wall_box(a, b, w.thickness_m) {
                    solids.push_box(b, base + w.height_m, HitKind::Wall);
                }
            }
        }
        for o in &config.objects {
            match (o.shape, o.center, o.radius_m) {
                (ObjectShape::Circle, Some(c), Some(r)) => {
                    let base = ground.at(v(c)).0;
                    solids.push_circle(v(c), r, base + o.height_m, HitKind::Object);
                }
                (ObjectShape::Polygon, _, _) => {
                    let verts: Vec<Vec2> = o.polygon.iter().copied().map(v).collect();
                    let centroid = verts.iter().sum::<Vec2>() / verts.len().max(1) as f64;
                    let base = ground.at(centroid).0;
                    let convex = is_convex(&o.polygon);
                    solids.push_polygon(&verts, base + o.height_m, HitKind::Object, convex);
                }
                // validate() rejected circles without centre or radius.
                _ => {}
            }
        }
        let doors = config
            .doors
            .iter()
            .map(|d| DoorState::new(d, ground.at((v(d.a) + v(d.b)) * 0.5).0))
            .collect();
        Ok(World::assemble(solids, ground, doors))
    }

    pub(crate) fn assemble(solids: Solids, ground: Ground, doors: Vec<DoorState>) -> World {
        let grid = UniformGrid::build(&solids);
        let mut world = World {
            solids,
            grid,
            ground,
            doors,
            door_panels: Vec::new(),
        };
        world.refresh_door_panels();
        world
    }

    fn refresh_door_panels(&mut self) {
        self.door_panels = self
            .doors
            .iter()
            .flat_map(|d| {
                d.panels().into_iter().map(|corners| DoorPanel {
                    corners,
                    top_z_m: d.top_z_m,
                })
            })
            .collect();
    }

    /// The doors and their state.
    pub fn doors(&self) -> &[DoorState] {
        &self.doors
    }

    /// Number of static solids (wall boxes, objects, extruded cell runs).
    pub fn solid_count(&self) -> usize {
        self.solids.solids.len()
    }

    /// Advances every door by `dt_s`; `bodies` are the robot, the user and the people.
    pub fn step_doors(&mut self, dt_s: f64, bodies: &[Vec2]) {
        for d in &mut self.doors {
            d.step(dt_s, bodies);
        }
        self.refresh_door_panels();
    }

    /// Ground level at a point, metres.
    pub fn ground_height_at(&self, p: Vec2) -> f64 {
        self.ground.at(p).0
    }

    /// Ground surface at a point.
    pub fn surface_at(&self, p: Vec2) -> Surface {
        self.ground.at(p).1
    }

    /// Whether a disc of `radius_m` at `p` overlaps a wall, an object or a
    /// door panel (as the doors are now). Touching counts as blocked.
    /// Door state is the one of the last [`World::step_doors`], so no time argument.
    pub fn is_blocked_2d(&self, p: Vec2, radius_m: f64) -> bool {
        if !(p.iter().all(|c| c.is_finite()) && radius_m.is_finite()) {
            return true; // hostile input: the safe answer
        }
        let r = radius_m.max(0.0);
        let query = Aabb2 {
            min: p - Vec2::new(r, r),
            max: p + Vec2::new(r, r),
        };
        if let Some((x0, x1, y0, y1)) = self.grid.cell_range(&query) {
            for iy in y0..=y1 {
                for ix in x0..=x1 {
                    for &i in self.grid.cell_items(ix, iy) {
                        if let Some(s) = self.solids.solids.get(i as usize)
                            && self.solids.distance(s, p) <= r
                        {
                            return true;
                        }
                    }
                }
            }
        }
        self.door_distance(p) <= r
    }

    /// Distance from the disc's edge to the nearest solid (walls, objects,
    /// closed door panels), metres: negative when overlapping, `+∞` in an empty world.
    pub fn min_clearance(&self, p: Vec2, radius_m: f64) -> f64 {
        if !p.iter().all(|c| c.is_finite()) {
            return f64::NAN;
        }
        self.solid_distance(p).min(self.door_distance(p)) - radius_m
    }

    fn door_distance(&self, p: Vec2) -> f64 {
        self.door_panels
            .iter()
            .map(|d| super::primitives::point_polygon_distance(p, &d.corners))
            .fold(f64::INFINITY, f64::min)
    }

    /// Nearest static solid by rings of grid cells around `p`: after ring k,
    /// any solid not yet seen is at least k cells away.
    fn solid_distance(&self, p: Vec2) -> f64 {
        let g = &self.grid;
        if g.nx == 0 {
            return f64::INFINITY;
        }
        let outside = g.bounds.distance_sq(p) > 0.0;
        if outside {
            // Outside the grid: a plain scan (rare; robots live inside the site).
            return self
                .solids
                .solids
                .iter()
                .map(|s| self.solids.distance(s, p))
                .fold(f64::INFINITY, f64::min);
        }
        let cx = (((p.x - g.bounds.min.x) / g.cell_m) as usize).min(g.nx - 1);
        let cy = (((p.y - g.bounds.min.y) / g.cell_m) as usize).min(g.ny - 1);
        let mut best = f64::INFINITY;
        let max_ring = g.nx.max(g.ny);
        for k in 0..=max_ring {
            let (x0, x1) = (cx.saturating_sub(k), (cx + k).min(g.nx - 1));
            let (y0, y1) = (cy.saturating_sub(k), (cy + k).min(g.ny - 1));
            for iy in y0..=y1 {
                for ix in x0..=x1 {
                    let on_ring = ix == x0 || ix == x1 || iy == y0 || iy == y1;
                    if !on_ring {
                        continue;
                    }
                    for &i in g.cell_items(ix, iy) {
                        if let Some(s) = self.solids.solids.get(i as usize) {
                            best = best.min(self.solids.distance(s, p));
                        }
                    }
                }
            }
            if best <= k as f64 * g.cell_m {
                break;
            }
        }
        best
    }

    /// Whether the plan segment `a`–`b` crosses or touches a wall, an object or
    /// a closed door panel (line of sight, straight-line reachability).
    pub fn segment_hits_solid(&self, a: Vec2, b: Vec2) -> bool {
        if !(a.iter().chain(b.iter()).all(|c| c.is_finite())) {
            return true;
        }
        // A horizontal ray far above nothing and below everything: z = −∞ makes
        // every prism's height irrelevant, so the 3-D cast reduces to the plan.
        let len = (b - a).norm();
        if len == 0.0 {
            return self.is_blocked_2d(a, 0.0);
        }
        let d = (b - a) / len;
        let ray = Ray {
            o: [a.x, a.y, f64::MIN],
            d: [d.x, d.y, 0.0],
        };
        let t_max = len * (1.0 + 1e-12) + 1e-12;
        let mut hit = false;
        self.grid.traverse(a, d, t_max, |items, best| {
            for &i in items {
                if let Some(s) = self.solids.solids.get(i as usize)
                    && self.solids.first_hit(s, &ray, t_max).is_some()
                {
                    hit = true;
                    return 0.0;
                }
            }
            best
        });
        hit || self.door_panels.iter().any(|p| {
            let bbox = Aabb2::of_points(&p.corners);
            prism_first_hit(&p.corners, &bbox, p.top_z_m, &ray, t_max).is_some()
        })
    }
}

/// The box of a wall segment: `thickness_m` wide, extended by half the
/// thickness at both ends so consecutive segments close their corners.
fn wall_box(a: Vec2, b: Vec2, thickness_m: f64) -> Option<OrientedBox> {
    let e = b - a;
    let len = e.norm();
    if len < 1e-12 {
        return None;
    }
    Some(OrientedBox {
        center: (a + b) * 0.5,
        u: e / len,
        half_u_m: 0.5 * (len + thickness_m),
        half_n_m: 0.5 * thickness_m,
    })
}

/// Whether a simple polygon is convex (all turns the same way).
fn is_convex(pts: &[[f64; 2]]) -> bool {
    let n = pts.len();
    let sign = polygon_area(pts).signum();
    (0..n).all(|i| {
        let [x0, y0] = pts[i];
        let [x1, y1] = pts[(i + 1) % n];
        let [x2, y2] = pts[(i + 2) % n];
        let turn = (x1 - x0) * (y2 - y1) - (y1 - y0) * (x2 - x1);
        turn * sign >= -1e-12
    })
}
