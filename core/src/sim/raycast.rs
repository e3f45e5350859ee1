//! Ray casting in the 2.5-D world (docs/design.md §5): the static solids (walls, objects,
//! extruded grid cells) live in a uniform 2-D grid built once and walked with
//! Amanatides–Woo along the ray's plan, stopping at the first cell whose exit
//! lies beyond the nearest hit so far; doors and people are few and dynamic,
//! so they are tested directly; the ground is a closed form per region.

use crate::geom::Vec2;

use super::primitives::{
    Aabb2, OrientedBox, Ray, box_first_hit, convex_overlaps_box, cylinder_first_hit,
    point_polygon_distance, prism_first_hit,
};
use super::world::{DoorPanel, World};

/// What a ray hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum HitKind {
    Wall,
    Object,
    /// A closed (or partly closed) door panel.
    Door,
    /// A person, by index into the `people` slice given to the cast.
    Person(usize),
    /// Floor (the default ground or a `floor` region).
    Ground,
    GroundGrass,
    /// A step-down region's floor or the riser between two ground levels.
    StepDown,
}

/// The nearest hit of a ray.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub range_m: f64,
    pub kind: HitKind,
}

/// A person seen by the LiDAR: a vertical cylinder from the floor to `height_m`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PersonShape {
    pub position: Vec2,
    pub radius_m: f64,
    pub height_m: f64,
}

/// A person with its cylinder top resolved against the ground (once per scan).
#[derive(Debug, Clone, Copy)]
pub(crate) struct PreparedPerson {
    pub center: Vec2,
    pub radius_m: f64,
    pub top_z_m: f64,
    pub index: usize,
}

#[derive(Debug, Clone, Copy)]
pub(crate) enum SolidShape {
    /// Vertices `first .. first + len` of [`Solids::vertices`].
    Polygon {
        first: u32,
        len: u32,
        convex: bool,
    },
    /// Walls and extruded cells.
    Box(OrientedBox),
    Circle {
        center: Vec2,
        radius_m: f64,
    },
}

#[derive(Debug, Clone, Copy)]
pub(crate) struct Solid {
    pub shape: SolidShape,
    pub top_z_m: f64,
    /// `HitKind::Wall` or `HitKind::Object`.
    pub kind: HitKind,
    pub bbox: Aabb2,
}

/// The static solids, polygons stored in one flat vertex array.
#[derive(Debug, Clone, Default)]
pub(crate) struct Solids {
    pub solids: Vec<Solid>,
    pub vertices: Vec<Vec2>,
}

impl Solids {
    pub fn push_polygon(&mut self, verts: &[Vec2], top_z_m: f64, kind: HitKind, convex: bool) {
        let first = self.vertices.len() as u32;
        self.vertices.extend_from_slice(verts);
        self.solids.push(Solid {
            shape: SolidShape::Polygon {
                first,
                len: verts.len() as u32,
                convex,
            },
            top_z_m,
            kind,
            bbox: Aabb2::of_points(verts),
        });
    }

    pub fn push_box(&mut self, b: OrientedBox, top_z_m: f64, kind: HitKind) {
        self.solids.push(Solid {
            shape: SolidShape::Box(b),
            top_z_m,
            kind,
            bbox: Aabb2::of_points(&b.corners()),
        });
    }

    pub fn push_circle(&mut self, center: Vec2, radius_m: f64, top_z_m: f64, kind: HitKind) {
        self.solids.push(Solid {
            shape: SolidShape::Circle { center, radius_m },
            top_z_m,
            kind,
            bbox: Aabb2::of_circle(center, radius_m),
        });
    }

    #[inline]
    pub fn verts(&self, first: u32, len: u32) -> &[Vec2] {
        let (a, b) = (first as usize, first as usize + len as usize);
        self.vertices.get(a..b).unwrap_or(&[])
    }

