//! Map view: the navigability map decimated to the canvas, the route graph
//! with POI labels, a mission's planned path; pan, zoom, recentre.

mod common;

use budde_core::geom::Vec2;
use budde_tui::app::Mode;
use budde_tui::app::map_view::{MapView, OccupancyPyramid};
use common::*;
use ratatui::crossterm::event::KeyCode;

#[test]
fn map_view_shows_the_site_and_the_planned_path() {
    let dir = project_copy();
    let mut app = app(dir.path());
    select_home(&mut app, "entrance-to-cardiology");
    press(&mut app, KeyCode::Enter);
    assert_eq!(app.mode, Mode::Map);
    // The planned path starts at the entrance POI (28, 72) and ends at cardiology (135, 18).
    let first = app.planned.first().copied().expect("planned path");
    let last = app.planned.last().copied().expect("planned path");
    assert!((first - Vec2::new(28.0, 72.0)).norm() < 1e-9, "{first:?}");
    assert!((last - Vec2::new(135.0, 18.0)).norm() < 1e-9, "{last:?}");
    let terminal = render(&app, 80, 24);
    let text = screen_text(&terminal);
    for poi in ["•entrance", "•bar", "•cardiology"] {
        assert!(text.contains(poi), "{poi} missing:\n{text}");
    }
    insta::assert_snapshot!("map_80x24", terminal.backend());
}

#[test]
fn pan_zoom_and_recentre_move_the_view() {
    let dir = project_copy();
    let mut app = app(dir.path());
    press(&mut app, KeyCode::Char('m'));
    let fit = app.view;
    press(&mut app, KeyCode::Char('+'));
    assert_eq!(app.view.half_width_m, fit.half_width_m / 2.0);
    press(&mut app, KeyCode::Right);
    press(&mut app, KeyCode::Char('k'));
    // A pan is a quarter of the width shown (half of the half-width).
    let step = fit.half_width_m / 4.0;
    assert!((app.view.centre - fit.centre - Vec2::new(step, step)).norm() < 1e-9);
    press(&mut app, KeyCode::Char('c'));
    assert_eq!(app.view, fit);
    press(&mut app, KeyCode::Esc);
    assert_eq!(app.mode, Mode::Home);
}

#[test]
fn pyramid_levels_match_a_brute_force_count() {
    let dir = project_copy();
    let map = budde_core::map::load_map(&dir.path().join("maps/niguarda/navigability.yaml"))
        .expect("map");
    let pyramid = OccupancyPyramid::new(&map);
    // Second method: count distinct coarse cells holding an occupied fine cell
    // with a boolean grid per level.
    for (level, (size_m, cells)) in pyramid.levels.iter().enumerate() {
        let f = 1usize << level;
        let (w, h) = (map.width as usize, map.height as usize);
        let (cw, ch) = (w.div_ceil(f), h.div_ceil(f));
        let mut hit = vec![false; cw * ch];
        for y in 0..h {
            for x in 0..w {
                if map.cells[y * w + x] >= 65 {
                    hit[(y / f) * cw + x / f] = true;
                }
            }
        }
        let count = hit.iter().filter(|b| **b).count();
        assert_eq!(cells.len(), count, "level {level}");
        assert!((size_m - map.resolution_m * f as f64).abs() < 1e-12);
    }
    // The view picks the coarsest level no wider than one Braille dot.
    assert_eq!(pyramid.level_for(0.3).len(), pyramid.levels[2].1.len()); // 0.2 m ≤ 0.3 m < 0.4 m
    let view = MapView::fit(&map);
    let (xb, yb) = view.bounds(78, 20);
    // Square metres on screen: height/width = 2 · rows / cols.
    assert!(((yb[1] - yb[0]) / (xb[1] - xb[0]) - 2.0 * 20.0 / 78.0).abs() < 1e-12);
}
