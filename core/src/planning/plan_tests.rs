//! Tests of mission plans against hand-computed geometry.

#![allow(clippy::unwrap_used)] // Tests: a broken fixture should fail loudly.

use std::f64::consts::FRAC_PI_2;

use proptest::prelude::*;
use serde_json::{Map, Value, json};

use super::*;

fn meta(v: Value) -> Map<String, Value> {
    v.as_object().cloned().unwrap_or_default()
}

/// entrance (0,0) → j (10,0) → cardiology (10,5) → entrance (straight, √125 m);
/// bar (0,5) reachable only from cardiology, and a dead end.
fn hospital() -> RouteGraph {
    let mut g = RouteGraph::new("hospital");
    g.add_node(1, Vec2::new(0.0, 0.0), Some("entrance"))
        .unwrap();
    g.add_node(2, Vec2::new(10.0, 0.0), None).unwrap();
    g.add_node(3, Vec2::new(10.0, 5.0), Some("cardiology"))
        .unwrap();
    g.add_node(4, Vec2::new(0.0, 5.0), Some("bar")).unwrap();
    g.add_node(5, Vec2::new(20.0, 0.0), Some("store")).unwrap();
    let cues = meta(json!({ "cues": [
        { "kind": "stairs", "station_m": 7.0 },
        { "kind": "door", "station_m": 2.5, "text": "double door" } ] }));
    let p = |x, y| Vec2::new(x, y);
    g.add_edge(
        10,
        1,
        2,
        vec![p(0.0, 0.0), p(5.0, 0.0), p(5.0, 0.0), p(10.0, 0.0)],
        cues,
    )
    .unwrap();
    g.add_edge(
        11,
        2,
        3,
        vec![p(10.0, 0.0), p(10.0, 5.0)],
        meta(json!({ "cues": [ { "kind": "crossing", "station_m": 1.0 } ] })),
    )
    .unwrap();
    g.add_edge(12, 3, 1, vec![p(10.0, 5.0), p(0.0, 0.0)], Map::new())
        .unwrap();
    g.add_edge(13, 3, 4, vec![p(10.0, 5.0), p(0.0, 5.0)], Map::new())
        .unwrap();
    g.add_edge(14, 4, 1, vec![p(0.0, 5.0), p(0.0, 0.0)], Map::new())
        .unwrap();
    g.add_edge(15, 2, 5, vec![p(10.0, 0.0), p(20.0, 0.0)], Map::new())
        .unwrap();
    g
}

#[test]
fn entrance_to_cardiology_matches_hand_geometry() {
    let plan = MissionPlan::build(&hospital(), "entrance", &["cardiology"]).unwrap();
    // 10 m east then 5 m north; the duplicate (5, 0) is dropped.
    assert_eq!(plan.polyline.len(), 4);
    assert!((plan.length_m() - 15.0).abs() < 1e-12);
    assert_eq!(
        plan.pois,
        vec![("entrance".into(), 0.0), ("cardiology".into(), 15.0)]
    );
    assert_eq!(plan.legs[0].edge_ids, vec![10, 11]);
    assert_eq!(plan.legs[0].node_ids, vec![1, 2, 3]);
    let stations: Vec<(CueKind, f64)> = plan.cues.iter().map(|c| (c.kind, c.station_m)).collect();
    // Edge 11 starts at plan station 10: its crossing at 1 m is at 11 m.
    assert_eq!(
        stations,
        vec![
            (CueKind::Door, 2.5),
            (CueKind::Stairs, 7.0),
            (CueKind::Crossing, 11.0)
        ]
    );
    assert_eq!(plan.cues[0].text.as_deref(), Some("double door"));
    assert!((plan.point_at(12.0) - Vec2::new(10.0, 2.0)).norm() < 1e-12);
    assert!((plan.heading_at(12.0) - FRAC_PI_2).abs() < 1e-12);
    assert!(plan.heading_at(5.0).abs() < 1e-12);
    // At the corner vertex the outgoing segment's heading; clamped beyond the ends.
    assert!((plan.heading_at(10.0) - FRAC_PI_2).abs() < 1e-12);
    assert!((plan.point_at(99.0) - Vec2::new(10.0, 5.0)).norm() < 1e-12);
    assert!((plan.point_at(-3.0) - Vec2::zeros()).norm() < 1e-12);
    assert!((plan.point_at(f64::NAN) - Vec2::zeros()).norm() < 1e-12);
}

