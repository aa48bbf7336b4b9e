//! `run.mcap`: time-stamped fields, membranes, events and log lines for Foxglove and `render`.
//!
//! Messages are JSON with JSON Schema schemas, on a fixed set of topics whatever the number of
//! cells ([`TOPICS`]): `/fields`, `/membrane`, `/pressure` (the pressure values along the contour)
//! and `/state` carry every snapshotted cell, each message naming its cell (frame `cell<id>`, or a
//! `cell_id` key); `/lineage/...` carry the same messages for the cells of one line of descent
//! (frame `lineage`), so that one 3D panel follows a cell through its divisions; `/events` and
//! `/log` carry every cell. `foxglove.Grid`, `foxglove.SceneUpdate` and `foxglove.Log` carry
//! Foxglove's published schemas verbatim, and every message fills every field they require (the
//! Grid's `data` is base64 of little-endian FLOAT32 cells, row-major; a membrane entity has one
//! line strip and empty lists of the other primitives); the others have schemas of their own. Log
//! time is simulated time in nanoseconds. The writer knows nothing of physics.

use serde::{Deserialize, Serialize};
use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap, HashMap};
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

/// One closed contour with a value (total pressure, Pa) per point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContourFrame {
    pub time_ns: u64,
    pub cell_id: u64,
    pub points: Vec<(f64, f64)>,
    pub pressure_pa: Vec<f64>,
}

/// A cell's size and pattern at one sampling time: the `/state` messages.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StateFrame {
    pub time_ns: u64,
    pub cell_id: u64,
    pub generation: u32,
    pub area_um2: f64,
    pub length_um: f64,
    pub length_target_um: f64,
    /// g1 / (g1 + g2) of the amounts inside.
    pub g1_share: f64,
    pub polarization: f64,
}

