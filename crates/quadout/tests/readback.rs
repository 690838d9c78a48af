//! Every format read back by real readers, not ours: meshio (Python, with netCDF4 for
//! Exodus) must see the same coordinates, connectivity, fields and sets, and Gmsh must open
//! the `.msh` without error. Without the readers the tests fail when
//! `VFMESH_REQUIRE_PEERS=1` (CI) and are skipped loudly otherwise.

use std::path::Path;
use std::process::Command;

use bitvec::prelude::*;
use quadout::{DefectOptions, PinchResolution, QuadMesh};

use crate::util;

fn meshio_available() -> bool {
    peers::python_modules(&["meshio", "netCDF4", "numpy"])
}

const FILES: [(&str, &str); 8] = [
    ("vtk_ascii", "mesh_ascii.vtk"),
    ("vtk_binary", "mesh_binary.vtk"),
    ("vtu", "mesh.vtu"),
    ("vtu_base64", "mesh_base64.vtu"),
    ("msh", "mesh.msh"),
    ("abaqus", "mesh.inp"),
    ("obj", "mesh.obj"),
    ("exodus", "mesh.exo"),
];

fn write_all(dir: &Path, mesh: &QuadMesh) {
    use quadout::{Format, abaqus, exodus, msh, obj, vtk, vtu};
    for (fmt, name) in FILES {
        let path = dir.join(name);
        quadout::write_atomically(&path, |w| match fmt {
            "vtk_ascii" => vtk::write(w, mesh, vtk::Encoding::Ascii),
            "vtk_binary" => vtk::write(w, mesh, vtk::Encoding::Binary),
            "vtu" => vtu::write(w, mesh, vtu::Encoding::Appended),
            "vtu_base64" => vtu::write(w, mesh, vtu::Encoding::Base64),
            "msh" => msh::write(w, mesh),
            "abaqus" => abaqus::write(w, mesh, &abaqus::Options::default()),
            "obj" => obj::write(w, mesh),
            "exodus" => exodus::write(w, mesh, &exodus::Options::default()),
            _ => quadout::write_mesh(w, mesh, Format::Vtu),
        })
        .expect("write");
    }
    let field = |name: &str| {
        let f = mesh.cell_fields().iter().find(|f| f.name == name).unwrap();
        (0..f.data.len())
            .map(|k| f.data.get_f64(k))
            .collect::<Vec<_>>()
    };
    let node_x = match &mesh.node_fields()[0].data {
        quadout::FieldData::F64(v) => v.clone(),
        _ => unreachable!("node_x is f64"),
    };
    let node_sets: serde_json::Map<String, serde_json::Value> = mesh
        .node_sets()
        .into_iter()
        .map(|s| (s.name, serde_json::json!(s.nodes)))
        .collect();
    let mut groups = vec!["block_1".to_string()];
    groups.extend(mesh.side_sets().into_iter().map(|s| s.name));
    let expected = serde_json::json!({
        "points": mesh.nodes().iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
        "quads": mesh.quads(),
        "volume_fraction": field("volume_fraction"),
        "component": field("component"),
        "node_x": node_x,
        "node_sets": node_sets,
        "set_names": mesh.side_sets().into_iter().map(|s| s.name).collect::<Vec<_>>(),
        "side_set_edges": mesh.side_sets().iter().map(|s| s.sides.iter().map(|&side| {
            let [a, b] = mesh.side_nodes(side).map(|v| mesh.nodes()[v as usize]);
            [a.x, a.y, b.x, b.y]
        }).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "side_set_sizes": mesh.side_sets().iter().map(|s| s.sides.len()).collect::<Vec<_>>(),
        "boundary_sides": mesh.loops().iter().map(|l| l.sides.len()).sum::<usize>(),
        "groups": groups,
        "files": FILES.iter().map(|(f, n)| (f.to_string(), serde_json::json!(n))).collect::<serde_json::Map<_, _>>(),
    });
    std::fs::write(dir.join("expected.json"), expected.to_string()).unwrap();
}

fn read_back(mesh: &QuadMesh) {
    let dir = tempfile::tempdir().unwrap();
    write_all(dir.path(), mesh);
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/readback.py");
    let out = Command::new("python3")
        .arg(script)
        .arg(dir.path())
        .output()
        .expect("run python3");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "meshio read-back failed\n--- stdout\n{stdout}\n--- stderr\n{stderr}"
    );
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("ok ")).count(),
        FILES.len()
    );
    vtk_read_back(dir.path());
}

