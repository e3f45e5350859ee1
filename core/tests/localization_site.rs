//! Localization on the demo site (docs/design.md §4.7, §5): the robot is driven
//! along entrance → cardiology by a technician (pure pursuit on the ground
//! truth), with the simulator's odometry drift, while the stack's own
//! localization front estimates the pose from the sensor boundary alone.
//! Bar: position RMS ≤ 0.10 m indoors and ≤ 0.30 m outdoors, heading RMS ≤ 2°,
//! never LOST, no jump over 0.2 m within 2 m of a door.

use budde_core::config::validate::Validator;
use budde_core::run::{LocalizationReport, LocalizationRun, LocalizeConfig};
use budde_core::sim::{CrowdLevel, SimScenario, WorldConfig};
use budde_core::stack::SiteMaps;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn drive(seed: u64, crowd: CrowdLevel, max_distance_m: Option<f64>) -> LocalizationReport {
    let mut v = Validator::default();
    let b = v
        .load_mission(&root().join("missions/sites/niguarda/entrance-to-cardiology.toml"))
        .expect("the bundled mission is valid");
    let world = WorldConfig::load(b.site.world_path.as_ref().expect("world")).expect("world file");
    let maps = SiteMaps::new(b.site.map.clone(), b.site.localization_map.as_ref()).expect("maps");
    let config = LocalizeConfig {
        scenario: SimScenario {
            seed,
            crowd,
            ..SimScenario::default()
        },
        max_distance_m,
        ..LocalizeConfig::default()
    };
    let mut run = LocalizationRun::new(
        &b.mission,
        &b.site.graph,
        &maps,
        &world,
        &b.robot,
        &b.profile,
        b.site.site.gnss_datum,
        config,
    )
    .expect("localization run");
    let report = run.run();
    // Where the localizer was weakest (for diagnosis when the bar is missed).
    for t in run.ticks().iter().filter(|t| t.quality < 0.5) {
        eprintln!(
            "t {:6.1} s at ({:6.2}, {:6.2}) indoor {} quality {:.3} error {:.3} m match {:?} accepted {}",
            t.t_s,
            t.truth.x_m,
            t.truth.y_m,
            t.is_indoor,
            t.quality,
            t.position_error_m,
            t.match_score,
            t.is_match_accepted
        );
    }
    eprintln!(
        "{}",
        serde_json::to_string_pretty(&report).expect("report serialises")
    );
    report
}

#[test]
fn whole_route_entrance_to_cardiology_meets_the_bar() {
    let r = drive(1, CrowdLevel::Nominal, None);
    assert!(r.is_complete, "{}", r.end_reason);
    assert!(r.distance_m > 150.0, "drove {:.1} m", r.distance_m);
    assert!(r.indoor.ticks > 100 && r.outdoor.ticks > 100);
    assert!(r.indoor.rms_m <= 0.10, "indoor RMS {:.3} m", r.indoor.rms_m);
    assert!(
        r.outdoor.rms_m <= 0.30,
        "outdoor RMS {:.3} m",
        r.outdoor.rms_m
    );
    assert!(
        r.heading_rms_deg <= 2.0,
        "heading RMS {:.2}°",
        r.heading_rms_deg
    );
    assert_eq!(r.ticks_lost, 0, "min quality {:.3}", r.min_quality);
    assert!(r.ticks_near_doors > 0, "the route crosses doors");
    assert!(
        r.door_jump_max_m <= 0.2,
        "door jump {:.3} m",
        r.door_jump_max_m
    );
    assert!(r.meets_bar, "{:?}", r.failures);
}
