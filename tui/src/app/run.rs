//! Run mode (docs/design.md §1 "dry run", §6): choose a mission and a
//! profile, start a dry run through the [`Launcher`](super::source::Launcher),
//! and watch it: FSM state and the last transition's reason, remaining
//! distance, speed, sparklines of robot–user distance, robot speed and handle
//! force over the last 30 s, the cues as spoken. Space acknowledges (the
//! handle button), `x` stops, `1`/`2`/`3` set 1×, 10× or maximum speed.

use super::StepRate;
use super::home::EntryKind;
use super::keys::Command;
use super::map_view::{MapScene, Overlay};
use super::source::{RunFrame, RunSource};
use super::{App, Mode};
use ratatui::buffer::Buffer;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::Line;
use ratatui::widgets::{
    Block, List, ListItem, ListState, Paragraph, Sparkline, StatefulWidget, Widget, Wrap,
};
use std::collections::VecDeque;

/// The sparklines show this much history, s.
pub const HISTORY_S: f64 = 30.0;
/// The run map starts 40 m across, following the robot.
const RUN_VIEW_HALF_WIDTH_M: f64 = 20.0;
/// The stack ticks at 10 Hz (docs/design.md §2).
pub const TICK_RATE_HZ: f64 = 10.0;

/// Simulation speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SimSpeed {
    #[default]
    RealTime,
    TenTimes,
    AsFastAsPossible,
}

impl SimSpeed {
    pub fn rate(self) -> StepRate {
        match self {
            SimSpeed::RealTime => StepRate::PerSecond(TICK_RATE_HZ),
            SimSpeed::TenTimes => StepRate::PerSecond(10.0 * TICK_RATE_HZ),
            SimSpeed::AsFastAsPossible => StepRate::AsFastAsPossible,
        }
    }

    fn label(self) -> &'static str {
        match self {
            SimSpeed::RealTime => "1×",
            SimSpeed::TenTimes => "10×",
            SimSpeed::AsFastAsPossible => "max",
        }
    }
}

/// One point of the sparklines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub t_s: f64,
    pub user_distance_m: Option<f64>,
    pub robot_speed_mps: f64,
    pub handle_force_n: f64,
}

/// Run mode's state.
#[derive(Default)]
pub struct RunState {
    pub profiles_focused: bool,
    pub mission_selected: usize,
    pub profile_selected: usize,
    pub speed: SimSpeed,
    pub last: Option<RunFrame>,
    pub history: VecDeque<Sample>,
    /// Cues as spoken, `(t_s, text)`, oldest first.
    pub cues: Vec<(f64, String)>,
    /// `FROM → TO: reason` of the last transition.
    pub last_transition: Option<String>,
    pub finished: Option<String>,
    pub title: String,
    source: Option<Box<dyn RunSource>>,
}

impl std::fmt::Debug for RunState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RunState")
            .field("title", &self.title)
            .field("speed", &self.speed)
            .field("finished", &self.finished)
            .finish_non_exhaustive()
    }
}

impl RunState {
    pub fn is_running(&self) -> bool {
        self.source.is_some()
    }

    /// Whether the run is on the robot's devices (real time, whatever the speed).
    pub fn on_robot(&self) -> bool {
        self.source.as_ref().is_some_and(|s| s.real_time())
    }

    fn record(&mut self, frame: RunFrame) {
        let o = &frame.outputs;
        for cue in &o.cues {
            self.cues.push((cue.t_s, cue.text.clone()));
        }
        if let Some(t) = &o.transition {
            self.last_transition = Some(format!(
                "{} → {}: {}",
                t.from.paper_name(),
                t.to.paper_name(),
                t.reason
            ));
        }
        let robot_speed_mps = frame
            .truth
            .as_ref()
            .map_or(o.v_ref_mps, |t| t.robot_speed_mps);
        self.history.push_back(Sample {
            t_s: frame.t_s,
            user_distance_m: o.telemetry.user_distance_m,
            robot_speed_mps,
            handle_force_n: o.telemetry.handle_force_n,
        });
        while self
            .history
            .front()
            .is_some_and(|s| s.t_s < frame.t_s - HISTORY_S)
        {
            self.history.pop_front();
        }
        self.last = Some(frame);
    }
}

