//! `budde plan <mission.toml> [--profile P] [--json]`: the
//! legs with their node sequences and lengths, the total length and the
//! expected duration at the profile's speed cap.

use crate::render::render;
use budde_core::config::validate::Validator;
use budde_core::planning::plan::MissionPlan;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Debug, Serialize)]
struct PlanOut {
    mission: String,
    site: String,
    profile: String,
    speed_cap_mps: f64,
    legs: Vec<LegOut>,
    length_m: f64,
    expected_duration_s: f64,
    pois: Vec<PoiOut>,
    cues: Vec<CueOut>,
}

#[derive(Debug, Serialize)]
struct LegOut {
    from: String,
    to: String,
    nodes: Vec<NodeOut>,
    edges: Vec<u64>,
    length_m: f64,
    expected_duration_s: f64,
}

#[derive(Debug, Serialize)]
struct NodeOut {
    id: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    name: Option<String>,
}

#[derive(Debug, Serialize)]
struct PoiOut {
    name: String,
    station_m: f64,
}

#[derive(Debug, Serialize)]
struct CueOut {
    kind: String,
    station_m: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    text: Option<String>,
}

fn round3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

pub fn run(mission: &Path, profile: Option<PathBuf>, json: bool) -> ExitCode {
    if !mission.exists() {
        eprintln!("error: {} does not exist", mission.display());
        return ExitCode::FAILURE;
    }
    let mut v = Validator::default();
    let bundle = v.load_mission(mission);
    let override_profile = profile.as_ref().map(|p| v.profile(p));
    let report = v.finish();
    for d in &report.diagnostics {
        eprintln!("{}", render(d));
    }
    let (Some(b), false) = (bundle, report.error_count() > 0) else {
        eprintln!("error: the mission is invalid: fix the errors above (see `budde validate`)");
        return ExitCode::from(1);
    };
    let profile = match override_profile {
        Some(Some((p, _))) => p,
        Some(None) => return ExitCode::from(1),
        None => b.profile.clone(),
    };
    let stops: Vec<&str> = b.mission.stops.iter().map(|s| s.poi.as_str()).collect();
    let plan = match MissionPlan::build(&b.site.graph, &b.mission.start, &stops) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error[{}]: {e}", e.code());
            return ExitCode::from(1);
        }
    };
    let speed = profile.speed_cap_mps;
    let graph = &b.site.graph;
    let out = PlanOut {
        mission: b.mission.name.clone(),
        site: b.site.site.name.clone(),
        profile: profile.name.clone(),
        speed_cap_mps: speed,
        legs: plan
            .legs
            .iter()
            .map(|l| LegOut {
                from: l.from.clone(),
                to: l.to.clone(),
                nodes: l
                    .node_ids
                    .iter()
                    .map(|id| NodeOut {
                        id: *id,
                        name: graph
                            .node_by_id(*id)
                            .and_then(|n| n.name().map(str::to_string)),
                    })
                    .collect(),
                edges: l.edge_ids.clone(),
                length_m: round3(l.length_m),
                expected_duration_s: round3(l.length_m / speed),
            })
            .collect(),
        length_m: round3(plan.length_m()),
        expected_duration_s: round3(plan.length_m() / speed),
        pois: plan
            .pois
            .iter()
            .map(|(name, s)| PoiOut {
                name: name.clone(),
                station_m: round3(*s),
            })
            .collect(),
        cues: plan
            .cues
            .iter()
            .map(|c| CueOut {
                kind: format!("{:?}", c.kind).to_lowercase(),
                station_m: round3(c.station_m),
                text: c.text.clone(),
            })
            .collect(),
    };
    if json {
        println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
    } else {
        print_human(&out);
    }
    ExitCode::SUCCESS
}

fn print_human(p: &PlanOut) {
    println!(
        "mission {} on site {} (profile {}, {} m/s)",
        p.mission, p.site, p.profile, p.speed_cap_mps
    );
    for (i, l) in p.legs.iter().enumerate() {
        let nodes: Vec<String> = l
            .nodes
            .iter()
            .map(|n| n.name.clone().unwrap_or_else(|| format!("#{}", n.id)))
            .collect();
        println!(
            "  leg {}: {} → {}  {:.1} m  ~{:.0} s  via {}",
            i + 1,
            l.from,
            l.to,
            l.length_m,
            l.expected_duration_s,
            nodes.join(" → ")
        );
    }
    println!(
        "  total {:.1} m, ~{:.0} s at the speed cap",
        p.length_m, p.expected_duration_s
    );
    for c in &p.cues {
        println!(
            "  cue at {:>6.1} m: {}{}",
            c.station_m,
            c.kind,
            c.text
                .as_deref()
                .map(|t| format!(" — {t}"))
                .unwrap_or_default()
        );
    }
}
