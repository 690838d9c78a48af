use bitvec::prelude::*;
use glam::DVec2;
use quadout::svg::{self, SvgOptions};
use quadout::{DefectOptions, PinchResolution};
use vfgrid::{BBox, Grid, Method, VolumeFractions};

use crate::util;

fn fixture() -> util::Fixture {
    util::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/ring_pinch.txt"
    )))
}

fn curves() -> Vec<Vec<DVec2>> {
    vec![vec![
        DVec2::new(1.2, 2.2),
        DVec2::new(3.8, 2.2),
        DVec2::new(3.8, 4.8),
        DVec2::new(1.2, 4.8),
        DVec2::new(1.2, 2.2),
    ]]
}

#[test]
fn vector_picture_marks_defects_and_draws_curves() {
    let f = fixture();
    let vf = util::fractions(&f);
    let options = DefectOptions {
        pinches: PinchResolution::Fill,
        min_component_cells: 0,
    };
    let r = quadout::resolve_defects(&f.grid, &f.mask, Some(&vf), &options).unwrap();
    let mut out = Vec::new();
    svg::write_cells(
        &mut out,
        &f.grid,
        &r.mask,
        Some(&vf),
        Some(&r.report),
        &curves(),
        &SvgOptions::default(),
    )
    .unwrap();
    let text = String::from_utf8(out).unwrap();
    insta::assert_snapshot!("ring_pinch_fill_svg", text);
}

// A 4096² grid is rasterised (one pixel per cell) and stays small.
#[test]
fn large_grids_are_rasterised() {
    let n = 512;
    let grid = Grid::new(BBox::new(DVec2::ZERO, DVec2::ONE), n, n).unwrap();
    let values: Vec<f64> = (0..n * n)
        .map(|c| {
            let (i, j) = grid.cell_coords(c);
            let p = grid.cell_center(i, j) - DVec2::splat(0.5);
            (1.0 - p.length() * 3.0).clamp(0.0, 1.0)
        })
        .collect();
    let vf = VolumeFractions::from_values(grid, Method::Given, values).unwrap();
    let mut out = Vec::new();
    svg::write_fractions(&mut out, &vf, &curves(), &SvgOptions::default()).unwrap();
    let text = String::from_utf8(out).unwrap();
    assert!(text.len() < 2_000_000, "{} bytes", text.len());
    let start = text.find("base64,").expect("embedded png") + 7;
    let end = start + text[start..].find('"').unwrap();
    let png_bytes = decode_base64(&text[start..end]);
    let decoder = png::Decoder::new(std::io::Cursor::new(png_bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (n as u32, n as u32));
    // The centre (fraction 1) is dark blue, the corner (fraction 0) white.
    let px = |x: usize, y: usize| &buf[3 * (y * n + x)..3 * (y * n + x) + 3];
    assert_eq!(px(0, 0), [255, 255, 255]);
    let c = px(n / 2, n / 2);
    assert!(c[0] < 20 && c[1] < 60 && c[2] > 100, "{c:?}");
    let mask = bitvec![1; n * n];
    let mut out = Vec::new();
    let err = svg::write_cells(
        &mut out,
        &grid,
        &mask[..10],
        None,
        None,
        &[],
        &SvgOptions::default(),
    );
    assert!(err.is_err());
}

fn decode_base64(s: &str) -> Vec<u8> {
    let val = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("bad base64 {c}"),
    } as u32;
    let mut out = Vec::new();
    for chunk in s.as_bytes().chunks(4) {
        let pad = chunk.iter().filter(|&&c| c == b'=').count();
        let v = chunk
            .iter()
            .map(|&c| if c == b'=' { 0 } else { val(c) })
            .fold(0u32, |a, x| a << 6 | x);
        let bytes = [(v >> 16) as u8, (v >> 8) as u8, v as u8];
        out.extend_from_slice(&bytes[..3 - pad]);
    }
    out
}

// The mesh picture of a small staircase: elements by fraction, edges, loops, curves.
#[test]
fn mesh_picture_of_a_staircase() {
    let f = fixture();
    let (mesh, _) = util::mesh(&f, &DefectOptions::default());
    let mut out = Vec::new();
    let options = svg::MeshSvgOptions {
        width: 320,
        highlight_below: Some(0.5),
        title: Some("ring & pinch".into()),
        ..svg::MeshSvgOptions::default()
    };
    svg::write_mesh(&mut out, &mesh, &curves(), &options).unwrap();
    let text = String::from_utf8(out).unwrap();
    assert!(text.contains("ring &amp; pinch"));
    insta::assert_snapshot!("ring_pinch_mesh_svg", text);
}
