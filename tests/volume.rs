//! Volumetric input end to end: STL/OBJ and 3D `.npy` through `fractions`, `inspect`,
//! `persistence` and `mesh`; predicted Betti numbers against the written hex meshes;
//! meshio and GUDHI on what the commands write; bad 3D input.

use std::path::PathBuf;
use std::process::Command;

use serde_json::Value;
use vfmesh::volume::{self, Grid3Spec, HexRequest, Pipeline3};

use crate::util::{json_of, peer_available, run, scratch, stderr};

fn solid(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/solid")
        .join(name)
        .display()
        .to_string()
}

fn betti(v: &Value) -> Vec<u64> {
    v.as_array()
        .unwrap_or_else(|| panic!("{v} is not an array"))
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect()
}

/// The issue's "done when": a torus meshed with exactly the topology asked for, in every
/// hex format, each read back by meshio with the element count the command reported.
#[test]
fn torus_meshes_with_the_requested_topology_in_every_hex_format() {
    let dir = scratch("volume-torus");
    let mut counts = Vec::new();
    for ext in ["exo", "vtu", "vtk", "msh", "inp"] {
        let out = dir.join(format!("torus.{ext}"));
        let o = out.display().to_string();
        let v = json_of(&[
            "mesh",
            &solid("torus.stl"),
            "--cells",
            "40x40x12",
            "--betti",
            "1,1,0",
            "-o",
            &o,
        ]);
        assert_eq!(betti(&v["mesh_betti"]), [1, 1, 0], "{ext}: {v}");
        assert_eq!(betti(&v["predicted_betti"]), [1, 1, 0], "{ext}");
        let t = v["threshold"].as_f64().unwrap();
        assert!(t > 0.0 && t <= 1.0, "{t}");
        counts.push((out, v["quality"]["elements"].as_u64().unwrap()));
    }
    // One grid, one threshold: the same mesh in every format.
    assert!(counts.windows(2).all(|w| w[0].1 == w[1].1), "{counts:?}");
    if !peer_available(
        "python3 with meshio and netCDF4",
        Command::new("python3").args(["-c", "import meshio, netCDF4"]),
    ) {
        return;
    }
    for (path, elements) in counts {
        let script = "import sys, meshio; m = meshio.read(sys.argv[1]); \
                      print(sum(len(c.data) for c in m.cells if c.type == 'hexahedron'))";
        let r = Command::new("python3")
            .args(["-c", script])
            .arg(&path)
            .output()
            .unwrap();
        assert!(
            r.status.success(),
            "meshio on {}: {}",
            path.display(),
            String::from_utf8_lossy(&r.stderr)
        );
        let read: u64 = String::from_utf8_lossy(&r.stdout).trim().parse().unwrap();
        assert_eq!(read, elements, "{}", path.display());
    }
}

/// Every solid fixture, at several thresholds: the diagram's Betti numbers, those of the
/// retained voxels by labelling, and those of the hex mesh built from them agree.
#[test]
fn predicted_betti_numbers_are_the_meshes_on_every_fixture() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("fixtures/solid");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".stl") || n.ends_with(".obj"))
        .collect();
    names.sort();
    assert!(names.len() >= 9, "{names:?}");
    for name in names {
        let surface = volume::read_surface(&dir.join(&name), 1 << 24).unwrap();
        // Messy surfaces (open, with caps) by sampling, to keep the test short; the exact
        // path is checked on the closed ones and in the crates.
        let method = if surface.soup.report().is_closed() {
            vfmesh::vfgrid3d::Method::Exact
        } else {
            vfmesh::vfgrid3d::Method::Sampled { k: 2 }
        };
        let run = Pipeline3::from_surface(surface, Grid3Spec::Cells([28, 28, 20]))
            .bbox_expand(0.05)
            .method(method)
            .run()
            .unwrap();
        let d = run.diagram().unwrap();
        for t in [0.1, 0.3, 0.5, 0.7, 0.95] {
            let predicted = d.betti(t);
            assert_eq!(
                run.betti_of_cells(t).unwrap(),
                predicted,
                "{name} at {t}: labelling"
            );
            match run.mesh(&HexRequest::at(t)) {
                Ok(o) => {
                    // The diagram was computed above, so the mesh reports its prediction.
                    assert_eq!(o.predicted, Some(predicted), "{name} at {t}");
                    assert_eq!(o.mesh_betti, predicted, "{name} at {t}: mesh");
                }
                Err(vfmesh::Error::EmptyMesh(_)) => assert_eq!(predicted, [0, 0, 0]),
                Err(e) => panic!("{name} at {t}: {e}"),
            }
        }
    }
}

