//! Record mode (docs/design.md §3 "Route graph", §4.8): teach a route
//! by driving. The robot is teleoperated with the keys through a
//! [`TeleopSource`] (in `budde tui`: the simulated robot, localized from its
//! sensors); every localized pose it reports goes into a journaled
//! [`RecordingSession`] (the growing edge is drawn live); `Enter` finishes
//! and commits through [`RouteStore::commit_edge`], asking before it
//! replaces edges; `u` undoes the last commit; a journal left by a cut-off
//! recording is offered for recovery on entry. `p` on the start POI opens a
//! guided recording instead (`super::guided`).

use super::map_view::{MapScene, MapView, Overlay};
use super::source::TeleopSource;
use super::{App, Mode, Popup};
use crate::app::keys::Command;
use budde_core::geom::{Pose2, Vec2};
use budde_recorder::route::{
    CommitOutcome, EndPoint, RecordedRoute, RecorderParams, RecordingSession, RouteStore,
    StartPoint, journal_path_for,
};
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::text::Line;
use ratatui::widgets::{Block, List, ListItem, ListState, Paragraph, StatefulWidget, Widget, Wrap};

/// Teleop steps per second (the stack's 10 Hz tick).
pub const TELEOP_RATE_HZ: f64 = 10.0;
/// One teleop step, s.
pub const TELEOP_DT_S: f64 = 1.0 / TELEOP_RATE_HZ;
/// One press of ↑/↓, m/s.
pub const SPEED_STEP_MPS: f64 = 0.1;
/// Teleop speed limits: up to the profiles' usual cap forwards, slowly backwards.
pub const SPEED_MAX_MPS: f64 = 1.2;
pub const SPEED_MIN_MPS: f64 = -0.3;
/// One press of ←/→, rad/s; turn rates are limited to ±1 rad/s.
pub const TURN_STEP_RPS: f64 = 0.1;
pub const TURN_MAX_RPS: f64 = 1.0;
/// Width of the record map, m (it follows the robot).
const RECORD_VIEW_WIDTH_M: f64 = 30.0;

/// Record mode's state.
#[derive(Default)]
pub struct RecordState {
    pub pick_selected: usize,
    pub start_poi: Option<String>,
    pub v_mps: f64,
    pub omega_rps: f64,
    pub pose: Option<Pose2>,
    pub end_name: Option<String>,
    pub two_way: bool,
    /// What happened last (shown in the side panel).
    pub message: String,
    session: Option<RecordingSession>,
    store: Option<RouteStore>,
    teleop: Option<Box<dyn TeleopSource>>,
    /// A finished recording not yet committed (waiting for y/n, or a failed write).
    pending: Option<RecordedRoute>,
}

impl std::fmt::Debug for RecordState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RecordState")
            .field("start_poi", &self.start_poi)
            .field("pose", &self.pose)
            .field("end_name", &self.end_name)
            .finish_non_exhaustive()
    }
}

impl RecordState {
    /// Whether a recording is in progress (the teleop keys are live).
    pub fn is_driving(&self) -> bool {
        self.session.is_some()
    }

    /// The accepted poses so far: the growing edge.
    pub fn trail(&self) -> Vec<Vec2> {
        self.session.as_ref().map_or_else(Vec::new, |s| {
            s.accepted_poses()
                .iter()
                .map(|p| p.pose.position())
                .collect()
        })
    }

    /// Forgets the open routes file: it was changed by another writer (the
    /// POI editor), and the store's copy of the graph must not be written back.
    pub(super) fn close_store(&mut self) {
        self.store = None;
    }

    fn clear_drive(&mut self) {
        self.session = None;
        self.teleop = None;
        self.pending = None;
        self.v_mps = 0.0;
        self.omega_rps = 0.0;
        self.end_name = None;
        self.two_way = false;
    }
}

fn step(value: f64, by: f64, min: f64, max: f64) -> f64 {
    // Rounded to the step so repeated presses land on 0.1, 0.2, … exactly as shown.
    (((value + by) / by.abs()).round() * by.abs()).clamp(min, max)
}

impl App {
    pub(super) fn enter_record(&mut self) {
        let Some(site) = &self.site else {
            self.status = "no site loaded: recording needs its map and routes".into();
            return;
        };
        self.mode = Mode::Record;
        if journal_path_for(&site.routes_path).exists() {
            self.popup = Some(Popup::RecoverJournal);
        }
    }

