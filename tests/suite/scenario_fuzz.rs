//! Property tests of the scenario parser and validator: whatever the text, it returns a scenario or
//! one clear line naming the file, and never panics; a scenario it accepts builds its cells.

use proptest::prelude::*;
use protocell::cell::pipeline::{Physics, Protocell};
use protocell::Scenario;

const FILE: &str = "fuzz.toml";

/// A scenario that sets a key in every table.
const BASE: &str = "[scenario]\nname = \"f\"\nseed = 3\nt_end_s = 10.0\n[lattice]\ndx_um = 0.5\ndt_s = 0.005\n\
    [chemistry]\nk1 = 1.9\nk3 = 0.5\n[membrane]\nrigid = false\ninitial_radius_um = 1.75\ndoubling_time_s = 300.0\n\
    area_law = \"balanced\"\n[bath]\ng0 = 0.0\n[initial]\ng1 = 0.5\n[division]\nneck_threshold_um = 1.0\n\
    [noise]\ninitial_relative = 0.01\n[population]\nmode = \"tree\"\nmax_generations = 2\n[output]\n\
    sample_interval_s = 1.0\n";

const VALUES: [&str; 22] = [
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "0.0",
    "-0.0",
    "1e308",
    "1e-320",
    "\"x\"",
    "\"nan\"",
    "[1, 2]",
    "{ a = 1 }",
    "true",
    "99999999999999999999",
    "-9223372036854775809",
    "1.5",
    "2",
    "1e6",
    "\"\"",
    "{ g1 = -1 }",
    "'''",
];

fn check(text: &str) {
    match Scenario::from_toml(text, FILE) {
        Ok(s) => {
            let physics = std::sync::Arc::new(Physics::from_scenario(&s));
            let _ = Protocell::founder(&physics, 1, 0);
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.starts_with(FILE) && !msg.trim().contains('\n'),
                "not one line naming the file: {msg}"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn any_text_gives_a_scenario_or_one_clear_line(text in "\\PC{0,200}") {
        check(&text);
    }

    #[test]
    fn any_value_in_any_line_gives_a_scenario_or_one_clear_line(line in 0usize..40, value in 0usize..VALUES.len()) {
        let lines: Vec<&str> = BASE.lines().collect();
        let k = line % lines.len();
        let edited: Vec<String> = lines
            .iter()
            .enumerate()
            .map(|(i, l)| match (i == k, l.split_once(" = ")) {
                (true, Some((key, _))) => format!("{key} = {}", VALUES[value]),
                _ => (*l).to_owned(),
            })
            .collect();
        check(&edited.join("\n"));
    }

    #[test]
    fn any_cut_or_splice_gives_a_scenario_or_one_clear_line(at in 0usize..600, len in 0usize..40, insert in "[\\[\\]=\"a-z0-9. \n#{}-]{0,12}") {
        let at = at % BASE.len();
        let end = (at + len).min(BASE.len());
        check(&format!("{}{insert}{}", &BASE[..at], &BASE[end..]));
    }
}