/// Nested spheres: a shell around a cavity (b2 = 1) chosen by --betti, and --keep filling
/// the cavity.
#[test]
fn cavities_are_chosen_and_filled() {
    let dir = scratch("volume-cavity");
    let input = solid("nested_spheres.stl");
    let out = dir.join("shell.vtu").display().to_string();
    let v = json_of(&[
        "mesh", &input, "--cells", "32", "--betti", "1,0,1", "-o", &out,
    ]);
    assert_eq!(betti(&v["mesh_betti"]), [1, 0, 1], "{v}");
    let t = v["threshold"].as_f64().unwrap().to_string();
    let filled = dir.join("filled.vtu").display().to_string();
    let v = json_of(&[
        "mesh",
        &input,
        "--cells",
        "32",
        "--threshold",
        &t,
        "--keep",
        "1,0,0",
        "-o",
        &filled,
    ]);
    assert_eq!(betti(&v["mesh_betti"]), [1, 0, 0], "{v}");
    assert_eq!(v["keep"]["cavities"], serde_json::json!([1, 0]));
    assert!(v["keep"]["voxels_filled"].as_u64().unwrap() > 0);
}

/// `fractions` writes a 3D .npy whose diagram, read back, is the one computed from the
/// surface; GUDHI's cubical complex of the same array gives the same pairs.
#[test]
fn fraction_grids_round_trip_and_match_gudhi() {
    let dir = scratch("volume-npy");
    let npy = dir.join("vf.npy");
    let npy_s = npy.display().to_string();
    let input = solid("torus_messy.stl");
    let grid = ["--cells", "20x20x8", "--samples", "2"];
    let mut args = vec!["fractions", input.as_str()];
    args.extend(grid);
    args.extend(["-o", &npy_s]);
    let v = json_of(&args);
    assert_eq!(v["sidecar"], true);
    let sidecar: Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{npy_s}.json")).unwrap()).unwrap();
    assert_eq!(sidecar["cells"], serde_json::json!([20, 20, 8]));
    let mut args = vec!["persistence", input.as_str()];
    args.extend(grid);
    let from_surface = json_of(&args);
    let from_npy = json_of(&["persistence", &npy_s]);
    for key in ["features", "zero_persistence", "betti_at", "widest_ranges"] {
        assert_eq!(from_surface[key], from_npy[key], "{key}");
    }
    let diagram = dir.join("d.npy").display().to_string();
    json_of(&["persistence", &npy_s, "-o", &diagram]);
    if !peer_available(
        "python3 with numpy and gudhi",
        Command::new("python3").args(["-c", "import numpy, gudhi"]),
    ) {
        return;
    }
    // GUDHI: sublevel filtration of −(clamped fraction) on the voxels (the T-construction).
    let script = r#"
import sys, numpy as np, gudhi
f = np.clip(np.load(sys.argv[1]), 0, 1)
cc = gudhi.CubicalComplex(top_dimensional_cells=-f)
theirs = sorted((d, -b, None if np.isinf(e) else -e) for d, (b, e) in cc.persistence() if e > b)
d = np.load(sys.argv[2])
ours = sorted((int(r[0]), r[1], None if np.isinf(r[2]) else r[2]) for r in d if r[1] > r[2])
assert len(ours) == len(theirs), (len(ours), len(theirs))
for a, b in zip(ours, theirs):
    assert a[0] == b[0] and abs(a[1] - b[1]) < 1e-12, (a, b)
    assert (a[2] is None) == (b[2] is None) and (a[2] is None or abs(a[2] - b[2]) < 1e-12), (a, b)
print(len(ours))
"#;
    let r = Command::new("python3")
        .args(["-c", script, &npy_s, &diagram])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let pairs: usize = String::from_utf8_lossy(&r.stdout).trim().parse().unwrap();
    assert!(pairs > 10, "{pairs}");
}

