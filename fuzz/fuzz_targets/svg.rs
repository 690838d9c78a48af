//! The SVG reader on arbitrary text, with a small flattening budget: an error or polylines,
//! never a panic, a hang or an unbounded allocation.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let options = vfmesh::input::ReadOptions {
        max_segments: 100_000,
        ..Default::default()
    };
    if let Ok(polylines) = vfmesh::input::parse_svg(text, "fuzz.svg", &options) {
        let points: usize = polylines.iter().map(Vec::len).sum();
        assert!(points <= 2 * 100_000 + 4 * polylines.len() + 16);
    }
});
