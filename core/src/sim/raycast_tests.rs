//! The uniform grid against a second method: brute force over every solid, on
//! random worlds and rays (results must agree exactly: same primitive code, so
//! only the traversal can differ).

#![allow(clippy::unwrap_used)] // tests: a panic is the failure report

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::geom::Vec2;

use super::ground::Ground;
use super::primitives::{OrientedBox, Ray};
use super::raycast::{HitKind, Solids};
use super::world::World;

fn random_world(rng: &mut ChaCha8Rng, walls: usize, objects: usize) -> World {
    let mut solids = Solids::default();
    for _ in 0..walls {
        let a = Vec2::new(rng.random_range(0.0..60.0), rng.random_range(0.0..40.0));
        let len = rng.random_range(0.5..8.0);
        let th: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let u = Vec2::new(th.cos(), th.sin());
        let n = Vec2::new(-u.y, u.x) * 0.1;
        let b = a + u * len;
        if rng.random_bool(0.5) {
            solids.push_polygon(&[a - n, b - n, b + n, a + n], 2.5, HitKind::Wall, true);
        } else {
            let center = (a + b) * 0.5;
            let half = OrientedBox {
                center,
                u,
                half_u_m: 0.5 * len,
                half_n_m: 0.1,
            };
            solids.push_box(half, 2.5, HitKind::Wall);
        }
    }
    for _ in 0..objects {
        let c = Vec2::new(rng.random_range(0.0..60.0), rng.random_range(0.0..40.0));
        let h = rng.random_range(0.3..2.0);
        if rng.random_bool(0.5) {
            solids.push_circle(c, rng.random_range(0.05..0.6), h, HitKind::Object);
        } else {
            // Non-convex L-shaped prism.
            let s = rng.random_range(0.3..1.5);
            let l = [
                c,
                c + Vec2::new(2.0 * s, 0.0),
                c + Vec2::new(2.0 * s, s),
                c + Vec2::new(s, s),
                c + Vec2::new(s, 2.0 * s),
                c + Vec2::new(0.0, 2.0 * s),
            ];
            solids.push_polygon(&l, h, HitKind::Object, false);
        }
    }
    World::assemble(solids, Ground::new(0.0, Vec::new()), Vec::new())
}

fn brute_force(w: &World, ray: &Ray, t_max: f64) -> Option<f64> {
    w.solids
        .solids
        .iter()
        .filter_map(|s| w.solids.first_hit(s, ray, t_max))
        .reduce(f64::min)
}

#[test]
fn grid_traversal_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let w = random_world(&mut rng, 300, 60);
    let mut hits = 0;
    for _ in 0..5000 {
        let o = [
            rng.random_range(-5.0..65.0),
            rng.random_range(-5.0..45.0),
            rng.random_range(0.2..3.0),
        ];
        let th: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let el: f64 = rng.random_range(-0.3..0.3);
        let d = [el.cos() * th.cos(), el.cos() * th.sin(), el.sin()];
        let ray = Ray { o, d };
        // Ground disabled: compare solids only (large max range).
        let mut best = 80.0;
        let mut grid_hit = None;
        w.grid.traverse(ray.o2(), ray.d2(), best, |items, mut b| {
            for &i in items {
                let s = &w.solids.solids[i as usize];
                if let Some(t) = w.solids.first_hit(s, &ray, b) {
                    b = t;
                    grid_hit = Some(t);
                }
            }
            best = b;
            b
        });
        let reference = brute_force(&w, &ray, 80.0);
        assert_eq!(grid_hit, reference, "ray {o:?} {d:?}");
        hits += usize::from(reference.is_some());
    }
    assert!(hits > 1000, "the test exercises hits: {hits}");
}

#[test]
fn clearance_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let w = random_world(&mut rng, 200, 40);
    for _ in 0..2000 {
        let p = Vec2::new(rng.random_range(-10.0..70.0), rng.random_range(-10.0..50.0));
        let reference = w
            .solids
            .solids
            .iter()
            .map(|s| w.solids.distance(s, p))
            .fold(f64::INFINITY, f64::min);
        let got = w.min_clearance(p, 0.0);
        assert!(
            (got - reference).abs() < 1e-12,
            "{p:?}: {got} vs {reference}"
        );
        let r = rng.random_range(0.0..1.0);
        assert_eq!(w.is_blocked_2d(p, r), reference <= r, "{p:?} r = {r}");
    }
}
