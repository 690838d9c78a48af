//! The `vfmesh` command line: geometry in, volume fractions, persistence and meshes out.
//!
//! Every command prints a short summary, or JSON with `--json`. Errors are one line on
//! stderr naming the file and what is wrong, with exit code 2. A closed pipe on standard
//! output ends the command quietly with exit code 0, as other Unix tools do.

use std::process::ExitCode;

use clap::Parser as _;

mod cli;

fn main() -> ExitCode {
    let args = match cli::args::Cli::try_parse() {
        Ok(args) => args,
        Err(err) if !err.use_stderr() => err.exit(), // --help, --version
        Err(err) => {
            // Clap's first line names the option and the problem; the usage that follows is
            // one `--help` away.
            let rendered = err.render().to_string();
            let first = rendered.lines().next().unwrap_or("invalid arguments");
            let _ = std::io::Write::write_all(
                &mut std::io::stderr(),
                format!(
                    "vfmesh: {} (see --help)\n",
                    first.trim_start_matches("error: ").trim_end()
                )
                .as_bytes(),
            );
            return ExitCode::from(2);
        }
    };
    match cli::commands::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) if is_broken_pipe(&err) => ExitCode::SUCCESS,
        Err(err) => {
            // The message is one line; if even stderr is gone there is no one to tell.
            let _ = std::io::Write::write_all(
                &mut std::io::stderr(),
                format!("vfmesh: error: {}\n", one_line(&err)).as_bytes(),
            );
            ExitCode::from(2)
        }
    }
}

/// The error and its causes on one line (each cause once).
fn one_line(err: &anyhow::Error) -> String {
    let mut parts: Vec<String> = Vec::new();
    for cause in err.chain() {
        let text = cause.to_string();
        if !parts.iter().any(|p| p.contains(&text)) {
            parts.push(text);
        }
    }
    parts.join(": ").replace('\n', " ")
}

/// True when the error is a write to a closed pipe, wherever it surfaced.
fn is_broken_pipe(err: &anyhow::Error) -> bool {
    let pipe = |e: &std::io::Error| e.kind() == std::io::ErrorKind::BrokenPipe;
    err.chain().any(|cause| {
        if let Some(e) = cause.downcast_ref::<std::io::Error>() {
            return pipe(e);
        }
        let mut lib = cause.downcast_ref::<vfmesh::Error>();
        while let Some(e) = lib {
            match e {
                vfmesh::Error::Io(e) => return pipe(e),
                vfmesh::Error::Mesh(q) => {
                    return matches!(q.kind(), vfmesh::quadout::ErrorKind::Io(e) if pipe(e));
                }
                vfmesh::Error::Writing { err, .. } => lib = Some(err),
                _ => return false,
            }
        }
        false
    })
}