    pub(super) fn answer_recovery(&mut self, yes: bool) {
        let Some(site) = &self.site else { return };
        let journal = journal_path_for(&site.routes_path);
        if !yes {
            self.record.message = match std::fs::remove_file(&journal) {
                Ok(()) => "the cut-off recording was discarded".into(),
                Err(e) => format!("cannot remove the journal: {e}"),
            };
            return;
        }
        match RecordingSession::recover(&journal) {
            Ok(Some(session)) => {
                let last = session.accepted_poses().last().map(|p| (p.t_s, p.pose));
                let (t0_s, pose) = last.unwrap_or((0.0, Pose2::default()));
                self.record.message = format!(
                    "recovered {} poses from the journal",
                    session.accepted_poses().len()
                );
                match self.launcher.start_teleop(pose, t0_s) {
                    Ok(t) => self.record.teleop = Some(t),
                    Err(e) => {
                        self.record.message = format!("cannot drive the robot: {e}");
                        return;
                    }
                }
                self.record.pose = Some(pose);
                self.record.session = Some(session);
                self.record.start_poi = Some("(recovered)".into());
                self.open_store();
            }
            Ok(None) => self.record.message = "the journal is gone".into(),
            Err(e) => self.record.message = format!("cannot recover: {e}"),
        }
    }

    pub(super) fn open_store(&mut self) {
        if self.record.store.is_some() {
            return;
        }
        let Some(site) = &self.site else { return };
        match RouteStore::open(&site.routes_path) {
            Ok(s) => self.record.store = Some(s),
            Err(e) => self.record.message = format!("cannot open the routes file: {e}"),
        }
    }

    pub(super) fn record_command(&mut self, c: Command) {
        let r = &mut self.record;
        if !r.is_driving() {
            let pois = self
                .site
                .as_ref()
                .map(|s| s.poi_names())
                .unwrap_or_default();
            match c {
                Command::Up => r.pick_selected = r.pick_selected.saturating_sub(1),
                Command::Down => {
                    r.pick_selected = (r.pick_selected + 1).min(pois.len().saturating_sub(1));
                }
                Command::Start => {
                    if let Some(poi) = pois.get(r.pick_selected) {
                        self.start_recording(poi.clone());
                    }
                }
                Command::Guided => {
                    if let Some(poi) = pois.get(r.pick_selected) {
                        self.open_guided(poi.clone());
                    }
                }
                Command::Undo => self.undo_edge(),
                Command::Back => self.mode = Mode::Home,
                _ => {}
            }
            return;
        }
        match c {
            Command::Faster => {
                r.v_mps = step(r.v_mps, SPEED_STEP_MPS, SPEED_MIN_MPS, SPEED_MAX_MPS)
            }
            Command::Slower => {
                r.v_mps = step(r.v_mps, -SPEED_STEP_MPS, SPEED_MIN_MPS, SPEED_MAX_MPS)
            }
            Command::TurnLeft => {
                r.omega_rps = step(r.omega_rps, TURN_STEP_RPS, -TURN_MAX_RPS, TURN_MAX_RPS)
            }
            Command::TurnRight => {
                r.omega_rps = step(r.omega_rps, -TURN_STEP_RPS, -TURN_MAX_RPS, TURN_MAX_RPS)
            }
            Command::StopRobot => {
                r.v_mps = 0.0;
                r.omega_rps = 0.0;
            }
            Command::NamePoi => {
                self.popup = Some(Popup::NamePoi(r.end_name.clone().unwrap_or_default()))
            }
            Command::ToggleTwoWay => r.two_way = !r.two_way,
            Command::Finish => self.finish_recording(),
            Command::Undo => self.undo_edge(),
            Command::Cancel => self.cancel_recording(),
            _ => {}
        }
    }

