//! Bad scenarios: every file under tests/scenarios/bad names the key (or line) it must be rejected
//! for in its first line (`# expect: KEY`). The binary must exit 2 with that key in one clear line.

use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_protocell");

fn bad_files() -> Vec<std::path::PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenarios/bad");
    let mut files: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    files
}

#[test]
fn every_bad_scenario_exits_2_naming_file_and_key() {
    let files = bad_files();
    assert!(files.len() >= 40, "{} bad scenarios", files.len());
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let expect = text
            .lines()
            .next()
            .unwrap()
            .strip_prefix("# expect: ")
            .expect("first line names the key")
            .trim();
        for cmd in ["check", "dispersion", "run"] {
            let out = Command::new(BIN)
                .args(
                    [cmd, f.to_str().unwrap(), "--out", std::env::temp_dir().to_str().unwrap()]
                        .iter()
                        .take(if cmd == "run" { 4 } else { 2 }),
                )
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{cmd} {}: {err}", f.display());
            assert!(
                err.contains(expect) && err.contains(f.file_name().unwrap().to_str().unwrap()),
                "{cmd} {}: {err}",
                f.display()
            );
            assert!(
                !err.contains("panicked") && err.trim().lines().count() == 1,
                "{cmd} {}: {err}",
                f.display()
            );
        }
    }
}

#[test]
fn unstable_dt_message_carries_the_limit() {
    let f = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenarios/bad/unstable_dt.toml");
    let out = Command::new(BIN).args(["check", f.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("0.02") && err.contains("0.010417"), "{err}");
}

/// A missing file, for every command that reads a scenario: exit 2, the path and the system's
/// reason named once.
#[test]
fn missing_file_and_bad_flag_exit_2() {
    for args in [&["check"][..], &["run"], &["bench", "--cycle", "--scenario"]] {
        let out = Command::new(BIN).args(args).arg("/nonexistent/scenario.toml").output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("/nonexistent/scenario.toml") && err.matches("os error").count() == 1,
            "{args:?}: {err}"
        );
    }
    let out = Command::new(BIN).args(["run", "--seed", "minus-one"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn shipped_scenarios_are_valid() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let out = Command::new(BIN).args(["check", p.to_str().unwrap()]).output().unwrap();
        assert!(out.status.success(), "{}: {}", p.display(), String::from_utf8_lossy(&out.stderr));
    }
}

/// `check` shows Table I, with units, against the scenario: the default holds γ0, κ and b, and a
/// scenario that changes one is told by how much it departs.
#[test]
fn check_prints_table_one_and_the_departures() {
    let default = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/default.toml");
    let out = Command::new(BIN).args(["check", default.to_str().unwrap()]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    for (symbol, paper, ours) in [
        ("γ0", "1.98 Pa cm", "19800 Pa µm"),
        ("κ", "1.34e-19 Pa cm³", "1.34e-7 Pa µm³"),
        ("b", "1.57e-13 cm Pa⁻¹", "1.57e-9 µm Pa⁻¹"),
    ] {
        let line = text
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{symbol} ")))
            .unwrap_or_else(|| {
                panic!("no Table I row for {symbol} in:\n{text}");
            });
        assert!(line.contains(paper) && line.contains(ours) && line.ends_with("Table I"), "{line}");
    }
    let dir = tempfile::tempdir().unwrap();
    let changed = dir.path().join("soft.toml");
    std::fs::write(&changed, "[membrane]\nsurface_tension_pa_um = 10.0\n").unwrap();
    let out = Command::new(BIN).args(["check", changed.to_str().unwrap()]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().find(|l| l.trim_start().starts_with("γ0 ")).unwrap();
    assert!(line.contains("departs: 5.051e-4× Table I"), "{line}");
}

#[test]
fn dispersion_without_a_steady_state_is_bad_input() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("no_annihilation.toml");
    std::fs::write(&path, "[chemistry]\nk3 = 0.0\n").unwrap();
    let out = Command::new(BIN).args(["dispersion", path.to_str().unwrap()]).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("no_annihilation.toml") && err.contains("no homogeneous steady state"),
        "{err}"
    );
}
