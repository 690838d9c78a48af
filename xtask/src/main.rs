//! Project tasks, run as `cargo xtask TASK` (see matklad/cargo-xtask).

use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        None | Some("help") | Some("--help") => {
            print_help();
            Ok(())
        }
        Some(other) => anyhow::bail!("unknown task `{other}`; run `cargo xtask help`"),
    }
}

fn print_help() {
    println!("cargo xtask TASK\n\ntasks:\n  help   this text");
}

/// The workspace root, so tasks behave the same from any directory.
#[allow(dead_code)]
fn project_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives one level below the workspace root")
        .to_path_buf()
}
