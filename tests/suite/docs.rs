//! The book and the README: every link, image and include resolves, every page is in the summary,
//! every TOML example is a valid scenario, every number quoted has a generated source, and no
//! user-facing text speaks of the project's history (issue numbers, sessions, commit hashes).

use std::path::{Path, PathBuf};

const BIN: &str = env!("CARGO_BIN_EXE_protocell");

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The Markdown files of the book, and the README.
fn pages() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()) {
            if e.is_dir() {
                walk(&e, out);
            } else if e.extension().is_some_and(|x| x == "md") {
                out.push(e);
            }
        }
    }
    let mut out = vec![root().join("README.md"), root().join("CHANGELOG.md")];
    walk(&root().join("docs"), &mut out);
    out.sort();
    out
}

/// The targets of the Markdown links and images of `text` (`](target)`), and of mdBook's
/// `{{#include target}}`.
fn targets(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (at, _) in text.match_indices("](") {
        let rest = &text[at + 2..];
        if let Some(end) = rest.find(')') {
            out.push(rest[..end].split_whitespace().next().unwrap_or("").to_owned());
        }
    }
    for (at, _) in text.match_indices("{{#include ") {
        let rest = &text[at + 11..];
        if let Some(end) = rest.find("}}") {
            out.push(rest[..end].trim().to_owned());
        }
    }
    out
}

/// The text outside fenced code blocks.
fn prose(text: &str) -> String {
    let mut inside = false;
    let mut out = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            inside = !inside;
        } else if !inside {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

#[test]
fn every_link_image_and_include_of_the_book_resolves() {
    let mut broken = Vec::new();
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        for t in targets(&prose(&text)) {
            if t.is_empty()
                || t.starts_with("http")
                || t.starts_with('#')
                || t.starts_with("mailto:")
            {
                continue;
            }
            let path = t.split('#').next().unwrap();
            if !page.parent().unwrap().join(path).exists() {
                broken.push(format!("{}: {t}", page.strip_prefix(root()).unwrap().display()));
            }
        }
    }
    assert!(broken.is_empty(), "broken links: {broken:#?}");
}

#[test]
fn every_page_of_the_book_is_in_its_summary() {
    let docs = root().join("docs");
    let summary = std::fs::read_to_string(docs.join("SUMMARY.md")).unwrap();
    let listed = targets(&summary);
    let missing: Vec<String> = pages()
        .into_iter()
        .filter(|p| p.starts_with(&docs) && !p.starts_with(docs.join("generated")))
        .map(|p| p.strip_prefix(&docs).unwrap().to_string_lossy().into_owned())
        .filter(|p| p != "SUMMARY.md" && !listed.contains(p))
        .collect();
    assert!(missing.is_empty(), "pages not in docs/SUMMARY.md: {missing:?}");
}

/// Every TOML block of the book is a valid scenario, or a valid sweep file when it has a `[sweep]`
/// table.
#[test]
fn every_toml_example_in_the_book_is_a_valid_scenario_or_sweep() {
    let mut checked = 0;
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        for block in text.split("```toml\n").skip(1) {
            let toml = block.split("```").next().unwrap();
            if toml.contains("[sweep]") {
                let dir = tempfile::tempdir().unwrap();
                let file = dir.path().join("example.toml");
                std::fs::write(&file, toml).unwrap();
                if let Err(e) = protocell::study::sweep::Sweep::from_file(&file) {
                    panic!("{}: {e}\n{toml}", page.display());
                }
            } else if let Err(e) = protocell::Scenario::from_toml(toml, &page.display().to_string())
            {
                panic!("{}: {e}\n{toml}", page.display());
            }
            checked += 1;
        }
    }
    assert!(checked > 0, "no example found");
}

