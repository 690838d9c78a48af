//! The `vfmesh` binary on fixtures and on bad input: clear one-line errors, exit code 2.

use std::path::PathBuf;
use std::process::Command;

use crate::util::{fixture, peer_available, scratch, vfmesh};

/// Runs `vfmesh demo` into a fresh directory; returns it and what the demo printed.
fn run_demo(name: &str, cells: usize) -> (PathBuf, String) {
    let out = scratch(name);
    let result = vfmesh()
        .args(["demo", "--cells", &cells.to_string(), "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    (out, String::from_utf8_lossy(&result.stdout).into_owned())
}

#[test]
fn demo_writes_fractions_pictures_and_meshes() {
    let (out, stdout) = run_demo("demo", 64);
    assert!(stdout.contains("fraction >= 0.5: b0 = "), "{stdout}");
    for file in [
        "fractions.npy",
        "fractions.npy.json",
        "fractions.svg",
        "mesh.vtu",
        "mesh.msh",
    ] {
        let meta = std::fs::metadata(out.join(file)).unwrap();
        assert!(meta.len() > 100, "{file} is nearly empty");
    }
    // The .npy round-trips through our reader with its sidecar.
    let sidecar = std::fs::read_to_string(out.join("fractions.npy.json")).unwrap();
    let bytes = std::fs::read(out.join("fractions.npy")).unwrap();
    let vf = vfmesh::vfgrid::npy::read_npy(&bytes[..], Some(&sidecar)).unwrap();
    assert_eq!((vf.grid().nx(), vf.grid().ny()), (64, 64));
}

#[test]
fn predicted_betti_numbers_match_the_retained_cells() {
    let polylines = vfmesh::read_soup_text(fixture("glyphs_sans_clean.txt")).unwrap();
    let run = vfmesh::Pipeline::new(polylines, vfmesh::GridSpec::Cells { nx: 96, ny: 24 })
        .run()
        .unwrap();
    for t in [0.25, 0.5, 0.75, 1.0] {
        assert_eq!(
            run.diagram().unwrap().betti(t),
            run.betti_of_cells(t).unwrap(),
            "at {t}"
        );
    }
}

fn assert_clean_failure(args: &[&str], needle: &str) {
    let result = vfmesh().args(args).output().unwrap();
    assert_eq!(result.status.code(), Some(2), "{args:?}");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains(needle), "{args:?}: {stderr}");
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    assert_eq!(stderr.trim().lines().count(), 1, "one line: {stderr}");
}

#[test]
fn bad_input_is_one_clear_line_and_exit_code_2() {
    let dir = scratch("bad");
    let missing = dir.join("missing.txt");
    assert_clean_failure(&["persistence", missing.to_str().unwrap()], "missing.txt");
    let nan = dir.join("nan.txt");
    std::fs::write(&nan, "0 0 1 0 1 1\n0 0 NaN 1\n").unwrap();
    assert_clean_failure(
        &["persistence", nan.to_str().unwrap()],
        "nan.txt:2: value 3",
    );
    let odd = dir.join("odd.txt");
    std::fs::write(&odd, "0 0 1 0 1\n").unwrap();
    assert_clean_failure(
        &["persistence", odd.to_str().unwrap()],
        "odd.txt:1: 5 values",
    );
    let empty = dir.join("empty.txt");
    std::fs::write(&empty, "\n").unwrap();
    assert_clean_failure(&["persistence", empty.to_str().unwrap()], "no segments");
    let square = dir.join("square.txt");
    std::fs::write(&square, "0 0 1 0 1 1 0 1 0 0\n").unwrap();
    let s = square.to_str().unwrap();
    assert_clean_failure(
        &["persistence", s, "--cells", "0"],
        "at least one cell per axis",
    );
    assert_clean_failure(
        &["persistence", s, "--cells", "100000x100000"],
        "exceed the limit of 1073741824 (see --max-cells)",
    );
    let out = dir.join("mesh.xyz");
    assert_clean_failure(
        &["mesh", s, "--threshold", "0.5", "-o", out.to_str().unwrap()],
        "unknown mesh format",
    );
}

#[test]
fn malformed_files_of_each_format_are_clear_errors() {
    let dir = scratch("malformed");
    let cases = [
        ("bad.svg", "<svg", "not valid SVG"),
        ("bad.geojson", "{\"type\": \"Feature\"", "not valid GeoJSON"),
        ("bad.npy", "NUMPY?", "not a readable .npy file"),
        ("bad.xyz", "", "unknown input format"),
    ];
    for (name, content, needle) in cases {
        let path = dir.join(name);
        std::fs::write(&path, content).unwrap();
        assert_clean_failure(&["persistence", path.to_str().unwrap()], needle);
    }
    let square = dir.join("sq.txt");
    std::fs::write(&square, "0 0 1 0 1 1 0 1 0 0\n").unwrap();
    let out = dir.join("m.vtu");
    assert_clean_failure(
        &[
            "mesh",
            square.to_str().unwrap(),
            "--threshold",
            "1",
            "--bbox",
            "2,2,3,3",
            "-o",
            out.to_str().unwrap(),
        ],
        "empty",
    );
    assert_clean_failure(
        &[
            "mesh",
            square.to_str().unwrap(),
            "--threshold",
            "NaN",
            "-o",
            out.to_str().unwrap(),
        ],
        "is not in (0, 1]",
    );
    assert!(!out.exists(), "a failed run must not leave a mesh");
}

#[test]
fn demo_meshes_are_read_by_meshio_and_gmsh() {
    let (out, stdout) = run_demo("demo-readers", 96);
    let line = stdout
        .lines()
        .find(|l| l.contains("mesh.msh:"))
        .expect("the demo reports the mesh");
    let line = line.split("mesh.msh:").nth(1).unwrap();
    let counts: Vec<usize> = line
        .split([' ', ','])
        .filter_map(|t| t.parse().ok())
        .take(2)
        .collect();
    if peer_available(
        "python3 with meshio",
        Command::new("python3").args(["-c", "import meshio"]),
    ) {
        for name in ["mesh.vtu", "mesh.msh"] {
            let script = "import sys, meshio; m = meshio.read(sys.argv[1]); \
                          print(len(m.points), sum(len(c.data) for c in m.cells if c.type == 'quad'))";
            let r = Command::new("python3")
                .args(["-c", script])
                .arg(out.join(name))
                .output()
                .unwrap();
            assert!(
                r.status.success(),
                "meshio on {name}: {}",
                String::from_utf8_lossy(&r.stderr)
            );
            let read: Vec<usize> = String::from_utf8_lossy(&r.stdout)
                .split_whitespace()
                .filter_map(|t| t.parse().ok())
                .collect();
            assert_eq!(read, counts, "{name}: meshio counts vs the CLI's");
        }
    }
    if peer_available("gmsh", Command::new("gmsh").arg("--version")) {
        let r = Command::new("gmsh")
            .arg(out.join("mesh.msh"))
            .args(["-save", "-format", "msh41", "-o"])
            .arg(out.join("resaved.msh"))
            .output()
            .unwrap();
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&r.stdout),
            String::from_utf8_lossy(&r.stderr)
        );
        assert!(
            r.status.success() && !text.contains("Error"),
            "gmsh: {text}"
        );
    }
}

