//! The site the TUI works on: its map (with the occupancy pyramid drawn by
//! the map view), its route graph and where they live, loaded through the
//! validator so the TUI reads files exactly as `budde validate` does.

use super::map_view::OccupancyPyramid;
use budde_core::config::validate::Validator;
use budde_core::config::{Mission, Source};
use budde_core::geom::Vec2;
use budde_core::map::{MapMeta, OccupancyGrid};
use budde_core::planning::plan::MissionPlan;
use budde_core::planning::routes::RouteGraph;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// A loaded site.
#[derive(Debug, Clone)]
pub struct SiteData {
    pub name: String,
    pub routes_path: PathBuf,
    pub map: OccupancyGrid,
    pub pyramid: OccupancyPyramid,
    pub graph: RouteGraph,
    /// SHA-256 of the map image, written on recorded edges.
    pub map_sha256: String,
}

impl SiteData {
    /// Loads `site_dir/site.toml`; the error says where to look.
    pub fn load(site_dir: &Path) -> Result<Self, String> {
        let mut v = Validator::default();
        let site = v.site(&site_dir.join("site.toml")).ok_or_else(|| {
            format!(
                "the site in {} does not load: see its diagnostics",
                site_dir.display()
            )
        })?;
        let map_sha256 = budde_core::limits::read_to_string_bounded(
            &site.map_path,
            budde_core::limits::MAX_CONFIG_BYTES,
        )
        .ok()
        .and_then(|text| MapMeta::parse(&text, &site.map_path).ok())
        .and_then(|meta| {
            budde_core::limits::read_bounded(
                &meta.image_path(&site.map_path),
                budde_core::limits::MAX_IMAGE_BYTES,
            )
            .ok()
        })
        .map(|png| format!("{:x}", Sha256::digest(&png)))
        .unwrap_or_default();
        Ok(Self {
            name: site.site.name.clone(),
            routes_path: site.routes_src.path.clone(),
            pyramid: OccupancyPyramid::new(&site.map),
            map: site.map.clone(),
            graph: site.graph.clone(),
            map_sha256,
        })
    }

    /// Reloads the route graph after a recording changed it.
    pub fn reload_graph(&mut self) -> Result<(), String> {
        self.graph = RouteGraph::load(&self.routes_path).map_err(|e| e.to_string())?;
        Ok(())
    }

    /// The planned path of a mission file on this site's graph.
    pub fn plan_for(&self, mission: &Path) -> Result<Vec<Vec2>, String> {
        let src = Source::read(mission).map_err(|d| d.message)?;
        let m: Mission = src.parse().map_err(|d| d.message)?;
        let stops: Vec<&str> = m.stops.iter().map(|s| s.poi.as_str()).collect();
        MissionPlan::build(&self.graph, &m.start, &stops)
            .map(|p| p.polyline)
            .map_err(|e| e.to_string())
    }

    /// POI names, sorted.
    pub fn poi_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.graph.poi_names().map(|(n, _)| n.to_string()).collect();
        names.sort();
        names
    }
}
