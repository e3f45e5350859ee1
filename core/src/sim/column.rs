//! What one RS16 column can hit (docs/design.md §5), gathered once for its 16 lasers:
//! the static solids in the grid cells under the column's plan wedge (up to
//! the maximum range), and the ground regions and boundary edges the wedge
//! touches. Each laser then runs the same primitive tests as
//! [`World::cast_among`] over these candidates only.
//!
//! Same hits: a culled solid, region or edge cannot meet any ray of the wedge,
//! so its test would have returned nothing; the kept ones are tested in the
//! same order as the brute-force reference (solids by index, regions and edges
//! as stored), each against the nearest hit so far. The grid walk of
//! `cast_among` tests solids in cell order instead: the two can differ only
//! when two solids are hit at the same range to the last bit or two (never
//! seen in the tests against both; see `column_tests.rs`).

use crate::geom::Vec2;

use super::ground::{GroundEdge, GroundView};
use super::primitives::{Aabb2, Ray};
use super::raycast::{HitKind, SolidShape};
use super::wedge::Wedge;
use super::world::{Surface, World};

/// Slack on the gathered area, metres: far above rounding, far below a cell.
const GATHER_SLACK_M: f64 = 1e-6;

/// A static solid some ray of the column may hit.
#[derive(Debug, Clone, Copy)]
struct SolidCandidate {
    index: u32,
    /// Lower bound on the range of any hit of this solid by a ray of the
    /// column (the plan distance from the sensor, less slack).
    near_m: f64,
}

/// One column's candidates; reused column after column (no allocation once
/// the buffers have grown).
#[derive(Debug, Clone, Default)]
pub(crate) struct ColumnCandidates {
    solids: Vec<SolidCandidate>,
    gathered: Vec<u32>,
    /// `stamp[i] == epoch`: solid `i` already gathered for this column.
    stamp: Vec<u32>,
    epoch: u32,
    regions: Vec<u32>,
    edges: Vec<GroundEdge>,
    /// Ground level and surface under the sensor.
    at_origin: Option<(f64, Surface)>,
    /// Every gathered region lies at the base level.
    is_level: bool,
}

impl ColumnCandidates {
    /// Gathers what the rays of `wedge` can meet within `range_m` of its apex.
    /// `origin_z_m` is the rays' common origin height: from above a level
    /// ground they need no region edges (see [`GroundView::is_level`]).
    pub fn gather(&mut self, world: &World, wedge: &Wedge, origin_z_m: f64, range_m: f64) {
        let range_m = range_m * (1.0 + 1e-9) + 1e-3;
        self.gather_solids(world, wedge, range_m);
        self.regions.clear();
        self.edges.clear();
        let ground = &world.ground;
        self.at_origin = Some(ground.at(wedge.apex));
        for (i, r) in ground.regions.iter().enumerate() {
            let b = &r.bbox;
            let corners = [
                b.min,
                Vec2::new(b.max.x, b.min.y),
                b.max,
                Vec2::new(b.min.x, b.max.y),
            ];
            if within(wedge, &corners, range_m) {
                self.regions.push(i as u32);
            }
        }
        self.is_level = ground.is_level_among(&self.regions);
        if self.is_level && origin_z_m > ground.base_height_m {
            return;
        }
        let mut kept = self.regions.iter().peekable();
        for e in ground.all().edges {
            while kept.next_if(|&&r| r < e.region).is_some() {}
            if kept.peek() == Some(&&e.region) && within(wedge, &[e.a, e.b], range_m) {
                self.edges.push(*e);
            }
        }
    }

