//! The floor plan in cells (docs/floor-generator.md, "Layout"): the building
//! outline, a network of corridors on a few row and column lines, waiting
//! areas opening onto corridors, and rooms lined up along the corridors'
//! sides, each behind a wall with one doorway. Everything is a rectangle of
//! cells that is carved free out of a solid building; what is not carved
//! stays wall.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::rect::Rect;

/// The long axis of a corridor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Axis {
    X,
    Y,
}

/// The generator's parameters converted to cells.
#[derive(Debug, Clone, Copy)]
pub(crate) struct CellSpec {
    pub width: (i32, i32),
    pub height: (i32, i32),
    pub corridor: (i32, i32),
    pub door: (i32, i32),
    pub wall: (i32, i32),
    pub outer_wall: i32,
    pub room_w: (i32, i32),
    pub room_d: (i32, i32),
    pub edge_band: (i32, i32),
    pub mid_band: (i32, i32),
    pub waiting_areas: (usize, usize),
    /// Cells per metre.
    pub per_m: f64,
}

impl CellSpec {
    /// Metres to cells, rounded.
    pub fn cells(&self, m: f64) -> i32 {
        (m * self.per_m).round() as i32
    }
}

#[derive(Debug, Clone)]
pub(crate) struct Corridor {
    pub rect: Rect,
    pub axis: Axis,
}

impl Corridor {
    /// Clear width across the corridor, cells.
    pub fn width(&self) -> i32 {
        match self.axis {
            Axis::X => self.rect.h(),
            Axis::Y => self.rect.w(),
        }
    }

    /// The coordinate of the centreline across the axis, cell units.
    pub fn centre_across(&self) -> f64 {
        let c = self.rect.center();
        match self.axis {
            Axis::X => c[1],
            Axis::Y => c[0],
        }
    }

    /// The extent along the axis, cells.
    pub fn span(&self) -> (i32, i32) {
        match self.axis {
            Axis::X => (self.rect.x0, self.rect.x1),
            Axis::Y => (self.rect.y0, self.rect.y1),
        }
    }

    /// A point on the centreline at `along` (cell units).
    pub fn point_at(&self, along: f64) -> [f64; 2] {
        match self.axis {
            Axis::X => [along, self.centre_across()],
            Axis::Y => [self.centre_across(), along],
        }
    }
}

/// An opening through the wall between a corridor and a room.
#[derive(Debug, Clone)]
pub(crate) struct Doorway {
    /// The cells of the gap through the wall.
    pub rect: Rect,
    pub corridor: usize,
    /// Unit step from the corridor into the room.
    pub normal: [i32; 2],
    /// Clear width between the jambs, cells.
    pub clear: i32,
}

impl Doorway {
    /// Centre of the gap, cell units.
    pub fn center(&self) -> [f64; 2] {
        self.rect.center()
    }
}

#[derive(Debug, Clone)]
pub(crate) struct Room {
    pub rect: Rect,
    pub doorway: usize,
}

/// An open area beside a corridor, no wall between them.
#[derive(Debug, Clone)]
pub(crate) struct Waiting {
    pub rect: Rect,
    pub corridor: usize,
    /// Unit step from the corridor into the area.
    pub normal: [i32; 2],
    /// Benches (and the reception desk in the entrance hall): occupied cells.
    pub furniture: Vec<Rect>,
    /// The entrance hall's reception desk, if this is the hall.
    pub desk: Option<Rect>,
}

/// The whole plan, in building cells: `(0, 0)` is the outer wall's lower-left corner.
#[derive(Debug, Clone)]
pub(crate) struct CellLayout {
    pub w: i32,
    pub h: i32,
    /// Interior walls' thickness, cells.
    pub t: i32,
    pub interior: Rect,
    pub corridors: Vec<Corridor>,
    pub rooms: Vec<Room>,
    pub doorways: Vec<Doorway>,
    pub waiting: Vec<Waiting>,
    /// The entrance's opening through the outer wall (bottom side).
    pub opening: Rect,
    pub entrance_corridor: usize,
    /// Dead ends: (corridor, which end: 0 = low, 1 = high).
    pub dead_ends: Vec<(usize, usize)>,
}

fn pick(rng: &mut ChaCha8Rng, range: (i32, i32)) -> i32 {
    if range.1 <= range.0 {
        range.0
    } else {
        rng.random_range(range.0..=range.1)
    }
}

