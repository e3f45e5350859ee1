//! Collision check of the rectangular footprint against the costmap under
//! the clearance rule of `docs/clearance.md`: a pose is rejected when any
//! footprint sample lands on a blocked cell of the keep-out layer
//! ([`Costmap::blocked`]: a wall, unknown, or within the keep-out of a sensed
//! obstacle off the map) or outside the window. Inflation is only a cost.
//!
//! Samples cover the outline and the interior at ≤ one cell (a blocked cell
//! that the outline only clips at a corner may be missed: a cell's corner
//! reaches at most half a diagonal, 0.035 m at 0.05 m cells, past the
//! samples). A distance bound from the costmap's distance field skips poses
//! that are provably clear (the circumscribed circle plus the keep-out
//! radius is free of LETHAL and NO_INFORMATION cells), which is most poses
//! in open space.
//!
//! The planner's pose check, [`Footprint::free_margin_m`], gives the same
//! answer as the sample test [`Footprint::is_free`] with less work: the
//! samples are grouped in tiles of the robot frame, and one distance lookup
//! at a tile's centre proves all its samples free when the nearest LETHAL
//! cell is farther than the tile's radius plus the keep-out (plus the cell
//! rounding); only the tiles it cannot prove are sampled. What is left of
//! the proven distance tells the planner how far the footprint may sweep
//! before it needs the next check.

use crate::geom::Vec2;
use crate::planning::costmap::Costmap;

/// Slack on the skip bound, metres.
const SKIP_SLACK_M: f64 = 1e-6;

/// Edge of the robot-frame tiles the samples are grouped in, metres: a
/// tile's bound needs a lookup, a tile it cannot prove costs its samples.
const TILE_M: f64 = 0.2;

/// Tiles whose reaches differ by less than this share one margin, metres.
const CLASS_WIDTH_M: f64 = 1e-3;

/// Samples of one tile, proven free together by one distance lookup.
#[derive(Debug, Clone)]
struct Tile {
    /// Centre of the samples' bounding box, robot frame, in cells.
    centre_cells: Vec2,
    /// The tile's samples: `points[start..end]`.
    start: usize,
    end: usize,
    /// Distance, metres, the nearest LETHAL cell must lie beyond, from the
    /// centre's cell: keep-out radius + tile radius + two half cell
    /// diagonals (the centre and each sample round to a cell) + slack.
    reach_m: f64,
    /// `reach_m²` in cells², for the lookup without a square root.
    reach2_cells: f64,
    /// A centre this many cells inside the window keeps every sample in it.
    border_cells: f64,
}

/// Tiles of nearly the same reach, `tiles[start..end]`: their margin needs
/// one square root, of the smallest distance, less the largest reach.
#[derive(Debug, Clone)]
struct ReachClass {
    start: usize,
    end: usize,
    reach_m: f64,
}

#[derive(Debug, Clone)]
pub struct Footprint {
    /// Sample points in the robot frame (x forward, y left), centre included,
    /// ordered tile by tile.
    points: Vec<Vec2>,
    /// Ordered by reach.
    tiles: Vec<Tile>,
    classes: Vec<ReachClass>,
    /// A pose this many cells inside the window keeps every tile centre
    /// inside its `border_cells`.
    window_border_cells: f64,
    /// Distance from the pose's cell that proves the footprint free at any
    /// heading: circumscribed + keep-out radius + two half diagonals + slack.
    clear_reach_m: f64,
    /// Half-diagonal, metres.
    pub circumscribed_radius_m: f64,
    /// Tests: check every pose with [`Footprint::is_free`], no bounds.
    #[cfg(test)]
    pub(crate) exhaustive: bool,
}

