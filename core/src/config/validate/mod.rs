//! `budde validate`: schema, references, reachability, route
//! clearance, profile against robot limits, and warnings for suspicious values.
//! Every finding is a [`Diagnostic`] with file, line and column.

mod clearance;
mod hardware;
pub mod limits;
pub mod poi;
mod robot;
mod site;

pub use clearance::{
    CellProblem, ClearanceViolation, EdgeGap, GAP_STEP_M, check_edge, check_pose, narrowest_gap,
};
pub use site::EdgeGapRow;
pub use site::LoadedSite;

use crate::config::diagnostic::{Diagnostic, nearest};
use crate::config::paths::{PathError, project_root_of, resolve};
use crate::config::{ConfigKind, HardwareFile, Mission, Profile, Robot, Source};
use crate::planning::plan::{MissionPlan, PlanError};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A mission with everything it names, loaded and checked.
#[derive(Debug, Clone)]
pub struct MissionBundle {
    pub mission: Mission,
    pub mission_src: Source,
    pub site: Arc<LoadedSite>,
    pub robot: Arc<Robot>,
    pub profile: Arc<Profile>,
}

/// What validation found.
#[derive(Debug, Default)]
pub struct Report {
    pub diagnostics: Vec<Diagnostic>,
    /// Every file read, in the order first read.
    pub files: Vec<PathBuf>,
    /// Each checked edge's narrowest gap, by route graph and edge id.
    pub gaps: Vec<EdgeGapRow>,
}

impl Report {
    pub fn error_count(&self) -> usize {
        self.diagnostics.iter().filter(|d| d.is_error()).count()
    }

    pub fn warning_count(&self) -> usize {
        self.diagnostics.len() - self.error_count()
    }
}

/// Validates files and folders (folders: every `*.toml` below them, sorted).
pub fn validate_paths(paths: &[PathBuf]) -> Report {
    validate_paths_with(paths, &mut |_: &Source| None)
}

/// A checker for a kind of file this crate does not own (the recorder's
/// teleop scripts): given a file whose `#:schema` line names another schema,
/// it returns that file's diagnostics, or `None` when it is not its kind.
pub type ExtraKind<'a> = dyn FnMut(&Source) -> Option<Vec<Diagnostic>> + 'a;

/// [`validate_paths`] with a checker for the kinds another crate owns.
pub fn validate_paths_with(paths: &[PathBuf], extra: &mut ExtraKind<'_>) -> Report {
    let mut v = Validator::default();
    for p in paths {
        if p.is_dir() {
            for f in toml_files(p) {
                v.file_with(&f, extra);
            }
        } else {
            v.file_with(p, extra);
        }
    }
    v.finish()
}

/// Every `*.toml` below `dir`, sorted (so results never depend on the file system's order).
pub fn toml_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "toml") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The robot files of a `missions/robots/` folder: its `*.toml` files
/// (sorted) but the hardware files that sit beside them.
pub fn robot_files(dir: &Path) -> Vec<PathBuf> {
    toml_files(dir)
        .into_iter()
        .filter(|p| is_robot_file(p))
        .collect()
}

/// Whether a file is a robot file, by the rules of [`ConfigKind::detect`];
/// an unreadable file counts as one, so that reading it reports why.
pub fn is_robot_file(path: &Path) -> bool {
    Source::read(path).map_or(true, |src| {
        ConfigKind::detect(&src.path, &src.text) == Some(ConfigKind::Robot)
    })
}

/// Loads each file once, caches what missions share (sites, robots, profiles)
/// and reports each file's own findings once.
#[derive(Default)]
pub struct Validator {
    diagnostics: Vec<Diagnostic>,
    seen: BTreeSet<(PathBuf, usize, usize, String, String)>,
    files: Vec<PathBuf>,
    robots: BTreeMap<PathBuf, Option<Arc<Robot>>>,
    hardware: BTreeMap<PathBuf, Option<Arc<HardwareFile>>>,
    profiles: BTreeMap<PathBuf, Option<Arc<Profile>>>,
    sites: BTreeMap<PathBuf, Option<Arc<LoadedSite>>>,
    clearance_done: BTreeSet<(PathBuf, PathBuf)>,
    gaps: Vec<EdgeGapRow>,
}

