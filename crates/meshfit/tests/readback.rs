//! Fitted meshes read back by real readers, not ours: meshio (Python, with netCDF4 for
//! Exodus) must see the same coordinates, connectivity, volume fractions and sets in VTK,
//! VTU, MSH, Abaqus and Exodus, and Gmsh must open and re-save the `.msh`. Without the
//! readers the tests fail when `VFMESH_REQUIRE_PEERS=1` (CI) and are skipped loudly
//! otherwise (as in `quadout`).

use std::path::Path;
use std::process::Command;

use glam::DVec2;
use meshfit::FitOptions;
use quadout::QuadMesh;
use vfgrid::{BBox, Grid};

use crate::util;

/// True when the peer can run; panics when it cannot and CI requires it.
fn peer_available(what: &str, probe: &mut Command) -> bool {
    let ok = probe.output().map(|o| o.status.success()).unwrap_or(false);
    if !ok {
        let msg = format!("{what} is not available");
        if std::env::var("VFMESH_REQUIRE_PEERS").as_deref() == Ok("1") {
            panic!("{msg} and VFMESH_REQUIRE_PEERS=1");
        }
        // Straight to the stderr handle: libtest captures `eprintln!` of passing tests.
        use std::io::Write;
        let _ = writeln!(
            std::io::stderr(),
            "\n*** SKIPPED: {msg}; install it (see .ci/run) to run this test ***\n"
        );
    }
    ok
}

fn meshio_available() -> bool {
    peer_available(
        "python3 with meshio, netCDF4 and numpy",
        Command::new("python3").args(["-c", "import meshio, netCDF4, numpy"]),
    )
}

const FILES: [(&str, &str); 6] = [
    ("vtk_ascii", "mesh_ascii.vtk"),
    ("vtk_binary", "mesh_binary.vtk"),
    ("vtu", "mesh.vtu"),
    ("msh", "mesh.msh"),
    ("abaqus", "mesh.inp"),
    ("exodus", "mesh.exo"),
];

/// Fitted meshes with holes and several components: a ring with a hole, and the glyphs.
fn meshes() -> Vec<QuadMesh> {
    let options = FitOptions {
        hausdorff: false,
        ..FitOptions::default()
    };
    let ring = vec![
        util::ellipse(DVec2::ZERO, 1.0, 1.0, 0.0, 1024),
        util::ellipse(DVec2::new(0.1, 0.05), 0.45, 0.45, 0.0, 1024)
            .into_iter()
            .rev()
            .collect(),
    ];
    let grid = util::grid_over(
        BBox::from_points(ring[0].iter().copied()),
        0.08,
        DVec2::new(0.3, 0.6),
    );
    let glyphs = util::read_polylines(&util::fixture("glyphs_sans_clean.txt"));
    let (soup, _) = winding::Soup::from_polylines(&glyphs).unwrap();
    let glyph_grid = Grid::new(soup.bbox(), 240, 60).unwrap();
    vec![
        util::fit_soup(&ring, grid, 0.5, &options).fitted.mesh,
        util::fit_soup(&glyphs, glyph_grid, 0.5, &options)
            .fitted
            .mesh,
    ]
}

fn write_all(dir: &Path, mesh: &QuadMesh) {
    use quadout::{abaqus, exodus, msh, vtk, vtu};
    for (fmt, name) in FILES {
        let path = dir.join(name);
        quadout::write_atomically(&path, |w| match fmt {
            "vtk_ascii" => vtk::write(w, mesh, vtk::Encoding::Ascii),
            "vtk_binary" => vtk::write(w, mesh, vtk::Encoding::Binary),
            "msh" => msh::write(w, mesh),
            "abaqus" => abaqus::write(w, mesh, &abaqus::Options::default()),
            "exodus" => exodus::write(w, mesh, &exodus::Options::default()),
            _ => vtu::write(w, mesh, vtu::Encoding::Appended),
        })
        .expect("write");
    }
    let vf = mesh
        .cell_fields()
        .iter()
        .find(|f| f.name == "volume_fraction")
        .expect("volume_fraction");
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
        "volume_fraction": (0..vf.data.len()).map(|k| vf.data.get_f64(k)).collect::<Vec<_>>(),
        "node_sets": node_sets,
        "boundary_sides": mesh.loops().iter().map(|l| l.sides.len()).sum::<usize>(),
        "groups": groups,
        "files": FILES.iter().map(|(f, n)| (f.to_string(), serde_json::json!(n))).collect::<serde_json::Map<_, _>>(),
    });
    std::fs::write(dir.join("expected.json"), expected.to_string()).unwrap();
}

#[test]
fn meshio_reads_fitted_meshes() {
    if !meshio_available() {
        return;
    }
    for mesh in meshes() {
        let dir = tempfile::tempdir().unwrap();
        write_all(dir.path(), &mesh);
        let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/readback.py");
        let out = Command::new("python3")
            .arg(script)
            .arg(dir.path())
            .output()
            .expect("run python3");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "meshio read-back failed\n--- stdout\n{stdout}\n--- stderr\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert_eq!(
            stdout.lines().filter(|l| l.starts_with("ok ")).count(),
            FILES.len()
        );
    }
}

/// Gmsh opens the `.msh` and re-saves it (`gmsh in.msh -save -format msh41 -o out.msh`
/// works headless) with every quad and physical group.
#[test]
fn gmsh_opens_fitted_meshes() {
    if !peer_available("gmsh", Command::new("gmsh").arg("--version")) {
        return;
    }
    for mesh in meshes() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("mesh.msh");
        quadout::write_atomically(&path, |w| quadout::msh::write(w, &mesh)).unwrap();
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
        assert_eq!(quads, mesh.num_elements());
        let mut names = vec!["block_1".to_string()];
        names.extend(mesh.side_sets().into_iter().map(|s| s.name));
        for name in names {
            assert!(
                resaved.contains(&format!("\"{name}\"")),
                "{name} missing after re-save"
            );
        }
    }
}