    #[inline]
    pub fn first_hit(&self, s: &Solid, ray: &Ray, t_max: f64) -> Option<f64> {
        match s.shape {
            SolidShape::Polygon { first, len, .. } => {
                prism_first_hit(self.verts(first, len), &s.bbox, s.top_z_m, ray, t_max)
            }
            SolidShape::Box(b) => box_first_hit(&b, s.top_z_m, ray, t_max),
            SolidShape::Circle { center, radius_m } => {
                cylinder_first_hit(center, radius_m, s.top_z_m, ray, t_max)
            }
        }
    }

    /// Plan distance from `p` to the solid (0 inside).
    pub fn distance(&self, s: &Solid, p: Vec2) -> f64 {
        match s.shape {
            SolidShape::Polygon { first, len, .. } => {
                point_polygon_distance(p, self.verts(first, len))
            }
            SolidShape::Box(b) => b.distance(p),
            SolidShape::Circle { center, radius_m } => ((p - center).norm() - radius_m).max(0.0),
        }
    }

    /// Whether the solid overlaps the axis-aligned cell (conservative for non-convex).
    fn overlaps_cell(&self, s: &Solid, cell: &Aabb2) -> bool {
        match s.shape {
            SolidShape::Circle { center, radius_m } => {
                cell.distance_sq(center) <= radius_m * radius_m
            }
            SolidShape::Polygon { first, len, convex } => {
                !convex || convex_overlaps_box(self.verts(first, len), cell)
            }
            SolidShape::Box(b) => convex_overlaps_box(&b.corners(), cell),
        }
    }
}

/// Uniform grid over the static solids, cells in compressed rows.
#[derive(Debug, Clone)]
pub(crate) struct UniformGrid {
    pub bounds: Aabb2,
    pub cell_m: f64,
    pub nx: usize,
    pub ny: usize,
    /// Highest top of any solid (−∞ without solids): a ray above it for good
    /// can hit no solid.
    pub max_top_z_m: f64,
    cell_start: Vec<u32>,
    items: Vec<u32>,
}

/// Upper bound on the number of cells, to keep memory bounded on huge sites.
const MAX_CELLS: f64 = 4.0e6;

impl UniformGrid {
    pub fn build(solids: &Solids) -> UniformGrid {
        let Some(bounds) = solids
            .solids
            .iter()
            .map(|s| s.bbox)
            .reduce(|a, b| a.union(&b))
        else {
            return UniformGrid {
                bounds: Aabb2 {
                    min: Vec2::zeros(),
                    max: Vec2::zeros(),
                },
                cell_m: 1.0,
                nx: 0,
                ny: 0,
                max_top_z_m: f64::NEG_INFINITY,
                cell_start: vec![0],
                items: Vec::new(),
            };
        };
        let bounds = Aabb2 {
            min: bounds.min - Vec2::new(1e-6, 1e-6),
            max: bounds.max + Vec2::new(1e-6, 1e-6),
        };
        let size = bounds.max - bounds.min;
        let area = (size.x * size.y).max(1e-6);
        let n = solids.solids.len() as f64;
        // About 16 cells per solid (the fastest of 1, 4, 16, 64 in the
        // sim_lidar benchmark), 0.25–8 m cells.
        let mut cell_m = (area / (16.0 * n)).sqrt().clamp(0.25, 8.0);
        if area / (cell_m * cell_m) > MAX_CELLS {
            cell_m = (area / MAX_CELLS).sqrt();
        }
        let nx = ((size.x / cell_m).ceil() as usize).max(1);
        let ny = ((size.y / cell_m).ceil() as usize).max(1);
        let mut cells: Vec<Vec<u32>> = vec![Vec::new(); nx * ny];
        for (idx, s) in solids.solids.iter().enumerate() {
            let ix0 = (((s.bbox.min.x - bounds.min.x) / cell_m).floor() as usize).min(nx - 1);
            let ix1 = (((s.bbox.max.x - bounds.min.x) / cell_m).floor() as usize).min(nx - 1);
            let iy0 = (((s.bbox.min.y - bounds.min.y) / cell_m).floor() as usize).min(ny - 1);
            let iy1 = (((s.bbox.max.y - bounds.min.y) / cell_m).floor() as usize).min(ny - 1);
            for iy in iy0..=iy1 {
                for ix in ix0..=ix1 {
                    let min = bounds.min + Vec2::new(ix as f64, iy as f64) * cell_m;
                    let cell = Aabb2 {
                        min,
                        max: min + Vec2::new(cell_m, cell_m),
                    };
                    if solids.overlaps_cell(s, &cell) {
                        cells[iy * nx + ix].push(idx as u32);
                    }
                }
            }
        }
        let mut cell_start = Vec::with_capacity(nx * ny + 1);
        let mut items = Vec::new();
        cell_start.push(0);
        for c in cells {
            items.extend_from_slice(&c);
            cell_start.push(items.len() as u32);
        }
        UniformGrid {
            bounds,
            cell_m,
            nx,
            ny,
            max_top_z_m: solids
                .solids
                .iter()
                .map(|s| s.top_z_m)
                .fold(f64::NEG_INFINITY, f64::max),
            cell_start,
            items,
        }
    }