impl std::fmt::Debug for Validator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Validator")
            .field("files", &self.files)
            .finish_non_exhaustive()
    }
}

impl Validator {
    pub fn finish(self) -> Report {
        let mut diagnostics = self.diagnostics;
        diagnostics.sort_by(|a, b| {
            (&a.file, a.line, a.column, &a.code).cmp(&(&b.file, b.line, b.column, &b.code))
        });
        let mut gaps = self.gaps;
        gaps.sort_by(|a, b| (&a.routes, a.edge_id).cmp(&(&b.routes, b.edge_id)));
        gaps.dedup_by(|a, b| a.routes == b.routes && a.edge_id == b.edge_id);
        Report {
            diagnostics,
            files: self.files,
            gaps,
        }
    }

    pub(crate) fn push(&mut self, d: Diagnostic) {
        let key = (
            d.file.clone(),
            d.line,
            d.column,
            d.code.clone(),
            d.message.clone(),
        );
        if self.seen.insert(key) {
            self.diagnostics.push(d);
        }
    }

    fn read(&mut self, path: &Path) -> Option<Source> {
        let path = crate::config::paths::normalise(&absolute(path));
        if !self.files.contains(&path) {
            self.files.push(path.clone());
        }
        match Source::read(&path) {
            Ok(s) => Some(s),
            Err(d) => {
                self.push(d);
                None
            }
        }
    }

    /// Validates one file of any kind.
    pub fn file(&mut self, path: &Path) {
        self.file_with(path, &mut |_: &Source| None);
    }

