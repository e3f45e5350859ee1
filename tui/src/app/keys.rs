//! The key-binding table (docs/style.md "TUI", gitui/yazi style): every binding is
//! data — keys, the scope it works in, the command, a short label for the key
//! bar and a description for the `?` overlay — so the bar, the help and the
//! dispatch in `App::handle_key` all read the same list and cannot drift.

use ratatui::crossterm::event::KeyCode;

/// Where a binding applies. The app is in one or more scopes at a time
/// (e.g. `Record` and `Global`); a text popup captures every key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Scope {
    Global,
    Home,
    Map,
    RecordPick,
    Record,
    RunPick,
    Running,
    Profile,
    Confirm,
    Text,
    PoiEdit,
    GuidedPick,
    Guided,
    Form,
}

impl Scope {
    pub const ALL: [Scope; 14] = [
        Scope::Global,
        Scope::Home,
        Scope::Map,
        Scope::RecordPick,
        Scope::Record,
        Scope::RunPick,
        Scope::Running,
        Scope::Profile,
        Scope::Confirm,
        Scope::Text,
        Scope::PoiEdit,
        Scope::GuidedPick,
        Scope::Guided,
        Scope::Form,
    ];

    pub fn title(self) -> &'static str {
        match self {
            Scope::Global => "everywhere",
            Scope::Home => "home",
            Scope::Map => "map view",
            Scope::RecordPick => "record: choose the start POI",
            Scope::Record => "record: driving",
            Scope::RunPick => "run: choose mission and profile",
            Scope::Running => "run: dry run in progress",
            Scope::Profile => "profile form",
            Scope::Confirm => "question",
            Scope::Text => "text input",
            Scope::PoiEdit => "POIs: place, move, remove",
            Scope::GuidedPick => "guided recording: choose the end POI",
            Scope::Guided => "guided recording: the pilot drives",
            Scope::Form => "new site from a SLAM map",
        }
    }
}

/// What a key does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    Quit,
    Help,
    Back,
    Up,
    Down,
    Select,
    Revalidate,
    OpenMap,
    OpenRecord,
    OpenRun,
    EditProfile,
    NewProfile,
    PanLeft,
    PanRight,
    PanUp,
    PanDown,
    ZoomIn,
    ZoomOut,
    Recentre,
    Follow,
    Faster,
    Slower,
    TurnLeft,
    TurnRight,
    StopRobot,
    NamePoi,
    ToggleTwoWay,
    Finish,
    Undo,
    Cancel,
    SwitchList,
    Start,
    Acknowledge,
    ManualStop,
    SpeedRealTime,
    SpeedTen,
    SpeedMax,
    Save,
    Yes,
    No,
    Accept,
    Erase,
    NewSite,
    EditPois,
    CursorWest,
    CursorEast,
    CursorNorth,
    CursorSouth,
    CursorFarWest,
    CursorFarEast,
    CursorFarNorth,
    CursorFarSouth,
    YawLeft,
    YawRight,
    AnyHeading,
    AddPoi,
    NextPoi,
    PlacePoi,
    RemovePoi,
    Guided,
    EditVia,
    ToggleOutdoor,
    NextField,
    PreviousField,
}

/// One row of the table.
#[derive(Debug, Clone, Copy)]
pub struct KeyBinding {
    /// How the key is written in the bar and the help, e.g. `↑/w`.
    pub label: &'static str,
    pub codes: &'static [KeyCode],
    pub scope: Scope,
    pub command: Command,
    /// One word for the key bar.
    pub short: &'static str,
    /// A sentence for the help overlay.
    pub description: &'static str,
}

use Command as C;
use KeyCode as K;
use Scope as S;

const fn b(
    label: &'static str,
    codes: &'static [KeyCode],
    scope: Scope,
    command: Command,
    short: &'static str,
    description: &'static str,
) -> KeyBinding {
    KeyBinding {
        label,
        codes,
        scope,
        command,
        short,
        description,
    }
}