impl Footprint {
    /// Samples for a `length_m × width_m` rectangle centred on the pose, for `costmap`'s cells.
    pub fn new(length_m: f64, width_m: f64, costmap: &Costmap) -> Self {
        let res = costmap.resolution_m();
        let spacing = res;
        let (hl, hw) = (0.5 * length_m.max(0.0), 0.5 * width_m.max(0.0));
        let steps = |extent: f64| ((2.0 * extent / spacing).ceil() as usize).max(1);
        let (nl, nw) = (steps(hl), steps(hw));
        // Tiles per side, and the tile of sample index i of 0..=n.
        let tiles_along = |extent: f64| ((2.0 * extent / TILE_M).ceil() as usize).max(1);
        let (tl, tw) = (tiles_along(hl), tiles_along(hw));
        let mut keyed = vec![(
            (nl / 2 * tl / (nl + 1), nw / 2 * tw / (nw + 1)),
            Vec2::zeros(),
        )];
        for i in 0..=nl {
            let x = -hl + 2.0 * hl * i as f64 / nl as f64;
            for j in 0..=nw {
                let key = (i * tl / (nl + 1), j * tw / (nw + 1));
                keyed.push((key, Vec2::new(x, -hw + 2.0 * hw * j as f64 / nw as f64)));
            }
        }
        let keepout_m = costmap.params().sensed_keepout_m;
        let (points, tiles, classes) = tiled(keyed, res, keepout_m);
        let circumscribed_radius_m = hl.hypot(hw);
        let max_border_cells = tiles.iter().map(|t| t.border_cells).fold(0.0, f64::max);
        let half_diag = res * std::f64::consts::FRAC_1_SQRT_2;
        Footprint {
            points,
            tiles,
            classes,
            window_border_cells: circumscribed_radius_m / res + max_border_cells + 1.0,
            clear_reach_m: circumscribed_radius_m + keepout_m + 2.0 * half_diag + SKIP_SLACK_M,
            circumscribed_radius_m,
            #[cfg(test)]
            exhaustive: false,
        }
    }

    /// Whether the footprint at (x, y) with heading (cos, sin) touches no blocked cell.
    pub fn is_free(&self, costmap: &Costmap, x: f64, y: f64, c: f64, s: f64) -> bool {
        samples_free(&self.points, costmap, x, y, c, s)
    }

    /// [`Footprint::is_free`] answered tile by tile: `None` when the footprint
    /// touches a blocked cell or leaves the window, else how far any point of
    /// the footprint may move before it could (0 when a tile was sampled).
    pub fn free_margin_m(&self, costmap: &Costmap, x: f64, y: f64, c: f64, s: f64) -> Option<f64> {
        #[cfg(test)]
        if self.exhaustive {
            return self.is_free(costmap, x, y, c, s).then_some(0.0);
        }
        let o = costmap.origin();
        let res = costmap.resolution_m();
        let inv_res = 1.0 / res;
        let n = costmap.size_cells();
        let nf = n as f64;
        let (px, py) = ((x - o.x) * inv_res, (y - o.y) * inv_res);
        let (lo, hi) = (self.window_border_cells, nf - self.window_border_cells);
        // NaN fails this too.
        if !(px >= lo && px < hi && py >= lo && py < hi) {
            return self.free_margin_near_border(costmap, (px, py), x, y, c, s);
        }
        let dist2 = costmap.distance2_cells();
        let mut margin_m = (px - lo).min(hi - px).min(py - lo).min(hi - py) * res;
        let mut sampled = false;
        for class in &self.classes {
            let mut min_d2 = f64::INFINITY;
            for t in &self.tiles[class.start..class.end] {
                let gx = px + c * t.centre_cells.x - s * t.centre_cells.y;
                let gy = py + s * t.centre_cells.x + c * t.centre_cells.y;
                // The pose's border keeps (gx, gy) inside [1, n − 1]².
                match dist2.get(gy as usize * n + gx as usize) {
                    Some(&d2) if d2 > t.reach2_cells => min_d2 = min_d2.min(d2),
                    _ => {
                        if !samples_free(&self.points[t.start..t.end], costmap, x, y, c, s) {
                            return None;
                        }
                        sampled = true;
                    }
                }
            }
            margin_m = margin_m.min(min_d2.sqrt() * res - class.reach_m);
        }
        Some(if sampled { 0.0 } else { margin_m.max(0.0) })
    }

    /// [`Footprint::free_margin_m`] for a pose (`p_cells` in window cells)
    /// whose tiles may reach the window's edge: each tile checked against it.
    fn free_margin_near_border(
        &self,
        costmap: &Costmap,
        (px, py): (f64, f64),
        x: f64,
        y: f64,
        c: f64,
        s: f64,
    ) -> Option<f64> {
        let res = costmap.resolution_m();
        let n = costmap.size_cells();
        let nf = n as f64;
        let dist2 = costmap.distance2_cells();
        let mut margin_m = f64::INFINITY;
        let mut sampled = false;
        for t in &self.tiles {
            let gx = px + c * t.centre_cells.x - s * t.centre_cells.y;
            let gy = py + s * t.centre_cells.x + c * t.centre_cells.y;
            let (lo, hi) = (t.border_cells, nf - t.border_cells);
            // NaN fails these; inside them the casts index the window.
            if gx >= lo && gx < hi && gy >= lo && gy < hi {
                let d2 = dist2[gy as usize * n + gx as usize];
                if d2 > t.reach2_cells {
                    let border = (gx - lo).min(hi - gx).min(gy - lo).min(hi - gy);
                    margin_m = margin_m.min(d2.sqrt() * res - t.reach_m).min(border * res);
                    continue;
                }
            }
            if !samples_free(&self.points[t.start..t.end], costmap, x, y, c, s) {
                return None;
            }
            sampled = true;
        }
        Some(if sampled { 0.0 } else { margin_m.max(0.0) })
    }