    /// Validates one file of any kind, asking `extra` about kinds another
    /// crate owns. A map's YAML and a route graph named directly are checked
    /// as what they are.
    pub fn file_with(&mut self, path: &Path, extra: &mut ExtraKind<'_>) {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if ext.eq_ignore_ascii_case("yaml") || ext.eq_ignore_ascii_case("yml") {
            return self.map_yaml(path);
        }
        if ext.eq_ignore_ascii_case("geojson") {
            return self.routes_file(path);
        }
        let Some(src) = self.read(path) else { return };
        if let Some(found) = extra(&src) {
            found.into_iter().for_each(|d| self.push(d));
            return;
        }
        match ConfigKind::detect(&src.path, &src.text) {
            Some(ConfigKind::Mission) => self.mission(src),
            Some(ConfigKind::Profile) => {
                self.profile(&src.path.clone());
            }
            Some(ConfigKind::Robot) => {
                self.robot(&src.path.clone());
            }
            Some(ConfigKind::Hardware) => {
                self.hardware(&src.path.clone());
            }
            Some(ConfigKind::Site) => self.site_alone(&src.path.clone()),
            Some(ConfigKind::World) => site::check_world_file(self, &src),
            None => self.push(
                Diagnostic::error(&src.path, "config::unknown-kind", "cannot tell what kind of file this is")
                    .with_help("start it with a `#:schema …/mission.schema.json` (or profile, robot, hardware, site) line"),
            ),
        }
    }

    pub fn robot(&mut self, path: &Path) -> Option<Arc<Robot>> {
        let key = crate::config::paths::normalise(&absolute(path));
        if let Some(r) = self.robots.get(&key) {
            return r.clone();
        }
        let loaded = self.read(&key).and_then(|src| match src.parse::<Robot>() {
            Ok(r) => {
                let mut out = Vec::new();
                robot::check_robot(&src, &r, &mut out);
                let ok = !out.iter().any(Diagnostic::is_error);
                out.into_iter().for_each(|d| self.push(d));
                ok.then(|| Arc::new(r))
            }
            Err(d) => {
                self.push(d);
                None
            }
        });
        self.robots.insert(key, loaded.clone());
        loaded
    }

    pub fn profile(&mut self, path: &Path) -> Option<(Arc<Profile>, Source)> {
        let key = crate::config::paths::normalise(&absolute(path));
        let src = self.read(&key)?;
        if let Some(p) = self.profiles.get(&key) {
            return p.clone().map(|p| (p, src));
        }
        let loaded = match src.parse::<Profile>() {
            Ok(p) => {
                let mut out = Vec::new();
                limits::check_profile(&src, &p, &mut out);
                let ok = !out.iter().any(Diagnostic::is_error);
                out.into_iter().for_each(|d| self.push(d));
                ok.then(|| Arc::new(p))
            }
            Err(d) => {
                self.push(d);
                None
            }
        };
        self.profiles.insert(key, loaded.clone());
        loaded.map(|p| (p, src))
    }

    pub fn site(&mut self, path: &Path) -> Option<Arc<LoadedSite>> {
        let key = crate::config::paths::normalise(&absolute(path));
        if let Some(s) = self.sites.get(&key) {
            return s.clone();
        }
        let loaded = self
            .read(&key)
            .and_then(|src| site::load_site(self, src))
            .map(Arc::new);
        self.sites.insert(key, loaded.clone());
        loaded
    }

    /// A site named on its own: its files, and the clearance of every edge
    /// for each robot of the project (`missions/robots/*.toml` but the
    /// hardware files beside them), so a route through a wall is found
    /// before a mission uses it.
    fn site_alone(&mut self, path: &Path) {
        let Some(site) = self.site(path) else { return };
        let robots_dir = project_root_of(&site.src.path)
            .join("missions")
            .join("robots");
        let robots = robot_files(&robots_dir);
        if robots.is_empty() {
            self.push(
                Diagnostic::warning(
                    &site.src.path,
                    "site::no-robot",
                    format!(
                        "no robot file in {}: the route clearance was not checked",
                        robots_dir.display()
                    ),
                )
                .with_help(
                    "validate a mission of this site, or add the robot file under missions/robots/",
                ),
            );
        }
        for robot_path in robots {
            if let Some(robot) = self.robot(&robot_path) {
                self.clearance(&site, &robot, &robot_path);
            }
        }
    }

    /// A map's YAML named on its own: loaded as the map server would.
    fn map_yaml(&mut self, path: &Path) {
        let Some(src) = self.read(path) else { return };
        if let Err(e) = crate::map::load_map(&src.path) {
            self.push(site::map_error_alone(&e, &src));
        }
    }

    /// A route graph named on its own: parsed with its warnings; its
    /// clearance needs the site's map, so a `site.toml` beside it naming it
    /// is validated too.
    fn routes_file(&mut self, path: &Path) {
        let Some(src) = self.read(path) else { return };
        match crate::planning::routes::RouteGraph::from_str(
            &src.text,
            &src.path.display().to_string(),
        ) {
            Ok(g) => {
                for w in g.warnings() {
                    self.push(site::route_error(w, &src));
                }
            }
            Err(e) => return self.push(site::route_error(&e, &src)),
        }
        let site_toml = src.path.with_file_name("site.toml");
        if site_toml.is_file() {
            self.site_alone(&site_toml);
        }
    }

    /// Resolves a path written at `key` of `src`, reporting what is wrong with it.
    fn reference(&mut self, src: &Source, key: &str, written: &str) -> Option<PathBuf> {
        let root = project_root_of(&src.path);
        match resolve(&src.path, written, &root) {
            Ok(p) => Some(p),
            Err(e @ PathError::OutsideProject { .. }) => {
                self.push(
                    src.error_at(key, "ref::outside-project", e.to_string())
                        .with_help("paths inside a file are relative to it and must stay inside the project"),
                );
                None
            }
            Err(e @ PathError::Missing { .. }) => {
                self.push(
                    src.error_at(key, "ref::missing-file", e.to_string())
                        .with_help("paths are relative to the file that names them"),
                );
                None
            }
        }
    }

    fn mission(&mut self, src: Source) {
        let _ = self.mission_bundle(src);
    }

    /// Loads and checks a mission and everything it names; the bundle is
    /// returned only when none of it has an error.
    pub fn load_mission(&mut self, path: &Path) -> Option<MissionBundle> {
        let src = self.read(path)?;
        let errors_before = self.diagnostics.iter().filter(|d| d.is_error()).count();
        let bundle = self.mission_bundle(src)?;
        let errors_after = self.diagnostics.iter().filter(|d| d.is_error()).count();
        (errors_after == errors_before).then_some(bundle)
    }

    fn mission_bundle(&mut self, src: Source) -> Option<MissionBundle> {
        let m: Mission = match src.parse() {
            Ok(m) => m,
            Err(d) => {
                self.push(d);
                return None;
            }
        };
        let mut found = Vec::new();
        limits::check_rules(&src, ConfigKind::Mission, &m, &mut found);
        found.into_iter().for_each(|d| self.push(d));
        for (i, stop) in m.stops.iter().enumerate() {
            for (j, cue) in stop.cues.iter().enumerate() {
                let at = format!("stops.{i}.cues.{j}");
                match (cue.when, cue.distance_m) {
                    (crate::config::CueWhen::OnApproach, None) => self.push(
                        src.error_at(
                            &at,
                            "mission::cue-distance",
                            "an `on_approach` cue needs `distance_m`",
                        )
                        .with_help("e.g. distance_m = 10.0"),
                    ),
                    (crate::config::CueWhen::OnApproach, Some(d))
                        if !(d.is_finite() && d > 0.0) =>
                    {
                        self.push(src.error_at(
                            &format!("{at}.distance_m"),
                            "value::not-positive",
                            format!("`distance_m` must be a positive number, found {d}"),
                        ));
                    }
                    (
                        crate::config::CueWhen::OnStart | crate::config::CueWhen::OnArrival,
                        Some(_),
                    ) => {
                        self.push(src.warning_at(
                            &format!("{at}.distance_m"),
                            "mission::cue-distance-ignored",
                            "`distance_m` only applies to `on_approach` cues",
                        ));
                    }
                    _ => {}
                }
                if cue.text.trim().is_empty() {
                    self.push(src.warning_at(
                        &format!("{at}.text"),
                        "mission::cue-empty",
                        "this cue says nothing",
                    ));
                }
            }
        }
        let site = self
            .reference(&src, "site", &m.site)
            .and_then(|p| self.site(&p));
        let robot_path = self.reference(&src, "robot", &m.robot);
        let robot = robot_path.as_ref().and_then(|p| self.robot(p));
        let profile = self
            .reference(&src, "profile", &m.profile)
            .and_then(|p| self.profile(&p));
        if let (Some((p, psrc)), Some(r)) = (&profile, &robot) {
            let mut out = Vec::new();
            limits::check_profile_against_robot(psrc, p, r, &mut out);
            out.into_iter().for_each(|d| self.push(d));
        }
        let site = site?;
        if let (Some(r), Some(rp)) = (&robot, &robot_path) {
            self.clearance(&site, r, rp);
        }
        self.stops_and_legs(&src, &m, &site);
        if let (Some(r), Some((p, _))) = (&robot, &profile) {
            self.start_room(&src, &m, &site, r, p);
        }
        Some(MissionBundle {
            mission: m,
            mission_src: src,
            site,
            robot: robot?,
            profile: profile?.0,
        })
    }

    fn clearance(&mut self, site: &LoadedSite, robot: &Robot, robot_path: &Path) {
        if !self
            .clearance_done
            .insert((site.src.path.clone(), robot_path.to_path_buf()))
        {
            return;
        }
        let mut out = Vec::new();
        site::check_clearance(site, robot, &mut out, &mut self.gaps);
        out.into_iter().for_each(|d| self.push(d));
    }

    fn stops_and_legs(&mut self, src: &Source, m: &Mission, site: &LoadedSite) {
        let names: Vec<String> = site.graph.poi_names().map(|(n, _)| n.to_string()).collect();
        let mut known = true;
        let pois = std::iter::once(("start".to_string(), &m.start)).chain(
            m.stops
                .iter()
                .enumerate()
                .map(|(i, s)| (format!("stops.{i}.poi"), &s.poi)),
        );
        for (key, poi) in pois {
            if !names.iter().any(|n| n == poi) {
                known = false;
                let help = match nearest(poi, names.iter().map(String::as_str)) {
                    Some(n) => format!("did you mean `{n}`?"),
                    None => format!("POIs of site `{}`: {}", site.site.name, names.join(", ")),
                };
                self.push(
                    src.error_at(
                        &key,
                        "mission::unknown-poi",
                        format!("`{poi}` is not a POI of site `{}`", site.site.name),
                    )
                    .with_help(help),
                );
            }
        }
        if !known || m.stops.is_empty() {
            return;
        }
        // A stop where the robot already is makes a leg of no length.
        let mut here = (m.start.as_str(), "the mission's start");
        let mut still = false;
        for (i, s) in m.stops.iter().enumerate() {
            if s.poi == here.0 {
                still = true;
                self.push(
                    src.error_at(
                        &format!("stops.{i}.poi"),
                        "mission::stop-where-it-is",
                        format!(
                            "stop {} is `{}`, where the robot already is ({})",
                            i + 1,
                            s.poi,
                            here.1
                        ),
                    )
                    .with_help("remove the stop, or stop at another POI in between"),
                );
            }
            here = (s.poi.as_str(), "the stop before");
        }
        if still {
            return;
        }
        let stops: Vec<&str> = m.stops.iter().map(|s| s.poi.as_str()).collect();
        if let Err(PlanError::Unreachable {
            leg,
            from,
            to,
            reachable,
        }) = MissionPlan::build(&site.graph, &m.start, &stops)
        {
            let key = format!("stops.{leg}.poi");
            let shown = if reachable.is_empty() {
                "none".to_string()
            } else {
                reachable.join(", ")
            };
            self.push(
                src.error_at(
                    &key,
                    "mission::unreachable",
                    format!("leg {} ({from} → {to}) has no path in the directed route graph", leg + 1),
                )
                .with_help(format!(
                    "edges are one-way: record the missing direction, or stop at a POI reachable from `{from}`: {shown}"
                )),
            );
        }
    }
}

