//! Shared by the demo-site benchmarks (`stack_tick`, `dry_run`): the bundled
//! mission entrance → cardiology loaded as `budde run` loads it, and this
//! thread's CPU time (the machine is shared, so wall time overstates).

use std::path::PathBuf;
use std::time::Duration;

use budde_core::config::validate::Validator;
use budde_core::run::{DryRun, RunConfig};
use budde_core::sim::{CrowdLevel, SimScenario, WorldConfig};
use budde_core::stack::SiteMaps;

/// A dry run of entrance → cardiology with the LiDAR simulated; `None` when
/// the bundled files cannot be loaded (the benchmark then says so).
pub fn dry_run(seed: u64, crowd: CrowdLevel) -> Option<DryRun> {
    // The project root above the bench's crate (core/ or core/onboard/).
    let root: PathBuf = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .find(|d| d.join("missions").is_dir())?
        .to_path_buf();
    let mut v = Validator::default();
    let b = v.load_mission(&root.join("missions/sites/niguarda/entrance-to-cardiology.toml"))?;
    let world = WorldConfig::load(b.site.world_path.as_ref()?).ok()?;
    let maps = SiteMaps::new(b.site.map.clone(), b.site.localization_map.as_ref()).ok()?;
    let config = RunConfig {
        scenario: SimScenario {
            seed,
            crowd,
            ..SimScenario::default()
        },
        lidar: true,
        ..RunConfig::default()
    };
    DryRun::new(
        &b.mission,
        &b.site.graph,
        &maps,
        Some(&world),
        &b.robot,
        &b.profile,
        b.site.site.gnss_datum,
        config,
    )
    .ok()
}

/// This thread's time on a CPU, from `/proc/thread-self/schedstat` (Linux);
/// `None` elsewhere.
#[allow(dead_code)] // included by several benches; not all of them read CPU time
pub fn thread_cpu_time() -> Option<Duration> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(Duration::from_nanos(ns))
}
