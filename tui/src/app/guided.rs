//! Guided recording in the record screen (docs/site-setup.md, "In the TUI"):
//! the technician picks the start POI (the record screen's list), the end POI
//! and optionally waypoints; the pilot of `budde record --from --to --via`
//! (`budde_recorder::route::GuidedDrive`, stepped a few ticks per frame so
//! the drive shows) drives the simulated robot and records the localized
//! poses. On arrival the edge is committed as the record screen commits a
//! teleop edge (asking before it replaces edges); a failed drive shows why,
//! and its journal is removed, as the command line does.

use super::keys::Command;
use super::map_view::{MapScene, MapView, Overlay};
use super::{App, Popup};
use budde_core::geom::Vec2;
use budde_core::planning::routes::Environment;
use budde_recorder::route::{GuidedDrive, GuidedRoute, GuidedStep, journal_path_for, parse_via};
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Modifier, Style};
use ratatui::text::Line;
use ratatui::widgets::{Block, List, ListItem, ListState, Paragraph, StatefulWidget, Widget, Wrap};

/// Width of the map while the pilot drives, m (it follows the robot).
const GUIDED_VIEW_WIDTH_M: f64 = 30.0;

/// What the guided recording is to be: chosen before the pilot starts.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GuidedPick {
    pub from: String,
    /// Selected row of the end POIs (every POI but `from`).
    pub to_selected: usize,
    /// Waypoints as typed, `X,Y;X,Y` in metres.
    pub via: String,
    pub two_way: bool,
    pub outdoor: bool,
}

/// The guided recording's state.
#[derive(Debug, Default)]
pub struct GuidedState {
    /// Kept after a failed drive, so the waypoints can be corrected.
    pub pick: Option<GuidedPick>,
    drive: Option<GuidedDrive>,
}

impl GuidedState {
    /// Whether the pilot is driving.
    pub fn is_driving(&self) -> bool {
        self.drive.is_some()
    }

    /// Whether the end POI and waypoints are being chosen.
    pub fn is_picking(&self) -> bool {
        self.pick.is_some() && self.drive.is_none()
    }

    /// The drive in progress.
    pub fn drive(&self) -> Option<&GuidedDrive> {
        self.drive.as_ref()
    }
}

impl App {
    /// The end POIs offered: every POI but the start.
    fn guided_ends(&self, from: &str) -> Vec<String> {
        self.site
            .as_ref()
            .map(|s| s.poi_names())
            .unwrap_or_default()
            .into_iter()
            .filter(|n| n != from)
            .collect()
    }

    /// From the record screen's list: the selected POI is the start.
    pub(super) fn open_guided(&mut self, from: String) {
        if self.guided_ends(&from).is_empty() {
            self.record.message =
                "a guided recording joins two POIs: add another (p on the home screen)".into();
            return;
        }
        self.record.message = format!("from {from}: choose where the pilot drives to");
        self.guided.pick = Some(GuidedPick {
            from,
            to_selected: 0,
            via: String::new(),
            two_way: false,
            outdoor: false,
        });
    }

    pub(super) fn guided_pick_command(&mut self, c: Command) {
        let Some(pick) = &self.guided.pick else {
            return;
        };
        let n = self.guided_ends(&pick.from).len();
        let Some(pick) = &mut self.guided.pick else {
            return;
        };
        match c {
            Command::Up => pick.to_selected = pick.to_selected.saturating_sub(1),
            Command::Down => pick.to_selected = (pick.to_selected + 1).min(n.saturating_sub(1)),
            Command::EditVia => self.popup = Some(Popup::Via(pick.via.clone())),
            Command::ToggleTwoWay => pick.two_way = !pick.two_way,
            Command::ToggleOutdoor => pick.outdoor = !pick.outdoor,
            Command::Start => self.start_guided(),
            Command::Back => {
                self.guided.pick = None;
                self.record.message.clear();
            }
            _ => {}
        }
    }

    /// The waypoints typed in the popup.
    pub(super) fn set_guided_via(&mut self, via: String) {
        if let Some(pick) = &mut self.guided.pick {
            pick.via = via;
        }
    }

