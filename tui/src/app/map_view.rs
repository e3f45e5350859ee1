//! The map view (docs/design.md §3 "Maps", "Route graph"): the navigability map as
//! Braille dots, the route graph with POI labels, the selected mission's
//! planned path, and while running the robot (with heading), the user,
//! pedestrians, tracks and the local plan; the POI editor's outlines. Pan,
//! zoom, recentre, follow.

use budde_core::geom::{Pose2, Vec2};
use budde_core::map::OccupancyGrid;
use budde_core::planning::routes::RouteGraph;
use ratatui::buffer::Buffer;
use ratatui::layout::Rect;
use ratatui::style::Color;
use ratatui::symbols::Marker;
use ratatui::widgets::canvas::{Canvas, Context, Line as CanvasLine, Points};
use ratatui::widgets::{Block, Widget};

/// Coarsest level of the occupancy pyramid: 2⁶ = 64 fine cells a side.
const PYRAMID_LEVELS: u32 = 7;

/// The occupied cells of a map at resolutions r, 2r, 4r, …: computed once,
/// so drawing never walks the full-resolution grid. A coarse cell is
/// occupied if any of its fine cells is.
#[derive(Debug, Clone)]
pub struct OccupancyPyramid {
    /// `(cell size m, centres of occupied cells)` from fine to coarse.
    pub levels: Vec<(f64, Vec<(f64, f64)>)>,
}

impl OccupancyPyramid {
    pub fn new(map: &OccupancyGrid) -> Self {
        let mut levels = Vec::new();
        // Level 0: the map's own occupied cells (≥ 65, map_saver's occupied class).
        let mut occupied: Vec<(u32, u32)> = Vec::new();
        for y in 0..map.height {
            for x in 0..map.width {
                if map.get(x, y).is_some_and(|v| v >= 65) {
                    occupied.push((x, y));
                }
            }
        }
        for level in 0..PYRAMID_LEVELS {
            let factor = 1u32 << level;
            let mut cells: Vec<(u32, u32)> = occupied
                .iter()
                .map(|&(x, y)| (x / factor, y / factor))
                .collect();
            cells.sort_unstable();
            cells.dedup();
            let size_m = map.resolution_m * f64::from(factor);
            let centres = cells
                .iter()
                .map(|&(cx, cy)| {
                    let local = Vec2::new(
                        (f64::from(cx) + 0.5) * size_m,
                        (f64::from(cy) + 0.5) * size_m,
                    );
                    let p = map.origin.transform_point(local);
                    (p.x, p.y)
                })
                .collect();
            levels.push((size_m, centres));
        }
        Self { levels }
    }

    /// The coarsest level whose cells are no wider than a dot of `dot_m`:
    /// every dot over an occupied area gets a point (no gaps), and no more
    /// points than about one per dot are drawn.
    pub fn level_for(&self, dot_m: f64) -> &[(f64, f64)] {
        self.levels
            .iter()
            .rev()
            .find(|(size, _)| *size <= dot_m)
            .or(self.levels.first())
            .map_or(&[], |(_, c)| c.as_slice())
    }
}

/// Where the view looks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapView {
    pub centre: Vec2,
    /// Half the width shown, m.
    pub half_width_m: f64,
    pub follow_robot: bool,
}

impl MapView {
    /// The whole map in view.
    pub fn fit(map: &OccupancyGrid) -> Self {
        let corner = map
            .origin
            .transform_point(Vec2::new(map.width_m(), map.height_m()));
        let centre = (map.origin.position() + corner) / 2.0;
        Self {
            centre,
            half_width_m: (map.width_m().max(map.height_m() * 2.0) / 2.0).max(1.0),
            follow_robot: false,
        }
    }

    /// Pans by a quarter of the view in the direction `(dx, dy)` (unit steps).
    pub fn pan(&mut self, dx: f64, dy: f64) {
        self.follow_robot = false;
        let step = self.half_width_m / 2.0;
        self.centre += Vec2::new(dx * step, dy * step);
    }

    /// Zooms by `factor` (< 1 zooms in), between 2 m and 10 km wide.
    pub fn zoom(&mut self, factor: f64) {
        self.half_width_m = (self.half_width_m * factor).clamp(1.0, 5000.0);
    }

