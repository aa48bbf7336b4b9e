//! run.mcap read back with the mcap crate: topics, message counts, Grid layout, metadata.

use std::collections::BTreeMap;

use base64::Engine;
use mcap::records::Record;
use protocell::cell::fate::Fate;
use protocell::output::render::render;
use protocell::study::run::{run, RunOptions};

use crate::common::scenario;

#[test]
fn mcap_round_trip() {
    let s = scenario("[scenario]\nt_end_s = 400.0\n[membrane]\nrigid = false\n[population]\nmode = \"tree\"\nmax_generations = 1\n[output]\nsnapshot_interval_s = 50.0\n");
    let tmp = tempfile::tempdir().unwrap();
    let summary = run(
        &s,
        &RunOptions { out_dir: Some(tmp.path().to_owned()), threads: 2, ..Default::default() },
    )
    .unwrap();
    let bytes = std::fs::read(tmp.path().join("run.mcap")).unwrap();
    let mut per_topic: BTreeMap<String, usize> = BTreeMap::new();
    let mut last_time = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        *per_topic.entry(m.channel.topic.clone()).or_default() += 1;
        assert!(m.log_time >= last_time, "messages in time order");
        last_time = m.log_time;
        let schema = m.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "jsonschema");
        assert_eq!(m.channel.message_encoding, "json");
        let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
        if m.channel.topic.ends_with("/fields") {
            assert_eq!(schema.name, "foxglove.Grid");
            let names: Vec<&str> = v["fields"]
                .as_array()
                .unwrap()
                .iter()
                .map(|f| f["name"].as_str().unwrap())
                .collect();
            assert_eq!(names, ["r1", "r2", "g1", "g2", "g0"]);
            assert!(v["fields"].as_array().unwrap().iter().all(|f| f["type"] == 7), "FLOAT32");
            let data = base64::engine::general_purpose::STANDARD
                .decode(v["data"].as_str().unwrap())
                .unwrap();
            let (cols, stride) = (
                v["column_count"].as_u64().unwrap() as usize,
                v["cell_stride"].as_u64().unwrap() as usize,
            );
            assert_eq!(stride, 20);
            assert_eq!(v["row_stride"].as_u64().unwrap() as usize, cols * stride);
            assert_eq!(data.len() % (cols * stride), 0, "whole rows");
            let rows = data.len() / (cols * stride);
            assert!(cols >= 8 && rows >= 8, "a lattice around the cell: {cols} x {rows}");
        } else if m.channel.topic.ends_with("/membrane") {
            assert_eq!(schema.name, "foxglove.SceneUpdate");
            let line = &v["entities"][0]["lines"][0];
            assert_eq!(line["type"], 1, "LINE_LOOP");
            assert_eq!(
                line["points"].as_array().unwrap().len(),
                line["colors"].as_array().unwrap().len()
            );
        } else if m.channel.topic.ends_with("/pressure") {
            assert_eq!(schema.name, "protocell.ContourPressure");
            let n = v["pressure_pa"].as_array().unwrap().len();
            assert!(n >= 16 && v["x_um"].as_array().unwrap().len() == n);
        } else if m.channel.topic.ends_with("/state") {
            assert_eq!(schema.name, "protocell.CellState");
            let share = v["g1_share"].as_f64().unwrap();
            assert!((0.0..=1.0).contains(&share) && v["area_um2"].as_f64().unwrap() > 0.0);
        } else if m.channel.topic == "/log" {
            assert_eq!(schema.name, "foxglove.Log");
        }
    }
    let simulated =
        summary.cells().unwrap().into_iter().filter(|c| c.fate != Fate::Unfollowed).count();
    assert_eq!(simulated, 3, "founder and its two daughters");
    let listed: Vec<&str> = protocell::output::mcap::TOPICS.iter().map(|t| t.0).collect();
    assert_eq!(
        per_topic.keys().collect::<Vec<_>>(),
        {
            let mut l = listed.clone();
            l.sort();
            l
        },
        "every topic, no other"
    );
    let per_cell = crate::common::messages_per_cell(tmp.path());
    let n = |topic: &str, cell: &str| {
        per_cell.get(&(topic.to_owned(), cell.to_owned())).copied().unwrap_or(0)
    };
    let framed: Vec<&String> = per_cell.keys().filter(|k| k.0 == "/fields").map(|k| &k.1).collect();
    assert_eq!(framed.len(), simulated, "{framed:?}");
    assert_eq!(n("/fields", "cell0"), n("/membrane", "cell0"));
    assert_eq!(n("/pressure", "cell0"), n("/membrane", "cell0"));
    assert!(n("/state", "cell0") > n("/fields", "cell0"), "states at every sample");
    // The lineage: the founder, then its first daughter.
    let first = protocell::population::identity::Identity::founder(0).daughter(0).id;
    let line = |topic: &str| n(topic, "cell0") + n(topic, &format!("cell{first}"));
    for topic in ["fields", "membrane", "pressure", "state"] {
        assert_eq!(
            n(&format!("/lineage/{topic}"), "lineage"),
            line(&format!("/{topic}")),
            "{topic}"
        );
    }
    let events = per_topic["/events"];
    assert_eq!(
        events,
        simulated + summary.cells().unwrap().len() + summary.divisions().unwrap().len(),
        "births, fates, divisions"
    );
    let metadata: Vec<String> = mcap::read::LinearReader::new(&bytes)
        .unwrap()
        .filter_map(|r| match r.unwrap() {
            Record::Metadata(m) => Some(m.name),
            _ => None,
        })
        .collect();
    assert_eq!(metadata, ["scenario", "provenance", "manifest"]);

    // `render` reads the same file back into pictures.
    let gif = tmp.path().join("cell0.gif");
    let frames = render(tmp.path(), 0, &gif, None).unwrap();
    assert_eq!(frames, n("/fields", "cell0"));
    assert_eq!(&std::fs::read(&gif).unwrap()[..6], b"GIF89a");
    let frames = tmp.path().join("frames");
    let daughter =
        summary.cells().unwrap().into_iter().find(|c| c.generation == 1).unwrap().cell_id;
    let own = n("/fields", &format!("cell{daughter}"));
    assert_eq!(render(tmp.path(), daughter, &frames, Some("g0")).unwrap(), own);
    assert_eq!(std::fs::read_dir(&frames).unwrap().count(), own);
    assert!(render(tmp.path(), 99, &gif, None).is_err(), "an unknown cell is an error");
    match render(tmp.path(), 0, &gif, Some("g7")) {
        Err(protocell::Error::Usage { reason, .. }) => {
            assert!(reason.contains("r1, r2, g1, g2, g0"), "{reason}")
        }
        other => panic!("an unrecorded field is a usage error naming the recorded ones: {other:?}"),
    }
}