    /// How far the centre can move from (x, y), in any direction and with any
    /// heading, before the footprint could touch a blocked cell or leave the
    /// window; ≤ 0 when a full check is needed.
    #[inline]
    pub fn clear_distance_m(&self, costmap: &Costmap, x: f64, y: f64) -> f64 {
        #[cfg(test)]
        if self.exhaustive {
            return 0.0;
        }
        let o = costmap.origin();
        let res = costmap.resolution_m();
        let inv_res = 1.0 / res;
        let n = costmap.size_cells();
        let nf = n as f64;
        let (fx, fy) = ((x - o.x) * inv_res, (y - o.y) * inv_res);
        // NaN fails this; inside it the casts index the window.
        if !(fx >= 0.0 && fy >= 0.0 && fx < nf && fy < nf) {
            return 0.0;
        }
        // The distance field is between cell centres: the pose is ≤ half a
        // diagonal from its cell's centre (from either cell if it rounded
        // onto a neighbour), a sample ≤ half a diagonal from the centre of
        // the cell it lands in.
        let d2 = costmap.distance2_cells()[fy as usize * n + fx as usize];
        let obstacle = d2.sqrt() * res - self.clear_reach_m;
        let border = fx.min(nf - fx).min(fy).min(nf - fy) * res - self.circumscribed_radius_m - res;
        obstacle.min(border)
    }
}

/// Groups samples by tile key (samples in their order within a tile): the
/// samples reordered tile by tile, the tiles with their bounds for cells of
/// `res` and a keep-out radius `keepout_m` (ordered by reach), and the
/// classes of tiles within [`CLASS_WIDTH_M`] of the same reach.
fn tiled(
    mut keyed: Vec<((usize, usize), Vec2)>,
    res: f64,
    keepout_m: f64,
) -> (Vec<Vec2>, Vec<Tile>, Vec<ReachClass>) {
    keyed.sort_by_key(|(k, _)| *k); // stable
    let half_diag = res * std::f64::consts::FRAC_1_SQRT_2;
    let mut points = Vec::with_capacity(keyed.len());
    let mut tiles = Vec::new();
    for group in keyed.chunk_by(|a, b| a.0 == b.0) {
        let start = points.len();
        points.extend(group.iter().map(|(_, p)| *p));
        let samples = &points[start..];
        let (mut lo, mut hi) = (samples[0], samples[0]);
        for p in samples {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let centre = (lo + hi) * 0.5;
        let radius_m = samples
            .iter()
            .map(|p| (p - centre).norm())
            .fold(0.0, f64::max);
        let reach_m = keepout_m + radius_m + 2.0 * half_diag + SKIP_SLACK_M;
        tiles.push(Tile {
            centre_cells: centre / res,
            start,
            end: points.len(),
            reach_m,
            reach2_cells: (reach_m / res).powi(2),
            border_cells: radius_m / res + 1.0,
        });
    }
    tiles.sort_by(|a, b| a.reach_m.total_cmp(&b.reach_m));
    let mut classes: Vec<ReachClass> = Vec::new();
    for (i, t) in tiles.iter().enumerate() {
        match classes.last_mut() {
            Some(class) if t.reach_m - tiles[class.start].reach_m < CLASS_WIDTH_M => {
                class.end = i + 1;
                class.reach_m = t.reach_m; // the largest so far: sorted
            }
            _ => classes.push(ReachClass {
                start: i,
                end: i + 1,
                reach_m: t.reach_m,
            }),
        }
    }
    (points, tiles, classes)
}

/// The sample test: every point of `points` (robot frame) at pose (x, y,
/// cos, sin) lands in the window on a cell that is not blocked.
fn samples_free(points: &[Vec2], costmap: &Costmap, x: f64, y: f64, c: f64, s: f64) -> bool {
    let o = costmap.origin();
    let inv_res = 1.0 / costmap.resolution_m();
    let n = costmap.size_cells();
    let nf = n as f64;
    let blocked = costmap.blocked();
    points.iter().all(|p| {
        let fx = (x + c * p.x - s * p.y - o.x) * inv_res;
        let fy = (y + s * p.x + c * p.y - o.y) * inv_res;
        // NaN or off the window: NO_INFORMATION, rejected. On [0, n) the
        // cast truncates as `floor` would (and needs no libm call).
        fx >= 0.0 && fy >= 0.0 && fx < nf && fy < nf && !blocked[fy as usize * n + fx as usize]
    })
}