/// The index in `profiles` of the profile `mission` names (its default).
fn mission_profile_index(
    mission: &std::path::Path,
    profiles: &[(String, std::path::PathBuf)],
) -> Option<usize> {
    let src = budde_core::config::Source::read(mission).ok()?;
    let m: budde_core::config::Mission = src.parse().ok()?;
    let named = mission.parent()?.join(&m.profile);
    let named = std::fs::canonicalize(named).ok()?;
    profiles
        .iter()
        .position(|(_, p)| std::fs::canonicalize(p).is_ok_and(|p| p == named))
}

impl App {
    pub(super) fn enter_run(&mut self) {
        self.mode = Mode::Run;
        self.select_missions_profile();
    }

    /// Points the profile list at the selected mission's own profile.
    fn select_missions_profile(&mut self) {
        let missions = self.run_choices(EntryKind::Mission);
        let profiles = self.run_choices(EntryKind::Profile);
        if let Some(i) = missions
            .get(self.run.mission_selected)
            .and_then(|(_, m)| mission_profile_index(m, &profiles))
        {
            self.run.profile_selected = i;
        }
    }

    fn run_choices(&self, kind: EntryKind) -> Vec<(String, std::path::PathBuf)> {
        self.catalog
            .of_kind(kind)
            .map(|e| (e.name.clone(), e.path.clone()))
            .collect()
    }

    pub(super) fn run_command(&mut self, c: Command) {
        if !self.run.is_running() {
            let missions = self.run_choices(EntryKind::Mission);
            let profiles = self.run_choices(EntryKind::Profile);
            let r = &mut self.run;
            let (sel, n) = if r.profiles_focused {
                (&mut r.profile_selected, profiles.len())
            } else {
                (&mut r.mission_selected, missions.len())
            };
            match c {
                Command::SwitchList => r.profiles_focused = !r.profiles_focused,
                Command::Up | Command::Down => {
                    *sel = if c == Command::Up {
                        sel.saturating_sub(1)
                    } else {
                        (*sel + 1).min(n.saturating_sub(1))
                    };
                    if !r.profiles_focused {
                        self.select_missions_profile();
                    }
                }
                Command::Start => {
                    let (Some(m), Some(p)) = (
                        missions.get(r.mission_selected),
                        profiles.get(r.profile_selected),
                    ) else {
                        self.status = "choose a mission and a profile first".into();
                        return;
                    };
                    match self.launcher.start_run(&m.1, &p.1) {
                        Ok(source) => {
                            let title = format!("{} with {}", m.0, p.0);
                            let mission = m.1.clone();
                            let speed = self.run.speed;
                            self.run = RunState {
                                source: Some(source),
                                title,
                                speed,
                                mission_selected: self.run.mission_selected,
                                profile_selected: self.run.profile_selected,
                                ..RunState::default()
                            };
                            self.select_mission(&mission);
                            // Start close in, following the robot.
                            self.view.half_width_m = RUN_VIEW_HALF_WIDTH_M;
                            self.view.follow_robot = true;
                        }
                        Err(e) => self.status = e,
                    }
                }
                Command::Back => self.mode = Mode::Home,
                _ => {}
            }
            return;
        }
        let r = &mut self.run;
        match c {
            Command::Acknowledge => {
                if let Some(s) = &mut r.source {
                    s.acknowledge();
                }
            }
            Command::ManualStop => {
                if let Some(s) = &mut r.source {
                    s.manual_stop();
                }
            }
            // A robot keeps the wall clock.
            Command::SpeedRealTime | Command::SpeedTen | Command::SpeedMax if r.on_robot() => {
                self.status = "on the robot the run keeps real time".into();
            }
            Command::SpeedRealTime => r.speed = SimSpeed::RealTime,
            Command::SpeedTen => r.speed = SimSpeed::TenTimes,
            Command::SpeedMax => r.speed = SimSpeed::AsFastAsPossible,
            Command::Follow => self.view.follow_robot = !self.view.follow_robot,
            Command::Back => {
                if let Some(s) = &mut r.source
                    && r.finished.is_none()
                {
                    s.manual_stop();
                }
                r.source = None;
            }
            _ => {}
        }
    }