/// `output.snapshot_cells` bounds the cells with fields, membranes and states in run.mcap: the
/// first by founder, generation and id keep them, and the lineage's cells whatever the bound;
/// every cell keeps its events, and a `/log` warning counts the cells left out.
#[test]
fn snapshots_go_to_the_first_cells_only_when_limited() {
    let text = "[scenario]\nt_end_s = 400.0\n[membrane]\nrigid = false\n[population]\nmode = \"tree\"\nmax_generations = 1\n[output]\nsnapshot_interval_s = 50.0\n";
    let tmp = tempfile::tempdir().unwrap();
    let topics = |limit: &str| {
        let dir = tmp.path().join(limit);
        let s = scenario(&format!("{text}snapshot_cells = {limit}\n"));
        run(&s, &RunOptions { out_dir: Some(dir.clone()), threads: 1, ..Default::default() })
            .unwrap();
        let warnings: Vec<String> = crate::common::messages(&dir)
            .into_iter()
            .filter(|m| m.0 == "/log")
            .map(|m| serde_json::from_slice::<serde_json::Value>(&m.2).unwrap())
            .filter(|v| v["level"] == 3)
            .map(|v| v["message"].as_str().unwrap().to_owned())
            .collect();
        (crate::common::messages_per_cell(&dir), warnings)
    };
    let (all, none_left_out) = topics("100");
    let (two, warnings) = topics("0");
    assert!(none_left_out.is_empty(), "{none_left_out:?}");
    let with = |t: &BTreeMap<(String, String), usize>, topic: &str| {
        t.keys().filter(|k| k.0 == topic).map(|k| k.1.clone()).collect::<Vec<_>>()
    };
    assert_eq!(with(&all, "/fields").len(), 3);
    // With no room, the lineage (the founder and its first daughter) keeps its own snapshots.
    let first = protocell::population::identity::Identity::founder(0).daughter(0).id;
    let mut line = vec!["cell0".to_owned(), format!("cell{first}")];
    line.sort();
    assert_eq!(with(&two, "/fields"), line, "the lineage only");
    assert_eq!(with(&two, "/state"), line);
    let events = |t: &BTreeMap<(String, String), usize>| t[&("/events".to_owned(), String::new())];
    assert_eq!(events(&two), events(&all), "every cell keeps its events");
    for topic in ["/lineage/fields", "/lineage/membrane", "/lineage/state"] {
        let key = (topic.to_owned(), "lineage".to_owned());
        assert_eq!(two[&key], all[&key], "the lineage keeps its copies: {topic}");
    }
    assert_eq!(warnings.len(), 1);
    assert!(
        warnings[0].starts_with("snapshots of 1 cells left out")
            && warnings[0].contains("output.snapshot_cells"),
        "{}",
        warnings[0]
    );
}
