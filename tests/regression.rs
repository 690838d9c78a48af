//! One test per reported problem, named after its issue and item (`i9_1` is issue 9, item 1),
//! each running the binary as a user would.

use std::process::Stdio;

use crate::util::{fixture, json_of as ok_json, run, scratch, square, stderr, vfmesh};

// See: issue 9.1. On the messy Chesapeake (rings that wind twice) `--betti` chose 1.3556.
#[test]
fn i9_1_betti_targets_never_choose_a_threshold_outside_the_unit_interval() {
    let dir = scratch("i9_1");
    let input = fixture("chesapeake_lite_messy.txt");
    let out = dir.join("m.vtu");
    let summary = ok_json(&["persistence", &input, "--cells", "256"]);
    for r in summary["widest_ranges"].as_array().unwrap() {
        let (above, at_most) = (r["above"].as_f64().unwrap(), r["at_most"].as_f64().unwrap());
        assert!(0.0 <= above && above < at_most && at_most <= 1.0, "{r}");
    }
    // Every target the diagram offers, and the one of the report.
    let mut targets = vec![(2, 0)];
    for r in summary["widest_ranges"].as_array().unwrap() {
        targets.push((r["b0"].as_u64().unwrap(), r["b1"].as_u64().unwrap()));
    }
    for (b0, b1) in targets {
        let betti = format!("{b0},{b1}");
        let m = vfmesh()
            .args(["mesh", &input, "--cells", "256", "--betti", &betti, "-o"])
            .arg(&out)
            .args(["--json", "--quiet"])
            .output()
            .unwrap();
        if !m.status.success() {
            assert!(
                stderr(&m).contains("no threshold in (0, 1] gives"),
                "{}",
                stderr(&m)
            );
            continue;
        }
        let m: serde_json::Value = serde_json::from_slice(&m.stdout).unwrap();
        let t = m["threshold"].as_f64().unwrap();
        assert!(t > 0.0 && t <= 1.0, "--betti {betti} chose {t}");
        assert_eq!(
            m["mesh_betti"],
            serde_json::json!([b0, b1]),
            "--betti {betti}"
        );
    }
    for bad in ["1.3556", "0", "-0.1", "inf", "NaN"] {
        let r = run(&[
            "mesh",
            &input,
            "--cells",
            "64",
            "--threshold",
            bad,
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(r.status.code(), Some(2), "--threshold {bad}");
        assert!(stderr(&r).contains("is not in (0, 1]"), "{}", stderr(&r));
    }
    let r = run(&["persistence", &input, "--cells", "64", "--at", "1.5"]);
    assert!(stderr(&r).contains("is not in (0, 1]"), "{}", stderr(&r));
}

// See: issue 9.1. The defects of the input that push fractions out of [0, 1] are reported.
#[test]
fn i9_1_inspect_and_fractions_report_cells_outside_the_unit_interval() {
    let dir = scratch("i9_1b");
    // Two overlapping squares (2 inside the overlap) and a reversed one (-1 inside it).
    let input = dir.join("overlap.txt");
    std::fs::write(
        &input,
        "0 0 4 0 4 4 0 4 0 0\n2 2 6 2 6 6 2 6 2 2\n10 0 10 4 14 4 14 0 10 0\n",
    )
    .unwrap();
    let input = input.display().to_string();
    let i = ok_json(&["inspect", &input, "--cells", "14x6"]);
    assert_eq!(i["out_of_range"]["above_one"], 4, "{i}");
    assert_eq!(i["out_of_range"]["max"][0], 2.0);
    assert_eq!(i["out_of_range"]["below_zero"], 16);
    assert_eq!(i["out_of_range"]["min"][0], -1.0);
    let text = String::from_utf8(run(&["inspect", &input, "--cells", "14x6"]).stdout).unwrap();
    assert!(text.contains("4 cells above 1"), "{text}");
    assert!(text.contains("16 cells below 0"), "{text}");
    let npy = dir.join("vf.npy");
    let svg = dir.join("vf.svg");
    let f = ok_json(&[
        "fractions",
        &input,
        "--cells",
        "14x6",
        "-o",
        npy.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(f["out_of_range"]["above_one"], 4);
    // The raw values stay in the .npy, and the picture outlines them.
    let back = vfmesh::vfgrid::npy::read_npy(std::fs::File::open(&npy).unwrap(), None).unwrap();
    assert!(back.values().contains(&2.0) && back.values().contains(&-1.0));
    let picture = std::fs::read_to_string(&svg).unwrap();
    assert!(picture.contains("above 1 (vermilion): 4 cells; below 0 (purple): 16 cells"));
}

// See: issue 9.2. "unexpected argument '-9' found".
#[test]
fn i9_2_negative_numbers_are_option_values() {
    let dir = scratch("i9_2");
    let sq = square(&dir);
    let out = dir.join("vf.npy");
    let f = ok_json(&[
        "fractions",
        &sq,
        "--bbox",
        "-90.5,-93.0,90.5,93.0",
        "--offset",
        "-1,-2.5",
        "--cells",
        "8",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        f["grid"]["bbox"],
        serde_json::json!([-91.5, -95.5, 89.5, 90.5])
    );
    let f = ok_json(&[
        "fractions",
        &sq,
        "--bbox-expand",
        "-0.25",
        "--cells",
        "4",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(f["grid"]["bbox"], serde_json::json!([1.0, 1.0, 3.0, 3.0]));
}

// See: issue 9.3. "cell size 0 x 0 is not finite and positive: cell size 0 x 0 is not ...".
#[test]
fn i9_3_errors_print_once() {
    let dir = scratch("i9_3");
    let sq = square(&dir);
    let missing = dir.join("missing.txt");
    for args in [
        vec!["persistence", &sq, "--cell-size", "0"],
        vec!["persistence", &sq, "--cell-size", "1e-320"],
        vec!["persistence", missing.to_str().unwrap()],
        vec!["persistence", &sq, "--samples", "0"],
    ] {
        let r = run(&args);
        assert_eq!(r.status.code(), Some(2), "{args:?}");
        let e = stderr(&r);
        let message = e.trim().trim_start_matches("vfmesh: error: ");
        // No clause of the message repeats.
        let clauses: Vec<&str> = message.split(": ").collect();
        for (k, c) in clauses.iter().enumerate() {
            assert!(!clauses[k + 1..].contains(c), "{args:?} repeats {c:?}: {e}");
        }
        assert_eq!(e.trim().lines().count(), 1, "{e}");
    }
}

// See: issue 9.4. `persistence ... --json | head -1` panicked (exit 101).
#[test]
fn i9_4_a_closed_pipe_ends_quietly() {
    for json in [true, false] {
        let mut cmd = vfmesh();
        cmd.args([
            "persistence",
            &fixture("chesapeake_lite_messy.txt"),
            "--cells",
            "128",
            "-q",
        ]);
        if json {
            cmd.arg("--json");
        }
        let mut child = cmd
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Close the reading end before the command writes a byte.
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        assert_eq!(stderr(&out), "", "nothing printed on a closed pipe");
    }
}

// See: issue 11.6. Writing to a full standard output panicked.
#[cfg(target_os = "linux")]
#[test]
fn i11_6_a_full_stdout_is_a_one_line_error() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = vfmesh()
        .args([
            "persistence",
            &fixture("chesapeake_lite_messy.txt"),
            "--cells",
            "32",
            "-q",
        ])
        .stdout(full)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let e = stderr(&out);
    assert!(e.contains("No space left on device"), "{e}");
    assert_eq!(e.trim().lines().count(), 1, "{e}");
    assert!(!e.contains("panicked"), "{e}");
}

// See: issue 9.5. Options silently ignored.
#[test]
fn i9_5_options_that_do_not_apply_are_refused() {
    let dir = scratch("i9_5");
    let sq = square(&dir);
    let out = dir.join("m.vtu");
    let o = out.to_str().unwrap();
    let r = run(&["mesh", &sq, "--threshold", "0.5", "--betti", "1,1", "-o", o]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("cannot be used with"), "{}", stderr(&r));
    let npy = dir.join("vf.npy");
    ok_json(&[
        "fractions",
        &sq,
        "--cells",
        "8",
        "-o",
        npy.to_str().unwrap(),
    ]);
    let n = npy.to_str().unwrap();
    for (option, value) in [
        ("--cells", Some("16")),
        ("--samples", Some("4")),
        ("--offset", Some("0.1,0.1")),
        ("--flip", None),
        ("--bbox", Some("0,0,1,1")),
        ("--cell-size", Some("0.5")),
    ] {
        let mut args = vec!["persistence", n, option];
        args.extend(value);
        let r = run(&args);
        assert_eq!(r.status.code(), Some(2), "{option}");
        assert!(
            stderr(&r).contains("does not apply to a .npy input"),
            "{option}: {}",
            stderr(&r)
        );
    }
    let r = run(&["persistence", &sq, "--svg-tolerance", "0.1"]);
    assert!(
        stderr(&r).contains("applies to SVG input only"),
        "{}",
        stderr(&r)
    );
}

// See: issue 11.1. `-o` replaced a character device or a symlink with a regular file.
#[cfg(unix)]
#[test]
fn i11_1_devices_fifos_and_links_are_written_through_not_replaced() {
    use std::os::unix::fs::FileTypeExt;
    let dir = scratch("i11_1");
    let sq = square(&dir);
    // A copy of /dev/null made with mknod (as root), else /dev/null itself.
    let copy = dir.join("null");
    let made = std::process::Command::new("mknod")
        .arg(&copy)
        .args(["c", "1", "3"])
        .status()
        .is_ok_and(|s| s.success());
    let device = if made {
        copy
    } else {
        std::path::PathBuf::from("/dev/null")
    };
    let target = device;
    let r = run(&[
        "fractions",
        &sq,
        "--cells",
        "8",
        "-o",
        target.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let ft = std::fs::metadata(&target).unwrap().file_type();
    assert!(
        ft.is_char_device(),
        "{} is no longer a device",
        target.display()
    );
    assert!(!std::path::Path::new(&format!("{}.json", target.display())).exists());
    // A FIFO: a reader gets the .npy, and the FIFO stays.
    let fifo = dir.join("pipe.npy");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read(fifo).unwrap())
    };
    let r = run(&[
        "fractions",
        &sq,
        "--cells",
        "8",
        "-o",
        fifo.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    let bytes = reader.join().unwrap();
    assert!(bytes.starts_with(b"\x93NUMPY"));
    let back = vfmesh::vfgrid::npy::read_npy(&bytes[..], None).unwrap();
    assert_eq!(back.values().len(), 64);
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    // A link: followed; the file it names is replaced, the link stays a link.
    let real = dir.join("real.npy");
    std::fs::write(&real, "old").unwrap();
    let link = dir.join("link.npy");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    let r = run(&[
        "fractions",
        &sq,
        "--cells",
        "8",
        "-o",
        link.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(std::fs::read(&real).unwrap().starts_with(b"\x93NUMPY"));
    // A directory is refused, by name.
    let r = run(&[
        "fractions",
        &sq,
        "--cells",
        "8",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("is a directory"), "{}", stderr(&r));
}

// See: issue 11.1. Standard output is a legitimate target.
#[test]
fn i11_1_dash_writes_to_standard_output() {
    let dir = scratch("i11_1b");
    let sq = square(&dir);
    let out = vfmesh()
        .args(["fractions", &sq, "--cells", "8", "-o", "-", "-q"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let back = vfmesh::vfgrid::npy::read_npy(&out.stdout[..], None).unwrap();
    assert_eq!(back.values().len(), 64);
    assert!(
        stderr(&out).contains("wrote -"),
        "the summary moves to stderr"
    );
    let out = vfmesh()
        .args(["persistence", &sq, "--cells", "8", "-o", "-", "-q"])
        .output()
        .unwrap();
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(doc["pairs"].is_array());
}

// See: issue 11.8. A command's outputs land together or not at all.
#[test]
fn i11_8_a_failing_second_output_leaves_the_first_untouched() {
    let dir = scratch("i11_8");
    let sq = square(&dir);
    let good = dir.join("good.vtu");
    std::fs::write(&good, "the good mesh").unwrap();
    let missing = dir.join("missing/dir/c.svg");
    let r = run(&[
        "mesh",
        &sq,
        "--cells",
        "8",
        "--threshold",
        "0.5",
        "-o",
        good.to_str().unwrap(),
        "--svg",
        missing.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2), "{}", stderr(&r));
    assert!(stderr(&r).contains("missing/dir"), "{}", stderr(&r));
    assert_eq!(std::fs::read_to_string(&good).unwrap(), "the good mesh");
    // The sidecar cannot be written (a directory sits at its path): the old array stays.
    let npy = dir.join("vf.npy");
    std::fs::write(&npy, "the old array").unwrap();
    std::fs::create_dir(dir.join("vf.npy.json")).unwrap();
    let r = run(&[
        "fractions",
        &sq,
        "--cells",
        "8",
        "-o",
        npy.to_str().unwrap(),
    ]);
    assert_eq!(r.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&npy).unwrap(), "the old array");
    // No temporary file is left behind by either failure.
    let left: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

// See: issue 11.8. Two runs to the same -o left one run's array with the other's sidecar.
#[test]
fn i11_8_concurrent_runs_never_mix_an_array_with_another_sidecar() {
    let dir = scratch("i11_8b");
    let sq = square(&dir);
    let out = dir.join("vf.npy");
    let o = out.to_str().unwrap().to_string();
    for _round in 0..12 {
        let children: Vec<_> = ["8", "16x12"]
            .iter()
            .map(|cells| {
                vfmesh()
                    .args(["fractions", &sq, "--cells", cells, "-q", "-o", &o])
                    .spawn()
                    .unwrap()
            })
            .collect();
        for mut c in children {
            assert!(c.wait().unwrap().success());
        }
        let sidecar = std::fs::read_to_string(format!("{o}.json")).unwrap();
        let bytes = std::fs::read(&out).unwrap();
        // The reader checks the sidecar's cells against the array's shape.
        vfmesh::vfgrid::npy::read_npy(&bytes[..], Some(&sidecar))
            .expect("array and sidecar from the same run");
    }
}

// See: issue 11.11. Temporary files stayed behind after SIGKILL; 11.1 the old file survives.
#[cfg(target_os = "linux")]
#[test]
fn i11_11_a_killed_write_leaves_the_old_file_and_its_temporary_is_cleaned() {
    let dir = scratch("i11_11");
    let sq = square(&dir);
    let out = dir.join("big.vtu");
    std::fs::write(&out, "the old mesh").unwrap();
    let o = out.to_str().unwrap();
    let mut child = vfmesh()
        .args([
            "mesh",
            &sq,
            "--cells",
            "3000",
            "--threshold",
            "0.5",
            "--stair",
            "-q",
            "-o",
            o,
        ])
        .spawn()
        .unwrap();
    // Kill it once its temporary file exists (mid-write), or after 20 s at the latest.
    let start = std::time::Instant::now();
    let temporary = || {
        std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .any(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
    };
    while !temporary() && start.elapsed().as_secs() < 20 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "the old mesh");
    assert!(temporary(), "the killed run's temporary file is there");
    // The next run to that output removes the dead run's temporary file.
    let r = run(&["mesh", &sq, "--cells", "8", "--threshold", "0.5", "-o", o]);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(!temporary(), "stale temporary removed");
}

// See: issue 12. A fitted mesh is the default; --stair gives the cells as they are.
#[test]
fn i12_fitted_by_default_staircase_on_request() {
    let dir = scratch("i12");
    let input = fixture("glyphs_sans_clean.txt");
    let out = dir.join("m.vtu");
    let o = out.to_str().unwrap();
    let base = [
        "mesh",
        input.as_str(),
        "--cells",
        "160x40",
        "--threshold",
        "0.5",
        "-o",
        o,
    ];
    let fitted = ok_json(&base);
    let mut args = base.to_vec();
    args.push("--stair");
    let stair = ok_json(&args);
    assert!(stair["fit"].is_null());
    let report = &fitted["fit"];
    assert!(report["pillow_elements"].as_u64().unwrap() > 0, "{report}");
    assert_eq!(
        fitted["mesh_betti"], stair["mesh_betti"],
        "the topology is kept"
    );
    assert!(report["quality"]["min_scaled_jacobian"].as_f64().unwrap() > 0.3);
    // Boundary nodes lie on the interface (a few relax back, never further than the
    // projection radius, a cell diagonal).
    let (hx, hy): (f64, f64) = ((462.9883 - 0.7812) / 160.0, (74.2188 + 20.8008) / 40.0);
    let boundary = &report["boundary"];
    assert!(
        boundary["rms_distance"].as_f64().unwrap() < 0.1 * hx.min(hy),
        "{boundary}"
    );
    assert!(boundary["max_distance"].as_f64().unwrap() <= (hx * hx + hy * hy).sqrt());
    let mut args = base.to_vec();
    args.extend(["--no-pillow", "--smooth-iters", "5", "--min-quality", "0.2"]);
    let plain = ok_json(&args);
    assert_eq!(plain["fit"]["pillow_elements"], 0);
    for bad in ["1.5", "-1", "NaN"] {
        let mut args = base.to_vec();
        args.extend(["--min-quality", bad]);
        let r = run(&args);
        assert_eq!(r.status.code(), Some(2), "--min-quality {bad}");
        assert!(stderr(&r).contains("--min-quality"), "{}", stderr(&r));
    }
    // The boundary refinement is the default: every split side adds two boundary sides,
    // each with its pillow element; --no-refine-boundary gives one node per cell side.
    let sides = |r: &serde_json::Value| r["fit"]["pillow_elements"].as_u64().unwrap();
    let refined = report["refined_sides"].as_u64().unwrap();
    assert!(refined > 0, "{report}");
    let mut args = base.to_vec();
    args.push("--no-refine-boundary");
    let unrefined = ok_json(&args);
    assert_eq!(unrefined["fit"]["refined_sides"], 0);
    assert_eq!(sides(&fitted), sides(&unrefined) + 2 * refined);
    assert_eq!(unrefined["mesh_betti"], stair["mesh_betti"]);
    for conflict in [
        &["--stair", "--no-pillow"][..],
        &["--stair", "--no-refine-boundary"],
        &["--refine-boundary", "--no-refine-boundary"],
    ] {
        let mut args = base.to_vec();
        args.extend_from_slice(conflict);
        assert_eq!(run(&args).status.code(), Some(2), "{conflict:?}");
    }
}

// See: issue 10. The diagram as a `.npy` array that numpy loads in one call.
#[test]
fn i10_the_diagram_npy_is_read_back_by_numpy() {
    let dir = scratch("i10_npy");
    let input = fixture("chesapeake_lite_messy.txt");
    let (npy, json) = (dir.join("d.npy"), dir.join("d.json"));
    for out in [&npy, &json] {
        let r = run(&[
            "persistence",
            &input,
            "--cells",
            "96x160",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(r.status.success(), "{}", stderr(&r));
    }
    let fractions = dir.join("f.npy");
    let r = run(&[
        "fractions",
        &input,
        "--cells",
        "96x160",
        "-o",
        fractions.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", stderr(&r));
    if !crate::util::peer_available(
        "python3 with numpy",
        std::process::Command::new("python3").args(["-c", "import numpy"]),
    ) {
        return;
    }
    // numpy reads both files; the diagram's rows equal the JSON pairs, value for value.
    let script = r#"
import json, sys, numpy as np
d = np.load(sys.argv[1]); j = json.load(open(sys.argv[2])); f = np.load(sys.argv[3])
assert d.dtype == np.float64 and d.ndim == 2 and d.shape[1] == 7, (d.dtype, d.shape)
assert f.dtype == np.float64 and f.shape == (160, 96), (f.dtype, f.shape)
pairs = j["pairs"]
assert d.shape[0] == len(pairs), (d.shape, len(pairs))
for row, p in zip(d, pairs):
    death = -np.inf if p["death"] is None else p["death"]
    cell = [-1, -1] if p["death_cell"] is None else p["death_cell"]
    want = [p["dim"], p["birth"], death, *p["birth_cell"], *cell]
    assert list(row) == want, (list(row), want)
print(d.shape[0], int(np.isinf(d[:, 2]).sum()))
"#;
    let out = std::process::Command::new("python3")
        .args(["-c", script])
        .args([&npy, &json, &fractions])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let printed = String::from_utf8_lossy(&out.stdout);
    let counts: Vec<usize> = printed
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    assert!(counts[0] > 10, "{printed}");
    assert_eq!(counts[1], 1, "one essential component");
}
