//! Every hex format read back by real readers: meshio must see the same points, hexahedra,
//! fields and sets; Gmsh must open and re-save the `.msh`; VTK's own readers (VTU, legacy,
//! Exodus II with its side sets) when the `vtk` Python package is installed. meshio and Gmsh
//! missing fail the tests when `VFMESH_REQUIRE_PEERS=1` (CI) and skip them loudly otherwise.

use std::path::Path;
use std::process::Command;

use quadout::{HexDefectOptions, HexMesh, NonManifoldResolution};

use crate::hexutil;

const FILES: [(&str, &str); 8] = [
    ("vtk_ascii", "mesh_ascii.vtk"),
    ("vtk_binary", "mesh_binary.vtk"),
    ("vtu", "mesh.vtu"),
    ("vtu_base64", "mesh_base64.vtu"),
    ("msh", "mesh.msh"),
    ("abaqus", "mesh.inp"),
    ("obj_boundary", "boundary.obj"),
    ("exodus", "mesh.exo"),
];

/// Abaqus C3D8 face number of each local face (Exodus side − 1), as the writer documents.
const ABAQUS_FACE: [u8; 6] = [3, 4, 5, 6, 1, 2];

fn write_all(dir: &Path, mesh: &HexMesh) {
    use quadout::{abaqus, exodus, msh, obj, vtk, vtu};
    for (fmt, name) in FILES {
        quadout::write_atomically(dir.join(name), |w| match fmt {
            "vtk_ascii" => vtk::write_hex(w, mesh, vtk::Encoding::Ascii),
            "vtk_binary" => vtk::write_hex(w, mesh, vtk::Encoding::Binary),
            "vtu" => vtu::write_hex(w, mesh, vtu::Encoding::Appended),
            "vtu_base64" => vtu::write_hex(w, mesh, vtu::Encoding::Base64),
            "msh" => msh::write_hex(w, mesh),
            "abaqus" => abaqus::write_hex(w, mesh, &abaqus::HexOptions::default()),
            "obj_boundary" => obj::write_hex_boundary(w, mesh),
            "exodus" => exodus::write_hex(w, mesh, &exodus::Options::hex()),
            _ => unreachable!(),
        })
        .expect("write");
    }
    let field = |name: &str| {
        let f = mesh.cell_fields().iter().find(|f| f.name == name).unwrap();
        (0..f.data.len())
            .map(|k| f.data.get_f64(k))
            .collect::<Vec<_>>()
    };
    let node_z = match &mesh.node_fields()[0].data {
        quadout::FieldData::F64(v) => v.clone(),
        _ => unreachable!("node_z is f64"),
    };
    let sets = mesh.side_sets();
    let node_sets: serde_json::Map<String, serde_json::Value> = mesh
        .node_sets()
        .into_iter()
        .map(|s| (s.name, serde_json::json!(s.nodes)))
        .collect();
    // Per side set: its faces (0-based node ids, outward order), their corner coordinates, and
    // the Abaqus element sets `<name>_S<f>` (1-based elements, ascending).
    let faces: Vec<Vec<[u32; 4]>> = sets
        .iter()
        .map(|s| s.sides.iter().map(|&f| mesh.face_nodes(f)).collect())
        .collect();
    let face_points: Vec<Vec<Vec<[f64; 3]>>> = faces
        .iter()
        .map(|fs| {
            fs.iter()
                .map(|f| {
                    f.iter()
                        .map(|&v| mesh.nodes()[v as usize].to_array())
                        .collect()
                })
                .collect()
        })
        .collect();
    let mut elsets = serde_json::Map::new();
    for s in &sets {
        for f in 1..=6u8 {
            let mut elems: Vec<u32> = s
                .sides
                .iter()
                .filter(|side| ABAQUS_FACE[side.side as usize] == f)
                .map(|side| side.element + 1)
                .collect();
            elems.sort_unstable();
            if !elems.is_empty() {
                elsets.insert(format!("{}_S{f}", s.name), serde_json::json!(elems));
            }
        }
    }
    let expected = serde_json::json!({
        "points": mesh.nodes().iter().map(|p| p.to_array()).collect::<Vec<_>>(),
        "hexes": mesh.hexes(),
        "volume_fraction": field("volume_fraction"),
        "component": field("component"),
        "node_z": node_z,
        "node_sets": node_sets,
        "set_names": sets.iter().map(|s| s.name.clone()).collect::<Vec<_>>(),
        "faces": faces,
        "face_points": face_points,
        "elsets": elsets,
        "files": FILES.iter().map(|(f, n)| (f.to_string(), serde_json::json!(n))).collect::<serde_json::Map<_, _>>(),
    });
    std::fs::write(dir.join("expected.json"), expected.to_string()).unwrap();
}