    fn gather_solids(&mut self, world: &World, wedge: &Wedge, range_m: f64) {
        let solids = &world.solids;
        self.solids.clear();
        self.gathered.clear();
        if self.stamp.len() != solids.solids.len() {
            self.stamp = vec![0; solids.solids.len()];
            self.epoch = 0;
        }
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.stamp.fill(0);
            self.epoch = 1;
        }
        // The wedge up to `range_m` along its bisector is a triangle holding
        // every point of the wedge within `range_m` of the apex.
        let normal = Vec2::new(-wedge.bisector.y, wedge.bisector.x);
        let far = wedge.apex + wedge.bisector * range_m;
        let side = normal * (range_m * wedge.tan_half);
        let triangle = [wedge.apex, far + side, far - side];
        let (epoch, stamp, gathered) = (self.epoch, &mut self.stamp, &mut self.gathered);
        for_cells_under_triangle(world, &triangle, |items| {
            for &i in items {
                if let Some(s) = stamp.get_mut(i as usize)
                    && *s != epoch
                {
                    *s = epoch;
                    gathered.push(i);
                }
            }
        });
        // Index order, as the brute-force reference tests them.
        self.gathered.sort_unstable();
        for &index in &self.gathered {
            let Some(s) = solids.solids.get(index as usize) else {
                continue;
            };
            let near_m = match s.shape {
                SolidShape::Circle { center, radius_m } => wedge
                    .may_touch(center, radius_m)
                    .then(|| wedge.along(center) - radius_m),
                SolidShape::Box(b) => nearest_along(wedge, &b.corners()),
                SolidShape::Polygon { first, len, .. } => {
                    nearest_along(wedge, solids.verts(first, len))
                }
            };
            if let Some(near_m) = near_m
                && near_m <= range_m
            {
                self.solids.push(SolidCandidate {
                    index,
                    near_m: (near_m - GATHER_SLACK_M).max(0.0),
                });
            }
        }
    }

    /// The ground regions and edges of the column.
    pub fn ground(&self) -> GroundView<'_> {
        GroundView {
            regions: &self.regions,
            edges: &self.edges,
            at_origin: self.at_origin,
            is_level: self.is_level,
        }
    }

    /// The nearest static solid hit by `ray` (one of the column's) before `t_max`.
    #[inline]
    pub fn first_solid(&self, world: &World, ray: &Ray, t_max: f64) -> Option<(f64, HitKind)> {
        let solids = &world.solids;
        let mut best = t_max;
        let mut hit = None;
        for c in &self.solids {
            // Its hits are at least `near_m` away: none can beat `best`.
            if c.near_m >= best {
                continue;
            }
            if let Some(s) = solids.solids.get(c.index as usize)
                && let Some(t) = solids.first_hit(s, ray, best)
            {
                best = t;
                hit = Some((t, s.kind));
            }
        }
        hit
    }
}

/// The least distance along the bisector of the hull of `points` if it may
/// meet the wedge.
fn nearest_along(wedge: &Wedge, points: &[Vec2]) -> Option<f64> {
    wedge.may_touch_hull(points).then(|| {
        points
            .iter()
            .map(|&p| wedge.along(p))
            .fold(f64::INFINITY, f64::min)
    })
}

/// Whether the hull of `points` may meet the wedge within `range_m`.
fn within(wedge: &Wedge, points: &[Vec2], range_m: f64) -> bool {
    nearest_along(wedge, points).is_some_and(|near| near <= range_m)
}

/// Calls `visit` with the items of every grid cell the triangle may overlap
/// (row by row: the triangle's extent in each row of cells, widened by the
/// slack). A cell may be visited once only.
fn for_cells_under_triangle(world: &World, triangle: &[Vec2; 3], mut visit: impl FnMut(&[u32])) {
    let grid = &world.grid;
    let eps = GATHER_SLACK_M;
    let bounds = Aabb2::of_points(triangle);
    let query = Aabb2 {
        min: bounds.min - Vec2::new(eps, eps),
        max: bounds.max + Vec2::new(eps, eps),
    };
    if grid.nx == 0
        || query.max.x < grid.bounds.min.x
        || query.max.y < grid.bounds.min.y
        || query.min.x > grid.bounds.max.x
        || query.min.y > grid.bounds.max.y
    {
        return;
    }
    // Clamped at 0 first, so truncation is floor (and inlines, unlike floor()).
    let cell = |v: f64, lo: f64, n: usize| (((v - lo) / grid.cell_m).max(0.0) as usize).min(n - 1);
    let (iy0, iy1) = (
        cell(query.min.y, grid.bounds.min.y, grid.ny),
        cell(query.max.y, grid.bounds.min.y, grid.ny),
    );
    for iy in iy0..=iy1 {
        let y0 = grid.bounds.min.y + iy as f64 * grid.cell_m - eps;
        let y1 = y0 + grid.cell_m + 2.0 * eps;
        let (mut x_lo, mut x_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for k in 0..3 {
            let (p, q) = (triangle[k], triangle[(k + 1) % 3]);
            if p.y.min(q.y) > y1 || p.y.max(q.y) < y0 {
                continue;
            }
            let dy = q.y - p.y;
            let (s0, s1) = if dy.abs() < 1e-12 {
                (0.0, 1.0)
            } else {
                let (a, b) = ((y0 - p.y) / dy, (y1 - p.y) / dy);
                (a.min(b).clamp(0.0, 1.0), a.max(b).clamp(0.0, 1.0))
            };
            for s in [s0, s1] {
                let x = p.x + (q.x - p.x) * s;
                x_lo = x_lo.min(x);
                x_hi = x_hi.max(x);
            }
        }
        if x_lo > x_hi {
            continue;
        }
        if x_hi + eps < grid.bounds.min.x || x_lo - eps > grid.bounds.max.x {
            continue;
        }
        let ix0 = cell(x_lo - eps, grid.bounds.min.x, grid.nx);
        let ix1 = cell(x_hi + eps, grid.bounds.min.x, grid.nx);
        for ix in ix0..=ix1 {
            visit(grid.cell_items(ix, iy));
        }
    }
}
