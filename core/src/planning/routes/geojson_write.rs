//! Writing Nav2 Route Server GeoJSON (docs/design.md §3 "Route graph"): pretty JSON
//! with Nav2's 4-space indent, `type` first and `features` last, each
//! feature's ids first, then its kept properties; atomic save.

use std::path::Path;

use serde::ser::{Serialize, SerializeMap, SerializeSeq, Serializer};
use serde_json::{Map, Value};

use super::error::RouteError;
use super::{EdgeGeometryKind, RouteEdge, RouteGraph, RouteNode};
use crate::geom::Vec2;

impl RouteGraph {
    /// Writes the graph atomically (`crate::atomic_write`: a temporary file in the
    /// same folder, fsynced, renamed, the folder fsynced).
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), RouteError> {
        let path = path.as_ref();
        let io = |action, e: std::io::Error| RouteError::Io {
            path: path.display().to_string(),
            action,
            message: e.to_string(),
        };
        crate::atomic_write::write_atomic(path, self.to_string().as_bytes()).map_err(|e| {
            let action = match &e {
                crate::atomic_write::AtomicWriteError::Io { action, .. } => *action,
                crate::atomic_write::AtomicWriteError::Injected(_) => "write",
            };
            io(action, e.into())
        })
    }

    /// Pretty GeoJSON (4-space indent, as Nav2 writes), nodes first, then edges.
    #[allow(clippy::inherent_to_string)] // No Display: this is a file format.
    pub fn to_string(&self) -> String {
        let mut out = Vec::new();
        let formatter = serde_json::ser::PrettyFormatter::with_indent(b"    ");
        let mut ser = serde_json::Serializer::with_formatter(&mut out, formatter);
        // Serializing Values and maps of Values into memory cannot fail.
        if CollectionOut(self).serialize(&mut ser).is_err() {
            return String::new();
        }
        out.push(b'\n');
        String::from_utf8(out).unwrap_or_default()
    }
}

struct CollectionOut<'a>(&'a RouteGraph);
struct NodeOut<'a>(&'a RouteNode);
struct EdgeOut<'a>(&'a RouteEdge);

fn coords(p: &Vec2) -> [f64; 2] {
    [p.x, p.y]
}

impl Serialize for CollectionOut<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let g = self.0;
        let mut map = s.serialize_map(None)?;
        map.serialize_entry(
            "type",
            g.collection_members
                .get("type")
                .unwrap_or(&Value::from("FeatureCollection")),
        )?;
        // `features` is ours to write, whatever a caller put in the members.
        let kept = |k: &&String| *k != "type" && *k != "features";
        for (k, v) in g.collection_members.iter().filter(|(k, _)| kept(k)) {
            map.serialize_entry(k, v)?;
        }
        struct Features<'a>(&'a RouteGraph);
        impl Serialize for Features<'_> {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let g = self.0;
                let mut seq = s.serialize_seq(None)?;
                for n in g.nodes() {
                    seq.serialize_element(&NodeOut(n))?;
                }
                for e in g.edges() {
                    seq.serialize_element(&EdgeOut(e))?;
                }
                for f in &g.other_features {
                    seq.serialize_element(f)?;
                }
                seq.end()
            }
        }
        map.serialize_entry("features", &Features(g))?;
        map.end()
    }
}

/// `properties` with the ids first, then the kept members.
struct PropsOut<'a> {
    ids: Vec<(&'static str, u64)>,
    rest: &'a Map<String, Value>,
}

impl Serialize for PropsOut<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(None)?;
        for (k, v) in &self.ids {
            map.serialize_entry(k, v)?;
        }
        for (k, v) in self.rest {
            if !self.ids.iter().any(|(id_key, _)| id_key == k) {
                map.serialize_entry(k, v)?;
            }
        }
        map.end()
    }
}

impl Serialize for NodeOut<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let n = self.0;
        let mut map = s.serialize_map(None)?;
        map.serialize_entry("type", "Feature")?;
        for (k, v) in &n.extra_members {
            map.serialize_entry(k, v)?;
        }
        map.serialize_entry(
            "properties",
            &PropsOut {
                ids: vec![("id", n.id)],
                rest: &n.properties,
            },
        )?;
        map.serialize_entry(
            "geometry",
            &serde_json::json!({ "type": "Point", "coordinates": coords(&n.position) }),
        )?;
        map.end()
    }
}

impl Serialize for EdgeOut<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let e = self.0;
        let points: Vec<[f64; 2]> = e.polyline.iter().map(coords).collect();
        let geometry = match e.geometry_kind {
            EdgeGeometryKind::LineString => {
                serde_json::json!({ "type": "LineString", "coordinates": points })
            }
            EdgeGeometryKind::MultiLineString => {
                serde_json::json!({ "type": "MultiLineString", "coordinates": [points] })
            }
        };
        let mut map = s.serialize_map(None)?;
        map.serialize_entry("type", "Feature")?;
        for (k, v) in &e.extra_members {
            map.serialize_entry(k, v)?;
        }
        map.serialize_entry(
            "properties",
            &PropsOut {
                ids: vec![("id", e.id), ("startid", e.start_id), ("endid", e.end_id)],
                rest: &e.properties,
            },
        )?;
        map.serialize_entry("geometry", &geometry)?;
        map.end()
    }
}
