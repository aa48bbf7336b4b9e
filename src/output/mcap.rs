//! `run.mcap`: time-stamped fields, membranes, events and log lines for Foxglove and `render`.
//!
//! Messages are JSON with JSON Schema schemas. Topics: `/cell/<id>/fields`, `/cell/<id>/membrane`,
//! `/cell/<id>/pressure` (the pressure values along the contour), `/events`, `/log`. `foxglove.Grid`,
//! `foxglove.SceneUpdate` and `foxglove.Log` follow Foxglove's published schemas field by field (names, types, enum values; the
//! Grid's `data` is base64 of little-endian FLOAT32 cells, row-major); `/events` has a schema of its
//! own. Log time is simulated time in nanoseconds. The writer knows nothing of physics.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

use base64::Engine;
use serde_json::{json, Value};

use super::atomic::write_atomic;
use crate::error::Error;

/// One lattice snapshot: `fields` are named FLOAT32 layers of `nx` × `ny` cells, row-major from the
/// corner at `origin`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridFrame {
    pub time_ns: u64,
    pub cell_id: u64,
    pub origin: (f64, f64),
    pub cell_size: f64,
    pub nx: usize,
    pub ny: usize,
    pub fields: Vec<(String, Vec<f32>)>,
}

/// One closed contour with a colour and a value (total pressure, Pa) per point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContourFrame {
    pub time_ns: u64,
    pub cell_id: u64,
    pub points: Vec<(f64, f64)>,
    pub colours: Vec<[f32; 4]>,
    pub pressure_pa: Vec<f64>,
}

/// A life event: birth, division, fate or quarantine.
#[derive(Debug, Clone, PartialEq)]
pub struct EventRecord {
    pub time_ns: u64,
    pub kind: &'static str,
    pub cell_id: u64,
    pub detail: Value,
}

/// Foxglove log levels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    Info = 2,
    Warning = 3,
}

/// Everything that goes into one MCAP file (the frames borrowed from their owners).
#[derive(Debug, Default)]
pub struct McapContent<'a> {
    pub grids: Vec<&'a GridFrame>,
    pub contours: Vec<&'a ContourFrame>,
    pub events: Vec<EventRecord>,
    pub logs: Vec<(u64, Level, String)>,
    /// Metadata records: name and key-value pairs.
    pub metadata: Vec<(String, BTreeMap<String, String>)>,
}