/// Issue numbers, sessions and commit hashes mean nothing to a user: they belong in the git log.
fn history_in(text: &str) -> Vec<String> {
    let mut found = Vec::new();
    let lower = text.to_lowercase();
    for word in ["issue ", "issue's", "session"] {
        for (at, _) in lower.match_indices(word) {
            found.push(text[at..(at + 40).min(text.len())].to_owned());
        }
    }
    for token in text.split(|c: char| !c.is_ascii_alphanumeric()) {
        let hex =
            token.len() >= 7 && token.len() <= 40 && token.chars().all(|c| c.is_ascii_hexdigit());
        let mixed = token.chars().any(|c| c.is_ascii_digit())
            && token.chars().any(|c| c.is_ascii_lowercase());
        if hex && mixed {
            found.push(token.to_owned());
        }
    }
    found
}

#[test]
fn user_facing_text_speaks_of_the_program_as_it_is() {
    let mut texts: Vec<(String, String)> = pages()
        .into_iter()
        .filter(|p| !p.ends_with("CHANGELOG.md"))
        .map(|p| (p.display().to_string(), std::fs::read_to_string(&p).unwrap()))
        .collect();
    for e in std::fs::read_dir(root().join("scenarios")).unwrap().map(|e| e.unwrap().path()) {
        texts.push((e.display().to_string(), std::fs::read_to_string(&e).unwrap()));
    }
    for command in
        ["run", "check", "dispersion", "stats", "render", "sweep", "merge", "reproduce", "bench"]
    {
        let out = std::process::Command::new(BIN).args([command, "--help"]).output().unwrap();
        texts.push((
            format!("protocell {command} --help"),
            String::from_utf8_lossy(&out.stdout).into_owned(),
        ));
    }
    let found: Vec<String> = texts
        .iter()
        .flat_map(|(name, text)| history_in(text).into_iter().map(move |h| format!("{name}: {h}")))
        .collect();
    assert!(found.is_empty(), "history in user-facing text: {found:#?}");
    assert_eq!(history_in("see issue 20 and commit 1dec9d8").len(), 2, "the check sees both");
}

/// The numbers of `text` with three significant digits or more (plain or with an exponent, signs
/// left off), each with its precision: the largest difference that still rounds to it. Unless
/// `anywhere`, a number must stand alone (not in `v2`, `64x64`, `a/b` or `#3`).
fn numbers(text: &str, anywhere: bool) -> Vec<(String, f64, f64)> {
    let chars: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut k = 0;
    while k < chars.len() {
        let alone = k == 0 || !(chars[k - 1].is_alphanumeric() || ".-_/#".contains(chars[k - 1]));
        let inside = k > 0 && (chars[k - 1].is_ascii_digit() || chars[k - 1] == '.');
        let starts = chars[k].is_ascii_digit() && (alone || (anywhere && !inside));
        if !starts {
            k += 1;
            continue;
        }
        let begin = k;
        let digits = |k: &mut usize| {
            while *k < chars.len() && chars[*k].is_ascii_digit() {
                *k += 1;
            }
        };
        digits(&mut k);
        let mut decimals = 0;
        if k + 1 < chars.len() && chars[k] == '.' && chars[k + 1].is_ascii_digit() {
            let dot = k;
            k += 1;
            digits(&mut k);
            decimals = k - dot - 1;
        }
        let mantissa_end = k;
        let mut exponent = 0;
        if k + 1 < chars.len() && chars[k] == 'e' {
            let mut j = k + 1;
            if j < chars.len() && chars[j] == '-' {
                j += 1;
            }
            if j < chars.len() && chars[j].is_ascii_digit() {
                digits(&mut j);
                exponent = chars[k + 1..j].iter().collect::<String>().parse::<i32>().unwrap_or(0);
                k = j;
            }
        }
        if !anywhere && k < chars.len() && (chars[k].is_alphanumeric() || chars[k] == '_') {
            continue;
        }
        let token: String = chars[begin..k].iter().collect();
        let mantissa: String = chars[begin..mantissa_end].iter().collect();
        let significant = mantissa.replace('.', "").trim_start_matches('0').len();
        if significant >= 3 {
            let value: f64 = token.parse().unwrap();
            out.push((token, value, 0.5 * 10f64.powi(exponent - decimals as i32)));
        }
    }
    out
}