/// Writes a `|u1` label array of shape (nz, ny, nx).
fn write_labels(path: &std::path::Path, n: [usize; 3], label: impl Fn(usize, usize, usize) -> u8) {
    let [nx, ny, nz] = n;
    let mut header =
        format!("{{'descr': '|u1', 'fortran_order': False, 'shape': ({nz}, {ny}, {nx}), }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((header.len() as u16).to_le_bytes());
    bytes.extend(header.as_bytes());
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                bytes.push(label(i, j, k));
            }
        }
    }
    std::fs::write(path, bytes).unwrap();
}

/// `vfmesh report` on a segmentation: the page's diagram is that of the chosen labels, and
/// its command remakes them (`--labels` as typed).
#[test]
fn segmentations_report_the_chosen_labels() {
    let dir = scratch("volume-labels-report");
    let seg = dir.join("seg.npy");
    // Label 3: a hollow 6³ box (one cavity); 0 elsewhere.
    write_labels(&seg, [8, 8, 8], |i, j, k| {
        let inside = |x: usize| (1..=6).contains(&x);
        let shell = [i, j, k].iter().any(|&x| x == 1 || x == 6);
        u8::from(inside(i) && inside(j) && inside(k) && shell) * 3
    });
    let s = seg.display().to_string();
    let html = dir.join("seg.html");
    let v = json_of(&["report", &s, "--labels", "3", "-o", html.to_str().unwrap()]);
    assert_eq!(v["grid"]["cells"], serde_json::json!([8, 8, 8]), "{v}");
    let page =
        vfmesh::vfreport::Embedded3::from_html(&std::fs::read_to_string(&html).unwrap()).unwrap();
    let ranges = page.ranges().unwrap();
    assert_eq!(
        ranges.first().map(|r| r.betti()),
        Some([1, 0, 1]),
        "{ranges:?}"
    );
    let command = page.meta.command.expect("command");
    assert!(
        command.prefix.contains("--labels 3 --threshold"),
        "{command:?}"
    );
}

#[test]
fn segmentations_mesh_the_chosen_labels() {
    let dir = scratch("volume-labels");
    let seg = dir.join("seg.npy");
    // Label 3: a hollow 6³ box; label 7: a lone voxel in its cavity; 0 elsewhere.
    write_labels(&seg, [8, 8, 8], |i, j, k| {
        let inside = |x: usize| (1..=6).contains(&x);
        let shell = [i, j, k].iter().any(|&x| x == 1 || x == 6);
        if (i, j, k) == (3, 3, 3) {
            7
        } else if inside(i) && inside(j) && inside(k) && shell {
            3
        } else {
            0
        }
    });
    let s = seg.display().to_string();
    let v = json_of(&["persistence", &s, "--labels", "3", "--at", "1"]);
    assert_eq!(v["betti_at"][0][1], serde_json::json!([1, 0, 1]), "{v}");
    let v = json_of(&["persistence", &s, "--labels", "3,7", "--at", "1"]);
    assert_eq!(v["betti_at"][0][1], serde_json::json!([2, 0, 1]), "{v}");
    let out = dir.join("box.inp").display().to_string();
    let v = json_of(&["mesh", &s, "--labels", "3", "--threshold", "1", "-o", &out]);
    assert_eq!(betti(&v["mesh_betti"]), [1, 0, 1]);
    assert_eq!(v["quality"]["elements"], 6 * 6 * 6 - 4 * 4 * 4);
}

