//! Records the git commit the binary is built from (PROTOCELL_GIT_COMMIT), for the manifest and
//! the provenance metadata of every output; absent outside a git checkout.

use std::process::Command;

fn main() {
    for path in [".git/HEAD", ".git/index", ".git/refs/heads", "src", "Cargo.toml", "Cargo.lock"] {
        println!("cargo:rerun-if-changed={path}");
    }
    let describe =
        Command::new("git").args(["describe", "--always", "--dirty", "--abbrev=40"]).output();
    if let Some(out) = describe.ok().filter(|o| o.status.success()) {
        println!(
            "cargo:rustc-env=PROTOCELL_GIT_COMMIT={}",
            String::from_utf8_lossy(&out.stdout).trim()
        );
    }
}
