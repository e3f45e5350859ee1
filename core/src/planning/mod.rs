//! Global planning (docs/design.md §4.8): the recorded route graph and mission plans built on it;
//! local planning: the rolling costmap (§4.9) and the modified DWA (§4.10).

pub mod costmap;
pub mod dwa;
pub mod plan;
pub mod routes;