/// A colour per value: blue (lowest) through white to red (highest), RGBA.
fn diverging_colours(values: &[f64]) -> Vec<[f32; 4]> {
    let (lo, hi) =
        values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    values
        .iter()
        .map(|&v| {
            let t = if hi > lo { ((v - lo) / (hi - lo)) as f32 } else { 0.5 };
            if t < 0.5 {
                [2.0 * t, 2.0 * t, 1.0, 1.0]
            } else {
                [1.0, 2.0 - 2.0 * t, 2.0 - 2.0 * t, 1.0]
            }
        })
        .collect()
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

/// One stream of messages: a life's frames, states, events and log lines, or the run's own log
/// lines.
#[derive(Debug, Default)]
pub struct McapContent {
    pub grids: Vec<GridFrame>,
    pub contours: Vec<ContourFrame>,
    pub states: Vec<StateFrame>,
    pub events: Vec<EventRecord>,
    pub logs: Vec<(u64, Level, String)>,
    /// Whether the cell is on the line of descent the `/lineage/...` topics show (its frames and
    /// states go to its own topics and, copied, to those).
    pub lineage: bool,
}

/// Every topic of the file, with the title of its schema.
pub const TOPICS: [(&str, &str); 10] = [
    ("/fields", "foxglove.Grid"),
    ("/membrane", "foxglove.SceneUpdate"),
    ("/pressure", "protocell.ContourPressure"),
    ("/state", "protocell.CellState"),
    ("/lineage/fields", "foxglove.Grid"),
    ("/lineage/membrane", "foxglove.SceneUpdate"),
    ("/lineage/pressure", "protocell.ContourPressure"),
    ("/lineage/state", "protocell.CellState"),
    ("/events", "protocell.Event"),
    ("/log", "foxglove.Log"),
];

/// The Foxglove layout that shows run.mcap (docs/foxglove/layout.json): the lineage's fields and
/// membrane, its area and dominance over time, the events and the log.
pub const FOXGLOVE_LAYOUT: &str = include_str!("../../docs/foxglove/layout.json");

/// The frame of the `/lineage/...` messages.
pub const LINEAGE_FRAME: &str = "lineage";

/// Metadata records: name and key-value pairs.
pub type Metadata = Vec<(String, BTreeMap<String, String>)>;

/// Where a stream stands among the others: none of its messages is earlier than `start_ns`, and
/// `rank` orders the messages of streams that share a time and a topic.
#[derive(Debug, Clone, Copy)]
pub struct Stream {
    pub start_ns: u64,
    pub rank: u64,
}

fn time(ns: u64) -> Value {
    json!({ "sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000 })
}

fn time_schema() -> Value {
    json!({ "type": "object", "properties": { "sec": { "type": "integer", "minimum": 0 }, "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 } }, "required": ["sec", "nsec"] })
}

fn identity_pose(x: f64, y: f64) -> Value {
    json!({ "position": { "x": x, "y": y, "z": 0.0 }, "orientation": { "x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0 } })
}

/// Foxglove's published JSON schemas (`@foxglove/schemas` 2.1.0 on npm, generated by foxglove-sdk),
/// embedded verbatim; `protocell-analysis foxglove --extract src/output/foxglove` writes them and
/// the analysis tests check them against the package.
pub const FOXGLOVE_SCHEMAS: [(&str, &str); 3] = [
    ("foxglove.Grid", include_str!("foxglove/Grid.json")),
    ("foxglove.SceneUpdate", include_str!("foxglove/SceneUpdate.json")),
    ("foxglove.Log", include_str!("foxglove/Log.json")),
];

/// JSON Schema of the `/pressure` messages: the total pressure at each contour point.
pub fn pressure_schema() -> Value {
    json!({
        "title": "protocell.ContourPressure", "type": "object",
        "properties": {
            "timestamp": time_schema(), "cell_id": { "type": "integer", "minimum": 0 },
            "x_um": { "type": "array", "items": { "type": "number" } },
            "y_um": { "type": "array", "items": { "type": "number" } },
            "pressure_pa": { "type": "array", "items": { "type": "number" } }
        },
        "required": ["timestamp", "cell_id", "x_um", "y_um", "pressure_pa"]
    })
}

/// JSON Schema of the `/state` messages: [`StateFrame`].
pub fn state_schema() -> Value {
    // A value is null where the model's is not finite (a quarantined cell, no morphogen left).
    let number = json!({ "type": ["number", "null"] });
    json!({
        "title": "protocell.CellState", "type": "object",
        "properties": {
            "timestamp": time_schema(), "cell_id": { "type": "integer", "minimum": 0 },
            "generation": { "type": "integer", "minimum": 0 }, "area_um2": number,
            "length_um": number, "length_target_um": number, "g1_share": number, "polarization": number
        },
        "required": ["timestamp", "cell_id", "generation", "area_um2", "length_um", "length_target_um", "g1_share", "polarization"]
    })
}

/// A function giving a JSON Schema.
pub type SchemaFn = fn() -> Value;

/// The schemas of the project's own messages, by title.
pub const OWN_SCHEMAS: [(&str, SchemaFn); 3] = [
    ("protocell.Event", event_schema),
    ("protocell.ContourPressure", pressure_schema),
    ("protocell.CellState", state_schema),
];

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

/// The frame of a cell's own messages, or of the lineage's copies.
fn frame(cell_id: u64, lineage: bool) -> String {
    if lineage {
        LINEAGE_FRAME.to_owned()
    } else {
        format!("cell{cell_id}")
    }
}

fn grid_message(g: &GridFrame, lineage: bool) -> Value {
    let stride = 4 * g.fields.len();
    let mut data = Vec::with_capacity(stride * g.nx * g.ny);
    for i in 0..g.nx * g.ny {
        for (_, v) in &g.fields {
            data.extend_from_slice(&v[i].to_le_bytes());
        }
    }
    let fields: Vec<Value> = g
        .fields
        .iter()
        .enumerate()
        .map(|(k, (name, _))| json!({ "name": name, "offset": 4 * k, "type": 7 }))
        .collect();
    json!({
        "timestamp": time(g.time_ns), "frame_id": frame(g.cell_id, lineage), "pose": identity_pose(g.origin.0, g.origin.1),
        "column_count": g.nx, "cell_size": { "x": g.cell_size, "y": g.cell_size },
        "row_stride": stride * g.nx, "cell_stride": stride, "fields": fields,
        "data": base64::engine::general_purpose::STANDARD.encode(data)
    })
}

fn contour_message(c: &ContourFrame, lineage: bool) -> Value {
    // The lineage's membrane is one entity that each new message replaces; a cell's own persists.
    let entity = if lineage { "membrane".to_owned() } else { format!("cell{}", c.cell_id) };
    let points: Vec<Value> =
        c.points.iter().map(|&(x, y)| json!({ "x": x, "y": y, "z": 0.0 })).collect();
    // The membrane coloured by its pressure.
    let colours = diverging_colours(&c.pressure_pa);
    let colors: Vec<Value> =
        colours.iter().map(|k| json!({ "r": k[0], "g": k[1], "b": k[2], "a": k[3] })).collect();
    json!({
        "deletions": [],
        "entities": [{
            "timestamp": time(c.time_ns), "frame_id": frame(c.cell_id, lineage), "id": entity,
            "lifetime": time(0), "frame_locked": false, "metadata": [],
            "arrows": [], "cubes": [], "spheres": [], "cylinders": [], "triangles": [], "texts": [], "models": [],
            "lines": [{ "type": 1, "pose": identity_pose(0.0, 0.0), "thickness": 0.05, "scale_invariant": false,
                        "points": points, "color": { "r": 1.0, "g": 1.0, "b": 1.0, "a": 1.0 }, "colors": colors, "indices": [] }]
        }]
    })
}

/// Which message of an [`McapContent`] to encode; `bool`: as the lineage's copy.
#[derive(Debug, Clone, Copy)]
enum Source {
    Grid(usize, bool),
    Membrane(usize, bool),
    Pressure(usize),
    State(usize),
    Event(usize),
    Log(usize),
}

impl Source {
    fn encode(self, content: &McapContent) -> Value {
        match self {
            Source::Grid(k, lineage) => grid_message(&content.grids[k], lineage),
            Source::Membrane(k, lineage) => contour_message(&content.contours[k], lineage),
            Source::Pressure(k) => {
                let c = &content.contours[k];
                let (x, y): (Vec<f64>, Vec<f64>) = c.points.iter().copied().unzip();
                json!({ "timestamp": time(c.time_ns), "cell_id": c.cell_id, "x_um": x, "y_um": y, "pressure_pa": c.pressure_pa })
            }
            Source::State(k) => {
                let s = &content.states[k];
                json!({ "timestamp": time(s.time_ns), "cell_id": s.cell_id, "generation": s.generation,
                        "area_um2": s.area_um2, "length_um": s.length_um, "length_target_um": s.length_target_um,
                        "g1_share": s.g1_share, "polarization": s.polarization })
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

/// Index into [`TOPICS`].
type Topic = usize;

impl McapContent {
    /// Its messages, by time, then topic, then the order in which they were added.
    fn order(&self) -> Vec<(u64, Topic, Source)> {
        // A cell's own topics are TOPICS[0..4]; the lineage's copies, the same + 4.
        let copies: &[(Topic, bool)] =
            if self.lineage { &[(0, false), (4, true)] } else { &[(0, false)] };
        let mut order: Vec<(u64, Topic, Source)> = Vec::new();
        for &(base, lineage) in copies {
            for (k, g) in self.grids.iter().enumerate() {
                order.push((g.time_ns, base, Source::Grid(k, lineage)));
            }
            for (k, c) in self.contours.iter().enumerate() {
                order.push((c.time_ns, base + 1, Source::Membrane(k, lineage)));
                order.push((c.time_ns, base + 2, Source::Pressure(k)));
            }
            for (k, s) in self.states.iter().enumerate() {
                order.push((s.time_ns, base + 3, Source::State(k)));
            }
        }
        order.extend(self.events.iter().enumerate().map(|(k, e)| (e.time_ns, 8, Source::Event(k))));
        order.extend(self.logs.iter().enumerate().map(|(k, l)| (l.0, 9, Source::Log(k))));
        order.sort_by_key(|m| (m.0, TOPICS[m.1].0));
        order
    }
}

/// A stream being merged: its content and its messages not yet written (last first).
struct Open {
    content: McapContent,
    rest: Vec<(u64, Topic, Source)>,
}

/// Writes to `path` atomically the messages of `streams` streams (`stream(k)` for k in 0..streams,
/// sorted by start), merged in order of time, then topic, then rank, then their order in their
/// stream, and then `metadata`. Stream k's content comes from `load(k)` when the merge reaches its
/// start and is dropped once written, so that only the streams that overlap in time are in memory
/// at once. A topic's channel is added with its first message.
pub fn write_mcap(
    path: &Path,
    (streams, stream): (usize, impl Fn(usize) -> Stream),
    mut load: impl FnMut(usize) -> Result<McapContent, Error>,
    metadata: &Metadata,
) -> Result<(), Error> {
    let fail = |e: mcap::McapError| Error::Write {
        path: path.to_owned(),
        source: std::io::Error::other(e),
    };
    write_atomic(path, |w| {
        // Chunks are compressed on this thread: the writer's default, a zstd worker per physical
        // core, would compete with the simulation's threads at every checkpoint, make the bytes
        // depend on the machine, and hold some 50 MB of compression buffers.
        let mut out = mcap::WriteOptions::new().compression_threads(0).create(w).map_err(fail)?;
        let mut schemas: HashMap<&str, u16> = HashMap::new();
        for (name, text) in FOXGLOVE_SCHEMAS {
            schemas
                .insert(name, out.add_schema(name, "jsonschema", text.as_bytes()).map_err(fail)?);
        }
        for (name, schema) in OWN_SCHEMAS {
            let text = schema().to_string();
            schemas
                .insert(name, out.add_schema(name, "jsonschema", text.as_bytes()).map_err(fail)?);
        }
        let none = BTreeMap::new();
        let mut channels: [Option<u16>; TOPICS.len()] = [None; TOPICS.len()];
        // The next message of every open stream, smallest first; each message is encoded only as it
        // is written, so that encoded messages (several times the size of the frames) never pile
        // up.
        let mut next: BinaryHeap<Reverse<(u64, &str, u64, usize)>> = BinaryHeap::new();
        let mut open: HashMap<usize, Open> = HashMap::new();
        let (mut opened, mut sequence) = (0, 1u32);
        let take = |k: usize, o: &Open, next: &mut BinaryHeap<_>| {
            if let Some(&(t, topic, _)) = o.rest.last() {
                next.push(Reverse((t, TOPICS[topic].0, stream(k).rank, k)));
            }
        };
        loop {
            let due = next.peek().map(|Reverse(m)| m.0);
            if opened < streams && due.is_none_or(|t| stream(opened).start_ns <= t) {
                let content = load(opened)?;
                let mut rest = content.order();
                rest.reverse();
                let o = Open { content, rest };
                take(opened, &o, &mut next);
                open.insert(opened, o);
                opened += 1;
                continue;
            }
            let Some(Reverse((t, _, _, k))) = next.pop() else { break };
            let o = open.get_mut(&k).expect("an open stream");
            let (_, topic, source) = o.rest.pop().expect("the message just taken");
            let channel = match channels[topic] {
                Some(c) => c,
                None => {
                    let (name, schema) = TOPICS[topic];
                    let c = out.add_channel(schemas[schema], name, "json", &none).map_err(fail)?;
                    channels[topic] = Some(c);
                    c
                }
            };
            let header = mcap::records::MessageHeader {
                channel_id: channel,
                sequence,
                log_time: t,
                publish_time: t,
            };
            out.write_to_known_channel(&header, source.encode(&o.content).to_string().as_bytes())
                .map_err(fail)?;
            sequence += 1;
            if o.rest.is_empty() {
                open.remove(&k);
            } else {
                take(k, o, &mut next);
            }
        }
        for (name, kv) in metadata {
            out.write_metadata(&mcap::records::Metadata {
                name: name.clone(),
                metadata: kv.clone(),
            })
            .map_err(fail)?;
        }
        out.finish().map_err(fail)?;
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Cell k's stream: a grid and a contour every 3 s from its birth at 2k s, an event at each
    /// grid, and log lines at the next multiple of 6 s, so that many messages tie on time and
    /// topic.
    fn stream(k: u64) -> McapContent {
        let grid = |t: u64| GridFrame {
            time_ns: t,
            cell_id: k,
            origin: (0.0, 0.0),
            cell_size: 1.0,
            nx: 1,
            ny: 1,
            fields: vec![("g1".into(), vec![k as f32])],
        };
        let contour = |t: u64| ContourFrame {
            time_ns: t,
            cell_id: k,
            points: vec![(0.0, 0.0)],
            pressure_pa: vec![0.0],
        };
        let times: Vec<u64> = (0..4).map(|i| (2 * k + 3 * i) * 1_000_000_000).collect();
        McapContent {
            grids: times.iter().map(|&t| grid(t)).collect(),
            contours: times.iter().map(|&t| contour(t)).collect(),
            events: times
                .iter()
                .map(|&t| EventRecord { time_ns: t, kind: "fate", cell_id: k, detail: json!({}) })
                .collect(),
            logs: times
                .iter()
                .map(|&t| (t.div_ceil(6_000_000_000) * 6_000_000_000, Level::Info, format!("{k}")))
                .collect(),
            ..McapContent::default()
        }
    }

    fn messages(path: &Path) -> Vec<(String, u64, Vec<u8>)> {
        let bytes = std::fs::read(path).unwrap();
        mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(|m| m.unwrap())
            .map(|m| (m.channel.topic.clone(), m.log_time, m.data.into_owned()))
            .collect()
    }

    /// The merge writes what one sort of every message (stable, in rank order) writes.
    #[test]
    fn merged_streams_equal_one_sorted_stream() {
        let dir = tempfile::tempdir().unwrap();
        // Ranks run against the starts (cell k has rank 5 − k), so ties go to the later-born cell.
        let mut one = McapContent::default();
        for k in (0..6).rev() {
            let s = stream(k);
            one.grids.extend(s.grids);
            one.contours.extend(s.contours);
            one.events.extend(s.events);
            one.logs.extend(s.logs);
        }
        let (whole, merged) = (dir.path().join("one.mcap"), dir.path().join("merged.mcap"));
        let whole_stream = (1, |_| Stream { start_ns: 0, rank: 0 });
        write_mcap(&whole, whole_stream, |_| Ok(std::mem::take(&mut one)), &Vec::new()).unwrap();
        let streams =
            (6, |k: usize| Stream { start_ns: 2 * k as u64 * 1_000_000_000, rank: 5 - k as u64 });
        let mut loaded = Vec::new();
        let load = |k: usize| {
            loaded.push(k);
            Ok(stream(k as u64))
        };
        write_mcap(&merged, streams, load, &Vec::new()).unwrap();
        assert_eq!(
            loaded,
            (0..6).collect::<Vec<_>>(),
            "each stream is loaded once, in order of start"
        );
        let (a, b) = (messages(&whole), messages(&merged));
        assert_eq!(a.len(), 6 * 4 * 5);
        assert!(a == b, "the merge reorders messages");
    }

    /// A lineage cell's `/lineage/...` messages are its own in the frame `lineage`, the membrane
    /// one entity; the topics are the fixed set whatever the number of cells.
    #[test]
    fn the_lineage_topics_copy_a_cells_messages_in_the_lineage_frame() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("l.mcap");
        let streams =
            (3, |k: usize| Stream { start_ns: 2 * k as u64 * 1_000_000_000, rank: k as u64 });
        let load = |k: usize| Ok(McapContent { lineage: k == 1, ..stream(k as u64) });
        write_mcap(&path, streams, load, &Vec::new()).unwrap();
        let all = messages(&path);
        let topics: std::collections::BTreeSet<&str> = all.iter().map(|m| m.0.as_str()).collect();
        let listed: std::collections::BTreeSet<&str> = TOPICS.iter().map(|t| t.0).collect();
        assert!(topics.is_subset(&listed), "{topics:?}");
        let json = |m: &(String, u64, Vec<u8>)| serde_json::from_slice::<Value>(&m.2).unwrap();
        for (own, copy) in [("/fields", "/lineage/fields"), ("/membrane", "/lineage/membrane")] {
            let mine: Vec<Value> = all
                .iter()
                .filter(|m| m.0 == own)
                .map(json)
                .filter(|v| v.to_string().contains("\"cell1\""))
                .collect();
            let copies: Vec<Value> = all.iter().filter(|m| m.0 == copy).map(json).collect();
            assert_eq!((mine.len(), copies.len()), (4, 4), "{own}");
            for (a, b) in mine.into_iter().zip(copies) {
                // The cell's frame (and its entity's id) become the lineage's.
                let text = a.to_string().replace("\"cell1\"", "\"lineage\"");
                let text = text.replace("\"id\":\"lineage\"", "\"id\":\"membrane\"");
                assert_eq!(serde_json::from_str::<Value>(&text).unwrap(), b, "{copy}");
            }
        }
    }
}