    /// Starts recording from an existing POI, the robot standing on it facing +x.
    pub fn start_recording(&mut self, poi: String) {
        let Some(site) = &self.site else { return };
        let Some(node) = site.graph.node_by_name(&poi) else {
            self.record.message = format!("`{poi}` is not a POI of this site");
            return;
        };
        let pose = Pose2::new(node.position.x, node.position.y, 0.0);
        let teleop = match self.launcher.start_teleop(pose, 0.0) {
            Ok(t) => t,
            Err(e) => {
                self.record.message = format!("cannot drive the robot from {poi}: {e}");
                return;
            }
        };
        let session = RecordingSession::start(
            &site.routes_path,
            RecorderParams::default(),
            StartPoint::ExistingPoi(poi.clone()),
        );
        match session {
            Ok(mut s) => {
                // The edge starts exactly at the POI.
                if let Err(e) = s.push_pose(0.0, pose, 1.0) {
                    self.record.message = format!("cannot write the journal: {e}");
                    return;
                }
                self.record.clear_drive();
                self.record.session = Some(s);
                self.record.teleop = Some(teleop);
                self.record.pose = Some(pose);
                self.record.start_poi = Some(poi.clone());
                self.record.message = format!("recording from {poi}: drive with the arrows");
                self.open_store();
            }
            Err(e) => self.record.message = format!("cannot start: {e}"),
        }
    }

    pub(super) fn record_tick(&mut self, steps: u32) {
        let r = &mut self.record;
        // Standing still adds nothing to the edge.
        if r.v_mps == 0.0 && r.omega_rps == 0.0 {
            return;
        }
        let (Some(session), Some(teleop)) = (&mut r.session, &mut r.teleop) else {
            return;
        };
        for _ in 0..steps {
            let (t_s, pose, quality) = teleop.drive(r.v_mps, r.omega_rps, TELEOP_DT_S);
            r.pose = Some(pose);
            if let Err(e) = session.push_pose(t_s, pose, quality) {
                r.message = format!("cannot write the journal: {e}");
                return;
            }
        }
    }

    fn finish_recording(&mut self) {
        if let Some(route) = self.record.pending.take() {
            self.commit(route, false);
            return;
        }
        let end = match &self.record.end_name {
            Some(name) => EndPoint::NewPoi(name.clone()),
            None => EndPoint::Junction,
        };
        let recorded_at = self.launcher.recorded_at();
        let map_sha = self
            .site
            .as_ref()
            .map(|s| s.map_sha256.clone())
            .unwrap_or_default();
        let two_way = self.record.two_way;
        let Some(session) = &mut self.record.session else {
            return;
        };
        match session.finish(end, two_way, recorded_at, map_sha) {
            Ok(route) => self.commit(route, false),
            Err(e) => self.record.message = format!("cannot finish: {e}"),
        }
    }

    pub(super) fn commit(&mut self, route: RecordedRoute, replace: bool) {
        let Some(store) = &mut self.record.store else {
            self.record.message = "the routes file is not open".into();
            self.record.pending = Some(route);
            return;
        };
        match store.commit_edge(&route, replace) {
            Ok(CommitOutcome::Committed {
                added_edge_ids,
                replaced,
                ..
            }) => {
                let ids: Vec<String> = added_edge_ids.iter().map(u64::to_string).collect();
                self.record.clear_drive();
                self.record.message = format!(
                    "saved edge {} ({} replaced); u undoes it",
                    ids.join(", "),
                    replaced.len()
                );
                self.after_routes_changed();
            }
            Ok(CommitOutcome::NeedsConfirmation(diffs)) => {
                let lines = diffs
                    .iter()
                    .map(|d| {
                        format!(
                            "edge {} → {}: {:.2} m → {:.2} m, max deviation {:.2} m",
                            d.old_edge_id,
                            d.new_edge_id,
                            d.old_length_m,
                            d.new_length_m,
                            d.max_deviation_m
                        )
                    })
                    .collect();
                self.record.pending = Some(route);
                self.popup = Some(Popup::ConfirmReplace(lines));
            }
            Err(e) => {
                self.record.pending = Some(route);
                self.record.message = format!("not saved: {e} (Enter retries)");
            }
        }
    }

    pub(super) fn answer_replace(&mut self, yes: bool) {
        let Some(route) = self.record.pending.take() else {
            return;
        };
        if yes {
            self.commit(route, true);
        } else {
            self.cancel_recording();
            self.record.message = "not saved: the existing edges stay".into();
        }
    }