#[test]
fn inspect_reports_loops_flips_duplicates_and_orientation() {
    let v = json_of(&[
        "inspect",
        &solid("torus_messy.stl"),
        "--cells",
        "8",
        "--samples",
        "1",
    ]);
    let errors: Value =
        serde_json::from_str(&std::fs::read_to_string(solid("torus_messy_errors.json")).unwrap())
            .unwrap();
    // What was injected (the errors file) is what inspect finds: the flipped patch, the
    // duplicated triangles as (original, copy) pairs, open boundary from the punched holes.
    let s = &v["surface"];
    assert_eq!(v["closed"], false);
    assert_eq!(s["triangles_in"], errors["triangles"]);
    assert_eq!(s["flipped"], errors["flipped"]);
    let pairs: Vec<Value> = errors["duplicated"]["originals"]
        .as_array()
        .unwrap()
        .iter()
        .zip(errors["duplicated"]["copies"].as_array().unwrap())
        .map(|(a, b)| serde_json::json!([a, b]))
        .collect();
    assert_eq!(s["duplicated"], Value::Array(pairs));
    assert!(!s["loops"].as_array().unwrap().is_empty());
    assert_eq!(v["orientation"], "positive");
    // The text form names the same things.
    let out = run(&[
        "inspect",
        &solid("torus_messy.stl"),
        "--cells",
        "8",
        "--samples",
        "1",
    ]);
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "boundary edges",
        "loop 0:",
        "flipped",
        "duplicated",
        "orientation: positive",
    ] {
        assert!(text.contains(needle), "{needle}: {text}");
    }
    // A flipped closed surface is called inside out.
    let dir = scratch("volume-flip");
    let flipped = dir.join("inside_out.obj");
    let obj = std::fs::read_to_string(solid("torus.obj")).unwrap();
    let reversed: String = obj
        .lines()
        .map(|l| match l.strip_prefix("f ") {
            Some(rest) => {
                let mut v: Vec<&str> = rest.split_whitespace().collect();
                v.reverse();
                format!("f {}\n", v.join(" "))
            }
            None => format!("{l}\n"),
        })
        .collect();
    std::fs::write(&flipped, reversed).unwrap();
    let f = flipped.display().to_string();
    let v = json_of(&["inspect", &f, "--cells", "8"]);
    assert_eq!(v["orientation"], "negative");
    let v = json_of(&["inspect", &f, "--cells", "8", "--flip"]);
    assert_eq!(v["out_of_range"]["below_zero"], 0, "{v}");
}