fn run(script: &str, dir: &Path, what: &str) -> String {
    let out = Command::new("python3")
        .arg(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("tests")
                .join(script),
        )
        .arg(dir)
        .output()
        .expect("run python3");
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "{what} read-back failed\n--- stdout\n{stdout}\n--- stderr\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

fn read_back(mesh: &HexMesh) {
    let dir = tempfile::tempdir().unwrap();
    write_all(dir.path(), mesh);
    let stdout = run("hex_readback.py", dir.path(), "meshio");
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("ok ")).count(),
        FILES.len(),
        "{stdout}"
    );
    // VTK itself: optional, as for quads (see readback.rs).
    let probe = Command::new("python3").args(["-c", "import vtk"]).output();
    if !probe.map(|o| o.status.success()).unwrap_or(false) {
        eprintln!(
            "note: python3 -c 'import vtk' failed; VTK hex read-back skipped (pip install vtk)"
        );
        return;
    }
    let stdout = run("hex_vtk_readback.py", dir.path(), "VTK");
    assert_eq!(
        stdout.lines().filter(|l| l.starts_with("ok ")).count(),
        5,
        "{stdout}"
    );
}

/// A deterministic blobby voxel mask: cavities, tunnels, non-manifold spots, specks.
pub fn blobs() -> hexutil::Fixture {
    let (nx, ny, nz) = (11, 9, 7);
    let mut text = String::new();
    for k in 0..nz {
        for line in 0..ny {
            let j = ny - 1 - line;
            for i in 0..nx {
                let (x, y, z) = (i as f64 / 2.5, j as f64 / 2.0, k as f64 / 1.7);
                let v = x.sin() * y.cos() + (0.7 * x + 1.3 * y - z).sin() * 0.6 + 0.3 * z.cos();
                text.push(if v > 0.1 { '#' } else { '.' });
            }
            text.push('\n');
        }
        text.push('\n');
    }
    hexutil::parse("blobs", &text)
}

fn fixtures() -> Vec<hexutil::Fixture> {
    vec![
        hexutil::fixture("block_cavity"),
        hexutil::fixture("checker"),
        blobs(),
    ]
}

#[test]
fn meshio_reads_every_hex_format() {
    if !peers::python_modules(&["meshio", "netCDF4", "numpy"]) {
        return;
    }
    for f in fixtures() {
        for nonmanifold in [NonManifoldResolution::Keep, NonManifoldResolution::Split] {
            let options = HexDefectOptions {
                nonmanifold,
                min_component_voxels: 0,
            };
            let (mesh, _) = hexutil::mesh(&f, &options);
            assert!(mesh.num_elements() > 0);
            read_back(&mesh);
        }
    }
}

#[test]
fn gmsh_opens_the_hex_msh() {
    if !peers::available("gmsh", Command::new("gmsh").arg("--version")) {
        return;
    }
    for f in fixtures() {
        let (mesh, _) = hexutil::mesh(&f, &HexDefectOptions::default());
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("mesh.msh");
        quadout::write_atomically(&path, |w| quadout::msh::write_hex(w, &mesh)).unwrap();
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
        // Element blocks `dim tag type count`: every hexahedron (5) and boundary quad (3).
        let count = |ty: &str| -> usize {
            resaved
                .lines()
                .skip_while(|l| *l != "$Elements")
                .skip(2)
                .take_while(|l| *l != "$EndElements")
                .filter_map(|l| {
                    let t: Vec<&str> = l.split_whitespace().collect();
                    (t.len() == 4 && t[2] == ty).then(|| t[3].parse::<usize>().unwrap())
                })
                .sum()
        };
        assert_eq!(count("5"), mesh.num_elements(), "{}", f.name);
        assert_eq!(count("3"), mesh.boundary_faces().len(), "{}", f.name);
        let mut names = vec!["block_1".to_string()];
        names.extend(mesh.side_sets().into_iter().map(|s| s.name));
        for name in names {
            assert!(
                resaved.contains(&format!("\"{name}\"")),
                "{name} missing after gmsh re-save"
            );
        }
    }
}