    #[inline]
    pub fn cell_items(&self, ix: usize, iy: usize) -> &[u32] {
        let c = iy * self.nx + ix;
        match (self.cell_start.get(c), self.cell_start.get(c + 1)) {
            (Some(&a), Some(&b)) => self.items.get(a as usize..b as usize).unwrap_or(&[]),
            _ => &[],
        }
    }

    /// Cell index range covering a box, clamped to the grid; `None` if disjoint.
    pub fn cell_range(&self, b: &Aabb2) -> Option<(usize, usize, usize, usize)> {
        if self.nx == 0
            || b.max.x < self.bounds.min.x
            || b.max.y < self.bounds.min.y
            || b.min.x > self.bounds.max.x
            || b.min.y > self.bounds.max.y
        {
            return None;
        }
        let f = |v: f64, lo: f64, n: usize| {
            (((v - lo) / self.cell_m).floor().max(0.0) as usize).min(n - 1)
        };
        Some((
            f(b.min.x, self.bounds.min.x, self.nx),
            f(b.max.x, self.bounds.min.x, self.nx),
            f(b.min.y, self.bounds.min.y, self.ny),
            f(b.max.y, self.bounds.min.y, self.ny),
        ))
    }

    /// Walks the cells pierced by `o + d t`, `t ∈ [0, t_max]` (Amanatides–Woo).
    /// `visit(items, best)` tests a cell's items and returns the new best `t`;
    /// the walk stops once the best hit lies inside the cells already visited.
    pub fn traverse(
        &self,
        o: Vec2,
        d: Vec2,
        t_max: f64,
        mut visit: impl FnMut(&[u32], f64) -> f64,
    ) {
        if self.nx == 0 {
            return;
        }
        // One reciprocal per axis serves the clip and the walk.
        let inv = Vec2::new(
            if d.x == 0.0 { f64::INFINITY } else { 1.0 / d.x },
            if d.y == 0.0 { f64::INFINITY } else { 1.0 / d.y },
        );
        let mut t0 = 0.0f64;
        let mut t1 = t_max;
        for k in 0..2 {
            if d[k] == 0.0 {
                if o[k] < self.bounds.min[k] || o[k] > self.bounds.max[k] {
                    return;
                }
            } else {
                let (a, b) = (
                    (self.bounds.min[k] - o[k]) * inv[k],
                    (self.bounds.max[k] - o[k]) * inv[k],
                );
                t0 = t0.max(a.min(b));
                t1 = t1.min(a.max(b));
            }
        }
        if t0 > t1 {
            return;
        }
        let (t_start, t_end) = (t0, t1);
        let p = o + d * t_start;
        let rel = (p - self.bounds.min) / self.cell_m;
        // rel ≥ 0 up to rounding: truncation is floor here (and inlines, unlike floor()).
        let mut ix = (rel.x.max(0.0) as usize).min(self.nx - 1);
        let mut iy = (rel.y.max(0.0) as usize).min(self.ny - 1);
        let axis = |d: f64, inv: f64, i: usize, lo: f64, ok: f64| -> (f64, f64) {
            if d == 0.0 {
                return (f64::INFINITY, f64::INFINITY);
            }
            let edge = if d > 0.0 { i + 1 } else { i };
            (
                (lo + edge as f64 * self.cell_m - ok) * inv,
                self.cell_m * inv.abs(),
            )
        };
        let (mut t_next_x, dt_x) = axis(d.x, inv.x, ix, self.bounds.min.x, o.x);
        let (mut t_next_y, dt_y) = axis(d.y, inv.y, iy, self.bounds.min.y, o.y);
        let mut best = t_max;
        loop {
            best = visit(self.cell_items(ix, iy), best);
            let cell_exit = t_next_x.min(t_next_y);
            if best <= cell_exit || cell_exit >= t_end {
                return;
            }
            if t_next_x < t_next_y {
                if d.x > 0.0 {
                    ix += 1;
                    if ix >= self.nx {
                        return;
                    }
                } else {
                    if ix == 0 {
                        return;
                    }
                    ix -= 1;
                }
                t_next_x += dt_x;
            } else {
                if d.y > 0.0 {
                    iy += 1;
                    if iy >= self.ny {
                        return;
                    }
                } else {
                    if iy == 0 {
                        return;
                    }
                    iy -= 1;
                }
                t_next_y += dt_y;
            }
        }
    }
}