    pub(super) fn run_tick(&mut self, steps: u32) {
        let r = &mut self.run;
        if r.finished.is_some() {
            return;
        }
        let Some(mut source) = r.source.take() else {
            return;
        };
        // On the robot each step waits for the next tick: one at a time.
        let steps = if source.real_time() { 1 } else { steps };
        for _ in 0..steps {
            match source.step() {
                Some(frame) => r.record(frame),
                None => {
                    r.finished = Some(source.summary().unwrap_or_else(|| "finished".into()));
                    break;
                }
            }
        }
        r.source = Some(source);
    }

    pub(super) fn render_run(&self, area: Rect, buf: &mut Buffer) {
        if !self.run.is_running() {
            self.render_run_pick(area, buf);
            return;
        }
        let r = &self.run;
        let [head, body] =
            Layout::vertical([Constraint::Length(4), Constraint::Min(5)]).areas(area);
        let (state, remaining, t_s) = r.last.as_ref().map_or(("—", 0.0, 0.0), |f| {
            (
                f.outputs.state.paper_name(),
                f.outputs.telemetry.remaining_m,
                f.t_s,
            )
        });
        let speed = r.history.back().map_or(0.0, |s| s.robot_speed_mps);
        let head_lines = vec![
            Line::from(vec![
                ratatui::text::Span::styled(
                    format!(" {state} "),
                    Style::new().add_modifier(Modifier::REVERSED | Modifier::BOLD),
                ),
                ratatui::text::Span::raw(format!(
                    "  remaining {remaining:.1} m  speed {speed:.2} m/s  t {t_s:.1} s  {}",
                    if r.on_robot() {
                        "on the robot".to_string()
                    } else {
                        format!("sim {}", r.speed.label())
                    }
                )),
            ]),
            Line::from(format!(
                "last: {}",
                r.last_transition
                    .as_deref()
                    .unwrap_or("(no transition yet)")
            )),
        ];
        let title = match &r.finished {
            Some(s) => format!(" {} — {s} ", r.title),
            None => format!(" {} ", r.title),
        };
        Paragraph::new(head_lines)
            .wrap(Wrap { trim: false })
            .block(Block::bordered().title(title))
            .render(head, buf);
        let [map_area, side] =
            Layout::horizontal([Constraint::Percentage(55), Constraint::Percentage(45)])
                .areas(body);
        let mut view = self.view;
        let overlay = r.last.as_ref().map_or_else(Overlay::default, |f| {
            let tel = &f.outputs.telemetry;
            let robot = f.truth.as_ref().map_or(tel.pose, |t| t.robot);
            if view.follow_robot {
                view.centre = robot.position();
            }
            Overlay {
                robot: Some(robot),
                user: f
                    .truth
                    .as_ref()
                    .map(|t| t.user.position)
                    .or(tel.user_position),
                pedestrians: f.truth.as_ref().map_or_else(Vec::new, |t| {
                    t.pedestrians.iter().map(|p| p.position).collect()
                }),
                tracks: tel.tracks.iter().map(|t| t.position).collect(),
                local_plan: tel.local_plan.iter().map(|p| p.position()).collect(),
                recording: Vec::new(),
                outlines: Vec::new(),
            }
        });
        MapScene {
            title: "dry run",
            view: &view,
            pyramid: self.site.as_ref().map(|s| &s.pyramid),
            graph: self.site.as_ref().map(|s| &s.graph),
            planned: &self.planned,
            overlay: &overlay,
        }
        .render(map_area, buf);
        let [d_area, v_area, f_area, cue_area] = Layout::vertical([
            Constraint::Length(3),
            Constraint::Length(3),
            Constraint::Length(3),
            Constraint::Min(3),
        ])
        .areas(side);
        let last = r.history.back();
        // Sparklines take integers: centimetres, cm/s and decinewtons.
        let spark = |values: Vec<u64>,
                     max: u64,
                     title: String,
                     colour: Color,
                     area: Rect,
                     buf: &mut Buffer| {
            let width = usize::from(area.width.saturating_sub(2));
            let skip = values.len().saturating_sub(width);
            Sparkline::default()
                .block(Block::bordered().title(title))
                .data(values.into_iter().skip(skip))
                .max(max)
                .style(Style::new().fg(colour))
                .render(area, buf);
        };
        let to_u64 = |x: f64| {
            if x.is_finite() {
                x.max(0.0).round() as u64
            } else {
                0
            }
        };
        spark(
            r.history
                .iter()
                .map(|s| to_u64(s.user_distance_m.unwrap_or(0.0) * 100.0))
                .collect(),
            400,
            format!(
                " robot–user {} ",
                last.and_then(|s| s.user_distance_m)
                    .map_or("lost".into(), |d| format!("{d:.2} m"))
            ),
            Color::Cyan,
            d_area,
            buf,
        );
        spark(
            r.history
                .iter()
                .map(|s| to_u64(s.robot_speed_mps * 100.0))
                .collect(),
            150,
            format!(" speed {:.2} m/s ", last.map_or(0.0, |s| s.robot_speed_mps)),
            Color::Green,
            v_area,
            buf,
        );
        spark(
            r.history
                .iter()
                .map(|s| to_u64(s.handle_force_n * 10.0))
                .collect(),
            100,
            format!(
                " handle force {:.1} N ",
                last.map_or(0.0, |s| s.handle_force_n)
            ),
            Color::Yellow,
            f_area,
            buf,
        );
        // Newest cues last; a long cue wraps, so keep as many as could show.
        let shown = usize::from(cue_area.height.saturating_sub(2));
        let skip = r.cues.len().saturating_sub(shown);
        let cues: Vec<Line<'_>> = r
            .cues
            .iter()
            .skip(skip)
            .map(|(t, text)| Line::from(format!("{t:>5.1} s {text}")))
            .collect();
        let inner_width = cue_area.width.saturating_sub(2).max(1);
        let wrapped_rows: usize = cues
            .iter()
            .map(|l| l.width().div_ceil(usize::from(inner_width)).max(1))
            .sum();
        let overflow = wrapped_rows.saturating_sub(shown) as u16;
        Paragraph::new(cues)
            .wrap(Wrap { trim: true })
            .scroll((overflow, 0))
            .block(Block::bordered().title(" cues "))
            .render(cue_area, buf);
    }

    fn render_run_pick(&self, area: Rect, buf: &mut Buffer) {
        let [m_area, p_area] =
            Layout::horizontal([Constraint::Percentage(60), Constraint::Percentage(40)])
                .areas(area);
        let r = &self.run;
        for (kind, sel, focused, title, a) in [
            (
                EntryKind::Mission,
                r.mission_selected,
                !r.profiles_focused,
                " mission ",
                m_area,
            ),
            (
                EntryKind::Profile,
                r.profile_selected,
                r.profiles_focused,
                " profile ",
                p_area,
            ),
        ] {
            let items: Vec<ListItem<'_>> = self
                .run_choices(kind)
                .into_iter()
                .map(|(n, _)| ListItem::new(n))
                .collect();
            let mut state = ListState::default().with_selected(Some(sel));
            let border = if focused {
                Color::Yellow
            } else {
                Color::DarkGray
            };
            StatefulWidget::render(
                List::new(items)
                    .block(
                        Block::bordered()
                            .title(title)
                            .border_style(Style::new().fg(border)),
                    )
                    .highlight_style(Style::new().add_modifier(Modifier::REVERSED))
                    .highlight_symbol("▸ "),
                a,
                buf,
                &mut state,
            );
        }
    }
}
