//! What a SLAM map cannot show (docs/floor-generator.md, "Simulation extras"):
//! automatic sliding doors across corridors and at the entrance, crowd flows
//! along the longest corridors and wanderers in the waiting areas, written
//! as `world.toml` tables.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::layout::{Axis, CellLayout};
use super::raster::Mask;
use super::rect::Rect;
use crate::sim::{CrowdConfig, DoorConfig};

/// Positions along corridors for sliding doors: stations where, for 1.2 m on
/// either side, the cross-section is exactly the corridor between two walls
/// (no doorway, junction or waiting area), at least 6 m apart.
pub(crate) fn sliding_doors(
    rng: &mut ChaCha8Rng,
    plan: &CellLayout,
    mask: &Mask,
    per_m: f64,
    count: usize,
) -> Vec<(usize, f64)> {
    let cells = |m: f64| (m * per_m).round() as i32;
    let mut stations = Vec::new();
    for (ci, c) in plan.corridors.iter().enumerate() {
        if ci == plan.entrance_corridor {
            continue; // the entrance has its own door
        }
        let (lo, hi) = c.span();
        let mut s = lo + cells(2.0);
        while s <= hi - cells(2.0) {
            let side = cells(1.2);
            let clean =
                (s - side..s + side).all(|a| cross_section_is_corridor(mask, c.axis, &c.rect, a));
            if clean {
                stations.push((ci, s));
            }
            s += cells(0.5).max(1);
        }
    }
    let mut chosen: Vec<(usize, f64)> = Vec::new();
    for _ in 0..count {
        let free: Vec<(usize, i32)> = stations
            .iter()
            .copied()
            .filter(|&(ci, s)| {
                chosen
                    .iter()
                    .all(|&(cj, t)| cj != ci || (f64::from(s) - t).abs() >= f64::from(cells(6.0)))
            })
            .collect();
        if free.is_empty() {
            break;
        }
        let (ci, s) = free[rng.random_range(0..free.len())];
        chosen.push((ci, f64::from(s)));
    }
    chosen
}

/// Whether the line of cells across `rect` at `along` is free and walled on both sides.
fn cross_section_is_corridor(mask: &Mask, axis: Axis, rect: &Rect, along: i32) -> bool {
    match axis {
        Axis::X => {
            (rect.y0..rect.y1).all(|y| mask.is_free(along, y))
                && !mask.is_free(along, rect.y0 - 1)
                && !mask.is_free(along, rect.y1)
        }
        Axis::Y => {
            (rect.x0..rect.x1).all(|x| mask.is_free(x, along))
                && !mask.is_free(rect.x0 - 1, along)
                && !mask.is_free(rect.x1, along)
        }
    }
}

/// A door's ends across corridor `ci` at `along`, cell units.
pub(crate) fn door_ends(plan: &CellLayout, ci: usize, along: f64) -> ([f64; 2], [f64; 2]) {
    let r = plan.corridors[ci].rect;
    match plan.corridors[ci].axis {
        Axis::X => ([along, f64::from(r.y0)], [along, f64::from(r.y1)]),
        Axis::Y => ([f64::from(r.x0), along], [f64::from(r.x1), along]),
    }
}

/// A sliding door of the world file between `a` and `b` (metres).
pub(crate) fn door_config(name: String, a: [f64; 2], b: [f64; 2], trigger_m: f64) -> DoorConfig {
    DoorConfig {
        name,
        a,
        b,
        height_m: 2.2,
        trigger_radius_m: trigger_m,
        open_time_s: 1.0,
        hold_open_s: 2.0,
    }
}

/// Crowd boxes in cell units: flows along the longest corridors (end to end,
/// the busiest both ways) and wanderers in the waiting areas.
pub(crate) struct CellCrowd {
    pub flows: Vec<(String, Rect, Rect, f64)>,
    pub wanderers: Vec<(Rect, u32)>,
}

pub(crate) fn crowd(rng: &mut ChaCha8Rng, plan: &CellLayout, mask: &Mask, per_m: f64) -> CellCrowd {
    let cells = |m: f64| (m * per_m).round() as i32;
    let all_free = |r: &Rect| (r.y0..r.y1).all(|y| (r.x0..r.x1).all(|x| mask.is_free(x, y)));
    let mut order: Vec<usize> = (0..plan.corridors.len()).collect();
    order.sort_by_key(|&i| {
        let (lo, hi) = plan.corridors[i].span();
        (-(hi - lo), i)
    });
    let mut flows = Vec::new();
    for (k, &ci) in order.iter().take(3).enumerate() {
        let c = &plan.corridors[ci];
        let (lo, hi) = c.span();
        if hi - lo < cells(12.0) {
            continue;
        }
        let inset = cells(0.5);
        let (a0, a1, b0, b1) = (
            lo + cells(1.0),
            lo + cells(2.5),
            hi - cells(2.5),
            hi - cells(1.0),
        );
        let (from, to) = match c.axis {
            Axis::X => (
                Rect::new(a0, c.rect.y0 + inset, a1, c.rect.y1 - inset),
                Rect::new(b0, c.rect.y0 + inset, b1, c.rect.y1 - inset),
            ),
            Axis::Y => (
                Rect::new(c.rect.x0 + inset, a0, c.rect.x1 - inset, a1),
                Rect::new(c.rect.x0 + inset, b0, c.rect.x1 - inset, b1),
            ),
        };
        if from.is_empty() || !all_free(&from) || !all_free(&to) {
            continue;
        }
        let rate = f64::from(rng.random_range(2..=8)) * 0.5;
        let (fwd, back) = match c.axis {
            Axis::X => ("east", "west"),
            Axis::Y => ("north", "south"),
        };
        flows.push((format!("corridor-{}-{fwd}", k + 1), from, to, rate));
        if k == 0 {
            flows.push((format!("corridor-{}-{back}", k + 1), to, from, rate));
        }
    }
    let wanderers = plan
        .waiting
        .iter()
        .map(|a| (a.rect.grown(-cells(0.5)), rng.random_range(2..=5)))
        .filter(|(r, _)| !r.is_empty())
        .collect();
    CellCrowd { flows, wanderers }
}

#[derive(Serialize)]
struct Extras<'a> {
    doors: &'a [DoorConfig],
    crowd: &'a CrowdConfig,
}

/// The extras as `world.toml` tables (`[[doors]]`, `[[crowd.flows]]`,
/// `[[crowd.wanderers]]`), ready to append to a world file.
pub fn extras_toml(doors: &[DoorConfig], crowd: &CrowdConfig) -> Result<String, toml::ser::Error> {
    let body = toml::to_string(&Extras { doors, crowd })?;
    Ok(format!(
        "# Simulation-only extras of a generated floor (docs/floor-generator.md):\n\
         # automatic sliding doors and crowds, which a SLAM map does not show.\n\n{body}"
    ))
}
