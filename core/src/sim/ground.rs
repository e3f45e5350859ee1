//! The piecewise-flat ground of the 2.5-D world (docs/design.md §3 "World", §5): a
//! default floor level and polygonal regions (grass, step-down stairs, floor at
//! another level). Where two regions of different level meet, the boundary is
//! a vertical riser; rays hit either the ground plane of the region they are
//! over, or the riser of a higher region they run into.

use crate::geom::Vec2;

use super::primitives::{Aabb2, Ray, point_in_polygon, ray_segment_t};
use super::raycast::HitKind;
use super::world::Surface;

#[derive(Debug, Clone)]
pub(crate) struct GroundRegion {
    pub surface: Surface,
    pub polygon: Vec<Vec2>,
    pub height_m: f64,
    pub bbox: Aabb2,
}

#[derive(Debug, Clone)]
pub(crate) struct Ground {
    pub base_height_m: f64,
    /// Later regions override earlier ones where they overlap.
    pub regions: Vec<GroundRegion>,
    pub min_height_m: f64,
    pub max_height_m: f64,
    /// Every region's index, ascending: the view of the whole ground.
    all_regions: Vec<u32>,
    /// Every region's boundary edges, region by region.
    edges: Vec<GroundEdge>,
    /// Every region lies at the base level.
    is_level: bool,
}

/// One edge of a region's boundary.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GroundEdge {
    pub region: u32,
    pub a: Vec2,
    pub b: Vec2,
}

/// The regions and edges a set of rays may meet (a column's, or all): a
/// culled view gives the same hits as the whole ground as long as it keeps,
/// in order, every region whose box and every edge the rays can touch.
#[derive(Debug, Clone, Copy)]
pub(crate) struct GroundView<'a> {
    /// Region indices, ascending.
    pub regions: &'a [u32],
    /// Edges in the order of [`Ground::edges`].
    pub edges: &'a [GroundEdge],
    /// `Ground::at` of the rays' common origin, if known.
    pub at_origin: Option<(f64, Surface)>,
    /// Every region of the view lies at the base level: the ground is one
    /// plane whose surface changes at region edges, but no level does. Rays
    /// from above that plane need no edges (the view may then hold none).
    pub is_level: bool,
}

/// Offset past a region boundary used to sample the next region, metres.
const BOUNDARY_STEP_M: f64 = 1e-7;

impl Ground {
    pub fn new(base_height_m: f64, regions: Vec<GroundRegion>) -> Ground {
        let min_height_m = regions
            .iter()
            .map(|r| r.height_m)
            .fold(base_height_m, f64::min);
        let max_height_m = regions
            .iter()
            .map(|r| r.height_m)
            .fold(base_height_m, f64::max);
        let edges = regions
            .iter()
            .enumerate()
            .flat_map(|(i, r)| {
                let n = r.polygon.len();
                (0..n).map(move |k| GroundEdge {
                    region: i as u32,
                    a: r.polygon[k],
                    b: r.polygon[(k + 1) % n],
                })
            })
            .collect();
        Ground {
            base_height_m,
            is_level: regions.iter().all(|r| r.height_m == base_height_m),
            all_regions: (0..regions.len() as u32).collect(),
            edges,
            regions,
            min_height_m,
            max_height_m,
        }
    }