/// Bad 3D input and options that do not apply: one line naming the file (and the facet or
/// line), exit code 2, nothing written.
#[test]
fn bad_volumetric_input_is_one_line_and_exit_2() {
    let dir = scratch("volume-bad");
    let truncated = dir.join("truncated.stl");
    let mut stl = vec![0u8; 80];
    stl.extend(10u32.to_le_bytes());
    stl.extend([0u8; 120]);
    std::fs::write(&truncated, stl).unwrap();
    let bad_obj = dir.join("bad.obj");
    std::fs::write(&bad_obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 9\n").unwrap();
    let nan_obj = dir.join("nan.obj");
    std::fs::write(&nan_obj, "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n").unwrap();
    let out = dir.join("out.vtu").display().to_string();
    let t = truncated.display().to_string();
    let b = bad_obj.display().to_string();
    let n = nan_obj.display().to_string();
    let torus = solid("torus.stl");
    let html = dir.join("r.html").display().to_string();
    // A 4-D array: neither a planar nor a volumetric grid.
    let four_d = dir.join("4d.npy");
    let mut header =
        "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2, 2, 2), }".to_string();
    while !(10 + header.len() + 1).is_multiple_of(64) {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((header.len() as u16).to_le_bytes());
    bytes.extend(header.as_bytes());
    bytes.extend((0..16).flat_map(|k| (k as f64 / 16.0).to_le_bytes()));
    std::fs::write(&four_d, bytes).unwrap();
    let four_d = four_d.display().to_string();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (
            vec!["inspect", &t],
            vec!["truncated.stl", "declares 10 facets"],
        ),
        (
            vec!["inspect", &b],
            vec!["bad.obj", "line 5", "vertex index 9"],
        ),
        (vec!["inspect", &n], vec!["nan.obj", "line 2", "not finite"]),
        (
            vec!["fractions", &torus, "--cells", "4x4", "-o", &out],
            vec!["NXxNYxNZ"],
        ),
        (
            vec!["mesh", &torus, "--betti", "1,1", "-o", &out],
            vec!["B0,B1,B2"],
        ),
        (
            vec!["mesh", &torus, "--threshold", "0.5", "-o", "x.obj"],
            vec!["OBJ holds surfaces"],
        ),
        (
            vec!["mesh", &torus, "--threshold", "1.5", "-o", &out],
            vec!["not in (0, 1]"],
        ),
        (
            vec!["mesh", &torus, "--threshold", "0.5", "--pillow", "-o", &out],
            vec!["hex mesh"],
        ),
        (vec!["inspect", &torus, "--labels", "1"], vec!["--labels"]),
        (
            vec!["inspect", &torus, "--bbox", "0,0,1,1"],
            vec!["expected 6 numbers"],
        ),
        (
            vec!["report", &torus, "--cells", "512", "-o", &html],
            vec!["torus.stl", "512x512x512", "above the 16777216"],
        ),
        (
            vec!["report", &torus, "--cells", "8x8", "-o", &html],
            vec!["NXxNYxNZ"],
        ),
        (vec!["report", &four_d, "-o", &html], vec!["4d.npy"]),
        (
            vec![
                "mesh", &torus, "--cells", "16", "--betti", "5,5,5", "-o", &out,
            ],
            vec!["no threshold", "achievable"],
        ),
    ];
    for (args, needles) in cases {
        let r = run(&args);
        let err = stderr(&r);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        for needle in needles {
            assert!(err.contains(needle), "{args:?}: {needle:?} not in {err}");
        }
        assert!(!err.contains("panicked"), "{err}");
    }
    assert!(!std::path::Path::new(&out).exists());
    assert!(
        !std::path::Path::new(&html).exists(),
        "a failed report left a file"
    );
    // A planar Betti triple on planar input is refused too.
    let square = crate::util::square(&dir);
    let r = run(&["mesh", &square, "--betti", "1,1,0", "-o", &out]);
    assert_eq!(r.status.code(), Some(2));
    assert!(stderr(&r).contains("3D"), "{}", stderr(&r));
}

/// `sweep` on a surface: the torus at fine cells is (1, 1, 0) for every shift; coarse cells
/// may break it, and the row says when shifts disagree.
#[test]
fn sweeps_of_a_surface_converge_to_the_torus() {
    let v = json_of(&[
        "sweep",
        &solid("torus.stl"),
        "--cell-sizes",
        "1,0.25",
        "--offsets",
        "3",
    ]);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    let fine = &rows[1];
    assert_eq!(fine["cell_size"], 0.25);
    for b in fine["betti_by_offset"].as_array().unwrap() {
        assert_eq!(betti(b), [1, 1, 0]);
    }
    assert_eq!(fine["offset_dependent"], false);
    let coarse = &rows[0];
    let distinct: std::collections::BTreeSet<Vec<u64>> = coarse["betti_by_offset"]
        .as_array()
        .unwrap()
        .iter()
        .map(betti)
        .collect();
    assert_eq!(coarse["offset_dependent"], distinct.len() > 1);
}

/// A tetrahedron with a notch punched out of one face (an open surface: one boundary loop,
/// capped), scaled by `s` and moved by `offset`, as OBJ text.
fn notched_tetrahedron(s: f64, offset: f64) -> String {
    let v = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.25, 0.25, 0.0],
    ];
    // The base (z = 0) is a fan around vertex 5 with one triangle missing.
    let f = [[1, 3, 5], [3, 2, 5], [1, 2, 4], [1, 4, 3], [2, 3, 4]];
    let mut text = String::new();
    for p in v {
        let q = p.map(|c| offset + s * c);
        text += &format!("v {:e} {:e} {:e}\n", q[0], q[1], q[2]);
    }
    for t in f {
        text += &format!("f {} {} {}\n", t[0], t[1], t[2]);
    }
    text
}

