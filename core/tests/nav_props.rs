//! Property tests of the DWA (docs/design.md §4.10): the dynamic window respects the
//! acceleration limits, and no returned trajectory touches a lethal cell.

#![allow(clippy::unwrap_used)] // tests fail loudly by design

mod nav_common;

use budde_core::geom::{Pose2, Vec2};
use budde_core::planning::costmap::{Costmap, CostmapParams, LETHAL_OBSTACLE};
use budde_core::planning::dwa::{Dwa, DwaOutput, DwaParams};
use nav_common::{footprint_samples, map_where, plan_through};
use proptest::prelude::*;

proptest! {
    #[test]
    fn dynamic_window_respects_the_limits(v in 0.0f64..=1.5, w in -1.0f64..=1.0) {
        let p = DwaParams::default();
        let dwa = Dwa::new(p.clone()).unwrap();
        let win = dwa.dynamic_window(v, w);
        let ts = p.control_period_s;
        for i in 0..p.v_samples {
            let vs = win.v_sample(i, p.v_samples);
            prop_assert!(vs >= 0.0 && vs <= p.v_max_mps);
            prop_assert!(vs - v <= p.accel_max_mps2 * ts + 1e-12, "accel {vs} from {v}");
            prop_assert!(v - vs <= p.decel_max_mps2 * ts + 1e-12, "decel {vs} from {v}");
        }
        for j in 0..p.omega_samples {
            let ws = win.omega_sample(j, p.omega_samples);
            prop_assert!(ws.abs() <= p.omega_max_rps);
            prop_assert!((ws - w).abs() <= p.yaw_accel_max_rps2 * ts + 1e-12, "yaw accel {ws} from {w}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    #[test]
    fn no_returned_trajectory_touches_a_lethal_cell(
        obstacles in prop::collection::vec((0.5f64..4.5, -2.5f64..2.5), 0..40),
        v in 0.0f64..=1.5,
        w in -1.0f64..=1.0,
        yaw in -0.5f64..0.5,
    ) {
        let map = map_where(-6.0, -6.0, 12.0, 6.0, |p| p.y.abs() < 3.0);
        let plan = plan_through(&[Vec2::new(0.0, 0.0), Vec2::new(10.0, 0.0)]);
        let points: Vec<Vec2> = obstacles.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
        let pose = Pose2::new(0.0, 0.0, yaw);
        let mut cm = Costmap::new(CostmapParams::default()).unwrap();
        cm.update(pose, &map, &points, pose.position());
        let mut dwa = Dwa::new(DwaParams::default()).unwrap();
        if let DwaOutput::Cmd { v_mps, omega_rps, trajectory, .. } = dwa.plan(pose, v, w, &cm, &plan, 0.0) {
            let win = dwa.dynamic_window(v, w);
            prop_assert!(v_mps >= win.v_min_mps && v_mps <= win.v_max_mps);
            prop_assert!(omega_rps >= win.omega_min_rps && omega_rps <= win.omega_max_rps);
            for p in &trajectory {
                for q in footprint_samples(*p, 0.6, 0.6) {
                    prop_assert!(cm.cost_at(q) < LETHAL_OBSTACLE, "pose {p:?} touches {q}");
                }
            }
        }
    }
}
