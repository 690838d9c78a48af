//! The helpers every integration test shares: the binary, fixtures, scratch directories,
//! JSON output, and real peers that CI must have.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

/// The `vfmesh` binary.
pub fn vfmesh() -> Command {
    Command::new(env!("CARGO_BIN_EXE_vfmesh"))
}

/// A fixture of `fixtures/real/` as a path string.
pub fn fixture(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/real")
        .join(name)
        .display()
        .to_string()
}

/// A fresh, empty directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vfmesh-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the binary quietly.
pub fn run(args: &[&str]) -> Output {
    vfmesh().args(args).arg("--quiet").output().unwrap()
}

/// Runs the binary with `--json --quiet`, asserts success and returns what it printed.
pub fn json_of(args: &[&str]) -> Value {
    let out = vfmesh()
        .args(args)
        .args(["--json", "--quiet"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// What the binary printed on stderr.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A square with a square hole, written in `dir`.
pub fn square(dir: &Path) -> String {
    let path = dir.join("square.txt");
    std::fs::write(&path, "0 0 4 0 4 4 0 4 0 0\n1 1 1 3 3 3 3 1 1 1\n").unwrap();
    path.display().to_string()
}

/// True when the peer runs (the project's rule for missing peers: see the `peers` crate).
pub fn peer_available(what: &str, probe: &mut Command) -> bool {
    peers::available(what, probe)
}
