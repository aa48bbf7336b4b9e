//! The parameter reference of the book (`docs/parameters.md`), generated from the scenario's own
//! declarations: every key with its unit, default, Table I value, valid range and meaning. A test
//! fails when the checked-in page differs from what this writes.

use std::fmt::Write;

use super::param::Entry;
use super::table_one::{significant, TABLE_ONE};
use super::Scenario;

/// The Table I rows a key holds: one for a number, one per species for a per-species table.
fn table_one(key: &str) -> String {
    let rows: Vec<String> = TABLE_ONE
        .iter()
        .filter(|r| {
            r.key == key || r.key.strip_prefix(key).is_some_and(|rest| rest.starts_with('.'))
        })
        .map(|r| {
            let species =
                r.key.strip_prefix(key).map(|s| s.trim_start_matches('.')).unwrap_or_default();
            let name = if species.is_empty() { String::new() } else { format!("{species}: ") };
            format!("{name}{} = {} {}", r.symbol, significant(r.paper), r.paper_unit)
        })
        .collect();
    if rows.is_empty() {
        "–".to_owned()
    } else {
        rows.join("; ")
    }
}

/// A table cell: pipes escaped, so that a value or a doc string cannot break the row.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

fn row(out: &mut String, e: &Entry) {
    let unit = if e.unit == "-" { "–" } else { e.unit };
    let _ = writeln!(
        out,
        "| `{}` | {} | `{}` | {} | {} | {} |",
        e.key,
        cell(unit),
        cell(&e.value),
        cell(&table_one(e.key)),
        cell(&e.domain),
        cell(e.doc)
    );
}

/// The page: one table per scenario table, keys in file order, each at the value it takes when a
/// scenario leaves it out.
pub fn markdown() -> String {
    let defaults = Scenario::from_toml("", "<empty>").expect("an empty scenario is valid");
    let mut out = String::from(
        "# Parameter reference\n\n\
         <!-- Generated from the scenario declarations in src/scenario/ by the test\n\
         `parameter_reference_is_current`; regenerate with\n\
         `PROTOCELL_BLESS=1 cargo test --release parameter_reference`. -->\n\n\
         Every key a scenario file may set, with the value it takes when the file leaves it out\n\
         (the *default* column: the embedded default scenario, `scenarios/default.toml`, sets a few\n\
         keys of its own, such as `scenario.t_end_s` and `population.max_generations`).\n\
         Units are those of the model (µm, s, M; [the model](model.md) §1). The Table I column gives\n\
         the paper's value in the paper's units where Table I has one; every such default is Table I\n\
         converted. Unknown keys are errors, and so is a value outside its valid range: the message\n\
         names the file, the key and the value. `protocell check SCENARIO` prints the same keys at\n\
         the scenario's values. Per-species tables (`{ r1 = …, r2 = …, g1 = …, g2 = …, g0 = … }`)\n\
         may name any subset of the species; the others keep their default.\n",
    );
    let mut table = "";
    for e in defaults.entries() {
        let section = e.key.split_once('.').map_or(e.key, |(t, _)| t);
        if section != table {
            table = section;
            let _ = write!(
                out,
                "\n## `[{section}]`\n\n| key | unit | default | Table I | valid | meaning |\n|---|---|---|---|---|---|\n"
            );
        }
        row(&mut out, &e);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The checked-in page is what the code generates (set PROTOCELL_BLESS=1 to rewrite it).
    #[test]
    fn parameter_reference_is_current() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/parameters.md");
        let page = markdown();
        if std::env::var_os("PROTOCELL_BLESS").is_some() {
            std::fs::write(&path, &page).unwrap();
        }
        let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            checked_in == page,
            "docs/parameters.md differs from what the scenario declarations generate: run \
             `PROTOCELL_BLESS=1 cargo test --release parameter_reference` and commit the page"
        );
    }

    #[test]
    fn every_key_is_listed_once_with_its_table_one_value() {
        let page = markdown();
        let defaults = Scenario::from_toml("", "<empty>").unwrap();
        for e in defaults.entries() {
            assert_eq!(page.matches(&format!("| `{}` |", e.key)).count(), 1, "{}", e.key);
        }
        assert!(
            page.contains("| `chemistry.k3` | M⁻¹ s⁻¹ | `0.5` | k3 = 0.5 M⁻¹ s⁻¹ | ≥ 0 |"),
            "{page}"
        );
        assert!(page.contains("g1: D_g1 = 1e-9 cm² s⁻¹"), "per-species Table I values");
        assert!(
            page.contains("| `population.mode` | – | `tree` | – | tree, lineage, capped |"),
            "choices"
        );
    }
}