/// The whole table, in the order the bar and the help show it.
// One row per binding: the table reads best unwrapped.
#[rustfmt::skip]
pub const BINDINGS: &[KeyBinding] = &[
    b("↑/k", &[K::Up, K::Char('k')], S::Home, C::Up, "up", "select the previous file"),
    b("↓/j", &[K::Down, K::Char('j')], S::Home, C::Down, "down", "select the next file"),
    b("Enter", &[K::Enter], S::Home, C::Select, "open", "open: a mission on the map, a profile in the form"),
    b("v", &[K::Char('v')], S::Home, C::Revalidate, "validate", "validate every file again"),
    b("m", &[K::Char('m')], S::Home, C::OpenMap, "map", "show the site's map and route graph"),
    b("r", &[K::Char('r')], S::Home, C::OpenRecord, "record", "record a new route edge by driving"),
    b("g", &[K::Char('g')], S::Home, C::OpenRun, "run", "start a dry run in the simulator"),
    b("e", &[K::Char('e')], S::Home, C::EditProfile, "edit", "edit the selected profile"),
    b("n", &[K::Char('n')], S::Home, C::NewProfile, "new", "create a new profile"),
    b("s", &[K::Char('s')], S::Home, C::NewSite, "new site", "create a site from a SLAM map (map_server YAML)"),
    b("p", &[K::Char('p')], S::Home, C::EditPois, "POIs", "place, move and remove the site's POIs on the map"),
    b("←/h", &[K::Left, K::Char('h')], S::Map, C::PanLeft, "pan", "pan west"),
    b("→/l", &[K::Right, K::Char('l')], S::Map, C::PanRight, "pan", "pan east"),
    b("↑/k", &[K::Up, K::Char('k')], S::Map, C::PanUp, "pan", "pan north"),
    b("↓/j", &[K::Down, K::Char('j')], S::Map, C::PanDown, "pan", "pan south"),
    b("+", &[K::Char('+'), K::Char('=')], S::Map, C::ZoomIn, "zoom in", "zoom in (halve the width shown)"),
    b("-", &[K::Char('-')], S::Map, C::ZoomOut, "zoom out", "zoom out (double the width shown)"),
    b("c", &[K::Char('c')], S::Map, C::Recentre, "centre", "recentre on the whole site"),
    b("f", &[K::Char('f')], S::Map, C::Follow, "follow", "follow the robot on or off"),
    b("p", &[K::Char('p')], S::Map, C::EditPois, "POIs", "edit POIs with a cursor at the centre of the view"),
    b("Esc", &[K::Esc], S::Map, C::Back, "home", "back to the home screen"),
    b("↑/k", &[K::Up, K::Char('k')], S::RecordPick, C::Up, "up", "select the previous POI"),
    b("↓/j", &[K::Down, K::Char('j')], S::RecordPick, C::Down, "down", "select the next POI"),
    b("Enter", &[K::Enter], S::RecordPick, C::Start, "start", "start recording from the selected POI"),
    b("p", &[K::Char('p')], S::RecordPick, C::Guided, "pilot", "guided: the pilot drives from the selected POI to another"),
    b("u", &[K::Char('u')], S::RecordPick, C::Undo, "undo", "undo the last recorded edge"),
    b("Esc", &[K::Esc], S::RecordPick, C::Back, "home", "back to the home screen"),
    b("↑/w", &[K::Up, K::Char('w')], S::Record, C::Faster, "faster", "speed up by 0.1 m/s"),
    b("↓/s", &[K::Down, K::Char('s')], S::Record, C::Slower, "slower", "slow down by 0.1 m/s (down to reversing slowly)"),
    b("←/a", &[K::Left, K::Char('a')], S::Record, C::TurnLeft, "left", "turn left 0.1 rad/s more"),
    b("→/d", &[K::Right, K::Char('d')], S::Record, C::TurnRight, "right", "turn right 0.1 rad/s more"),
    b("space", &[K::Char(' ')], S::Record, C::StopRobot, "stop", "stop the robot (speed and turn to zero)"),
    b("n", &[K::Char('n')], S::Record, C::NamePoi, "name", "name the POI the edge will end at"),
    b("t", &[K::Char('t')], S::Record, C::ToggleTwoWay, "2-way", "record the edge in both directions or one"),
    b("Enter", &[K::Enter], S::Record, C::Finish, "save", "finish the edge and save it to the routes file"),
    b("u", &[K::Char('u')], S::Record, C::Undo, "undo", "undo the last recorded edge"),
    b("Esc", &[K::Esc], S::Record, C::Cancel, "cancel", "cancel this recording (nothing is saved)"),
    b("Tab", &[K::Tab], S::RunPick, C::SwitchList, "switch", "switch between the mission and profile lists"),
    b("↑/k", &[K::Up, K::Char('k')], S::RunPick, C::Up, "up", "select the previous item"),
    b("↓/j", &[K::Down, K::Char('j')], S::RunPick, C::Down, "down", "select the next item"),
    b("Enter", &[K::Enter], S::RunPick, C::Start, "start", "start the dry run"),
    b("Esc", &[K::Esc], S::RunPick, C::Back, "home", "back to the home screen"),
    b("space", &[K::Char(' ')], S::Running, C::Acknowledge, "ack", "press the handle button (acknowledge, go on)"),
    b("x", &[K::Char('x')], S::Running, C::ManualStop, "stop", "manual stop"),
    b("1", &[K::Char('1')], S::Running, C::SpeedRealTime, "1×", "simulate in real time"),
    b("2", &[K::Char('2')], S::Running, C::SpeedTen, "10×", "simulate ten times faster"),
    b("3", &[K::Char('3')], S::Running, C::SpeedMax, "max", "simulate as fast as possible"),
    b("f", &[K::Char('f')], S::Running, C::Follow, "follow", "follow the robot on or off"),
    b("Esc", &[K::Esc], S::Running, C::Back, "leave", "leave the run (it is stopped first)"),
    b("↑/k", &[K::Up, K::Char('k')], S::Profile, C::Up, "up", "select the previous field"),
    b("↓/j", &[K::Down, K::Char('j')], S::Profile, C::Down, "down", "select the next field"),
    b("Enter", &[K::Enter], S::Profile, C::Select, "edit", "edit the selected field"),
    b("w", &[K::Char('w')], S::Profile, C::Save, "write", "write the profile (comments are kept)"),
    b("Esc", &[K::Esc], S::Profile, C::Back, "home", "back to the home screen (unsaved edits are lost)"),
    b("←/h", &[K::Left, K::Char('h')], S::PoiEdit, C::CursorWest, "W", "move the cursor 0.1 m west"),
    b("→/l", &[K::Right, K::Char('l')], S::PoiEdit, C::CursorEast, "E", "move the cursor 0.1 m east"),
    b("↑/k", &[K::Up, K::Char('k')], S::PoiEdit, C::CursorNorth, "N", "move the cursor 0.1 m north"),
    b("↓/j", &[K::Down, K::Char('j')], S::PoiEdit, C::CursorSouth, "S", "move the cursor 0.1 m south"),
    b("⇧←/H", &[K::Char('H')], S::PoiEdit, C::CursorFarWest, "far", "move the cursor 1 m west (shift+arrow or capital letter)"),
    b("⇧→/L", &[K::Char('L')], S::PoiEdit, C::CursorFarEast, "far", "move the cursor 1 m east"),
    b("⇧↑/K", &[K::Char('K')], S::PoiEdit, C::CursorFarNorth, "far", "move the cursor 1 m north"),
    b("⇧↓/J", &[K::Char('J')], S::PoiEdit, C::CursorFarSouth, "far", "move the cursor 1 m south"),
    b("[", &[K::Char('[')], S::PoiEdit, C::YawLeft, "yaw+", "turn the heading 15° left (the way out, user behind)"),
    b("]", &[K::Char(']')], S::PoiEdit, C::YawRight, "yaw-", "turn the heading 15° right"),
    b("y", &[K::Char('y')], S::PoiEdit, C::AnyHeading, "any yaw", "any heading that fits, or a fixed one again"),
    b("a", &[K::Char('a')], S::PoiEdit, C::AddPoi, "add", "add a POI at the cursor (asks for its name)"),
    b("Tab", &[K::Tab], S::PoiEdit, C::NextPoi, "select", "select the next POI (the cursor jumps to it)"),
    b("Enter", &[K::Enter], S::PoiEdit, C::PlacePoi, "move", "pick up the selected POI to move it; again puts it down"),
    b("x", &[K::Char('x')], S::PoiEdit, C::RemovePoi, "remove", "remove the selected POI (refused if edges use it)"),
    b("+", &[K::Char('+'), K::Char('=')], S::PoiEdit, C::ZoomIn, "zoom in", "zoom in (halve the width shown)"),
    b("-", &[K::Char('-')], S::PoiEdit, C::ZoomOut, "zoom out", "zoom out (double the width shown)"),
    b("Esc", &[K::Esc], S::PoiEdit, C::Back, "back", "stop moving the POI, or back to the home screen"),
    b("↑/k", &[K::Up, K::Char('k')], S::GuidedPick, C::Up, "up", "select the previous end POI"),
    b("↓/j", &[K::Down, K::Char('j')], S::GuidedPick, C::Down, "down", "select the next end POI"),
    b("v", &[K::Char('v')], S::GuidedPick, C::EditVia, "via", "type the waypoints, X,Y;X,Y in metres"),
    b("t", &[K::Char('t')], S::GuidedPick, C::ToggleTwoWay, "2-way", "record the edge in both directions or one"),
    b("o", &[K::Char('o')], S::GuidedPick, C::ToggleOutdoor, "outdoor", "mark the edge outdoor or indoor"),
    b("Enter", &[K::Enter], S::GuidedPick, C::Start, "drive", "start the pilot: it drives and records the edge"),
    b("Esc", &[K::Esc], S::GuidedPick, C::Back, "back", "back to choosing the start POI"),
    b("Esc", &[K::Esc], S::Guided, C::Cancel, "stop", "stop the pilot (nothing is saved)"),
    b("Tab/↓", &[K::Tab, K::Down], S::Form, C::NextField, "next", "go to the next field"),
    b("⇧Tab/↑", &[K::BackTab, K::Up], S::Form, C::PreviousField, "previous", "go to the previous field"),
    b("Enter", &[K::Enter], S::Form, C::Accept, "create", "create the site and load it"),
    b("Backspace", &[K::Backspace], S::Form, C::Erase, "erase", "erase the last character"),
    b("Esc", &[K::Esc], S::Form, C::Cancel, "cancel", "close the form (nothing is written)"),
    b("y", &[K::Char('y')], S::Confirm, C::Yes, "yes", "yes"),
    b("n", &[K::Char('n'), K::Esc], S::Confirm, C::No, "no", "no"),
    b("Enter", &[K::Enter], S::Text, C::Accept, "accept", "accept the text"),
    b("Backspace", &[K::Backspace], S::Text, C::Erase, "erase", "erase the last character"),
    b("Esc", &[K::Esc], S::Text, C::Cancel, "cancel", "cancel the input"),
    b("?", &[K::Char('?')], S::Global, C::Help, "help", "show or hide this help"),
    b("q", &[K::Char('q')], S::Global, C::Quit, "quit", "quit (the terminal is restored)"),
];

