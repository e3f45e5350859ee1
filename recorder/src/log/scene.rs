//! Scene entities for Foxglove's 3D panel (docs/design.md §6): tracks, the mission and
//! local plans, and the simulated people, as `SceneUpdate`s in the map frame.
//!
//! Tracks and people are replaced wholesale every tick (a delete-all before the
//! new entities, which Foxglove applies first), so a track that vanished does
//! not linger. The mission plan and the local plan have fixed entity ids, so
//! the mission line published once stays while the local plan is replaced.

use budde_core::geom::Pose2;
use budde_core::planning::plan::MissionPlan;
use budde_core::sim::{GroundTruth, PersonTruth};
use budde_core::stack::TrackView;
use foxglove::messages::line_primitive::Type as LineType;
use foxglove::messages::scene_entity_deletion::Type as DeletionType;
use foxglove::messages::{
    Color, CylinderPrimitive, LinePrimitive, Point3, SceneEntity, SceneEntityDeletion, SceneUpdate,
    TextPrimitive, Vector3,
};

use super::schemas::{MAP_FRAME, pose_at, timestamp};

/// Drawn size of a track (the tracker keeps no extent): a person-sized cylinder.
pub const TRACK_DIAMETER_M: f64 = 0.5;
pub const TRACK_HEIGHT_M: f64 = 1.7;

/// Entity id of the mission polyline on `/scene/plan`.
pub const MISSION_PLAN_ID: &str = "mission_plan";
/// Entity id of the chosen DWA trajectory on `/scene/plan`.
pub const LOCAL_PLAN_ID: &str = "local_plan";

/// The guided user's track.
pub const USER_COLOR: Color = Color {
    r: 0.1,
    g: 0.8,
    b: 0.2,
    a: 0.9,
};
/// A confirmed track that is not the user.
pub const CONFIRMED_COLOR: Color = Color {
    r: 0.2,
    g: 0.5,
    b: 1.0,
    a: 0.8,
};
/// A tentative track (not yet confirmed).
pub const TENTATIVE_COLOR: Color = Color {
    r: 0.6,
    g: 0.6,
    b: 0.6,
    a: 0.5,
};
const PEDESTRIAN_COLOR: Color = Color {
    r: 1.0,
    g: 0.55,
    b: 0.1,
    a: 0.6,
};
const TRUTH_USER_COLOR: Color = Color {
    r: 0.7,
    g: 0.2,
    b: 0.9,
    a: 0.6,
};
const MISSION_COLOR: Color = Color {
    r: 1.0,
    g: 0.85,
    b: 0.0,
    a: 1.0,
};
const LOCAL_PLAN_COLOR: Color = Color {
    r: 0.0,
    g: 0.9,
    b: 0.9,
    a: 1.0,
};
const LABEL_COLOR: Color = Color {
    r: 1.0,
    g: 1.0,
    b: 1.0,
    a: 1.0,
};

/// The colour a track is drawn in: user, confirmed or tentative.
pub fn track_color(track: &TrackView) -> Color {
    if track.is_user {
        USER_COLOR
    } else if track.confirmed {
        CONFIRMED_COLOR
    } else {
        TENTATIVE_COLOR
    }
}

/// The label over a track: `user 3`, `3`, or `3?` while tentative.
pub fn track_label(track: &TrackView) -> String {
    match (track.is_user, track.confirmed) {
        (true, _) => format!("user {}", track.id),
        (false, true) => track.id.to_string(),
        (false, false) => format!("{}?", track.id),
    }
}

fn delete_all(t_ns: u64) -> SceneEntityDeletion {
    SceneEntityDeletion {
        timestamp: Some(timestamp(t_ns)),
        r#type: DeletionType::All as i32,
        id: String::new(),
    }
}

fn entity(id: String, t_ns: u64) -> SceneEntity {
    SceneEntity {
        timestamp: Some(timestamp(t_ns)),
        frame_id: MAP_FRAME.to_string(),
        id,
        // No lifetime: an entity lives until replaced or deleted.
        lifetime: None,
        ..Default::default()
    }
}

