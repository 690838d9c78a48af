//! The `.npy` reader and its sidecar on arbitrary bytes (the first byte splits the input
//! into the array and the sidecar text): an error or a grid whose values are all finite.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&split, rest)) = data.split_first() else {
        return;
    };
    let at = (split as usize * rest.len()) / 256;
    let (array, sidecar) = rest.split_at(at);
    let sidecar = std::str::from_utf8(sidecar).ok();
    // A small cell limit keeps the fuzzer from spending its time allocating.
    if let Ok(vf) = vfmesh::vfgrid::npy::read_npy_limited(array, sidecar, 1 << 16) {
        assert!(vf.values().iter().all(|v| v.is_finite()));
        assert_eq!(vf.values().len(), vf.grid().len());
    }
});