impl Validator {
    /// The mission's start: the robot's footprint free at the start POI and
    /// room for the user d0 behind it, along the start pose's heading (the
    /// POI's own, else the plan's first: where the simulator and the robot's
    /// technician put the user).
    fn start_room(
        &mut self,
        src: &Source,
        m: &Mission,
        site: &LoadedSite,
        robot: &Robot,
        profile: &Profile,
    ) {
        let Ok((_, start)) = crate::stack::mission_plan(m, &site.graph) else {
            return;
        };
        // Sizes out of range are reported by the rules; not swept.
        use crate::config::rules::{D0_MAX_M, sweepable_sizes};
        if !(sweepable_sizes(
            robot.footprint.length_m,
            robot.footprint.width_m,
            site.site.route_margin_m,
        ) && (0.0..=D0_MAX_M).contains(&profile.d0_m))
        {
            return;
        }
        let rule = poi::PoiRule {
            length_m: robot.footprint.length_m,
            width_m: robot.footprint.width_m,
            margin_m: site.site.route_margin_m,
            d0_m: profile.d0_m,
        };
        let (at, heading) = (start.position(), start.yaw_rad);
        let Err(problem) = poi::check_poi(&site.map, at, Some(heading), &rule) else {
            return;
        };
        let site_dir = site
            .src
            .path
            .parent()
            .map_or_else(|| "maps/<site>".to_string(), |d| d.display().to_string());
        let help = match poi::nearest_fit(&site.map, at, Some(heading), &rule, 3.0) {
            Some((p, _)) => format!(
                "move the POI to ({:.2}, {:.2}) m, {:.2} m away (`budde site poi {site_dir} move {} --at {:.2},{:.2}`), then re-record the edges that leave it",
                p.x,
                p.y,
                (p - at).norm(),
                m.start,
                p.x,
                p.y
            ),
            None => "place the start POI where the robot has open floor behind it for the user"
                .to_string(),
        };
        self.push(
            src.error_at(
                "start",
                "mission::start-room",
                format!(
                    "the mission cannot start at `{}` with d0 = {:.2} m: {problem}",
                    m.start, profile.d0_m
                ),
            )
            .with_help(help),
        );
    }
}

fn absolute(p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir().map_or_else(|_| p.to_path_buf(), |c| c.join(p))
    }
}