/// The command bound to `code` in the first of `scopes` that binds it.
pub fn lookup(scopes: &[Scope], code: KeyCode) -> Option<Command> {
    scopes.iter().find_map(|s| {
        BINDINGS
            .iter()
            .find(|b| b.scope == *s && b.codes.contains(&code))
            .map(|b| b.command)
    })
}

/// The bindings of `scopes`, in table order within each scope.
pub fn bindings_of(scopes: &[Scope]) -> Vec<&'static KeyBinding> {
    scopes
        .iter()
        .flat_map(|s| BINDINGS.iter().filter(move |b| b.scope == *s))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_key_is_bound_twice_in_one_scope() {
        for s in Scope::ALL {
            let mut seen: Vec<KeyCode> = Vec::new();
            for b in BINDINGS.iter().filter(|b| b.scope == s) {
                for c in b.codes {
                    assert!(!seen.contains(c), "{c:?} bound twice in {s:?}");
                    seen.push(*c);
                }
            }
        }
    }

    #[test]
    fn descriptions_fit_the_help_overlay() {
        // The overlay is 76 cells wide: 2 borders, 2 + 10 for the key column.
        for b in BINDINGS {
            assert!(b.description.chars().count() <= 62, "{}", b.description);
        }
    }

    #[test]
    fn lookup_prefers_the_first_scope() {
        assert_eq!(
            lookup(&[Scope::Record, Scope::Global], KeyCode::Up),
            Some(Command::Faster)
        );
        assert_eq!(
            lookup(&[Scope::Map, Scope::Global], KeyCode::Up),
            Some(Command::PanUp)
        );
        assert_eq!(
            lookup(&[Scope::Map, Scope::Global], KeyCode::Char('q')),
            Some(Command::Quit)
        );
        assert_eq!(lookup(&[Scope::Text], KeyCode::Char('q')), None);
    }
}
