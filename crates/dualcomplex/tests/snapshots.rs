use dualcomplex::{Construction, Method, Representative, VfDiagram};
use serde::Serialize;

#[derive(Serialize)]
struct Row {
    dim: u8,
    birth: f64,
    death: Option<f64>,
    birth_cell: [usize; 2],
    death_cell: Option<[usize; 2]>,
}

/// (dimension, threshold, component cells or hole interior, hole boundary).
type Rep = (u8, f64, Vec<[usize; 2]>, Vec<[usize; 2]>);

#[derive(Serialize)]
struct Snapshot {
    nx: usize,
    ny: usize,
    /// Union-find = note's complex = T-construction (checked equal here).
    diagram: Vec<Row>,
    /// The same in the note's figure-3 parameter, 1 - fraction.
    one_minus: Vec<(u8, f64, Option<f64>)>,
    zero_persistence: [usize; 2],
    betti_curve: Vec<(f64, [usize; 2])>,
    v_construction: Vec<(u8, f64, Option<f64>)>,
    /// Each feature's cells at the threshold where it is born: a component's cells, or a
    /// hole's interior and boundary.
    representatives: Vec<Rep>,
    /// Columns of the T-construction.
    t_matrix_columns: usize,
}

fn rows(d: &VfDiagram) -> Vec<Row> {
    d.intervals()
        .into_iter()
        .map(|i| Row {
            dim: i.dim,
            birth: i.birth,
            death: i.death,
            birth_cell: i.birth_cell,
            death_cell: i.death_cell,
        })
        .collect()
}

/// The one helper that calls the API: fixture text in, snapshot value out.
fn check(text: &str) -> Snapshot {
    let (nx, ny, f) = dualcomplex::text::parse_grid(text).unwrap();
    let uf = dualcomplex::persistence_of(nx, ny, &f).unwrap();
    for c in [Construction::Note, Construction::T] {
        let d = dualcomplex::persistence_with(nx, ny, &f, Method::Reduction(c)).unwrap();
        assert_eq!(d.values(), uf.values(), "{c:?}");
    }
    let v = dualcomplex::persistence_with(nx, ny, &f, Method::Reduction(Construction::V)).unwrap();
    let ord = dualcomplex::Ordinals::new(nx, ny, &f).unwrap();
    let t = dualcomplex::Filtration::new(&ord, Construction::T).unwrap();
    let grid = vfgrid::Grid::from_origin(glam::DVec2::ZERO, glam::DVec2::ONE, nx, ny).unwrap();
    let vf = vfgrid::VolumeFractions::from_values(grid, vfgrid::Method::Given, f.clone()).unwrap();
    let mut representatives = Vec::new();
    for iv in uf.intervals() {
        let t = iv.birth;
        match dualcomplex::representative(&vf, &iv, t).unwrap() {
            Some(Representative::Component(cells)) => {
                assert!(cells.contains(&iv.birth_cell));
                representatives.push((iv.dim, t, cells, vec![]));
            }
            Some(Representative::Hole(h)) => {
                assert!(h.boundary.contains(&iv.birth_cell));
                assert!(h.interior.contains(&iv.death_cell.unwrap()));
                representatives.push((iv.dim, t, h.interior, h.boundary));
            }
            other => panic!("{iv:?} has no representative at its birth: {other:?}"),
        }
        // Dead features have none.
        if let Some(d) = iv.death {
            assert_eq!(dualcomplex::representative(&vf, &iv, d).unwrap(), None);
        }
    }
    Snapshot {
        representatives,
        nx,
        ny,
        diagram: rows(&uf),
        one_minus: uf.one_minus(),
        zero_persistence: [uf.zero_persistence(0), uf.zero_persistence(1)],
        betti_curve: uf.betti_curve(),
        v_construction: v.values(),
        t_matrix_columns: t.matrix().len(),
    }
}

#[test]
fn fixture_diagrams() {
    insta::glob!("fixtures/*.txt", |path| {
        let text = std::fs::read_to_string(path).unwrap();
        insta::assert_yaml_snapshot!(check(&text), {
            ".diagram[].birth" => insta::rounded_redaction(6),
            ".diagram[].death" => insta::rounded_redaction(6),
            ".one_minus[][1]" => insta::rounded_redaction(6),
            ".one_minus[][2]" => insta::rounded_redaction(6),
            ".betti_curve[][0]" => insta::rounded_redaction(6),
            ".v_construction[][1]" => insta::rounded_redaction(6),
            ".v_construction[][2]" => insta::rounded_redaction(6),
            ".representatives[][1]" => insta::rounded_redaction(6),
        });
    });
}

/// A small matrix as readable text: the T-construction of a 2 × 1 grid in PHAT's format.
#[test]
fn t_matrix_of_two_cells() {
    let ord = dualcomplex::Ordinals::new(2, 1, &[1.0, 0.5]).unwrap();
    let t = dualcomplex::Filtration::new(&ord, Construction::T).unwrap();
    insta::assert_snapshot!(t.matrix().to_phat_ascii());
}
