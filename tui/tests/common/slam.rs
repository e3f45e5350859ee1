//! A small SLAM-style map written by the tests (a corridor and a room behind
//! a 1.0 m door, negative origin, unknown outside), and a project folder
//! around it: the repository's robots and profiles, `maps/`, the map in `slam/`.

use std::path::Path;

pub const RES_M: f64 = 0.05;
pub const ORIGIN: (f64, f64) = (-2.0, -3.0);

/// A 24 × 14 m SLAM-style map: unknown outside, 0.1 m walls, a 3 m wide
/// corridor along y ∈ [0, 3] from x = 0 to 20, and a 5 × 5 m room above it
/// (y ∈ [3.1, 8.1], x ∈ [10, 15]) behind a 1.0 m door at x ∈ [12, 13].
/// Written as `dir/clinic.yaml` + `dir/clinic.pgm`.
pub fn write_slam_map(dir: &Path) {
    let (w, h) = (480usize, 280usize);
    let mut px = vec![205u8; w * h]; // unknown
    let cell = |x_m: f64, y_m: f64| {
        (
            ((x_m - ORIGIN.0) / RES_M).floor() as isize,
            ((y_m - ORIGIN.1) / RES_M).floor() as isize,
        )
    };
    let mut fill = |x0: f64, y0: f64, x1: f64, y1: f64, v: u8| {
        let (cx0, cy0) = cell(x0, y0);
        let (cx1, cy1) = cell(x1, y1);
        for cy in cy0..cy1 {
            for cx in cx0..cx1 {
                // PGM rows top first.
                let row = h as isize - 1 - cy;
                px[row as usize * w + cx as usize] = v;
            }
        }
    };
    // Walls (occupied) around corridor and room, then the free insides.
    fill(-0.1, -0.1, 20.1, 3.1, 0);
    fill(9.9, 3.0, 15.1, 8.2, 0);
    fill(0.0, 0.0, 20.0, 3.0, 254);
    fill(10.0, 3.1, 15.0, 8.1, 254);
    fill(12.0, 2.9, 13.0, 3.2, 254); // the door
    let mut bytes =
        format!("P5\n# CREATOR: map_saver {RES_M:.3} m/pix\n{w} {h}\n255\n").into_bytes();
    bytes.extend_from_slice(&px);
    std::fs::create_dir_all(dir).expect("mkdir");
    std::fs::write(dir.join("clinic.pgm"), bytes).expect("pgm");
    std::fs::write(
        dir.join("clinic.yaml"),
        format!(
            "image: clinic.pgm\nmode: trinary\nresolution: {RES_M}\norigin: [{}, {}, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.25\n",
            ORIGIN.0, ORIGIN.1
        ),
    )
    .expect("yaml");
}

/// A fresh project: `missions/robots` and `missions/profiles` copied from
/// the repository, empty `maps/` and `schemas/`, the map in `slam/`.
pub fn slam_project() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().expect("tempdir");
    for sub in ["robots", "profiles"] {
        let to = tmp.path().join("missions").join(sub);
        std::fs::create_dir_all(&to).expect("mkdir");
        for e in std::fs::read_dir(super::root().join("missions").join(sub))
            .expect("read")
            .flatten()
        {
            std::fs::copy(e.path(), to.join(e.file_name())).expect("copy");
        }
    }
    std::fs::create_dir_all(tmp.path().join("maps")).expect("maps");
    std::fs::create_dir_all(tmp.path().join("schemas")).expect("schemas");
    write_slam_map(&tmp.path().join("slam"));
    tmp
}

/// `maps/clinic` in `project` made from the map by the library behind
/// `budde site new`, with the POIs `entrance` (2.5, 1.5) facing east and
/// `radiology` (12.5, 6.0) in the room facing the door, as `site poi add`
/// writes them.
pub fn clinic_site(project: &Path) -> std::path::PathBuf {
    use budde_core::geom::Vec2;
    use budde_tui::setup::new_site::create_site;
    use budde_tui::setup::poi::{Hints, add_poi, load_site, project_d0_m, robot_rule};
    let dir = project.join("maps/clinic");
    create_site(&dir, &project.join("slam/clinic.yaml"), None).expect("site new");
    let d0_m = project_d0_m(&project.join("missions/profiles"));
    for (name, at, yaw_deg) in [
        ("entrance", Vec2::new(2.5, 1.5), 0.0_f64),
        ("radiology", Vec2::new(12.5, 6.0), -90.0),
    ] {
        let files = load_site(&dir).expect("site");
        let rule =
            robot_rule(&project.join("missions/robots/yape.toml"), d0_m, &files).expect("rule");
        add_poi(
            &files,
            &rule,
            name,
            at,
            Some(yaw_deg.to_radians()),
            Hints::Tui,
        )
        .expect(name);
    }
    dir
}

/// An app on `site` driving the simulator (guided recordings), recordings
/// stamped with [`super::RECORDED_AT`].
pub fn sim_app(project: &Path, site: &Path) -> budde_tui::app::App {
    let mut launcher =
        budde_tui::app::sim_launcher::SimLauncher::new(site, &project.join("missions"));
    launcher.recorded_at = Some(super::RECORDED_AT.into());
    budde_tui::app::App::new(site, &project.join("missions"), Box::new(launcher))
}

/// An app on `site` with the scripted launcher (no simulator).
pub fn replay_app(project: &Path, site: &Path) -> budde_tui::app::App {
    budde_tui::app::App::new(
        site,
        &project.join("missions"),
        Box::new(budde_tui::app::source::ReplayLauncher {
            frames: Vec::new(),
            recorded_at: super::RECORDED_AT.into(),
        }),
    )
}