/// Splits `len` cells into bands and corridor lines: edge band, corridor,
/// middle band, corridor, …, edge band. Returns each line's (start, width).
fn split_axis(rng: &mut ChaCha8Rng, len: i32, s: &CellSpec) -> Option<Vec<(i32, i32)>> {
    let feasible: Vec<i32> = (1..=8)
        .filter(|&n| {
            let lo = n * s.corridor.0 + 2 * s.edge_band.0 + (n - 1) * s.mid_band.0;
            let hi = n * s.corridor.1 + 2 * s.edge_band.1 + (n - 1) * s.mid_band.1;
            lo <= len && len <= hi
        })
        .collect();
    if feasible.is_empty() {
        return None;
    }
    for _ in 0..200 {
        let n = feasible[rng.random_range(0..feasible.len())];
        let widths: Vec<i32> = (0..n).map(|_| pick(rng, s.corridor)).collect();
        let rest = len - widths.iter().sum::<i32>();
        let ranges: Vec<(i32, i32)> = (0..=n)
            .map(|i| {
                if i == 0 || i == n {
                    s.edge_band
                } else {
                    s.mid_band
                }
            })
            .collect();
        let lo: i32 = ranges.iter().map(|r| r.0).sum();
        let hi: i32 = ranges.iter().map(|r| r.1).sum();
        if rest < lo || rest > hi {
            continue;
        }
        let mut depth: Vec<i32> = ranges.iter().map(|r| r.0).collect();
        let mut extra = rest - lo;
        while extra > 0 {
            let open: Vec<usize> = (0..depth.len())
                .filter(|&i| depth[i] < ranges[i].1)
                .collect();
            if open.is_empty() {
                break;
            }
            let i = open[rng.random_range(0..open.len())];
            let room = ranges[i].1 - depth[i];
            let add = rng.random_range(1..=room.min(extra).min(40));
            depth[i] += add;
            extra -= add;
        }
        if extra != 0 {
            continue;
        }
        let mut pos = 0;
        let mut lines = Vec::with_capacity(widths.len());
        for (i, w) in widths.iter().enumerate() {
            pos += depth[i];
            lines.push((pos, *w));
            pos += w;
        }
        return Some(lines);
    }
    None
}

/// The low and high ends of the lines' range a corridor covers, as cells.
fn line_span(lines: &[(i32, i32)], lo: usize, hi: usize) -> (i32, i32) {
    (lines[lo].0, lines[hi].0 + lines[hi].1)
}