#[test]
fn detour_mission_joins_legs() {
    let g = hospital();
    let plan = MissionPlan::build(&g, "entrance", &["cardiology", "bar", "entrance"]).unwrap();
    let legs: Vec<f64> = plan.legs.iter().map(|l| l.length_m).collect();
    assert_eq!(legs, vec![15.0, 10.0, 5.0]);
    let sum: f64 = legs.iter().sum();
    assert!((plan.length_m() - sum).abs() < 1e-12);
    assert_eq!(
        plan.pois.iter().map(|p| p.1).collect::<Vec<_>>(),
        vec![0.0, 15.0, 25.0, 30.0]
    );
    assert!(plan.stations_m.windows(2).all(|w| w[1] > w[0]));
    // The way back takes the direct edge 12 (√125 ≈ 11.18 m), not bar (15 m).
    let back = MissionPlan::build(&g, "cardiology", &["entrance"]).unwrap();
    assert_eq!(back.legs[0].edge_ids, vec![12]);
    assert!((back.length_m() - 125f64.sqrt()).abs() < 1e-12);
    assert!((back.heading_at(1.0) - (-5f64).atan2(-10.0)).abs() < 1e-12);
}

#[test]
fn plan_errors_name_what_is_wrong() {
    let g = hospital();
    let e = MissionPlan::build(&g, "entrance", &["radiology"]).unwrap_err();
    assert_eq!(e.code(), "plan::unknown-poi");
    assert_eq!(
        e,
        PlanError::UnknownPoi {
            name: "radiology".into(),
            known: vec![
                "bar".into(),
                "cardiology".into(),
                "entrance".into(),
                "store".into()
            ]
        }
    );
    // The store is a dead end (one-way in): nothing leads back.
    let e = MissionPlan::build(&g, "entrance", &["store", "bar"]).unwrap_err();
    assert_eq!(e.code(), "plan::unreachable");
    assert_eq!(
        e,
        PlanError::Unreachable {
            leg: 1,
            from: "store".into(),
            to: "bar".into(),
            reachable: vec!["store".into()]
        }
    );
    assert_eq!(
        MissionPlan::build(&g, "entrance", &[]).unwrap_err(),
        PlanError::EmptyStops
    );
    assert!(e.to_string().contains("no route from \"store\" to \"bar\""));
}

#[test]
fn a_stop_equal_to_the_start_is_a_point_plan() {
    let plan = MissionPlan::build(&hospital(), "bar", &["bar"]).unwrap();
    assert_eq!(plan.polyline, vec![Vec2::new(0.0, 5.0)]);
    assert_eq!(plan.length_m(), 0.0);
    assert_eq!(plan.heading_at(0.0), 0.0);
    let proj = plan.project(Vec2::new(3.0, 9.0), None).unwrap();
    assert_eq!((proj.station_m, proj.lateral_m), (0.0, 5.0));
}

#[test]
fn projection_signs_and_hints() {
    // Out and back along a corridor 0.5 m wide: a hairpin that passes near itself.
    let mut g = RouteGraph::new("hairpin");
    g.add_node(0, Vec2::new(0.0, 0.0), Some("a")).unwrap();
    g.add_node(1, Vec2::new(0.0, 0.5), Some("b")).unwrap();
    let line = vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(10.0, 0.0),
        Vec2::new(10.0, 0.5),
        Vec2::new(0.0, 0.5),
    ];
    g.add_edge(2, 0, 1, line, Map::new()).unwrap();
    let plan = MissionPlan::build(&g, "a", &["b"]).unwrap();
    let p = Vec2::new(4.0, 0.2);
    // Without a hint: the closest leg, the outward one (0.2 m to its left).
    let out = plan.project(p, None).unwrap();
    assert!((out.station_m - 4.0).abs() < 1e-12 && (out.lateral_m - 0.2).abs() < 1e-12);
    // Hinted on the way back (station 16.5 = 10 + 0.5 + 6): the return leg, 0.3 m to its left
    // (walking -x, left is -y).
    let back = plan.project(p, Some(16.0)).unwrap();
    assert!((back.station_m - 16.5).abs() < 1e-12, "{back:?}");
    assert!((back.lateral_m - 0.3).abs() < 1e-12, "{back:?}");
    // Right of the outward leg is negative.
    let right = plan.project(Vec2::new(2.0, -1.0), Some(2.0)).unwrap();
    assert!((right.lateral_m + 1.0).abs() < 1e-12);
    assert!(plan.project(Vec2::new(f64::NAN, 0.0), None).is_none());
    // A hint outside the plan is clamped, not rejected.
    let far = plan.project(Vec2::new(0.5, 0.5), Some(1e9)).unwrap();
    assert!((far.station_m - 20.0).abs() < 1e-12);
}

