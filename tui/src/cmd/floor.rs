//! `budde sim floor --seed N --out DIR [--name NAME]`: generates a hospital
//! floor (docs/floor-generator.md) and writes its SLAM-style map, its
//! localization map, POIs, route hints and simulator world into DIR, then
//! says what it wrote. Exit 0 on success, 1 when a file cannot be written.

use budde_core::sim::floorgen::{FloorParams, generate};
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

pub fn run(seed: u64, out: &Path, name: &str) -> ExitCode {
    let start = Instant::now();
    let floor = generate(seed, &FloorParams::default());
    let generated_s = start.elapsed().as_secs_f64();
    let files = match floor.write(out, name) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    };
    let (w, h) = floor
        .layout
        .building
        .map_or((0.0, 0.0), |b| (b.max[0] - b.min[0], b.max[1] - b.min[1]));
    println!(
        "floor of seed {seed}: building {w:.2} × {h:.2} m, {} corridors, {} rooms, {} waiting areas, \
         {} automatic doors, map {} × {} cells at {} m (generated in {:.0} ms)",
        floor.layout.corridors.len(),
        floor.layout.rooms.len(),
        floor.layout.waiting_areas.len(),
        floor.doors.len(),
        floor.grid.width,
        floor.grid.height,
        floor.grid.resolution_m,
        generated_s * 1e3,
    );
    let names: Vec<&str> = floor.pois.iter().map(|p| p.name.as_str()).collect();
    println!(
        "{} POIs: {}; {} route hints",
        names.len(),
        names.join(", "),
        floor.route_hints.len()
    );
    for path in files.all() {
        let size = std::fs::metadata(path).map(|m| m.len()).unwrap_or(0);
        println!("wrote {} ({size} bytes)", path.display());
    }
    ExitCode::SUCCESS
}