#[test]
fn reversed_input_is_reported_and_flip_repairs_it() {
    let dir = scratch("flip");
    let reversed = dir.join("cw.txt");
    // A clockwise square: its inside winds -1.
    std::fs::write(&reversed, "0 0 0 4 4 4 4 0 0 0\n").unwrap();
    let path = reversed.to_str().unwrap();
    let plain = vfmesh()
        .args(["persistence", path, "--cells", "8", "--at", "0.5"])
        .output()
        .unwrap();
    assert!(plain.status.success());
    assert!(
        String::from_utf8_lossy(&plain.stderr).contains("winds -1"),
        "a warning names the problem"
    );
    assert!(String::from_utf8_lossy(&plain.stdout).contains("fraction >= 0.5: b0 = 0, b1 = 0"));
    let flipped = vfmesh()
        .args(["persistence", path, "--cells", "8", "--at", "0.5", "--flip"])
        .output()
        .unwrap();
    assert!(!String::from_utf8_lossy(&flipped.stderr).contains("winds -1"));
    assert!(String::from_utf8_lossy(&flipped.stdout).contains("fraction >= 0.5: b0 = 1, b1 = 0"));
    let inspect = vfmesh().args(["inspect", path]).output().unwrap();
    assert!(String::from_utf8_lossy(&inspect.stdout).contains("NEGATIVE"));
}