/// Size of the per-ray mailbox (a handful of recent solids suffices).
const MAILBOX: usize = 8;

impl World {
    /// Nearest hit of a ray from `origin` along `dir` (any length, normalised
    /// here) within `max_range_m`, against the ground, static solids, closed
    /// door panels and `people`. `None` when nothing is hit or the input is not
    /// finite.
    pub fn raycast(
        &self,
        origin: [f64; 3],
        dir: [f64; 3],
        max_range_m: f64,
        people: &[PersonShape],
    ) -> Option<Hit> {
        let norm = (dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]).sqrt();
        if !(norm > 0.0 && norm.is_finite() && origin.iter().all(|c| c.is_finite())) {
            return None;
        }
        let ray = Ray {
            o: origin,
            d: [dir[0] / norm, dir[1] / norm, dir[2] / norm],
        };
        let prepared = self.prepare_people(people);
        self.cast(&ray, max_range_m, &prepared)
    }

    /// Highest top among the static solids, `doors` and `people`: what a ray
    /// must stay below to hit anything but the ground.
    pub(crate) fn top_z_m(&self, doors: &[DoorPanel], people: &[PreparedPerson]) -> f64 {
        let doors_top = doors
            .iter()
            .map(|d| d.top_z_m)
            .fold(f64::NEG_INFINITY, f64::max);
        let people_top = people
            .iter()
            .map(|p| p.top_z_m)
            .fold(f64::NEG_INFINITY, f64::max);
        self.grid.max_top_z_m.max(doors_top).max(people_top)
    }

    pub(crate) fn prepare_people(&self, people: &[PersonShape]) -> Vec<PreparedPerson> {
        people
            .iter()
            .enumerate()
            .filter(|(_, p)| {
                p.position.iter().all(|c| c.is_finite())
                    && p.radius_m.is_finite()
                    && p.radius_m > 0.0
                    && p.height_m.is_finite()
            })
            .map(|(index, p)| PreparedPerson {
                center: p.position,
                radius_m: p.radius_m,
                top_z_m: self.ground_height_at(p.position) + p.height_m,
                index,
            })
            .collect()
    }

    /// `ray.d` is unit length, people are prepared; every door panel is a candidate.
    pub(crate) fn cast(
        &self,
        ray: &Ray,
        max_range_m: f64,
        people: &[PreparedPerson],
    ) -> Option<Hit> {
        let top_z_m = self.top_z_m(&self.door_panels, people);
        self.cast_among(ray, max_range_m, people, &self.door_panels, top_z_m)
    }

    /// The hot path: as [`World::cast`] against the given subset of the door
    /// panels (the caller culled those the ray cannot meet), `top_z_m` from
    /// [`World::top_z_m`] over the same panels and people.
    pub(crate) fn cast_among(
        &self,
        ray: &Ray,
        max_range_m: f64,
        people: &[PreparedPerson],
        doors: &[DoorPanel],
        top_z_m: f64,
    ) -> Option<Hit> {
        self.cast_with(
            ray,
            max_range_m,
            (people, doors, top_z_m),
            |t_max| self.ground.first_hit(ray, t_max),
            |reach| self.first_solid_by_grid(ray, reach),
        )
    }

    /// The order of every cast: the ground (`ground(max_range_m)`), then,
    /// below the height cut, the static solids (`solids(reach)`: the nearest
    /// hit before `reach`), the door panels and the people of `dynamic`
    /// (people, doors, the [`World::top_z_m`] over them and the solids).
    #[inline]
    pub(crate) fn cast_with(
        &self,
        ray: &Ray,
        max_range_m: f64,
        dynamic: (&[PreparedPerson], &[DoorPanel], f64),
        ground: impl FnOnce(f64) -> Option<(f64, HitKind)>,
        solids: impl FnOnce(f64) -> Option<(f64, HitKind)>,
    ) -> Option<Hit> {
        let (people, doors, top_z_m) = dynamic;
        if max_range_m.is_nan() || max_range_m <= 0.0 {
            return None;
        }
        let mut best_t = max_range_m;
        let mut best_kind = None;
        if let Some((t, kind)) = ground(best_t) {
            best_t = t;
            best_kind = Some(kind);
        }
        // Every hit of a solid, door or person has z ≤ its top ≤ top_z_m, so a
        // rising ray has none past the height where it clears them all: half
        // the lasers look up, and stop there instead of at the maximum range.
        let reach = reach_below(ray, top_z_m, best_t);
        if reach <= 0.0 {
            return best_kind.map(|kind| Hit {
                range_m: best_t,
                kind,
            });
        }
        let ground_t = best_t;
        best_t = reach;
        if let Some((t, kind)) = solids(reach) {
            best_t = t;
            best_kind = Some(kind);
        }
        for panel in doors {
            let bbox = Aabb2::of_points(&panel.corners);
            if let Some(t) = prism_first_hit(&panel.corners, &bbox, panel.top_z_m, ray, best_t) {
                best_t = t;
                best_kind = Some(HitKind::Door);
            }
        }
        for p in people {
            if let Some(t) = cylinder_first_hit(p.center, p.radius_m, p.top_z_m, ray, best_t) {
                best_t = t;
                best_kind = Some(HitKind::Person(p.index));
            }
        }
        // Nothing above the ground was hit: the ground's range stands.
        let range_m = if best_t >= reach { ground_t } else { best_t };
        best_kind.map(|kind| Hit { range_m, kind })
    }

    /// The nearest static solid hit before `t_max`, walking the grid.
    fn first_solid_by_grid(&self, ray: &Ray, t_max: f64) -> Option<(f64, HitKind)> {
        let solids = &self.solids;
        let mut best_hit = None;
        // Mailbox of recently tested solids: a wall spanning several cells
        // along the ray is tested once.
        let mut recent = [u32::MAX; MAILBOX];
        let mut next_slot = 0;
        self.grid
            .traverse(ray.o2(), ray.d2(), t_max, |items, mut best| {
                for &i in items {
                    if recent.contains(&i) {
                        continue;
                    }
                    recent[next_slot] = i;
                    next_slot = (next_slot + 1) % MAILBOX;
                    if let Some(s) = solids.solids.get(i as usize)
                        && let Some(t) = solids.first_hit(s, ray, best)
                    {
                        best = t;
                        best_hit = Some((t, s.kind));
                    }
                }
                best
            });
        best_hit
    }
}

/// How far along `ray` a hit of something no higher than `top_z_m` can lie
/// (at most `t_max`); 0 when the ray is above `top_z_m` and not descending.
/// Slack so that a hit exactly at the top is kept.
#[inline]
fn reach_below(ray: &Ray, top_z_m: f64, t_max: f64) -> f64 {
    let (oz, dz) = (ray.o[2], ray.d[2]);
    if oz > top_z_m {
        if dz < 0.0 { t_max } else { 0.0 }
    } else if dz > 0.0 {
        let t = (top_z_m - oz) / dz;
        (t * (1.0 + 1e-9) + 1e-9).min(t_max)
    } else {
        t_max
    }
}
