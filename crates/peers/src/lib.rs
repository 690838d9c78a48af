//! The project's rule for the real peers tests compare against: fail in CI when one is
//! missing, skip loudly elsewhere.
//!
//! A test that checks vfmesh's output with a real reader (meshio, Gmsh, VTK), a peer
//! library (GUDHI, CubicalRipser) or a browser (chromium) asks [`available`] first. When
//! the peer is missing and `VFMESH_REQUIRE_PEERS=1` (as `.ci/run` sets after installing
//! every peer) the test panics, so CI cannot pass without running it; otherwise it prints a
//! note straight to stderr (libtest captures `eprintln!` of passing tests) and the test
//! returns early.
//!
//! # Example
//! ```no_run
//! use std::process::Command;
//!
//! let mut probe = Command::new("gmsh");
//! probe.arg("--version");
//! if peers::available("gmsh", &mut probe) {
//!     // run gmsh on the file
//! }
//! ```
#![deny(missing_docs)]

use std::io::Write;
use std::process::Command;

/// True when CI requires every peer (`VFMESH_REQUIRE_PEERS=1`).
pub fn required() -> bool {
    std::env::var("VFMESH_REQUIRE_PEERS").is_ok_and(|v| v == "1")
}

/// True when `probe` runs and succeeds; otherwise fails the test when peers are
/// [`required`], or prints a skip note naming `what` and returns false.
pub fn available(what: &str, probe: &mut Command) -> bool {
    let ok = probe.output().map(|o| o.status.success()).unwrap_or(false);
    present(what, ok)
}

/// [`available`] for a condition the caller checked itself (a file that must exist, say).
pub fn present(what: &str, ok: bool) -> bool {
    if !ok {
        missing(what, "");
    }
    ok
}

/// Reports a peer that failed to run, with why: panics when peers are [`required`], else
/// prints the skip note.
pub fn missing(what: &str, why: &str) {
    let because = if why.is_empty() {
        String::new()
    } else {
        format!(" ({})", why.trim())
    };
    assert!(
        !required(),
        "{what} is not available{because} and VFMESH_REQUIRE_PEERS=1"
    );
    let _ = writeln!(
        std::io::stderr(),
        "\n*** SKIPPED: {what} is not available{because}; install it (see .ci/run) to run this test ***\n"
    );
}

/// True when `python3` imports every module of `modules` (see [`available`]).
pub fn python_modules(modules: &[&str]) -> bool {
    let what = format!("python3 with {}", modules.join(", "));
    available(
        &what,
        Command::new("python3").args(["-c", &format!("import {}", modules.join(", "))]),
    )
}
