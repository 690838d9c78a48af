use phom::{BoundaryMatrix, ErrorKind, grid2d};

fn kind(r: Result<BoundaryMatrix, phom::Error>) -> ErrorKind {
    let e = r.unwrap_err();
    // Messages are lowercase without a trailing period.
    let msg = e.to_string();
    assert!(!msg.ends_with('.'), "{msg}");
    match e.kind() {
        ErrorKind::FaceNotBefore { .. } => ErrorKind::FaceNotBefore { column: 0, face: 0 },
        ErrorKind::UnsortedFaces { .. } => ErrorKind::UnsortedFaces { column: 0 },
        ErrorKind::FaceDimension { .. } => ErrorKind::FaceDimension {
            column: 0,
            dim: 0,
            face: 0,
            face_dim: 0,
        },
        ErrorKind::NonMonotone { .. } => ErrorKind::NonMonotone {
            column: 0,
            previous: 0.0,
            value: 0.0,
        },
        ErrorKind::NotANumber { .. } => ErrorKind::NotANumber { what: "", index: 0 },
        ErrorKind::ShapeMismatch { .. } => ErrorKind::ShapeMismatch {
            what: "",
            expected: 0,
            found: 0,
        },
        ErrorKind::VertexWithFaces { .. } => ErrorKind::VertexWithFaces { column: 0 },
        ErrorKind::Parse(_) => ErrorKind::Parse(String::new()),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn bad_matrices_are_errors() {
    let v = |n: usize| (0..n).map(|k| k as f64).collect::<Vec<_>>();
    // Face not before its column.
    let e = kind(BoundaryMatrix::new(
        vec![0, 1],
        vec![0, 0, 2],
        vec![0, 1],
        v(2),
    ));
    assert!(matches!(e, ErrorKind::FaceNotBefore { .. }));
    // Unsorted faces.
    let e = kind(BoundaryMatrix::new(
        vec![0, 0, 1],
        vec![0, 0, 0, 2],
        vec![1, 0],
        v(3),
    ));
    assert!(matches!(e, ErrorKind::UnsortedFaces { .. }));
    // Face of the wrong dimension.
    let e = kind(BoundaryMatrix::new(
        vec![0, 0, 2],
        vec![0, 0, 0, 2],
        vec![0, 1],
        v(3),
    ));
    assert!(matches!(e, ErrorKind::FaceDimension { .. }));
    // Decreasing values.
    let e = kind(BoundaryMatrix::new(
        vec![0, 0],
        vec![0, 0, 0],
        vec![],
        vec![1.0, 0.0],
    ));
    assert!(matches!(e, ErrorKind::NonMonotone { .. }));
    // NaN.
    let e = kind(BoundaryMatrix::new(
        vec![0],
        vec![0, 0],
        vec![],
        vec![f64::NAN],
    ));
    assert!(matches!(e, ErrorKind::NotANumber { .. }));
    // Lengths.
    let e = kind(BoundaryMatrix::new(vec![0], vec![0], vec![], v(1)));
    assert!(matches!(e, ErrorKind::ShapeMismatch { .. }));
    // A vertex with faces.
    let e = kind(BoundaryMatrix::new(
        vec![0, 0],
        vec![0, 0, 1],
        vec![0],
        v(2),
    ));
    assert!(matches!(e, ErrorKind::VertexWithFaces { .. }));
    // Bad text, with its line.
    let r = BoundaryMatrix::from_phat_ascii("0\n0\n1 0 x\n");
    assert_eq!(r.as_ref().unwrap_err().line(), Some(3));
    assert!(matches!(kind(r), ErrorKind::Parse(_)));
}

#[test]
fn builder_leaves_itself_unchanged_on_error() {
    let mut b = BoundaryMatrix::builder();
    b.push(0, &[], 0.0).unwrap();
    assert!(b.push(1, &[0, 5], 1.0).is_err());
    assert_eq!(b.len(), 1);
    b.push(0, &[], 1.0).unwrap();
    b.push(1, &[0, 1], 1.0).unwrap();
    assert_eq!(b.build().len(), 3);
}

#[test]
fn bad_grids_are_errors() {
    assert!(grid2d::persistence(0, 3, &[]).is_err());
    assert!(grid2d::persistence(2, 2, &[0.0; 3]).is_err());
    let e = grid2d::persistence(2, 1, &[0.0, f64::NAN]).unwrap_err();
    assert!(matches!(e.kind(), ErrorKind::NotANumber { index: 1, .. }));
    let v = [0.0; 4];
    assert!(grid2d::component(2, 2, &v, Default::default(), 0.0, 4).is_err());
}
