//! The xtask binary reports failures in one line, like the CLI.

use std::process::Command;

// See: issue 9.6. A failed claim printed an anyhow stack backtrace under RUST_BACKTRACE=1.
#[test]
fn i9_6_a_failed_task_is_one_line_without_a_backtrace() {
    let out = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["repro-counterexamples", "--expect-fail", "4.1", "--out"])
        .arg(std::env::temp_dir().join(format!("xtask-errors-{}", std::process::id())))
        .env("RUST_BACKTRACE", "1")
        .env("RUST_LIB_BACKTRACE", "1")
        .output()
        .unwrap();
    assert!(
        !out.status.success(),
        "claim 4.1 passes, so expecting it to fail must fail"
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    let errors: Vec<&str> = stderr.lines().filter(|l| l.contains("error")).collect();
    assert_eq!(errors.len(), 1, "{stderr}");
    assert!(errors[0].starts_with("xtask: error: "), "{stderr}");
    assert!(
        !stderr.contains("backtrace") && !stderr.contains("Backtrace"),
        "{stderr}"
    );
}

#[test]
fn an_unknown_task_is_one_line() {
    let out = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .arg("no-such-task")
        .env("RUST_BACKTRACE", "1")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.starts_with("xtask: error: unknown task `no-such-task`"),
        "{stderr}"
    );
    assert!(!stderr.contains("Stack backtrace"), "{stderr}");
}
