//! Automatic sliding doors (docs/design.md §5, §7: the final demo's automatic double
//! doors). A door is two panels meeting at the centre of its line `a`–`b`;
//! opening slides each panel towards its own end (into a wall pocket), so at
//! open fraction `f` each panel covers `(1 − f)` of its half, and a fully open
//! door leaves no panel. The door opens while any body is within
//! `trigger_radius_m` of its centre and closes `hold_open_s` after the last one
//! left, moving at `1 / open_time_s` of its travel per second.

use crate::geom::Vec2;

use super::world_config::DoorConfig;

/// Thickness of a door panel, metres (not in the world file: glass sliding
/// panels are a few centimetres; the value only matters to grazing rays).
pub const DOOR_PANEL_THICKNESS_M: f64 = 0.04;

/// Below this open fraction a panel is treated as fully closed (no float dust).
const CLOSED_EPS: f64 = 1e-9;

/// A door's configuration and its state in time.
#[derive(Debug, Clone, PartialEq)]
pub struct DoorState {
    pub name: String,
    pub a: Vec2,
    pub b: Vec2,
    /// Top of the panels, metres (ground at the centre + panel height).
    pub top_z_m: f64,
    pub trigger_radius_m: f64,
    pub open_time_s: f64,
    pub hold_open_s: f64,
    /// 0 = closed, 1 = fully open.
    pub open_fraction: f64,
    /// Time since a body was last within the trigger radius, seconds.
    pub since_trigger_s: f64,
}

impl DoorState {
    pub(crate) fn new(config: &DoorConfig, ground_z_m: f64) -> DoorState {
        DoorState {
            name: config.name.clone(),
            a: Vec2::new(config.a[0], config.a[1]),
            b: Vec2::new(config.b[0], config.b[1]),
            top_z_m: ground_z_m + config.height_m,
            trigger_radius_m: config.trigger_radius_m,
            open_time_s: config.open_time_s,
            hold_open_s: config.hold_open_s,
            open_fraction: 0.0,
            since_trigger_s: f64::INFINITY,
        }
    }

    pub fn center(&self) -> Vec2 {
        (self.a + self.b) * 0.5
    }

    /// Advances the door by `dt_s` given the bodies (robot, user, people) near it.
    /// A non-finite or negative `dt_s` leaves the door as it is.
    pub fn step(&mut self, dt_s: f64, bodies: &[Vec2]) {
        if !(dt_s.is_finite() && dt_s > 0.0) {
            return;
        }
        let c = self.center();
        let triggered = bodies
            .iter()
            .any(|p| (p - c).norm_squared() <= self.trigger_radius_m * self.trigger_radius_m);
        if triggered {
            self.since_trigger_s = 0.0;
        } else {
            self.since_trigger_s += dt_s;
        }
        let rate = dt_s / self.open_time_s;
        self.open_fraction = if self.since_trigger_s < self.hold_open_s || triggered {
            (self.open_fraction + rate).min(1.0)
        } else {
            (self.open_fraction - rate).max(0.0)
        };
    }

    /// The panels as thin rectangles (4 corners each), none when fully open.
    pub fn panels(&self) -> Vec<[Vec2; 4]> {
        let covered = 1.0 - self.open_fraction;
        if covered <= CLOSED_EPS {
            return Vec::new();
        }
        let m = self.center();
        let along = self.b - self.a;
        let len = along.norm();
        if len <= 0.0 {
            return Vec::new();
        }
        let n = Vec2::new(-along.y, along.x) * (0.5 * DOOR_PANEL_THICKNESS_M / len);
        // Each panel spans from its end towards the centre by `covered` of the half.
        [(self.a, m), (self.b, m)]
            .iter()
            .map(|&(end, mid)| {
                let tip = end + (mid - end) * covered;
                [end - n, tip - n, tip + n, end + n]
            })
            .collect()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a panic is the failure report
mod tests {
    use super::*;

    fn door() -> DoorState {
        DoorState::new(
            &DoorConfig {
                name: "d".into(),
                a: [30.0, 10.0],
                b: [32.0, 10.0],
                height_m: 2.2,
                trigger_radius_m: 2.0,
                open_time_s: 1.0,
                hold_open_s: 2.0,
            },
            0.0,
        )
    }

    #[test]
    fn opens_when_body_approaches_and_closes_after_hold() {
        let mut d = door();
        let dt = 0.1;
        let far = [Vec2::new(31.0, 20.0)];
        let near = [Vec2::new(31.0, 8.5)]; // 1.5 m from the centre
        for _ in 0..10 {
            d.step(dt, &far);
        }
        assert_eq!(d.open_fraction, 0.0, "no body: stays closed");
        assert_eq!(d.panels().len(), 2);
        for _ in 0..5 {
            d.step(dt, &near);
        }
        // Half of open_time_s = 1 s elapsed: half open (tolerance 1e-9).
        assert!((d.open_fraction - 0.5).abs() < 1e-9);
        let p = d.panels();
        let half_width = (p[0][1] - p[0][0]).norm();
        assert!(
            (half_width - 0.5).abs() < 1e-9,
            "each panel covers half its half"
        );
        for _ in 0..10 {
            d.step(dt, &near);
        }
        assert!((d.open_fraction - 1.0).abs() < 1e-12);
        assert!(d.panels().is_empty(), "fully open door leaves no panel");
        // Body leaves: stays open for hold_open_s = 2 s (19 steps: 1.9 s < 2 s).
        for _ in 0..19 {
            d.step(dt, &far);
        }
        assert!((d.open_fraction - 1.0).abs() < 1e-12, "held open");
        // Then closes within open_time_s (plus a step of rounding).
        for _ in 0..12 {
            d.step(dt, &far);
        }
        assert_eq!(d.open_fraction, 0.0, "closed after hold + open time");
    }

    #[test]
    fn hostile_dt_is_ignored() {
        let mut d = door();
        d.step(f64::NAN, &[d.center()]);
        d.step(-1.0, &[d.center()]);
        assert_eq!(d.open_fraction, 0.0);
    }
}