/// Lays out one floor; `None` when this draw of the building's size admits no
/// plan (the caller draws again).
pub(crate) fn lay_out(rng: &mut ChaCha8Rng, s: &CellSpec) -> Option<CellLayout> {
    let w = pick(rng, s.width);
    let h = pick(rng, s.height);
    let outer = s.outer_wall;
    let t = pick(rng, s.wall);
    let interior = Rect::new(outer, outer, w - outer, h - outer);
    let mut cols = split_axis(rng, interior.w(), s)?;
    let mut rows = split_axis(rng, interior.h(), s)?;
    for c in &mut cols {
        c.0 += interior.x0;
    }
    for r in &mut rows {
        r.0 += interior.y0;
    }
    let (nv, nh) = (cols.len(), rows.len());
    if nv < 2 {
        return None;
    }

    // Topology: a main row through every column; each column covers a run of
    // rows including the main one; the other rows run between columns that reach them.
    let main = rng.random_range(0..nh);
    let mut col_range: Vec<(usize, usize)> = (0..nv)
        .map(|_| {
            let lo = if rng.random_bool(0.6) {
                0
            } else {
                rng.random_range(0..=main)
            };
            let hi = if rng.random_bool(0.6) {
                nh - 1
            } else {
                rng.random_range(main..nh)
            };
            (lo, hi)
        })
        .collect();
    let entrance_col = rng.random_range(0..nv);
    col_range[entrance_col].0 = 0;
    let mut row_range: Vec<(usize, usize)> = vec![(0, nv - 1); nh];
    for (r, range) in row_range.iter_mut().enumerate() {
        if r == main {
            continue;
        }
        let mut reach: Vec<usize> = (0..nv)
            .filter(|&c| col_range[c].0 <= r && r <= col_range[c].1)
            .collect();
        if reach.is_empty() {
            let c = rng.random_range(0..nv);
            col_range[c].0 = col_range[c].0.min(r);
            col_range[c].1 = col_range[c].1.max(r);
            reach.push(c);
        }
        let k = reach[rng.random_range(0..reach.len())];
        let (mut a, mut b) = if rng.random_bool(0.5) {
            (0, nv - 1)
        } else {
            (rng.random_range(0..=k), rng.random_range(k..nv))
        };
        if a == b {
            if b + 1 < nv {
                b += 1;
            } else {
                a -= 1;
            }
        }
        *range = (a, b);
    }

    let stub = |rng: &mut ChaCha8Rng, room: i32| -> Option<i32> {
        let (lo, hi) = (s.cells(3.0), room - s.cells(3.0));
        (hi >= lo && rng.random_bool(0.4)).then(|| rng.random_range(lo..=hi))
    };
    let mut corridors = Vec::new();
    for (r, &(a, b)) in row_range.iter().enumerate() {
        let (mut x0, mut x1) = line_span(&cols, a, b);
        let left_room = if a == 0 {
            x0 - interior.x0
        } else {
            (x0 - (cols[a - 1].0 + cols[a - 1].1)) / 2
        };
        let right_room = if b == nv - 1 {
            interior.x1 - x1
        } else {
            (cols[b + 1].0 - x1) / 2
        };
        if let Some(l) = stub(rng, left_room) {
            x0 -= l;
        }
        if let Some(l) = stub(rng, right_room) {
            x1 += l;
        }
        let (y0, width) = rows[r];
        corridors.push(Corridor {
            rect: Rect::new(x0, y0, x1, y0 + width),
            axis: Axis::X,
        });
    }
    let mut entrance_corridor = 0;
    for (c, &(lo, hi)) in col_range.iter().enumerate() {
        let (mut y0, mut y1) = line_span(&rows, lo, hi);
        let low_room = if lo == 0 {
            y0 - interior.y0
        } else {
            (y0 - (rows[lo - 1].0 + rows[lo - 1].1)) / 2
        };
        let high_room = if hi == nh - 1 {
            interior.y1 - y1
        } else {
            (rows[hi + 1].0 - y1) / 2
        };
        if c == entrance_col {
            y0 = interior.y0;
        } else if let Some(l) = stub(rng, low_room) {
            y0 -= l;
        }
        if let Some(l) = stub(rng, high_room) {
            y1 += l;
        }
        let (x0, width) = cols[c];
        let rect = Rect::new(x0, y0, x0 + width, y1);
        if lo == hi && rect.h() <= rows[lo].1 {
            continue; // only the junction square: no corridor of its own
        }
        if c == entrance_col {
            entrance_corridor = corridors.len();
        }
        corridors.push(Corridor {
            rect,
            axis: Axis::Y,
        });
    }
    let opening = {
        let e = &corridors[entrance_corridor].rect;
        Rect::new(e.x0, 0, e.x1, outer)
    };

    let mut plan = CellLayout {
        w,
        h,
        t,
        interior,
        dead_ends: dead_ends(&corridors, entrance_corridor),
        corridors,
        rooms: Vec::new(),
        doorways: Vec::new(),
        waiting: Vec::new(),
        opening,
        entrance_corridor,
    };
    place_entrance_hall(rng, s, &mut plan);
    let extra_areas =
        rng.random_range(s.waiting_areas.0..=s.waiting_areas.1.max(s.waiting_areas.0));
    for _ in 0..extra_areas {
        place_waiting_area(rng, s, &mut plan);
    }
    place_rooms(rng, s, &mut plan);
    Some(plan)
}

/// Corridor ends no other corridor meets (the entrance corridor's low end is the entrance).
fn dead_ends(corridors: &[Corridor], entrance: usize) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    for (i, c) in corridors.iter().enumerate() {
        let wdt = c.width();
        let r = c.rect;
        let ends = match c.axis {
            Axis::X => [
                Rect::new(r.x0, r.y0, r.x0 + wdt, r.y1),
                Rect::new(r.x1 - wdt, r.y0, r.x1, r.y1),
            ],
            Axis::Y => [
                Rect::new(r.x0, r.y0, r.x1, r.y0 + wdt),
                Rect::new(r.x0, r.y1 - wdt, r.x1, r.y1),
            ],
        };
        for (k, end) in ends.iter().enumerate() {
            if i == entrance && k == 0 {
                continue;
            }
            let met = corridors
                .iter()
                .enumerate()
                .any(|(j, o)| j != i && o.rect.overlaps(end));
            if !met {
                out.push((i, k));
            }
        }
    }
    out
}