    /// `(x bounds, y bounds)` for a canvas of `cols × rows` cells, keeping
    /// metres square on screen (a cell is about twice as tall as wide).
    pub fn bounds(&self, cols: u16, rows: u16) -> ([f64; 2], [f64; 2]) {
        let cols = f64::from(cols.max(1));
        let rows = f64::from(rows.max(1));
        let half_height_m = self.half_width_m * 2.0 * rows / cols;
        (
            [
                self.centre.x - self.half_width_m,
                self.centre.x + self.half_width_m,
            ],
            [self.centre.y - half_height_m, self.centre.y + half_height_m],
        )
    }
}

/// What moves on the map while running or recording.
#[derive(Debug, Clone, Default)]
pub struct Overlay {
    pub robot: Option<Pose2>,
    pub user: Option<Vec2>,
    pub pedestrians: Vec<Vec2>,
    pub tracks: Vec<Vec2>,
    pub local_plan: Vec<Vec2>,
    /// The edge being recorded.
    pub recording: Vec<Vec2>,
    /// Closed outlines (the POI editor's footprint and user's room), each with its colour.
    pub outlines: Vec<(Vec<Vec2>, Color)>,
}

/// Everything the map draws.
#[derive(Debug, Clone, Copy)]
pub struct MapScene<'a> {
    pub title: &'a str,
    pub view: &'a MapView,
    pub pyramid: Option<&'a OccupancyPyramid>,
    pub graph: Option<&'a RouteGraph>,
    pub planned: &'a [Vec2],
    pub overlay: &'a Overlay,
}

fn polyline(ctx: &mut Context<'_>, points: &[Vec2], color: Color) {
    for w in points.windows(2) {
        ctx.draw(&CanvasLine {
            x1: w[0].x,
            y1: w[0].y,
            x2: w[1].x,
            y2: w[1].y,
            color,
        });
    }
}

impl Widget for MapScene<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let inner_cols = area.width.saturating_sub(2);
        let inner_rows = area.height.saturating_sub(2);
        let (xb, yb) = self.view.bounds(inner_cols, inner_rows);
        // Braille: 2 dots per cell across.
        let dot_m = (xb[1] - xb[0]) / (f64::from(inner_cols.max(1)) * 2.0);
        let occupied: Vec<(f64, f64)> = self.pyramid.map_or_else(Vec::new, |p| {
            p.level_for(dot_m)
                .iter()
                .copied()
                .filter(|&(x, y)| x >= xb[0] && x <= xb[1] && y >= yb[0] && y <= yb[1])
                .collect()
        });
        let scale_m = 2.0 * self.view.half_width_m;
        let title = format!(
            " {} · {:.0} m across{} ",
            self.title,
            scale_m,
            if self.view.follow_robot {
                " · following"
            } else {
                ""
            }
        );
        Canvas::default()
            .block(Block::bordered().title(title))
            .marker(Marker::Braille)
            .x_bounds(xb)
            .y_bounds(yb)
            .paint(|ctx| {
                ctx.draw(&Points {
                    coords: &occupied,
                    color: Color::DarkGray,
                });
                ctx.layer();
                if let Some(g) = self.graph {
                    for e in g.edges() {
                        polyline(ctx, &e.polyline, Color::Blue);
                    }
                }
                polyline(ctx, self.planned, Color::Yellow);
                let o = self.overlay;
                polyline(ctx, &o.recording, Color::LightYellow);
                polyline(ctx, &o.local_plan, Color::LightGreen);
                for (corners, color) in &o.outlines {
                    let mut closed = corners.clone();
                    closed.extend(corners.first().copied());
                    polyline(ctx, &closed, *color);
                }
                ctx.layer();
                let pts =
                    |v: &[Vec2]| -> Vec<(f64, f64)> { v.iter().map(|p| (p.x, p.y)).collect() };
                ctx.draw(&Points {
                    coords: &pts(&o.tracks),
                    color: Color::Red,
                });
                ctx.draw(&Points {
                    coords: &pts(&o.pedestrians),
                    color: Color::Magenta,
                });
                if let Some(g) = self.graph {
                    for n in g.nodes() {
                        if let Some(name) = n.name() {
                            ctx.print(n.position.x, n.position.y, format!("•{name}"));
                        }
                    }
                }
                if let Some(u) = o.user {
                    ctx.print(u.x, u.y, "U");
                }
                if let Some(r) = o.robot {
                    let nose = r.transform_point(Vec2::new(1.0_f64.max(dot_m * 4.0), 0.0));
                    ctx.draw(&CanvasLine {
                        x1: r.x_m,
                        y1: r.y_m,
                        x2: nose.x,
                        y2: nose.y,
                        color: Color::Green,
                    });
                    ctx.print(r.x_m, r.y_m, "R");
                }
            })
            .render(area, buf);
    }
}