    fn start_guided(&mut self) {
        let (Some(pick), Some(site)) = (&self.guided.pick, &self.site) else {
            return;
        };
        let Some(to) = self.guided_ends(&pick.from).get(pick.to_selected).cloned() else {
            return;
        };
        let via = match parse_via(&pick.via) {
            Ok(v) => v,
            Err(e) => {
                self.record.message = format!("{e}: v edits the waypoints (X,Y;X,Y in metres)");
                return;
            }
        };
        // As `record` does: a cut-off recording is never overwritten.
        if journal_path_for(&site.routes_path).exists() {
            self.record.message = "a cut-off recording's journal is in the way: leave the record screen and come back to recover or discard it".into();
            return;
        }
        let route = GuidedRoute {
            from: pick.from.clone(),
            to: to.clone(),
            via,
            two_way: pick.two_way,
            environment: if pick.outdoor {
                Environment::Outdoor
            } else {
                Environment::Indoor
            },
        };
        let routes = site.routes_path.clone();
        match self.launcher.start_guided(&routes, &route) {
            Ok(drive) => {
                self.record.message = format!("the pilot drives from {} to {to}", route.from);
                self.guided.drive = Some(drive);
            }
            Err(e) => self.record.message = format!("not started: {e}"),
        }
    }

    pub(super) fn guided_command(&mut self, c: Command) {
        if c == Command::Cancel
            && let Some(mut drive) = self.guided.drive.take()
        {
            drive.abandon();
            self.record.message = "the pilot was stopped: nothing was saved".into();
        }
    }

    /// Drives up to `steps` ticks; on arrival finishes and commits the edge.
    pub(super) fn guided_tick(&mut self, steps: u32) {
        let Some(drive) = &mut self.guided.drive else {
            return;
        };
        for _ in 0..steps {
            match drive.step() {
                Ok(GuidedStep::Driving) => {}
                Ok(GuidedStep::Arrived) => {
                    self.finish_guided();
                    return;
                }
                Err(e) => {
                    self.guided.drive = None;
                    self.record.message = format!("the pilot failed, nothing was saved: {e}");
                    return;
                }
            }
        }
    }

    fn finish_guided(&mut self) {
        let Some(drive) = self.guided.drive.take() else {
            return;
        };
        let recorded_at = self.launcher.recorded_at();
        let map_sha = self
            .site
            .as_ref()
            .map(|s| s.map_sha256.clone())
            .unwrap_or_default();
        match drive.finish(recorded_at, map_sha) {
            Ok((route, ticks)) => {
                // As `record` prints: how far the localizer was from the truth.
                let max_error_m = ticks
                    .iter()
                    .map(|d| (d.pose.position() - d.truth.position()).norm())
                    .fold(0.0, f64::max);
                let drove = format!(
                    "drove {:.1} s, localization error ≤ {max_error_m:.2} m",
                    ticks.last().map_or(0.0, |d| d.t_s)
                );
                self.guided.pick = None;
                self.open_store();
                self.commit(route, false);
                self.record.message = format!("{drove}; {}", self.record.message);
            }
            Err(e) => self.record.message = format!("not saved: {e}"),
        }
    }

    pub(super) fn render_guided(&self, area: Rect, buf: &mut Buffer) {
        let [map_area, side] =
            Layout::horizontal([Constraint::Percentage(60), Constraint::Percentage(40)])
                .areas(area);
        let graph = self.site.as_ref().map(|s| &s.graph);
        let drive = self.guided.drive();
        let pose = drive.and_then(|d| d.ticks().last()).map(|t| t.pose);
        let (from, to, via) = match (drive, &self.guided.pick) {
            (Some(d), _) => {
                let r = d.route();
                (r.from.clone(), r.to.clone(), r.via.clone())
            }
            (None, Some(p)) => (
                p.from.clone(),
                self.guided_ends(&p.from)
                    .get(p.to_selected)
                    .cloned()
                    .unwrap_or_default(),
                parse_via(&p.via).unwrap_or_default(),
            ),
            (None, None) => return,
        };
        let at = |name: &str| graph.and_then(|g| g.node_by_name(name)).map(|n| n.position);
        let mut waypoints: Vec<Vec2> = at(&from).into_iter().collect();
        waypoints.extend(via.iter().copied());
        waypoints.extend(at(&to));
        let centre = pose
            .map(|p| p.position())
            .or_else(|| waypoints.first().copied())
            .unwrap_or(self.view.centre);
        let view = MapView {
            centre,
            half_width_m: GUIDED_VIEW_WIDTH_M / 2.0,
            follow_robot: pose.is_some(),
        };
        let overlay = Overlay {
            robot: pose,
            recording: drive.map_or_else(Vec::new, |d| {
                d.session()
                    .accepted_poses()
                    .iter()
                    .map(|p| p.pose.position())
                    .collect()
            }),
            ..Overlay::default()
        };
        MapScene {
            title: "guided recording",
            view: &view,
            pyramid: self.site.as_ref().map(|s| &s.pyramid),
            graph,
            planned: &waypoints,
            overlay: &overlay,
        }
        .render(map_area, buf);
        match drive {
            Some(d) => self.render_guided_progress(d, side, buf),
            None => self.render_guided_pick(side, buf),
        }
    }