// The coordinates a file can hold span the whole double range. Surfaces are built at about
// unit size (a power-of-two frame), so an open surface at 1e-300, 2^-1000, 2^600, 1e300,
// 1.7e308 or offset by 1e6 gets the fractions it has at unit size (the same at powers of
// two, whose frame holds the very same local soup; within the cap quadrature's accuracy
// where decimal coordinates round differently),
// a grid in its own units, and an inspect report and a hex mesh quality in its own units. (Before, 1e160 and up were refused as "zero area", 1e-160 wrote NaN fractions and
// the same report as good ones, and 1e-300 was refused.)
#[test]
fn surfaces_at_any_scale_get_the_fractions_of_the_unit_surface() {
    let dir = scratch("volume-scales");
    let fractions_at = |s: f64, offset: f64| -> (Vec<f64>, Value, Value, Value) {
        let path = dir.join(format!("tet_{s:e}_{offset:e}.obj"));
        std::fs::write(&path, notched_tetrahedron(s, offset)).unwrap();
        let p = path.display().to_string();
        let out = dir.join("f.npy").display().to_string();
        json_of(&["fractions", &p, "--cells", "4", "-o", &out]);
        let bytes = std::fs::read(&out).unwrap();
        // Little-endian float64 after the .npy header (its length at bytes 8..10).
        let header = 10 + u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        let values: Vec<f64> = bytes[header..]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        let sidecar: Value =
            serde_json::from_str(&std::fs::read_to_string(format!("{out}.json")).unwrap()).unwrap();
        // The report and the mesh do not need exact fractions.
        let inspect = json_of(&["inspect", &p, "--cells", "4", "--samples", "2"]);
        let mesh = dir.join("m.vtu").display().to_string();
        let quality = json_of(&[
            "mesh",
            &p,
            "--cells",
            "4",
            "--samples",
            "2",
            "--threshold",
            "0.5",
            "-o",
            &mesh,
        ])["quality"]
            .clone();
        (values, sidecar, inspect, quality)
    };
    let (unit, unit_sidecar, unit_report, unit_quality) = fractions_at(1.0, 0.0);
    assert_eq!(unit.len(), 64);
    assert!(unit.iter().any(|&v| v > 0.5), "a solid tetrahedron");
    assert_eq!(unit_report["closed"], false);
    let unit_length = unit_report["surface"]["loops"][0]["length"]
        .as_f64()
        .unwrap();
    for (s, offset) in [
        (1e-300, 0.0),
        (2f64.powi(-1000), 0.0),
        (2f64.powi(600), 0.0),
        (1e-160, 0.0),
        (1e160, 0.0),
        (1e300, 0.0),
        (1.7e308, 0.0),
        (1.0, 1e6),
    ] {
        let (v, sidecar, report, quality) = fractions_at(s, offset);
        let worst = v
            .iter()
            .zip(&unit)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(v.iter().all(|x| x.is_finite()), "{s:e}: {v:?}");
        // A power of two scales every operation exactly: the same fractions. Decimal scales
        // move the vertices by their rounding, and the cap quadrature of an open surface
        // (stated accuracy 1e-12 per near cap triangle and cell, more where its budget runs
        // out) follows.
        let exact = s.log2().fract() == 0.0 && offset == 0.0;
        let tolerance = if exact { 1e-15 } else { 1e-9 };
        assert!(
            worst <= tolerance,
            "{s:e} + {offset:e}: fractions differ by {worst}"
        );
        // The grid in the file's units: the unit grid's box, scaled and moved.
        let bbox = |j: &Value| -> Vec<f64> {
            j["bbox"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        };
        for (got, want) in bbox(&sidecar).iter().zip(bbox(&unit_sidecar)) {
            let want = offset + s * want;
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(s),
                "{s:e}: sidecar box {got:e}, want {want:e}"
            );
        }
        // The report in the file's units too, and the orientation verdict of the unit one.
        // (JSON has no infinity: a length beyond the largest double is null.)
        let length = &report["surface"]["loops"][0]["length"];
        let want = s * unit_length;
        if want.is_finite() {
            let length = length.as_f64().unwrap();
            assert!(
                (length - want).abs() <= 1e-12 * want,
                "{s:e}: loop length {length:e}"
            );
        } else {
            assert!(length.is_null(), "{s:e}: loop length {length}");
        }
        assert_eq!(report["orientation"], unit_report["orientation"], "{s:e}");
        // The hex mesh's quality in the file's units: the same scaled Jacobians (they
        // overflowed to infinity at 1e300 and underflowed to 0, "non-positive", at 1e-300),
        // and the shortest edge scaled.
        for key in ["min_scaled_jacobian", "avg_scaled_jacobian"] {
            let (a, b) = (
                quality[key].as_f64().unwrap(),
                unit_quality[key].as_f64().unwrap(),
            );
            assert!((a - b).abs() <= 1e-12, "{s:e}: {key} {a} vs {b}");
        }
        assert_eq!(quality["non_positive_jacobians"], 0, "{s:e}");
        let edge = quality["min_edge_length"].as_f64().unwrap();
        let unit_edge = unit_quality["min_edge_length"].as_f64().unwrap();
        assert!(
            (edge - s * unit_edge).abs() <= 1e-9 * s * unit_edge,
            "{s:e}: shortest edge {edge:e}"
        );
    }
}
