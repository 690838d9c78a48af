//! The segment-soup text reader on arbitrary bytes: an error or polylines, never a panic;
//! whatever it accepts, the soup builds or names a non-finite coordinate.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(polylines) = vfmesh::parse_soup_text(text, "fuzz.txt") {
        let _ = vfmesh::winding::Soup::from_polylines(&polylines);
    }
});
