//! The GeoJSON reader on arbitrary text: an error or polylines of finite points.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(polylines) = vfmesh::input::parse_geojson(text, "fuzz.geojson") {
        assert!(polylines.iter().flatten().all(|p| p.is_finite()));
    }
});
