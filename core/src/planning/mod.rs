//! Global planning (SPEC §4.8): the recorded route graph and mission plans built on it.

pub mod plan;
pub mod routes;