    /// The whole ground as a view.
    pub fn all(&self) -> GroundView<'_> {
        GroundView {
            regions: &self.all_regions,
            edges: &self.edges,
            at_origin: None,
            is_level: self.is_level,
        }
    }

    /// Whether the regions with the given indices all lie at the base level.
    pub fn is_level_among(&self, regions: &[u32]) -> bool {
        regions.iter().all(|&i| {
            self.regions
                .get(i as usize)
                .is_none_or(|r| r.height_m == self.base_height_m)
        })
    }

    /// Ground level and surface at a point.
    pub fn at(&self, p: Vec2) -> (f64, Surface) {
        self.at_among(p, &self.all_regions)
    }

    /// As [`Ground::at`] over the given regions (ascending indices); the same
    /// answer whenever they include every region whose box contains `p`.
    fn at_among(&self, p: Vec2, regions: &[u32]) -> (f64, Surface) {
        regions
            .iter()
            .rev()
            .filter_map(|&i| self.regions.get(i as usize))
            .find(|r| r.bbox.distance_sq(p) == 0.0 && point_in_polygon(p, &r.polygon))
            .map_or((self.base_height_m, Surface::Floor), |r| {
                (r.height_m, r.surface)
            })
    }

    /// First hit of the ray with the ground (plane or riser) before `t_max`.
    pub fn first_hit(&self, ray: &Ray, t_max: f64) -> Option<(f64, HitKind)> {
        self.first_hit_among(ray, t_max, self.all())
    }

    /// As [`Ground::first_hit`] over a view of the ground that keeps every
    /// region and edge the ray can touch (the same operations, minus tests of
    /// what the ray cannot meet, so the same hit to the bit).
    pub fn first_hit_among(
        &self,
        ray: &Ray,
        t_max: f64,
        view: GroundView<'_>,
    ) -> Option<(f64, HitKind)> {
        let (oz, dz) = (ray.o[2], ray.d[2]);
        // Beyond t_limit the ray is below every ground level (so it has hit
        // already) or above every level for good.
        let t_limit = if dz < 0.0 {
            t_max.min((self.min_height_m - oz) / dz)
        } else if oz >= self.max_height_m {
            return None;
        } else if dz > 0.0 {
            t_max.min((self.max_height_m - oz) / dz)
        } else {
            t_max
        };
        if view.is_level && oz > self.base_height_m {
            // One plane, no risers: a ray that does not descend never meets
            // it (the walk below finds no plane hit and, z never dropping
            // below the level, no riser); a descending one meets it at this
            // same `t` (the formula of `plane_hit`), where the walk reports
            // the surface of the region it is over.
            if dz >= 0.0 {
                return None;
            }
            let t = (self.base_height_m - oz) / dz;
            return (t < t_max).then(|| {
                let (_, surface) = self.at_among(ray.xy_at(t), view.regions);
                (t, surface_kind(surface))
            });
        }
        if self.regions.is_empty() {
            return plane_hit(ray, self.base_height_m, 0.0, t_limit, t_max)
                .map(|t| (t, HitKind::Ground));
        }
        let (o, d) = (ray.o2(), ray.d2());
        // Regions whose box the plan segment [0, t_limit] touches (bit i for
        // region i; regions past 64 are always candidates).
        let end = ray.xy_at(t_limit.min(1e9));
        let seg = Aabb2 {
            min: o.inf(&end),
            max: o.sup(&end),
        };
        let mut candidates = 0u64;
        for (i, r) in view
            .regions
            .iter()
            .take_while(|&&i| i < 64)
            .filter_map(|&i| Some((i, self.regions.get(i as usize)?)))
        {
            let overlaps = r.bbox.min.x <= seg.max.x
                && r.bbox.max.x >= seg.min.x
                && r.bbox.min.y <= seg.max.y
                && r.bbox.max.y >= seg.min.y;
            if overlaps
                && r.bbox
                    .ray_interval(o, d)
                    .is_some_and(|(t0, t1)| t1 >= 0.0 && t0 <= t_limit)
            {
                candidates |= 1 << i;
            }
        }
        if candidates == 0 && self.regions.len() <= 64 {
            // Over the default floor for the whole segment.
            return plane_hit(ray, self.base_height_m, 0.0, t_limit, t_max)
                .map(|t| (t, HitKind::Ground));
        }
        let mut t_cur = 0.0;
        let (mut h, mut surface) = view
            .at_origin
            .unwrap_or_else(|| self.at_among(o, view.regions));
        loop {
            let t_next = next_crossing(view.edges, o, d, t_cur, t_limit, candidates);
            if t_cur > 0.0 && ray.z_at(t_cur) < h {
                // Ran into the riser of a higher region.
                return Some((t_cur, HitKind::StepDown));
            }
            if let Some(t) = plane_hit(ray, h, t_cur, t_next, t_max) {
                return Some((t, surface_kind(surface)));
            }
            if t_next >= t_limit {
                return None;
            }
            t_cur = t_next;
            (h, surface) = self.at_among(ray.xy_at(t_cur + BOUNDARY_STEP_M), view.regions);
        }
    }
}

/// Nearest crossing of a candidate region's boundary in `(t_after, t_limit)`,
/// or `t_limit`.
fn next_crossing(
    edges: &[GroundEdge],
    o: Vec2,
    d: Vec2,
    t_after: f64,
    t_limit: f64,
    candidates: u64,
) -> f64 {
    let mut best = t_limit;
    for e in edges {
        let i = e.region;
        if i < 64 && candidates & (1 << i) == 0 {
            continue;
        }
        if let Some(t) = ray_segment_t(o, d, e.a, e.b, best)
            && t > t_after + BOUNDARY_STEP_M
        {
            best = t;
        }
    }
    best
}

fn surface_kind(surface: Surface) -> HitKind {
    match surface {
        Surface::Floor => HitKind::Ground,
        Surface::Grass => HitKind::GroundGrass,
        Surface::StepDown => HitKind::StepDown,
    }
}

/// Where the ray meets the plane `z = h` within `[t0, t1]` (and before `t_max`).
#[inline]
fn plane_hit(ray: &Ray, h: f64, t0: f64, t1: f64, t_max: f64) -> Option<f64> {
    if ray.d[2] >= 0.0 {
        return None;
    }
    let t = (h - ray.o[2]) / ray.d[2];
    (t >= t0 && t <= t1 && t < t_max).then_some(t)
}
