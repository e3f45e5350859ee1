//! Perception (docs/design.md §4.5): the RS16 packet driver, the range image and the
//! pipeline after Bogoslavskyi & Stachniss — hole repair, ground removal in a
//! gravity-aligned frame, β-criterion segmentation, oriented boxes and the
//! human-size filter — plus the `perceive` file format and a test-scene ray caster.

pub mod boxes;
pub mod columns;
pub mod file_io;
pub mod ground;
pub mod params;
pub mod pipeline;
pub mod range_image;
pub mod rs16;
pub mod segment;
pub mod testscene;

pub use boxes::OrientedBox;
pub use file_io::{
    ClusterReport, PerceiveFileError, PerceiveReport, StageTimings, load_range_image,
    load_range_image_noting, perceive_with_timings,
};
pub use params::{PerceptionParams, PerceptionParamsError};
pub use pipeline::{Cluster, Perception, PerceptionOutput};
pub use range_image::{RangeImage, RangeImageError};
