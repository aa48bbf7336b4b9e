//! The book and the README: every link, image and include resolves, every page is in the summary,
//! every TOML example is a valid scenario, and no user-facing text speaks of the project's history
//! (issue numbers, sessions, commit hashes).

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

#[test]
fn every_toml_example_in_the_book_is_a_valid_scenario() {
    let mut checked = 0;
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        for block in text.split("```toml\n").skip(1) {
            let toml = block.split("```").next().unwrap();
            if let Err(e) = protocell::Scenario::from_toml(toml, &page.display().to_string()) {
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
