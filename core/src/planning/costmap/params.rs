//! Costmap parameters (docs/design.md §4.9, defaults §4.14) and their validation.

/// Parameters of the rolling costmap.
#[derive(Debug, Clone, PartialEq)]
pub struct CostmapParams {
    /// Edge of the square window centred on the robot, metres. Example: 10.0
    pub size_m: f64,
    /// Cell edge, metres. Example: 0.05
    pub resolution_m: f64,
    /// Distance from an obstacle over which cost decays to 0, metres. Example: 0.5
    pub inflation_radius_m: f64,
    /// Cells this close to an obstacle are INSCRIBED (253), Nav2's cost
    /// value: half the footprint's width. A cost only, as all inflation:
    /// the footprint test reads [`Costmap::blocked`](super::Costmap::blocked)
    /// (`docs/clearance.md`). Example: 0.3
    pub inscribed_radius_m: f64,
    /// Exponential decay rate of the inflation, 1/m (Nav2's default 3.0). Example: 3.0
    pub cost_scaling_factor: f64,
    /// LiDAR returns farther than this from the sensor are ignored for marking,
    /// and clearing rays stop here, metres. Example: 5.0
    pub obstacle_max_range_m: f64,
    /// Clear obstacle-layer marks along the free ray to each return. Example: true
    pub clear_along_rays: bool,
    /// Unknown cells of the navigability map (and the world off the map) are
    /// LETHAL (254) when true, NO_INFORMATION (255) when false. Either way they
    /// are inflated around (Nav2's `inflate_around_unknown`), since an unknown
    /// cell of a navigability map is not navigable. Example: true
    pub unknown_is_lethal: bool,
    /// The footprint keeps this far from a sensed obstacle that is not on the
    /// map (a person standing, a cart): the cells within it are blocked for
    /// the planner's footprint test (`docs/clearance.md`). Walls of the map
    /// need only that the footprint does not touch them. Example: 0.3
    pub sensed_keepout_m: f64,
    /// The footprint keeps this far from the map's walls too: the robot's
    /// tracking error, as the validator's `route_margin_m` (cell centres
    /// within it of a LETHAL or NO_INFORMATION cell of the map are blocked;
    /// a LiDAR mark on a wall's face already stands part of a cell off it),
    /// metres. At most `sensed_keepout_m`. Example: 0.05
    pub wall_margin_m: f64,
    /// A LiDAR mark this close to a LETHAL or unknown cell of the map is that
    /// wall (localization and range error put returns off a wall's face), not
    /// a sensed obstacle of its own, metres. Example: 0.15
    pub on_map_tolerance_m: f64,
}

impl Default for CostmapParams {
    fn default() -> Self {
        Self::for_footprint_width(0.6)
    }
}

impl CostmapParams {
    /// docs/design.md §4.14 defaults with the inscribed radius of a footprint `width_m` wide.
    pub fn for_footprint_width(width_m: f64) -> Self {
        CostmapParams {
            size_m: 10.0,
            resolution_m: 0.05,
            inflation_radius_m: 0.5,
            inscribed_radius_m: 0.5 * width_m,
            cost_scaling_factor: 3.0,
            obstacle_max_range_m: 5.0,
            clear_along_rays: true,
            unknown_is_lethal: true,
            sensed_keepout_m: 0.3,
            wall_margin_m: 0.05,
            on_map_tolerance_m: 0.15,
        }
    }

    /// Checks every field; the window may have at most [`MAX_CELLS_PER_SIDE`] cells a side.
    pub fn validate(&self) -> Result<(), CostmapError> {
        let positive = |name, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(CostmapError::InvalidParameter {
                    name,
                    value,
                    expected: "a finite value > 0",
                })
            }
        };
        let non_negative = |name, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                Err(CostmapError::InvalidParameter {
                    name,
                    value,
                    expected: "a finite value ≥ 0",
                })
            }
        };
        positive("resolution_m", self.resolution_m)?;
        positive("size_m", self.size_m)?;
        positive("obstacle_max_range_m", self.obstacle_max_range_m)?;
        non_negative("inflation_radius_m", self.inflation_radius_m)?;
        non_negative("inscribed_radius_m", self.inscribed_radius_m)?;
        non_negative("cost_scaling_factor", self.cost_scaling_factor)?;
        non_negative("sensed_keepout_m", self.sensed_keepout_m)?;
        non_negative("wall_margin_m", self.wall_margin_m)?;
        if self.wall_margin_m > self.sensed_keepout_m {
            return Err(CostmapError::InvalidParameter {
                name: "wall_margin_m",
                value: self.wall_margin_m,
                expected: "at most sensed_keepout_m",
            });
        }
        non_negative("on_map_tolerance_m", self.on_map_tolerance_m)?;
        let cells = (self.size_m / self.resolution_m).round();
        if !(1.0..=MAX_CELLS_PER_SIDE as f64).contains(&cells) {
            return Err(CostmapError::InvalidParameter {
                name: "size_m",
                value: self.size_m,
                expected: "between 1 and 4096 cells a side (size_m / resolution_m)",
            });
        }
        Ok(())
    }

    /// Cells per side of the window.
    pub(crate) fn cells_per_side(&self) -> usize {
        // Validated to lie in 1..=MAX_CELLS_PER_SIDE, so the cast is exact.
        (self.size_m / self.resolution_m).round() as usize
    }
}

/// Largest window side, cells (keeps the distance transform exact in f64).
pub const MAX_CELLS_PER_SIDE: usize = 4096;

/// A costmap that cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CostmapError {
    #[error("costmap parameter {name} = {value}: expected {expected}")]
    InvalidParameter {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
}