    fn render_guided_progress(&self, d: &GuidedDrive, side: Rect, buf: &mut Buffer) {
        let r = d.route();
        let (station_m, length_m) = d.progress_m();
        let last = d.ticks().last();
        let pct = if length_m > 0.0 {
            100.0 * station_m / length_m
        } else {
            0.0
        };
        let pose = last.map(|t| t.pose).unwrap_or_default();
        let lines = vec![
            Line::from(format!("from     {}", r.from)),
            Line::from(format!("to       {}", r.to)),
            Line::from(format!(
                "via      {}",
                if r.via.is_empty() {
                    "-".to_string()
                } else {
                    r.via
                        .iter()
                        .map(|p| format!("{:.1},{:.1}", p.x, p.y))
                        .collect::<Vec<_>>()
                        .join(";")
                }
            )),
            Line::from(format!("two-way  {}", if r.two_way { "yes" } else { "no" })),
            Line::from(format!(
                "driven   {station_m:.1} of {length_m:.1} m ({pct:.0}%)"
            )),
            Line::from(format!("time     {:.1} s", last.map_or(0.0, |t| t.t_s))),
            Line::from(format!(
                "pose     {:.1}, {:.1} m {:+.0}°",
                pose.x_m,
                pose.y_m,
                pose.yaw_rad.to_degrees()
            )),
            Line::from(format!("quality  {:.2}", last.map_or(0.0, |t| t.quality))),
            Line::from(format!(
                "poses    {} kept",
                d.session().accepted_poses().len()
            )),
            Line::raw(""),
            Line::from(self.record.message.clone()),
        ];
        Paragraph::new(lines)
            .wrap(Wrap { trim: true })
            .block(Block::bordered().title(" the pilot drives "))
            .render(side, buf);
    }

    fn render_guided_pick(&self, side: Rect, buf: &mut Buffer) {
        let Some(p) = &self.guided.pick else { return };
        let ends = self.guided_ends(&p.from);
        let [list_area, opts] =
            Layout::vertical([Constraint::Min(3), Constraint::Length(7)]).areas(side);
        let items: Vec<ListItem<'_>> = ends.iter().map(|n| ListItem::new(n.as_str())).collect();
        let mut state = ListState::default().with_selected(Some(p.to_selected));
        StatefulWidget::render(
            List::new(items)
                .block(Block::bordered().title(format!(" from {} to ", p.from)))
                .highlight_style(Style::new().add_modifier(Modifier::REVERSED))
                .highlight_symbol("▸ "),
            list_area,
            buf,
            &mut state,
        );
        let via = if p.via.trim().is_empty() {
            "(none: v adds)".to_string()
        } else {
            p.via.clone()
        };
        let lines = vec![
            Line::from(format!("via      {via}")),
            Line::from(format!(
                "two-way  {}   {}",
                if p.two_way { "yes" } else { "no" },
                if p.outdoor { "outdoor" } else { "indoor" }
            )),
            Line::from(self.record.message.clone()),
        ];
        Paragraph::new(lines)
            .wrap(Wrap { trim: true })
            .block(Block::bordered())
            .render(opts, buf);
    }
}
