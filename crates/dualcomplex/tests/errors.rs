use dualcomplex::{ErrorKind, Method, Ordinals};

#[test]
fn nan_is_an_error() {
    let f = [0.5, f64::NAN, 0.1, 0.2];
    for m in [Method::UnionFind, Method::Reduction(Default::default())] {
        let e = dualcomplex::persistence_with(2, 2, &f, m).unwrap_err();
        assert!(matches!(e.kind(), ErrorKind::NotANumber { cell: 1 }), "{e}");
    }
}

#[test]
fn shape_mismatch_is_an_error() {
    assert!(Ordinals::new(3, 2, &[0.0; 5]).is_err());
    assert!(Ordinals::new(0, 0, &[]).is_err());
    assert!(dualcomplex::persistence_of(2, 2, &[0.0; 3]).is_err());
}

#[test]
fn out_of_range_cell_is_an_error() {
    assert!(dualcomplex::component_at(2, 2, &[0.0; 4], 0.0, [2, 0]).is_err());
}

#[test]
fn bad_text_is_an_error_with_its_line() {
    let e = dualcomplex::text::parse_grid("0 1\n0 x\n").unwrap_err();
    assert_eq!(e.line(), Some(2));
    assert!(dualcomplex::text::parse_grid("0 1\n0\n").is_err());
}