impl CellLayout {
    /// Every carved rectangle but the ones listed in `except` (indices into
    /// corridors), for the spacing test.
    fn clashes(&self, r: &Rect, except_corridor: Option<usize>) -> bool {
        let grown = r.grown(self.t);
        self.corridors
            .iter()
            .enumerate()
            .filter(|(i, _)| Some(*i) != except_corridor)
            .any(|(_, c)| c.rect.overlaps(&grown))
            || self.rooms.iter().any(|o| o.rect.overlaps(&grown))
            || self.waiting.iter().any(|o| o.rect.overlaps(&grown))
    }

    /// A rectangle beside corridor `ci` on `side` (−1 low, +1 high), `gap`
    /// cells away, spanning `a..b` along the corridor and `depth` cells deep.
    fn beside(&self, ci: usize, side: i32, gap: i32, a: i32, b: i32, depth: i32) -> Rect {
        let c = &self.corridors[ci];
        match (c.axis, side < 0) {
            (Axis::X, true) => Rect::new(a, c.rect.y0 - gap - depth, b, c.rect.y0 - gap),
            (Axis::X, false) => Rect::new(a, c.rect.y1 + gap, b, c.rect.y1 + gap + depth),
            (Axis::Y, true) => Rect::new(c.rect.x0 - gap - depth, a, c.rect.x0 - gap, b),
            (Axis::Y, false) => Rect::new(c.rect.x1 + gap, a, c.rect.x1 + gap + depth, b),
        }
    }

    fn normal(&self, ci: usize, side: i32) -> [i32; 2] {
        match self.corridors[ci].axis {
            Axis::X => [0, side.signum()],
            Axis::Y => [side.signum(), 0],
        }
    }
}

/// The entrance hall: an open area beside the entrance corridor, between the
/// outer wall and the first corridor row, with the reception desk.
fn place_entrance_hall(rng: &mut ChaCha8Rng, s: &CellSpec, plan: &mut CellLayout) {
    let ci = plan.entrance_corridor;
    let c = plan.corridors[ci].rect;
    // The corridor row the entrance corridor meets first.
    let first_row = plan
        .corridors
        .iter()
        .filter(|o| o.axis == Axis::X && o.rect.x0 < c.x1 && c.x0 < o.rect.x1)
        .map(|o| o.rect.y0)
        .min()
        .unwrap_or(c.y1);
    let (a, b) = (plan.interior.y0, first_row - plan.t);
    if b - a < s.cells(4.0) {
        return;
    }
    let first_side = if rng.random_bool(0.5) { -1 } else { 1 };
    for side in [first_side, -first_side] {
        let mut depth = pick(rng, (s.cells(4.6), s.cells(7.0)));
        while depth >= s.cells(4.6) {
            let r = plan.beside(ci, side, 0, a, b, depth);
            if plan.interior.contains(&r) && !plan.clashes(&r, Some(ci)) {
                let normal = plan.normal(ci, side);
                // The desk stands 0.8 m off the back wall, 0.6 m deep, 2 m long.
                let back = if side < 0 { r.x0 } else { r.x1 };
                let (d0, d1) = if side < 0 {
                    (back + s.cells(0.8), back + s.cells(1.4))
                } else {
                    (back - s.cells(1.4), back - s.cells(0.8))
                };
                let mid = (r.y0 + r.y1) / 2;
                let half = s.cells(1.0).min((r.h() - s.cells(1.6)) / 2);
                let desk = Rect::new(d0, mid - half, d1, mid + half);
                plan.waiting.push(Waiting {
                    rect: r,
                    corridor: ci,
                    normal,
                    furniture: vec![desk],
                    desk: Some(desk),
                });
                return;
            }
            depth -= s.cells(0.5);
        }
    }
}

/// A waiting area beside a random corridor, benches along its back wall and,
/// when deep enough, an island of benches with an aisle through the middle.
fn place_waiting_area(rng: &mut ChaCha8Rng, s: &CellSpec, plan: &mut CellLayout) {
    for _ in 0..40 {
        let ci = rng.random_range(0..plan.corridors.len());
        let side = if rng.random_bool(0.5) { -1 } else { 1 };
        let (lo, hi) = plan.corridors[ci].span();
        let len = pick(rng, (s.cells(5.0), s.cells(9.0)));
        if hi - lo < len + 2 * s.cells(1.0) {
            continue;
        }
        let a = rng.random_range(lo + s.cells(1.0)..=hi - s.cells(1.0) - len);
        let depth = pick(rng, (s.cells(4.0), s.cells(6.5)));
        let r = plan.beside(ci, side, 0, a, a + len, depth);
        if !plan.interior.contains(&r) || plan.clashes(&r, Some(ci)) {
            continue;
        }
        let normal = plan.normal(ci, side);
        let furniture = benches(s, &r, normal);
        plan.waiting.push(Waiting {
            rect: r,
            corridor: ci,
            normal,
            furniture,
            desk: None,
        });
        return;
    }
}

