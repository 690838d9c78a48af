use quadout::{DefectOptions, PinchResolution};

use crate::util;

const OPTIONS: [(&str, DefectOptions); 3] = [
    (
        "keep",
        DefectOptions {
            pinches: PinchResolution::Keep,
            min_component_cells: 0,
        },
    ),
    (
        "fill",
        DefectOptions {
            pinches: PinchResolution::Fill,
            min_component_cells: 2,
        },
    ),
    (
        "split",
        DefectOptions {
            pinches: PinchResolution::Split,
            min_component_cells: 0,
        },
    ),
];

#[test]
fn fixtures() {
    insta::glob!("fixtures/*.txt", |path| {
        let f = util::load(path);
        for (name, options) in OPTIONS {
            insta::assert_snapshot!(name, util::check(&f, &options));
        }
    });
}
