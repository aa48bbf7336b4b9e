//! Injected I/O faults, for the fault suite (tests/suite/io_faults.rs), in the spirit of SQLite's
//! I/O-error tests. `PROTOCELL_INJECT_FAULT=SITE:N` makes the N-th write (counted from 1) at SITE
//! fail with an I/O error, as a failing disk would, and every other write succeed. A site is the
//! name of the file written, as in the run directory (`cells.parquet`, `run.mcap`,
//! `manifest.json`, ...), or `unit` (a journal unit), `pictures` (a final picture), `frames` (a
//! frame), `records.spill` (the spill file) or `.lock`. It is announced on stderr when set and
//! when it fires.
//! Unset, a site costs one load of a cached `None`.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::OnceLock;

/// The environment variable that names the site and the write that fails.
pub const VARIABLE: &str = "PROTOCELL_INJECT_FAULT";

fn target() -> Option<&'static (String, u64)> {
    static TARGET: OnceLock<Option<(String, u64)>> = OnceLock::new();
    TARGET
        .get_or_init(|| {
            let v = std::env::var(VARIABLE).ok()?;
            eprintln!("warning: {VARIABLE}={v}: a write will fail on purpose (a fault test)");
            let (site, n) = v.rsplit_once(':')?;
            Some((site.to_owned(), n.parse().ok()?))
        })
        .as_ref()
}

/// A write at `site` is about to happen: an error if it is the one to fail.
pub fn check(site: &str) -> std::io::Result<()> {
    static WRITES: AtomicU64 = AtomicU64::new(0);
    match target() {
        Some((s, n)) if s == site && WRITES.fetch_add(1, Ordering::Relaxed) + 1 == *n => {
            let what = format!("injected fault at write {n} of {site}");
            eprintln!("{what}");
            Err(std::io::Error::other(what))
        }
        _ => Ok(()),
    }
}
