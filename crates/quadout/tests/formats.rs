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
