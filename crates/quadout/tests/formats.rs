use quadout::{DefectOptions, Format};

use crate::util;

fn text(mesh: &quadout::QuadMesh, format: Format) -> String {
    let mut out = Vec::new();
    quadout::write_mesh(&mut out, mesh, format).expect("write");
    String::from_utf8(out).expect("text format")
}

#[test]
fn text_formats() {
    insta::glob!("fixtures/*.txt", |path| {
        let f = util::load(path);
        let (mesh, _) = util::mesh(&f, &DefectOptions::default());
        insta::assert_snapshot!("vtk", text(&mesh, Format::VtkAscii));
        insta::assert_snapshot!("msh", text(&mesh, Format::Msh));
        insta::assert_snapshot!("inp", text(&mesh, Format::Abaqus));
        insta::assert_snapshot!("obj", text(&mesh, Format::Obj));
    });
}

/// FNV-1a, 64 bits: a fingerprint of a file's bytes.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

// The quad writers' bytes, every format (binary ones included), fingerprinted: the writers'
// shared core for quads and hexes must leave quad files byte-identical. The fingerprints
// were recorded from the writers before hexes were added.
#[test]
fn quad_files_are_byte_identical() {
    use quadout::{PinchResolution, abaqus, exodus, vtk, vtu};
    let mut out = String::new();
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures");
    let mut paths: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "txt"))
        .collect();
    paths.sort();
    assert!(!paths.is_empty());
    for path in &paths {
        let f = util::load(path);
        for pinches in [PinchResolution::Keep, PinchResolution::Split] {
            let options = DefectOptions {
                pinches,
                min_component_cells: 0,
            };
            let (mesh, _) = util::mesh(&f, &options);
            let mut files: Vec<(String, Vec<u8>)> = Vec::new();
            for format in Format::ALL {
                let mut b = Vec::new();
                quadout::write_mesh(&mut b, &mesh, format).expect("write");
                files.push((format!("{format:?}"), b));
            }
            let mut b = Vec::new();
            vtu::write(&mut b, &mesh, vtu::Encoding::Base64).unwrap();
            files.push(("vtu base64".into(), b));
            let mut b = Vec::new();
            vtk::write(&mut b, &mesh, vtk::Encoding::Ascii).unwrap();
            files.push(("vtk ascii".into(), b));
            let mut b = Vec::new();
            let cpe4 = abaqus::Options {
                element: abaqus::Element::Cpe4,
            };
            abaqus::write(&mut b, &mesh, &cpe4).unwrap();
            files.push(("inp cpe4".into(), b));
            let mut b = Vec::new();
            let titled = exodus::Options {
                title: "a title".into(),
            };
            exodus::write(&mut b, &mesh, &titled).unwrap();
            files.push(("exo titled".into(), b));
            for (name, bytes) in files {
                out += &format!(
                    "{} {pinches:?} {name}: {} bytes, fnv1a {:016x}\n",
                    f.name,
                    bytes.len(),
                    fnv1a(&bytes)
                );
            }
        }
    }
    insta::assert_snapshot!("quad_fingerprints", out);
}

fn hex_text(mesh: &quadout::HexMesh, format: Format) -> String {
    let mut out = Vec::new();
    quadout::write_hex_mesh(&mut out, mesh, format).expect("write");
    String::from_utf8(out).expect("text format")
}

// The hex text formats of two small meshes: a block with a cavity (side sets outer and
// cavity_1) and two voxels sharing an edge, split (node copies).
#[test]
fn hex_text_formats() {
    use quadout::{HexDefectOptions, NonManifoldResolution};
    for (name, nonmanifold) in [
        ("block_cavity", NonManifoldResolution::Keep),
        ("edge_pair", NonManifoldResolution::Split),
    ] {
        let f = crate::hexutil::fixture(name);
        let options = HexDefectOptions {
            nonmanifold,
            min_component_voxels: 0,
        };
        let (mesh, _) = crate::hexutil::mesh(&f, &options);
        insta::assert_snapshot!(format!("hex_vtk_{name}"), hex_text(&mesh, Format::VtkAscii));
        insta::assert_snapshot!(format!("hex_msh_{name}"), hex_text(&mesh, Format::Msh));
        insta::assert_snapshot!(format!("hex_inp_{name}"), hex_text(&mesh, Format::Abaqus));
        let mut obj = Vec::new();
        quadout::obj::write_hex_boundary(&mut obj, &mesh).unwrap();
        insta::assert_snapshot!(
            format!("hex_obj_boundary_{name}"),
            String::from_utf8(obj).unwrap()
        );
    }
}
