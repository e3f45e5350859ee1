//! The convex hull of a planar point set (docs/design.md §4.5): Andrew's
//! monotone chain over the points Akl and Toussaint's octagon filter keeps,
//! proven equal to the plain chain in `perception::boxes`'s tests. Used by
//! perception's boxes and the simulator's buildings.

use super::Vec2;

/// The z of (a − o) × (b − o): positive for a left turn o → a → b.
pub(crate) fn cross(o: Vec2, a: Vec2, b: Vec2) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

/// Convex hull by Andrew's monotone chain, counter-clockwise, without collinear
/// points. Reorders `points` (the hull's candidates first, sorted); `hull` is
/// a reused buffer. Non-finite points must have been removed by the caller.
pub fn convex_hull(points: &mut [Vec2], hull: &mut Vec<Vec2>) {
    hull.clear();
    // Points well inside the octagon of the cloud's extremes cannot be hull
    // vertices: only the rest is sorted and chained (Akl and Toussaint's
    // heuristic; most of a wall's or a person's returns are dropped).
    let candidates = keep_outside_octagon(points);
    let points = &mut points[..candidates];
    // Unstable is enough: points equal under `total_cmp` on both axes are the
    // same bits, so any order of them gives the same hull; it also spares the
    // stable sort's buffer.
    points.sort_unstable_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    if points.len() < 3 {
        hull.extend_from_slice(points);
        hull.dedup();
        return;
    }
    // The chain in a slice with its length in a local: the same pushes and
    // pops as on the `Vec`, without storing the length at every step. There
    // are 2n − 1 pushes in all, so 2n slots always suffice.
    hull.resize(2 * points.len(), Vec2::zeros());
    let chain = hull.as_mut_slice();
    let mut len = 0usize;
    for &p in points.iter() {
        while len >= 2 && cross(chain[len - 2], chain[len - 1], p) <= 0.0 {
            len -= 1;
        }
        chain[len] = p;
        len += 1;
    }
    let lower_len = len + 1;
    for &p in points.iter().rev().skip(1) {
        while len >= lower_len && cross(chain[len - 2], chain[len - 1], p) <= 0.0 {
            len -= 1;
        }
        chain[len] = p;
        len += 1;
    }
    // The last point pushed is the first one again.
    hull.truncate(len - 1);
}

/// Clouds smaller than this are chained whole (the filter would not pay).
const OCTAGON_MIN_POINTS: usize = 32;

/// Moves to the front the points not strictly inside the octagon whose
/// vertices are the cloud's extremes along x, y, x + y and x − y, and returns
/// how many there are. "Strictly" is by a margin of 1e-9 of the cloud's span
/// squared in the cross product, far above its rounding (about 1e-15 of the
/// coordinates squared), so a dropped point is inside the hull by more than
/// any float turn test can blur: the chain over the rest gives the same hull.
pub(crate) fn keep_outside_octagon(points: &mut [Vec2]) -> usize {
    let n = points.len();
    if n < OCTAGON_MIN_POINTS {
        return n;
    }
    // Extremes along the eight directions, in counter-clockwise order of
    // their outward normals (180°, 225°, …, 135°): the octagon's vertices.
    let mut ext = [points[0]; 8];
    let key = |p: Vec2| {
        [
            -p.x,
            -(p.x + p.y),
            -p.y,
            p.x - p.y,
            p.x,
            p.x + p.y,
            p.y,
            p.y - p.x,
        ]
    };
    let mut best = key(points[0]);
    for &p in points.iter().skip(1) {
        let k = key(p);
        for d in 0..8 {
            if k[d] > best[d] {
                best[d] = k[d];
                ext[d] = p;
            }
        }
    }
    let span = (ext[4].x - ext[0].x) + (ext[6].y - ext[2].y);
    let margin = 1e-9 * span * span;
    if !(margin > 0.0 && margin.is_finite()) {
        return n;
    }
    let mut edges = [(Vec2::zeros(), Vec2::zeros()); 8];
    let mut m = 0;
    for d in 0..8 {
        let (a, b) = (ext[d], ext[(d + 1) % 8]);
        if a != b {
            edges[m] = (a, b);
            m += 1;
        }
    }
    if m < 3 {
        return n;
    }
    let edges = &edges[..m];
    let mut kept = 0;
    for i in 0..n {
        let q = points[i];
        let inside = edges.iter().all(|&(a, b)| cross(a, b, q) > margin);
        if !inside {
            points.swap(kept, i);
            kept += 1;
        }
    }
    kept
}
