//! Points of interest on the cell plan (docs/floor-generator.md, "POIs"):
//! candidates at the entrance, the reception desk, inside rooms on their
//! doorway's axis, at corridor dead ends and in waiting areas; each faces
//! the way out and is kept only when the robot's footprint with its margin
//! and the user standing behind it fit on free floor.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::layout::{Axis, CellLayout};
use super::raster::Mask;

/// Clear radius around a POI: the 0.6 m footprint's half plus 0.3 m, metres.
pub const POI_CLEAR_RADIUS_M: f64 = 0.6;
/// How far behind the robot the user stands (the profile's d0), metres.
pub const USER_BEHIND_M: f64 = 1.5;
/// Radius of the user's free spot, metres.
pub const USER_RADIUS_M: f64 = 0.3;
/// Radius swept along route hints when the generator checks them, metres
/// (the 0.3 m footprint radius plus 0.05 m).
pub const ROUTE_CHECK_RADIUS_M: f64 = 0.35;

/// What a POI is, for naming and selection.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum PoiKind {
    Entrance,
    Reception,
    Room,
    DeadEnd,
    Waiting,
}

/// A POI in cell units with the way from it to a corridor centreline.
#[derive(Debug, Clone)]
pub(crate) struct CellPoi {
    pub kind: PoiKind,
    pub name: String,
    pub p: [f64; 2],
    /// Unit heading (the way out), axis-aligned.
    pub yaw: [f64; 2],
    /// Points after `p` to the corridor centreline, the last one on it;
    /// empty when `p` is on the centreline. Doorway centres are in here.
    pub access: Vec<[f64; 2]>,
    pub corridor: usize,
}

pub(crate) struct Radii {
    pub poi: f64,
    pub user: f64,
    pub behind: f64,
    pub route: f64,
}

impl Radii {
    pub fn new(per_m: f64) -> Radii {
        Radii {
            poi: POI_CLEAR_RADIUS_M * per_m,
            user: USER_RADIUS_M * per_m,
            behind: USER_BEHIND_M * per_m,
            route: ROUTE_CHECK_RADIUS_M * per_m,
        }
    }
}

/// Whether the POI's footprint rule holds on `mask`: a free disc of the clear
/// radius around it, a free disc for the user `behind` it (opposite its
/// heading) and free floor between them.
pub(crate) fn poi_fits(mask: &Mask, p: [f64; 2], yaw: [f64; 2], r: &Radii) -> bool {
    let user = [p[0] - yaw[0] * r.behind, p[1] - yaw[1] * r.behind];
    mask.capsule_free(p, p, r.poi) && mask.capsule_free(p, user, r.user)
}

fn access_clear(mask: &Mask, c: &CellPoi, r: &Radii) -> bool {
    let mut prev = c.p;
    for q in &c.access {
        if !mask.capsule_free(prev, *q, r.route) {
            return false;
        }
        prev = *q;
    }
    true
}

const DEPARTMENTS: [&str; 24] = [
    "radiology",
    "cardiology",
    "oncology",
    "pharmacy",
    "laboratory",
    "physiotherapy",
    "pediatrics",
    "dermatology",
    "neurology",
    "orthopedics",
    "ophthalmology",
    "blood-tests",
    "day-hospital",
    "admissions",
    "ultrasound",
    "dialysis",
    "endoscopy",
    "urology",
    "gynecology",
    "audiology",
    "nephrology",
    "rheumatology",
    "vaccinations",
    "x-ray",
];

const CORRIDOR_ENDS: [&str; 5] = [
    "lifts",
    "stairs",
    "service-lifts",
    "emergency-exit",
    "chapel",
];