fn cylinder(x_m: f64, y_m: f64, diameter_m: f64, height_m: f64, color: Color) -> CylinderPrimitive {
    CylinderPrimitive {
        pose: Some(pose_at(x_m, y_m, 0.5 * height_m, 0.0)),
        size: Some(Vector3 {
            x: diameter_m,
            y: diameter_m,
            z: height_m,
        }),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color: Some(color),
    }
}

/// `/scene/tracks`: a cylinder and an id label per track.
pub fn tracks_scene(tracks: &[TrackView], t_ns: u64) -> SceneUpdate {
    let entities = tracks
        .iter()
        .map(|track| {
            let (x_m, y_m) = (track.position.x, track.position.y);
            let mut e = entity(format!("track/{}", track.id), t_ns);
            e.cylinders.push(cylinder(
                x_m,
                y_m,
                TRACK_DIAMETER_M,
                TRACK_HEIGHT_M,
                track_color(track),
            ));
            e.texts.push(TextPrimitive {
                pose: Some(pose_at(x_m, y_m, TRACK_HEIGHT_M + 0.3, 0.0)),
                billboard: true,
                font_size: 14.0,
                scale_invariant: true,
                color: Some(LABEL_COLOR),
                text: track_label(track),
            });
            e
        })
        .collect();
    SceneUpdate {
        deletions: vec![delete_all(t_ns)],
        entities,
    }
}

fn person_cylinder(person: &PersonTruth, color: Color) -> CylinderPrimitive {
    cylinder(
        person.position.x,
        person.position.y,
        2.0 * person.radius_m,
        person.height_m,
        color,
    )
}

/// `/scene/people`: the simulated user and pedestrians, as they really are.
pub fn people_scene(truth: &GroundTruth, t_ns: u64) -> SceneUpdate {
    let user = std::iter::once((&truth.user, TRUTH_USER_COLOR));
    let others = truth.pedestrians.iter().map(|p| (p, PEDESTRIAN_COLOR));
    let entities = user
        .chain(others)
        .map(|(person, color)| {
            let mut e = entity(format!("person/{}", person.id), t_ns);
            e.cylinders.push(person_cylinder(person, color));
            e
        })
        .collect();
    SceneUpdate {
        deletions: vec![delete_all(t_ns)],
        entities,
    }
}

fn line_strip(points: Vec<Point3>, thickness_px: f64, color: Color) -> LinePrimitive {
    LinePrimitive {
        r#type: LineType::LineStrip as i32,
        pose: Some(pose_at(0.0, 0.0, 0.0, 0.0)),
        thickness: thickness_px,
        scale_invariant: true,
        points,
        color: Some(color),
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

/// `/scene/plan` at start: the joined mission polyline, just above the floor.
pub fn mission_plan_scene(plan: &MissionPlan, t_ns: u64) -> SceneUpdate {
    let points = plan
        .polyline
        .iter()
        .map(|p| Point3 {
            x: p.x,
            y: p.y,
            z: 0.02,
        })
        .collect();
    let mut e = entity(MISSION_PLAN_ID.to_string(), t_ns);
    e.lines.push(line_strip(points, 4.0, MISSION_COLOR));
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![e],
    }
}

/// `/scene/plan` each tick: the chosen DWA trajectory, or its deletion when
/// the planner has none (so a stale trajectory is not shown).
pub fn local_plan_scene(local_plan: &[Pose2], t_ns: u64) -> SceneUpdate {
    if local_plan.is_empty() {
        return SceneUpdate {
            deletions: vec![SceneEntityDeletion {
                timestamp: Some(timestamp(t_ns)),
                r#type: DeletionType::MatchingId as i32,
                id: LOCAL_PLAN_ID.to_string(),
            }],
            entities: Vec::new(),
        };
    }
    let points = local_plan
        .iter()
        .map(|p| Point3 {
            x: p.x_m,
            y: p.y_m,
            z: 0.04,
        })
        .collect();
    let mut e = entity(LOCAL_PLAN_ID.to_string(), t_ns);
    e.lines.push(line_strip(points, 3.0, LOCAL_PLAN_COLOR));
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![e],
    }
}