/// Benches of a waiting area `r` open towards `−normal`.
fn benches(s: &CellSpec, r: &Rect, normal: [i32; 2]) -> Vec<Rect> {
    // Local frame: u along the open side, v from the back wall towards the corridor.
    let (u0, u1, depth) = if normal[0] == 0 {
        (r.x0, r.x1, r.h())
    } else {
        (r.y0, r.y1, r.w())
    };
    let to_rect = |ua: i32, ub: i32, va: i32, vb: i32| -> Rect {
        // v measured from the back wall.
        match normal {
            [0, 1] => Rect::new(ua, r.y1 - vb, ub, r.y1 - va),
            [0, _] => Rect::new(ua, r.y0 + va, ub, r.y0 + vb),
            [1, _] => Rect::new(r.x1 - vb, ua, r.x1 - va, ub),
            _ => Rect::new(r.x0 + va, ua, r.x0 + vb, ub),
        }
    };
    let (bench, gap, side_margin) = (s.cells(1.8), s.cells(1.0), s.cells(0.6));
    let (back_gap, seat) = (s.cells(0.4), s.cells(0.45));
    let mut out = Vec::new();
    let mut u = u0 + side_margin;
    while u + bench <= u1 - side_margin {
        out.push(to_rect(u, u + bench, back_gap, back_gap + seat));
        u += bench + gap;
    }
    if depth >= s.cells(5.5) {
        let (va, vb) = (
            back_gap + seat + s.cells(1.6),
            back_gap + seat + s.cells(1.6) + s.cells(0.9),
        );
        let mid = (u0 + u1) / 2;
        let aisle = s.cells(0.7);
        for (ua, ub) in [
            (mid - aisle - bench, mid - aisle),
            (mid + aisle, mid + aisle + bench),
        ] {
            if ua >= u0 + side_margin && ub <= u1 - side_margin {
                out.push(to_rect(ua, ub, va, vb));
            }
        }
    }
    out
}

/// Rooms along both sides of every corridor, in a shuffled corridor order.
fn place_rooms(rng: &mut ChaCha8Rng, s: &CellSpec, plan: &mut CellLayout) {
    let mut order: Vec<(usize, i32)> = (0..plan.corridors.len())
        .flat_map(|c| [(c, -1), (c, 1)])
        .collect();
    for i in (1..order.len()).rev() {
        order.swap(i, rng.random_range(0..=i));
    }
    let t = plan.t;
    let (min_w, min_d) = (s.room_w.0, s.room_d.0);
    let step = s.cells(0.5).max(1);
    for (ci, side) in order {
        let (lo, hi) = plan.corridors[ci].span();
        let mut a = lo;
        while a + min_w <= hi {
            let want_w = pick(rng, s.room_w);
            let want_d = pick(rng, s.room_d);
            let mut placed = None;
            let mut wdt = want_w.min(hi - a);
            'size: while wdt >= min_w {
                let mut d = want_d;
                while d >= min_d {
                    let r = plan.beside(ci, side, t, a, a + wdt, d);
                    if plan.interior.contains(&r) && !plan.clashes(&r, None) {
                        placed = Some(r);
                        break 'size;
                    }
                    d -= step;
                }
                wdt -= step;
            }
            let Some(r) = placed else {
                a += step;
                continue;
            };
            let clear = pick(rng, s.door);
            // The doorway's centre at least 0.6 m from the room's side walls,
            // its jambs at least 0.2 m wide.
            let margin = (s.cells(0.6) - clear / 2).max(s.cells(0.2));
            let (ra, rb) = match plan.corridors[ci].axis {
                Axis::X => (r.x0, r.x1),
                Axis::Y => (r.y0, r.y1),
            };
            let (da, db) = (ra + margin, rb - margin - clear);
            if db < da {
                a += step;
                continue;
            }
            let d0 = rng.random_range(da..=db);
            let gap = plan.beside(ci, side, 0, d0, d0 + clear, t);
            plan.doorways.push(Doorway {
                rect: gap,
                corridor: ci,
                normal: plan.normal(ci, side),
                clear,
            });
            plan.rooms.push(Room {
                rect: r,
                doorway: plan.doorways.len() - 1,
            });
            a = rb + t;
        }
    }
}