fn time(ns: u64) -> Value {
    json!({ "sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000 })
}

fn vector(keys: &[&str]) -> Value {
    let props: serde_json::Map<String, Value> =
        keys.iter().map(|k| (k.to_string(), json!({ "type": "number" }))).collect();
    json!({ "type": "object", "properties": props })
}

fn time_schema() -> Value {
    json!({ "type": "object", "properties": { "sec": { "type": "integer", "minimum": 0 }, "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 } } })
}

fn pose_schema() -> Value {
    json!({ "type": "object", "properties": { "position": vector(&["x", "y", "z"]), "orientation": vector(&["x", "y", "z", "w"]) } })
}

fn identity_pose(x: f64, y: f64) -> Value {
    json!({ "position": { "x": x, "y": y, "z": 0.0 }, "orientation": { "x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0 } })
}

/// JSON Schema of foxglove.Grid.
pub fn grid_schema() -> Value {
    json!({
        "title": "foxglove.Grid", "type": "object",
        "properties": {
            "timestamp": time_schema(), "frame_id": { "type": "string" }, "pose": pose_schema(),
            "column_count": { "type": "integer", "minimum": 0 }, "cell_size": vector(&["x", "y"]),
            "row_stride": { "type": "integer", "minimum": 0 }, "cell_stride": { "type": "integer", "minimum": 0 },
            "fields": { "type": "array", "items": { "type": "object", "properties": {
                "name": { "type": "string" }, "offset": { "type": "integer", "minimum": 0 },
                "type": { "oneOf": (0..=8).map(|k| json!({ "const": k })).collect::<Vec<_>>() } } } },
            "data": { "type": "string", "contentEncoding": "base64" }
        }
    })
}

/// JSON Schema of foxglove.SceneUpdate, with the primitives this program uses (lines).
pub fn scene_update_schema() -> Value {
    let colour = vector(&["r", "g", "b", "a"]);
    let line = json!({ "type": "object", "properties": {
        "type": { "oneOf": [{ "const": 0 }, { "const": 1 }, { "const": 2 }] }, "pose": pose_schema(),
        "thickness": { "type": "number" }, "scale_invariant": { "type": "boolean" },
        "points": { "type": "array", "items": vector(&["x", "y", "z"]) }, "color": colour.clone(),
        "colors": { "type": "array", "items": colour }, "indices": { "type": "array", "items": { "type": "integer", "minimum": 0 } } } });
    json!({
        "title": "foxglove.SceneUpdate", "type": "object",
        "properties": {
            "deletions": { "type": "array", "items": { "type": "object", "properties": {
                "timestamp": time_schema(), "type": { "oneOf": [{ "const": 0 }, { "const": 1 }] }, "id": { "type": "string" } } } },
            "entities": { "type": "array", "items": { "type": "object", "properties": {
                "timestamp": time_schema(), "frame_id": { "type": "string" }, "id": { "type": "string" },
                "lifetime": time_schema(), "frame_locked": { "type": "boolean" },
                "metadata": { "type": "array", "items": { "type": "object", "properties": { "key": { "type": "string" }, "value": { "type": "string" } } } },
                "lines": { "type": "array", "items": line } } } }
        }
    })
}

/// JSON Schema of foxglove.Log.
pub fn log_schema() -> Value {
    json!({
        "title": "foxglove.Log", "type": "object",
        "properties": {
            "timestamp": time_schema(), "level": { "oneOf": (0..=5).map(|k| json!({ "const": k })).collect::<Vec<_>>() },
            "message": { "type": "string" }, "name": { "type": "string" }, "file": { "type": "string" }, "line": { "type": "integer", "minimum": 0 }
        }
    })
}

/// JSON Schema of the `/cell/<id>/pressure` messages: the total pressure at each contour point.
pub fn pressure_schema() -> Value {
    json!({
        "title": "protocell.ContourPressure", "type": "object",
        "properties": {
            "timestamp": time_schema(),
            "x_um": { "type": "array", "items": { "type": "number" } },
            "y_um": { "type": "array", "items": { "type": "number" } },
            "pressure_pa": { "type": "array", "items": { "type": "number" } }
        }
    })
}

/// JSON Schema of the `/events` messages.
pub fn event_schema() -> Value {
    json!({
        "title": "protocell.Event", "type": "object",
        "properties": {
            "timestamp": time_schema(), "kind": { "enum": ["birth", "division", "fate", "quarantine"] },
            "cell_id": { "type": "integer", "minimum": 0 }, "detail": { "type": "object" }
        },
        "required": ["timestamp", "kind", "cell_id"]
    })
}

fn grid_message(g: &GridFrame) -> Value {
    let stride = 4 * g.fields.len();
    let mut data = Vec::with_capacity(stride * g.nx * g.ny);
    for i in 0..g.nx * g.ny {
        for (_, v) in &g.fields {
            data.extend_from_slice(&v[i].to_le_bytes());
        }
    }
    let fields: Vec<Value> =
        g.fields.iter().enumerate().map(|(k, (name, _))| json!({ "name": name, "offset": 4 * k, "type": 7 })).collect();
    json!({
        "timestamp": time(g.time_ns), "frame_id": format!("cell{}", g.cell_id), "pose": identity_pose(g.origin.0, g.origin.1),
        "column_count": g.nx, "cell_size": { "x": g.cell_size, "y": g.cell_size },
        "row_stride": stride * g.nx, "cell_stride": stride, "fields": fields,
        "data": base64::engine::general_purpose::STANDARD.encode(data)
    })
}

fn contour_message(c: &ContourFrame) -> Value {
    let points: Vec<Value> = c.points.iter().map(|&(x, y)| json!({ "x": x, "y": y, "z": 0.0 })).collect();
    let colors: Vec<Value> = c.colours.iter().map(|k| json!({ "r": k[0], "g": k[1], "b": k[2], "a": k[3] })).collect();
    json!({
        "deletions": [],
        "entities": [{
            "timestamp": time(c.time_ns), "frame_id": format!("cell{}", c.cell_id), "id": "membrane",
            "lifetime": time(0), "frame_locked": false, "metadata": [],
            "lines": [{ "type": 1, "pose": identity_pose(0.0, 0.0), "thickness": 0.05, "scale_invariant": false,
                        "points": points, "color": { "r": 1.0, "g": 1.0, "b": 1.0, "a": 1.0 }, "colors": colors, "indices": [] }]
        }]
    })
}

/// Which message of an [`McapContent`] to encode.
#[derive(Debug, Clone, Copy)]
enum Source {
    Grid(usize),
    Membrane(usize),
    Pressure(usize),
    Event(usize),
    Log(usize),
}

impl Source {
    fn encode(self, content: &McapContent<'_>) -> Value {
        match self {
            Source::Grid(k) => grid_message(&content.grids[k]),
            Source::Membrane(k) => contour_message(&content.contours[k]),
            Source::Pressure(k) => {
                let c = &content.contours[k];
                let (x, y): (Vec<f64>, Vec<f64>) = c.points.iter().copied().unzip();
                json!({ "timestamp": time(c.time_ns), "x_um": x, "y_um": y, "pressure_pa": c.pressure_pa })
            }
            Source::Event(k) => {
                let e = &content.events[k];
                json!({ "timestamp": time(e.time_ns), "kind": e.kind, "cell_id": e.cell_id, "detail": e.detail })
            }
            Source::Log(k) => {
                let (t, level, text) = &content.logs[k];
                json!({ "timestamp": time(*t), "level": *level as u8, "message": text, "name": "protocell", "file": "", "line": 0 })
            }
        }
    }
}

/// Writes `content` to `path` atomically, messages ordered by time, then topic, then cell.
pub fn write_mcap(path: &Path, content: &McapContent<'_>) -> Result<(), Error> {
    let fail = |e: mcap::McapError| Error::Write { path: path.to_owned(), source: std::io::Error::other(e) };
    write_atomic(path, |w| {
        let mut out = mcap::Writer::new(w).map_err(fail)?;
        let schema = |out: &mut mcap::Writer<_>, name: &str, v: Value| {
            out.add_schema(name, "jsonschema", v.to_string().as_bytes())
        };
        let grid = schema(&mut out, "foxglove.Grid", grid_schema()).map_err(fail)?;
        let scene = schema(&mut out, "foxglove.SceneUpdate", scene_update_schema()).map_err(fail)?;
        let log = schema(&mut out, "foxglove.Log", log_schema()).map_err(fail)?;
        let event = schema(&mut out, "protocell.Event", event_schema()).map_err(fail)?;
        let pressure = schema(&mut out, "protocell.ContourPressure", pressure_schema()).map_err(fail)?;
        let none = BTreeMap::new();
        let events = out.add_channel(event, "/events", "json", &none).map_err(fail)?;
        let logs = out.add_channel(log, "/log", "json", &none).map_err(fail)?;
        let mut channels: BTreeMap<String, u16> = BTreeMap::new();
        // Sort keys first and encode each message only as it is written, so that the encoded
        // messages (several times the size of the frames) never all sit in memory at once.
        let mut order: Vec<(u64, String, Source)> = Vec::new();
        for (k, g) in content.grids.iter().enumerate() {
            order.push((g.time_ns, format!("/cell/{}/fields", g.cell_id), Source::Grid(k)));
        }
        for (k, c) in content.contours.iter().enumerate() {
            order.push((c.time_ns, format!("/cell/{}/membrane", c.cell_id), Source::Membrane(k)));
            order.push((c.time_ns, format!("/cell/{}/pressure", c.cell_id), Source::Pressure(k)));
        }
        order.extend(
            content.events.iter().enumerate().map(|(k, e)| (e.time_ns, "/events".to_owned(), Source::Event(k))),
        );
        order.extend(content.logs.iter().enumerate().map(|(k, l)| (l.0, "/log".to_owned(), Source::Log(k))));
        order.sort_by(|a, b| a.0.cmp(&b.0).then_with(|| a.1.cmp(&b.1)));
        let mut sequence = 0u32;
        for (t, topic, source) in order {
            let channel = match topic.as_str() {
                "/events" => events,
                "/log" => logs,
                _ => match channels.get(&topic) {
                    Some(&c) => c,
                    None => {
                        let s = match source {
                            Source::Grid(_) => grid,
                            Source::Pressure(_) => pressure,
                            _ => scene,
                        };
                        let c = out.add_channel(s, &topic, "json", &none).map_err(fail)?;
                        channels.insert(topic.clone(), c);
                        c
                    }
                },
            };
            sequence += 1;
            let header = mcap::records::MessageHeader { channel_id: channel, sequence, log_time: t, publish_time: t };
            out.write_to_known_channel(&header, source.encode(content).to_string().as_bytes()).map_err(fail)?;
        }
        for (name, kv) in &content.metadata {
            out.write_metadata(&mcap::records::Metadata { name: name.clone(), metadata: kv.clone() }).map_err(fail)?;
        }
        out.finish().map_err(fail)?;
        Ok(())
    })
}