/// VTK itself (ParaView's readers, and SEACAS libexodus inside VTK's Exodus reader), when
/// the `vtk` Python package is installed. An optional peer: CI does not install it, so this
/// never fails for its absence.
fn vtk_read_back(dir: &Path) {
    let probe = Command::new("python3").args(["-c", "import vtk"]).output();
    if !probe.map(|o| o.status.success()).unwrap_or(false) {
        eprintln!("note: python3 -c 'import vtk' failed; VTK read-back skipped (pip install vtk)");
        return;
    }
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/vtk_readback.py");
    let out = Command::new("python3")
        .arg(script)
        .arg(dir)
        .output()
        .expect("run python3");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "VTK read-back failed\n--- stdout\n{stdout}\n--- stderr\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("ok ")).count(),
        5,
        "{stdout}"
    );
}

/// A deterministic blobby mask on a larger grid: holes, pinches, several components.
fn blobs() -> util::Fixture {
    let (nx, ny) = (37, 23);
    let text: String = (0..ny)
        .map(|line| {
            let j = ny - 1 - line;
            let row: String = (0..nx)
                .map(|i| {
                    let (x, y) = (i as f64 / 6.0, j as f64 / 5.0);
                    let v = (x.sin() * y.cos() + (0.7 * x + 1.3 * y).sin() * 0.6) as f32;
                    if v > 0.1 { '#' } else { '.' }
                })
                .collect();
            row + "\n"
        })
        .collect();
    util::parse("blobs", &text)
}

#[test]
fn meshio_reads_every_format() {
    if !meshio_available() {
        return;
    }
    let fixtures = [
        util::load(Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/fixtures/ring_pinch.txt"
        ))),
        blobs(),
    ];
    let options = [
        DefectOptions::default(),
        DefectOptions {
            pinches: PinchResolution::Split,
            min_component_cells: 3,
        },
    ];
    for f in &fixtures {
        for o in &options {
            let (mesh, _) = util::mesh(f, o);
            assert!(mesh.num_elements() > 0);
            read_back(&mesh);
        }
    }
}

#[test]
fn gmsh_opens_the_msh() {
    if !peers::available("gmsh", Command::new("gmsh").arg("--version")) {
        return;
    }
    let ring = util::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/ring_pinch.txt"
    )));
    for f in [ring, blobs()] {
        let (mesh, _) = util::mesh(&f, &DefectOptions::default());
        gmsh_resave(&mesh);
    }
}

/// Gmsh opens the `.msh` and re-saves it (`gmsh in.msh -save -format msh41 -o out.msh`
/// works headless) with every quad and physical group.
fn gmsh_resave(mesh: &QuadMesh) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("mesh.msh");
    quadout::write_atomically(&path, |w| quadout::msh::write(w, mesh)).unwrap();
    let out_path = dir.path().join("resaved.msh");
    let out = Command::new("gmsh")
        .arg(&path)
        .args(["-save", "-format", "msh41", "-o"])
        .arg(&out_path)
        .output()
        .expect("run gmsh");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "gmsh failed:\n{text}");
    assert!(!text.contains("Error"), "gmsh reported an error:\n{text}");
    // Gmsh saw every quad: the re-saved file has as many 4-node quadrangles.
    let resaved = std::fs::read_to_string(&out_path).unwrap();
    let quads: usize = resaved
        .lines()
        .skip_while(|l| *l != "$Elements")
        .skip(2)
        .take_while(|l| *l != "$EndElements")
        .filter_map(|l| {
            let t: Vec<&str> = l.split_whitespace().collect();
            (t.len() == 4 && t[0] == "2" && t[2] == "3").then(|| t[3].parse::<usize>().unwrap())
        })
        .sum();
    assert_eq!(quads, mesh.num_elements(), "{resaved}");
    // And kept the physical groups.
    let mut names = vec!["block_1".to_string()];
    names.extend(mesh.side_sets().into_iter().map(|s| s.name));
    for name in names {
        assert!(
            resaved.contains(&format!("\"{name}\"")),
            "{name} missing after gmsh re-save"
        );
    }
}

#[test]
fn full_grid_reads_back() {
    if !meshio_available() {
        return;
    }
    let g = vfgrid::Grid::new(
        vfgrid::BBox::new(glam::DVec2::new(-1.5, 2.0), glam::DVec2::new(3.25, 4.0)),
        50,
        20,
    )
    .unwrap();
    let mask = bitvec![1; g.len()];
    let f = util::Fixture {
        name: "full".into(),
        grid: g,
        mask,
    };
    let (mesh, _) = util::mesh(&f, &DefectOptions::default());
    read_back(&mesh);
}
