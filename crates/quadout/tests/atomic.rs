use std::path::Path;

use quadout::atomic::{Destination, Staged};

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_staged_file_appears_only_on_commit() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.vtu");
    std::fs::write(&path, "old").unwrap();
    let mut staged = Staged::create(&path).unwrap();
    staged.writer().write_all(b"new").unwrap();
    let finished = staged.finish().unwrap();
    // Complete, synced, but not yet in place: the old file is still what readers see.
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
    assert_eq!(
        names(dir.path()).len(),
        2,
        "the temporary file sits beside it"
    );
    finished.commit().unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
    assert_eq!(names(dir.path()), ["a.vtu"]);
    // Dropped before the commit: nothing changes, nothing is left.
    let mut staged = Staged::create(&path).unwrap();
    staged.writer().write_all(b"never").unwrap();
    drop(staged.finish().unwrap());
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
    assert_eq!(names(dir.path()), ["a.vtu"]);
}

#[cfg(unix)]
#[test]
fn a_link_is_followed_and_stays_a_link() {
    let dir = tempfile::tempdir().unwrap();
    let real = dir.path().join("real.msh");
    let link = dir.path().join("link.msh");
    std::fs::write(&real, "old").unwrap();
    std::os::unix::fs::symlink(&real, &link).unwrap();
    quadout::write_atomically(&link, |w| Ok(w.write_all(b"new")?)).unwrap();
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(std::fs::read_to_string(&real).unwrap(), "new");
}

#[cfg(unix)]
#[test]
fn devices_and_fifos_are_written_through_not_replaced() {
    use std::os::unix::fs::FileTypeExt;
    // /dev/null is a character device: after the write it still is one.
    assert_eq!(
        Destination::of(Path::new("/dev/null")).unwrap(),
        Destination::Device
    );
    quadout::write_atomically("/dev/null", |w| Ok(w.write_all(b"bytes")?)).unwrap();
    assert!(
        std::fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device()
    );
    // A FIFO: a reader gets the bytes, and the FIFO is still there afterwards.
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("pipe");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("mkfifo unavailable; FIFO case not run");
        return;
    }
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    quadout::write_atomically(&fifo, |w| Ok(w.write_all(b"through the pipe")?)).unwrap();
    assert_eq!(reader.join().unwrap(), "through the pipe");
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    assert_eq!(names(dir.path()), ["pipe"], "no temporary file for a FIFO");
}

#[test]
fn a_directory_is_refused_with_its_name() {
    let dir = tempfile::tempdir().unwrap();
    let err = Staged::create(dir.path()).unwrap_err();
    assert!(err.to_string().contains("is a directory"), "{err}");
    assert_eq!(err.path(), Some(dir.path()));
}

#[cfg(target_os = "linux")]
#[test]
fn temporaries_of_dead_processes_are_removed_and_live_ones_kept() {
    let dir = tempfile::tempdir().unwrap();
    // A pid above the kernel's limit (2^22) never runs; our own pid does.
    let dead = dir.path().join(".m.vtu.4194399.abc123.tmp");
    let live = dir
        .path()
        .join(format!(".m.vtu.{}.zzz999.tmp", std::process::id()));
    let other = dir.path().join(".n.vtu.4194399.abc123.tmp");
    for p in [&dead, &live, &other] {
        std::fs::write(p, "x").unwrap();
    }
    quadout::write_atomically(dir.path().join("m.vtu"), |w| Ok(w.write_all(b"mesh")?)).unwrap();
    let left = names(dir.path());
    assert!(
        !left.contains(&".m.vtu.4194399.abc123.tmp".to_string()),
        "{left:?}"
    );
    assert!(
        left.iter().any(|n| n.ends_with(".zzz999.tmp")),
        "ours is live: {left:?}"
    );
    assert!(
        left.contains(&".n.vtu.4194399.abc123.tmp".to_string()),
        "another output's"
    );
}
