//! Modified DWA (SPEC §4.10).
