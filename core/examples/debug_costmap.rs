use budde_core::config::validate::Validator;
use budde_core::run::{DryRun, RunConfig};
use budde_core::sim::WorldConfig;
use budde_core::stack::SiteMaps;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let t_end: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(24.0);
    let mut v = Validator::default();
    let b = v.load_mission(std::path::Path::new("missions/sites/niguarda/entrance-to-cardiology.toml")).expect("mission");
    let world = WorldConfig::load(b.site.world_path.as_ref().unwrap()).unwrap();
    let maps = SiteMaps::new(b.site.map.clone(), b.site.localization_map.as_ref()).unwrap();
    let mut run = DryRun::new(&b.mission, &b.site.graph, &maps, Some(&world), &b.robot, &b.profile, b.site.site.gnss_datum, RunConfig::default()).unwrap();
    while run.step(&mut []) { if run.last_outputs().unwrap().t_s >= t_end { break; } }
    let pose = run.last_truth().unwrap().robot;
    println!("robot {:?}; doors {:?}", pose, run.last_truth().unwrap().doors_open);
    let cm = run.stack.costmap();
    for dy in (-30..=12).rev() {
        let mut line = String::new();
        for dx in -30..=30 {
            let p = budde_core::geom::Vec2::new(pose.x_m + dx as f64 * 0.1, pose.y_m + dy as f64 * 0.1);
            let c = cm.cost_at(p);
            line.push(match c { 0 => '.', 1..=127 => '-', 128..=252 => '+', 253 => 'i', 254 => '#', _ => '?' });
        }
        println!("{line}");
    }
}