    fn cancel_recording(&mut self) {
        self.record.clear_drive();
        if let Some(site) = &self.site {
            let journal = journal_path_for(&site.routes_path);
            if journal.exists()
                && let Err(e) = std::fs::remove_file(&journal)
            {
                self.record.message = format!("cannot remove the journal: {e}");
                return;
            }
        }
        self.record.message = "recording cancelled".into();
    }

    fn undo_edge(&mut self) {
        self.open_store();
        let Some(store) = &mut self.record.store else {
            return;
        };
        match store.undo() {
            Ok(entry) => {
                let ids: Vec<String> = entry.added_edge_ids.iter().map(u64::to_string).collect();
                self.record.message = format!("undone: edge {} removed", ids.join(", "));
                self.after_routes_changed();
            }
            Err(e) => self.record.message = format!("cannot undo: {e}"),
        }
    }

    pub(super) fn after_routes_changed(&mut self) {
        if let Some(site) = &mut self.site
            && let Err(e) = site.reload_graph()
        {
            self.record.message = format!("cannot reload the routes: {e}");
        }
        self.catalog = super::home::Catalog::load(&self.site_dir, &self.missions_dir);
    }

    pub(super) fn render_record(&self, area: Rect, buf: &mut Buffer) {
        if self.guided.is_driving() || self.guided.is_picking() {
            self.render_guided(area, buf);
            return;
        }
        let [map_area, side] =
            Layout::horizontal([Constraint::Percentage(60), Constraint::Percentage(40)])
                .areas(area);
        let r = &self.record;
        let view = r.pose.map_or(self.view, |p| MapView {
            centre: p.position(),
            half_width_m: RECORD_VIEW_WIDTH_M / 2.0,
            follow_robot: true,
        });
        let overlay = Overlay {
            robot: r.pose,
            recording: r.trail(),
            ..Overlay::default()
        };
        MapScene {
            title: "record",
            view: &view,
            pyramid: self.site.as_ref().map(|s| &s.pyramid),
            graph: self.site.as_ref().map(|s| &s.graph),
            planned: &[],
            overlay: &overlay,
        }
        .render(map_area, buf);
        if !r.is_driving() {
            let pois = self
                .site
                .as_ref()
                .map(|s| s.poi_names())
                .unwrap_or_default();
            let [list_area, msg_area] =
                Layout::vertical([Constraint::Min(3), Constraint::Length(4)]).areas(side);
            let items: Vec<ListItem<'_>> = pois.iter().map(|p| ListItem::new(p.as_str())).collect();
            let mut state = ListState::default().with_selected(Some(r.pick_selected));
            StatefulWidget::render(
                List::new(items)
                    .block(Block::bordered().title(" start from POI "))
                    .highlight_style(Style::new().add_modifier(Modifier::REVERSED))
                    .highlight_symbol("▸ "),
                list_area,
                buf,
                &mut state,
            );
            Paragraph::new(r.message.as_str())
                .wrap(Wrap { trim: true })
                .block(Block::bordered())
                .render(msg_area, buf);
            return;
        }
        let accepted = r.session.as_ref().map_or(0, |s| s.accepted_poses().len());
        let rejected = r.session.as_ref().map_or(0, |s| s.rejected().total());
        let trail = r.trail();
        let length_m: f64 = trail.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
        let pose = r.pose.unwrap_or_default();
        let lines = vec![
            Line::from(format!(
                "from     {}",
                r.start_poi.as_deref().unwrap_or("?")
            )),
            Line::from(format!(
                "to       {}",
                r.end_name.as_deref().unwrap_or("(junction: n names it)")
            )),
            Line::from(format!("two-way  {}", if r.two_way { "yes" } else { "no" })),
            Line::from(format!("speed    {:+.1} m/s", r.v_mps)),
            Line::from(format!("turn     {:+.1} rad/s", r.omega_rps)),
            Line::from(format!(
                "pose     {:.1}, {:.1} m {:+.0}°",
                pose.x_m,
                pose.y_m,
                pose.yaw_rad.to_degrees()
            )),
            Line::from(format!("driven   {length_m:.1} m")),
            Line::from(format!("poses    {accepted} kept, {rejected} rejected")),
            Line::raw(""),
            Line::from(r.message.clone()),
        ];
        Paragraph::new(lines)
            .wrap(Wrap { trim: true })
            .block(Block::bordered().title(" recording "))
            .render(side, buf);
    }
}