/// Every candidate that passes the rules, then a seeded choice of 5–8.
pub(crate) fn choose_pois(
    rng: &mut ChaCha8Rng,
    plan: &CellLayout,
    mask: &Mask,
    per_m: f64,
    count: usize,
) -> Vec<CellPoi> {
    let r = Radii::new(per_m);
    let cells = |m: f64| (m * per_m).round();
    let ok = |c: &CellPoi| poi_fits(mask, c.p, c.yaw, &r) && access_clear(mask, c, &r);
    let mut out = Vec::new();

    // The entrance: on the entrance corridor's centreline, 2.5 m inside, facing in.
    let e = &plan.corridors[plan.entrance_corridor];
    let entrance = CellPoi {
        kind: PoiKind::Entrance,
        name: "entrance".into(),
        p: [e.centre_across(), f64::from(plan.interior.y0) + cells(2.5)],
        yaw: [0.0, 1.0],
        access: Vec::new(),
        corridor: plan.entrance_corridor,
    };
    if !ok(&entrance) {
        return out;
    }
    out.push(entrance);

    // Reception: 2.2 m in front of the hall's desk, facing the corridor.
    let reception = plan.waiting.iter().find_map(|a| {
        let desk = a.desk?;
        let n = [f64::from(a.normal[0]), f64::from(a.normal[1])];
        let front = if a.normal[0] < 0 { desk.x1 } else { desk.x0 };
        let y = desk.center()[1];
        let p = [f64::from(front) - n[0] * cells(2.2), y];
        let c = &plan.corridors[a.corridor];
        Some(CellPoi {
            kind: PoiKind::Reception,
            name: "reception".into(),
            p,
            yaw: [-n[0], -n[1]],
            access: vec![[c.centre_across(), y]],
            corridor: a.corridor,
        })
    });

    let mut rooms: Vec<CellPoi> = plan
        .rooms
        .iter()
        .filter_map(|room| {
            let d = &plan.doorways[room.doorway];
            let n = [f64::from(d.normal[0]), f64::from(d.normal[1])];
            let (depth, edge) = match d.normal {
                [0, 1] => (room.rect.h(), f64::from(room.rect.y0)),
                [0, _] => (room.rect.h(), f64::from(room.rect.y1)),
                [1, _] => (room.rect.w(), f64::from(room.rect.x0)),
                _ => (room.rect.w(), f64::from(room.rect.x1)),
            };
            let depth = f64::from(depth);
            let q = (depth - cells(1.8))
                .min((0.4 * depth).max(cells(1.2)))
                .floor();
            if q < r.poi {
                return None;
            }
            let dc = d.center();
            let p = if d.normal[0] == 0 {
                [dc[0], edge + n[1] * q]
            } else {
                [edge + n[0] * q, dc[1]]
            };
            let c = &plan.corridors[d.corridor];
            let mouth = if c.axis == Axis::X {
                [dc[0], c.centre_across()]
            } else {
                [c.centre_across(), dc[1]]
            };
            Some(CellPoi {
                kind: PoiKind::Room,
                name: String::new(),
                p,
                yaw: [-n[0], -n[1]],
                access: vec![dc, mouth],
                corridor: d.corridor,
            })
        })
        .filter(|c| ok(c))
        .collect();

    match reception.filter(|c| ok(c)) {
        Some(c) => out.push(c),
        None => {
            // No hall: the room whose doorway is nearest the entrance.
            let e = out[0].p;
            let nearest = rooms
                .iter()
                .enumerate()
                .min_by(|(_, a), (_, b)| {
                    let da = (a.p[0] - e[0]).abs() + (a.p[1] - e[1]).abs();
                    let db = (b.p[0] - e[0]).abs() + (b.p[1] - e[1]).abs();
                    da.total_cmp(&db)
                })
                .map(|(i, _)| i);
            if let Some(i) = nearest {
                let mut c = rooms.remove(i);
                c.kind = PoiKind::Reception;
                c.name = "reception".into();
                out.push(c);
            }
        }
    }

    let ends: Vec<CellPoi> = plan
        .dead_ends
        .iter()
        .filter_map(|&(ci, k)| {
            let c = &plan.corridors[ci];
            let (lo, hi) = c.span();
            let (along, dir) = if k == 0 {
                (f64::from(lo) + cells(2.2), 1.0)
            } else {
                (f64::from(hi) - cells(2.2), -1.0)
            };
            let yaw = match c.axis {
                Axis::X => [dir, 0.0],
                Axis::Y => [0.0, dir],
            };
            let cand = CellPoi {
                kind: PoiKind::DeadEnd,
                name: String::new(),
                p: c.point_at(along),
                yaw,
                access: Vec::new(),
                corridor: ci,
            };
            ok(&cand).then_some(cand)
        })
        .collect();

    let areas: Vec<CellPoi> = plan
        .waiting
        .iter()
        .filter(|a| a.desk.is_none())
        .filter_map(|a| {
            let c = &plan.corridors[a.corridor];
            let n = [f64::from(a.normal[0]), f64::from(a.normal[1])];
            let mid = a.rect.center();
            let depth = f64::from(if a.normal[0] == 0 {
                a.rect.h()
            } else {
                a.rect.w()
            });
            // From the back of the area towards the corridor, the first spot that fits.
            let mut k = depth - r.poi;
            while k >= r.poi {
                let edge = if a.normal[0] == 0 {
                    [
                        mid[0],
                        if n[1] > 0.0 {
                            f64::from(a.rect.y0)
                        } else {
                            f64::from(a.rect.y1)
                        },
                    ]
                } else {
                    [
                        if n[0] > 0.0 {
                            f64::from(a.rect.x0)
                        } else {
                            f64::from(a.rect.x1)
                        },
                        mid[1],
                    ]
                };
                let p = [edge[0] + n[0] * k, edge[1] + n[1] * k];
                let mouth = if c.axis == Axis::X {
                    [p[0], c.centre_across()]
                } else {
                    [c.centre_across(), p[1]]
                };
                let cand = CellPoi {
                    kind: PoiKind::Waiting,
                    name: String::new(),
                    p,
                    yaw: [-n[0], -n[1]],
                    access: vec![mouth],
                    corridor: a.corridor,
                };
                if ok(&cand) {
                    return Some(cand);
                }
                k -= 1.0;
            }
            None
        })
        .collect();

    // The rest: shuffled rooms, at most two dead ends and one waiting area.
    let mut pool: Vec<CellPoi> = Vec::new();
    pool.extend(ends.into_iter().take(2));
    pool.extend(areas.into_iter().take(1));
    pool.extend(rooms);
    for i in (1..pool.len()).rev() {
        pool.swap(i, rng.random_range(0..=i));
    }
    let mut departments: Vec<&str> = DEPARTMENTS.to_vec();
    for i in (1..departments.len()).rev() {
        departments.swap(i, rng.random_range(0..=i));
    }
    let (mut next_dept, mut next_end, mut areas_named) = (0usize, 0usize, 0usize);
    for mut c in pool {
        if out.len() >= count {
            break;
        }
        c.name = match c.kind {
            PoiKind::Room => {
                let Some(dept) = departments.get(next_dept) else {
                    continue;
                };
                next_dept += 1;
                if rng.random_bool(0.5) {
                    format!("{dept}-{}", rng.random_range(1..=6))
                } else {
                    (*dept).to_string()
                }
            }
            PoiKind::DeadEnd => {
                let name = CORRIDOR_ENDS[next_end % CORRIDOR_ENDS.len()];
                next_end += 1;
                name.to_string()
            }
            _ => {
                areas_named += 1;
                if areas_named == 1 {
                    "waiting-area".into()
                } else {
                    format!("waiting-area-{areas_named}")
                }
            }
        };
        out.push(c);
    }
    out
}
