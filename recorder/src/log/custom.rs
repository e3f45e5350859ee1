//! Our own channels next to the well-known ones (docs/design.md §6): `/telemetry`
//! (JSON with a JSON Schema, so Foxglove's Plot and Raw Messages panels read
//! every field by name) and `/fsm/state` (the supervisor state each tick, a
//! protobuf message from foxglove's `Encode` derive).

use budde_core::stack::Outputs;
use foxglove::Encode;
use foxglove::Schema;
use foxglove::bytes::BufMut;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Schema name of `/telemetry`: stable, unlike a Rust type path, so old logs
/// keep matching panels after a refactor.
pub const TELEMETRY_SCHEMA_NAME: &str = "budde.Telemetry";

/// What the stack reports about itself in one tick. Non-finite numbers are
/// written as JSON `null` (serde_json's rule), never as invalid JSON.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TelemetryMessage {
    /// Tick time, s.
    pub t_s: f64,
    /// Supervisor state, the paper's name (e.g. "CRUISE").
    pub state: String,
    /// Speed reference to the balancing controller, m/s.
    pub v_ref_mps: f64,
    /// Yaw-rate reference, rad/s.
    pub omega_ref_rps: f64,
    /// Distance-controller output, m/s.
    pub v_dist_mps: f64,
    /// DWA command, when the planner found one.
    pub v_dwa_mps: Option<f64>,
    pub omega_dwa_rps: Option<f64>,
    /// Load-cell force on the handle, N.
    pub handle_force_n: f64,
    /// Tether force setpoint, N.
    pub tether_force_ref_n: f64,
    /// Robot–user distance along the heading, m (absent when the user is not tracked).
    pub user_distance_m: Option<f64>,
    pub user_speed_mps: Option<f64>,
    /// Localization quality in [0, 1].
    pub localization_quality: f64,
    /// Arc length along the mission plan, m.
    pub station_m: f64,
    pub remaining_m: f64,
    pub track_count: u64,
}

impl TelemetryMessage {
    pub fn from_outputs(outputs: &Outputs) -> Self {
        let t = &outputs.telemetry;
        Self {
            t_s: outputs.t_s,
            state: outputs.state.paper_name().to_string(),
            v_ref_mps: outputs.v_ref_mps,
            omega_ref_rps: outputs.omega_ref_rps,
            v_dist_mps: t.v_dist_mps,
            v_dwa_mps: t.v_dwa_mps,
            omega_dwa_rps: t.omega_dwa_rps,
            handle_force_n: t.handle_force_n,
            tether_force_ref_n: outputs.tether.force_ref_n,
            user_distance_m: t.user_distance_m,
            user_speed_mps: t.user_speed_mps,
            localization_quality: t.localization_quality,
            station_m: t.station_m,
            remaining_m: t.remaining_m,
            track_count: t.tracks.len() as u64,
        }
    }

    /// The JSON Schema (draft 7, definitions inlined: Foxglove does not follow `$ref`).
    pub fn json_schema() -> serde_json::Value {
        let generator = schemars::generate::SchemaSettings::draft07()
            .with(|s| s.inline_subschemas = true)
            .into_generator();
        generator.into_root_schema_for::<Self>().to_value()
    }
}

impl Encode for TelemetryMessage {
    type Error = serde_json::Error;

    fn get_schema() -> Option<Schema> {
        // Serialising a `serde_json::Value` cannot fail; `None` would only mean
        // a log without a schema, still readable as JSON.
        let data = serde_json::to_vec(&Self::json_schema()).ok()?;
        Some(Schema::new(TELEMETRY_SCHEMA_NAME, "jsonschema", data))
    }

    fn get_message_encoding() -> String {
        "json".to_string()
    }

    fn encode(&self, buf: &mut impl BufMut) -> Result<(), Self::Error> {
        serde_json::to_writer(buf.writer(), self)
    }
}

/// `/fsm/state`: the supervisor state each tick (schema `fsmstate.FsmState`).
#[derive(Debug, Clone, PartialEq, Encode)]
pub struct FsmState {
    /// The paper's name of the state, e.g. "STOPPED HUMAN".
    pub state: String,
    pub t_s: f64,
}