/// Numbers quoted in the book that are not measured and have no generated source, with why.
const NOT_MEASURED: [(&str, &str); 13] = [
    ("362", "the paper's volume (Phil. Trans. R. Soc. B 362)"),
    ("1821", "the paper's pages (1821-1829)"),
    ("113", "a journal volume (PNAS 113)"),
    ("10.1098", "the paper's DOI"),
    ("112", "a journal volume (Phys. Rev. Lett. 112), and the bytes per lattice site"),
    ("2.27e6", "RT in Pa per M at 273 K"),
    ("1e8", "a unit conversion"),
    ("1e4", "a unit conversion, and a population size"),
    ("1e12", "a unit conversion"),
    ("1e3", "a population size"),
    ("1e5", "a population size"),
    ("18.69", "the membrane faces of an r = 3 µm disc, asserted by a unit test of the lattice"),
    ("18.85", "the circumference of an r = 3 µm disc, 6π"),
];

#[test]
fn every_number_the_book_quotes_has_a_generated_source() {
    let read = |p: &Path| std::fs::read_to_string(p).unwrap();
    // What the runs measured (docs/generated), the inputs (scenarios, analysis scripts, the
    // regeneration script), and the code's constants (not its comments): tracked files only.
    let listed = std::process::Command::new("git")
        .args(["ls-files", "docs/generated", "scenarios", "analysis", "src"])
        .args(["docs/parameters.md", "docs/regenerate.sh", "Cargo.toml", "analysis/pyproject.toml"])
        .current_dir(root())
        .output()
        .expect("git lists the tracked files");
    let mut sources = String::new();
    for file in String::from_utf8(listed.stdout).unwrap().lines() {
        let text = read(&root().join(file));
        if file.ends_with(".rs") {
            for line in text.lines() {
                sources += line.split("//").next().unwrap_or("");
                sources.push('\n');
            }
        } else if [".md", ".toml", ".py", ".txt", ".sh"].iter().any(|x| file.ends_with(x)) {
            sources += &text;
        }
    }
    let known: Vec<f64> = numbers(&sources, true).into_iter().map(|(_, v, _)| v).collect();
    let mut missing = Vec::new();
    for page in pages() {
        let name = page.strip_prefix(root()).unwrap().to_string_lossy().into_owned();
        let generated = ["docs/generated/", "docs/appendix/", "docs/parameters.md", "CHANGELOG.md"];
        if generated.iter().any(|g| name.starts_with(g)) {
            continue;
        }
        let text = prose(&read(&page));
        for (token, value, within) in numbers(&text, false) {
            let year = !token.contains('.') && (1900.0..2100.0).contains(&value);
            let exempt = NOT_MEASURED.iter().any(|(t, _)| *t == token);
            if !year && !exempt && !known.iter().any(|k| (k - value).abs() <= within * (1.0 + 1e-9))
            {
                missing.push(format!("{name}: {token}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "numbers with no generated source (docs/regenerate.sh): {missing:#?}"
    );
}

#[test]
fn numbers_are_read_with_their_precision() {
    let got: Vec<(String, f64)> =
        numbers("0.9367 [0.9253, 0.9464], 2053 cells, 64x64, 1.25e-3 M, v2, 12 s, 4.0", false)
            .into_iter()
            .map(|(t, _, w)| (t, w))
            .collect();
    let want =
        [("0.9367", 5e-5), ("0.9253", 5e-5), ("0.9464", 5e-5), ("2053", 0.5), ("1.25e-3", 5e-6)];
    assert_eq!(got.len(), want.len(), "{got:?}");
    for ((t, w), (t2, w2)) in got.iter().zip(want) {
        assert_eq!(t, t2);
        assert!((w - w2).abs() < 1e-12 * w2, "{t}: {w}");
    }
}