proptest! {
    /// project(point_at(s)) == s on random zig-zag plans, within 1e-9 m, with a hint
    /// (without one a zig-zag may touch itself and the nearest station is ambiguous).
    /// Turns stay below 2.5 rad so no segment doubles back onto the previous one,
    /// and the 0.25 m window is under the 0.5 m shortest segment, so only
    /// neighbouring segments compete.
    #[test]
    fn project_inverts_point_at(
        steps in prop::collection::vec((0.5..5.0f64, -2.5..2.5f64), 1..8),
        fraction in 0.0..1.0f64,
    ) {
        let mut g = RouteGraph::new("zigzag");
        let mut p = Vec2::zeros();
        let mut line = vec![p];
        let mut yaw = 0.0f64;
        for (len, turn) in &steps {
            yaw += turn;
            p += Vec2::new(yaw.cos(), yaw.sin()) * *len;
            line.push(p);
        }
        g.add_node(0, Vec2::zeros(), Some("a")).unwrap();
        g.add_node(1, p, Some("b")).unwrap();
        g.add_edge(2, 0, 1, line, Map::new()).unwrap();
        let plan = MissionPlan::build(&g, "a", &["b"]).unwrap();
        let expected_length: f64 = steps.iter().map(|s| s.0).sum();
        prop_assert!((plan.length_m() - expected_length).abs() < 1e-9);
        prop_assert!(plan.stations_m.windows(2).all(|w| w[1] > w[0]));
        let s = fraction * plan.length_m();
        let q = plan.point_at(s);
        let proj = plan.project_in_window(q, Some(s), 0.25).unwrap();
        prop_assert!(proj.lateral_m.abs() < 1e-9, "{proj:?}");
        prop_assert!((proj.point - q).norm() < 1e-9);
        // Where two segments meet, the same point has one station: compare points, then stations.
        prop_assert!((plan.point_at(proj.station_m) - q).norm() < 1e-9);
        prop_assert!((proj.station_m - s).abs() < 1e-9, "{} vs {}", proj.station_m, s);
    }
}

/// Random graphs whose edges end exactly at their nodes, every node a POI,
/// every edge with a cue at a random fraction of its length.
fn random_poi_graph(
    points: &[(f64, f64)],
    edges: &[(usize, usize, (f64, f64), f64)],
) -> RouteGraph {
    let mut g = RouteGraph::new("random");
    let n = points.len();
    for (i, &(x, y)) in points.iter().enumerate() {
        g.add_node(i as u64, Vec2::new(x, y), Some(&format!("p{i}")))
            .unwrap();
    }
    for (k, &(a, b, (mx, my), fraction)) in edges.iter().enumerate() {
        let (a, b) = (a % n, b % n);
        let line = vec![
            Vec2::new(points[a].0, points[a].1),
            Vec2::new(mx, my),
            Vec2::new(points[b].0, points[b].1),
        ];
        let length_m: f64 = line.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        let cue = json!({ "cues": [ { "kind": "door", "station_m": fraction * length_m } ] });
        g.add_edge(100 + k as u64, a as u64, b as u64, line, meta(cue))
            .unwrap();
    }
    g
}

proptest! {
    /// On any plan that builds: stations increase, the joined length is the sum
    /// of the legs, each POI's station maps back to its node, cues lie on the plan
    /// in order, one per edge walked. Tolerance 1e-9 m (float summation order).
    #[test]
    fn plan_invariants_on_random_graphs(
        points in prop::collection::vec((-20.0..20.0f64, -20.0..20.0f64), 2..7),
        edges in prop::collection::vec((0usize..7, 0usize..7, (-20.0..20.0f64, -20.0..20.0f64), 0.0..1.0f64), 1..20),
        stops in prop::collection::vec(0usize..7, 1..4),
        start in 0usize..7,
    ) {
        let g = random_poi_graph(&points, &edges);
        let n = points.len();
        let start = format!("p{}", start % n);
        let stops: Vec<String> = stops.iter().map(|s| format!("p{}", s % n)).collect();
        let stop_refs: Vec<&str> = stops.iter().map(String::as_str).collect();
        match MissionPlan::build(&g, &start, &stop_refs) {
            Err(PlanError::Unreachable { leg, from, to, reachable }) => {
                let from_id: u64 = from[1..].parse().unwrap();
                let to_id: u64 = to[1..].parse().unwrap();
                prop_assert!(leg < stops.len());
                prop_assert!(!g.reachable_from(from_id).contains(&to_id));
                prop_assert!(reachable.contains(&from));
            }
            Err(e) => prop_assert!(false, "unexpected {e}"),
            Ok(plan) => {
                prop_assert!(plan.stations_m.windows(2).all(|w| w[1] > w[0]));
                let legs: f64 = plan.legs.iter().map(|l| l.length_m).sum();
                prop_assert!((plan.length_m() - legs).abs() < 1e-9, "{} vs {}", plan.length_m(), legs);
                prop_assert!(plan.pois.windows(2).all(|w| w[1].1 >= w[0].1));
                for (name, station_m) in &plan.pois {
                    let node = g.node_by_name(name).unwrap();
                    prop_assert!((plan.point_at(*station_m) - node.position).norm() < 1e-9);
                }
                let walked: usize = plan.legs.iter().map(|l| l.edge_ids.len()).sum();
                prop_assert_eq!(plan.cues.len(), walked);
                prop_assert!(plan.cues.windows(2).all(|w| w[1].station_m >= w[0].station_m));
                prop_assert!(plan.cues.iter().all(|c| (0.0..=plan.length_m() + 1e-9).contains(&c.station_m)));
            }
        }
    }
}
