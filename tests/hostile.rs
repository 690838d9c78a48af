//! The hostile corpus (`fixtures/hostile/cases.json`): every case runs the binary in a
//! scratch copy of the corpus, with a time limit, and must give its stated outcome: the exit
//! code, a phrase in the output, one line on stderr when it fails, never a panic.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use serde_json::Value;

use crate::util::{scratch, vfmesh};

fn corpus() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures/hostile")
}

/// The large cases, made at test time.
fn generate(name: &str, dir: &Path) {
    let path = dir.join(name);
    match name {
        "deep.svg" => {
            let depth = 30_000;
            let mut s = String::from("<svg xmlns=\"http://www.w3.org/2000/svg\">");
            s.push_str(&"<g>".repeat(depth));
            s.push_str("<rect width=\"4\" height=\"4\"/>");
            s.push_str(&"</g>".repeat(depth));
            s.push_str("</svg>");
            std::fs::write(path, s).unwrap();
        }
        "token.txt" => {
            let token = "7".repeat(100 << 20);
            std::fs::write(path, format!("0 0 {token}x 1 1 1\n")).unwrap();
        }
        "fifo.svg" => {
            let fifo = dir.join("pipe");
            let made = std::process::Command::new("mkfifo").arg(&fifo).status();
            assert!(
                made.is_ok_and(|s| s.success()),
                "mkfifo is needed for the FIFO case"
            );
            let svg = format!(
                "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 10 10\"><image href=\"{}\" width=\"5\" height=\"5\"/><rect x=\"1\" y=\"1\" width=\"8\" height=\"8\"/></svg>",
                fifo.display()
            );
            std::fs::write(path, svg).unwrap();
        }
        other => panic!("no generator for {other}"),
    }
}

#[test]
fn every_hostile_case_has_its_stated_outcome() {
    let dir = scratch("hostile");
    for entry in std::fs::read_dir(corpus()).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), dir.join(entry.file_name())).unwrap();
    }
    let cases: Vec<Value> =
        serde_json::from_str(&std::fs::read_to_string(corpus().join("cases.json")).unwrap())
            .unwrap();
    assert!(cases.len() >= 30);
    let mut failures = Vec::new();
    for case in &cases {
        let name = case["name"].as_str().unwrap();
        if let Some(g) = case["generate"].as_str() {
            generate(g, &dir);
        }
        let args: Vec<&str> = case["args"]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| a.as_str().unwrap())
            .collect();
        let limit = Duration::from_secs(case["seconds"].as_u64().unwrap_or(30));
        let mut child = vfmesh()
            .args(&args)
            .arg("--quiet")
            .current_dir(&dir)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut out_pipe = child.stdout.take().unwrap();
        let mut err_pipe = child.stderr.take().unwrap();
        let reader = std::thread::spawn(move || {
            let (mut out, mut err) = (String::new(), String::new());
            let _ = out_pipe.read_to_string(&mut out);
            let _ = err_pipe.read_to_string(&mut err);
            (out, err)
        });
        let start = Instant::now();
        let status = loop {
            if let Some(status) = child.try_wait().unwrap() {
                break Some(status);
            }
            if start.elapsed() > limit {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let (stdout, stderr) = reader.join().unwrap();
        let Some(status) = status else {
            failures.push(format!("{name}: still running after {limit:?}"));
            continue;
        };
        let expected = case["exit"].as_i64().unwrap() as i32;
        let mut problems = Vec::new();
        if status.code() != Some(expected) {
            problems.push(format!("exit {:?}, expected {expected}", status.code()));
        }
        if stderr.contains("panicked") {
            problems.push("panicked".into());
        }
        if let Some(needle) = case["stdout"].as_str()
            && !stdout.contains(needle)
        {
            problems.push(format!("stdout lacks {needle:?}"));
        }
        if let Some(needle) = case["stderr"].as_str()
            && !stderr.contains(needle)
        {
            problems.push(format!("stderr lacks {needle:?}"));
        }
        if expected != 0 {
            let lines = stderr.lines().filter(|l| l.contains("error")).count();
            if lines != 1 {
                problems.push(format!("{lines} error lines"));
            }
        }
        if let Some(max) = case["max_stderr_bytes"].as_u64()
            && stderr.len() as u64 > max
        {
            problems.push(format!("stderr of {} bytes", stderr.len()));
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{name}: {}\n  stdout: {}\n  stderr: {}",
                problems.join("; "),
                stdout.lines().next().unwrap_or(""),
                stderr.chars().take(300).collect::<String>()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
