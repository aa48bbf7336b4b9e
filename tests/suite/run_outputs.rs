//! `protocell run` on a rigid scenario: the files, their schema and their metadata.

use std::process::Command;

use polars::prelude::*;

#[test]
fn rigid_run_writes_timeseries_manifest_and_picture() {
    let tmp = tempfile::tempdir().unwrap();
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/fig3_rigid_disc.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_protocell"))
        .args(["run", scenario, "--out", tmp.path().to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(out.stdout.is_empty(), "--quiet prints nothing");

    let mut reader =
        ParquetReader::new(std::fs::File::open(tmp.path().join("timeseries.parquet")).unwrap());
    let kv = reader.get_metadata().unwrap().key_value_metadata().clone().unwrap_or_default();
    let df = reader.finish().unwrap();
    let expected = [
        ("cell_id", DataType::UInt64),
        ("time_s", DataType::Float64),
        ("length_um", DataType::Float64),
        ("length_target_um", DataType::Float64),
        ("area_um2", DataType::Float64),
        ("g1_total", DataType::Float64),
        ("g2_total", DataType::Float64),
        ("g0_total", DataType::Float64),
        ("r1_total", DataType::Float64),
        ("r2_total", DataType::Float64),
        ("polarization", DataType::Float64),
        ("waist_um", DataType::Float64),
        ("pressure_min_pa", DataType::Float64),
        ("pressure_max_pa", DataType::Float64),
    ];
    for (name, dtype) in expected {
        assert_eq!(df.column(name).unwrap().dtype(), &dtype, "{name}");
    }
    assert_eq!(df.height(), 121, "t = 0..600 s every 5 s");
    let last = |c: &str| df.column(c).unwrap().f64().unwrap().get(df.height() - 1).unwrap();
    assert!(last("polarization") >= 0.8);
    assert!((last("time_s") - 600.0).abs() < 1e-9);
    assert!(
        last("pressure_max_pa") > last("pressure_min_pa"),
        "a polarized cell has a pressure contrast"
    );

    let manifest: serde_json::Value =
        serde_json::from_slice(&std::fs::read(tmp.path().join("manifest.json")).unwrap()).unwrap();
    assert_eq!(manifest["status"], "complete");
    assert_eq!(manifest["seed"], 1);
    let sha = manifest["scenario_sha256"].as_str().unwrap();
    assert_eq!(sha.len(), 64);
    assert!(
        kv.iter().any(|e| e.key == "protocell.scenario_sha256" && e.value.as_deref() == Some(sha)),
        "{kv:?}"
    );

    let png = std::fs::read(tmp.path().join("pictures/final_fields.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let leftovers: Vec<_> = std::fs::read_dir(tmp.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty(), "no temporary files remain");
}
