//! Invariances the product promises, as properties over random soups (proptest), and
//! determinism over thread counts: translation, permutation, reversal with flip and segment
//! splitting leave the volume fractions unchanged (to 1e-12 of a cell: the sums round
//! differently), and outputs are byte-identical for any number of threads.

use glam::DVec2;
use proptest::prelude::*;
use vfmesh::{GridSpec, Pipeline, vfgrid};

use crate::util::{fixture, run, scratch};

const TOLERANCE: f64 = 1e-12;

/// A star-shaped closed ring (counter-clockwise) or, when `open`, the same chain without its
/// last edge (a gap, so the chord term is exercised).
fn ring(centre: DVec2, radii: &[f64], open: bool) -> Vec<DVec2> {
    let n = radii.len();
    let mut pts: Vec<DVec2> = radii
        .iter()
        .enumerate()
        .map(|(k, &r)| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            centre + r * DVec2::new(a.cos(), a.sin())
        })
        .collect();
    if !open {
        pts.push(pts[0]);
    }
    pts
}

fn soup() -> impl Strategy<Value = Vec<Vec<DVec2>>> {
    prop::collection::vec(
        (
            -3.0f64..3.0,
            -3.0f64..3.0,
            prop::collection::vec(0.4f64..1.5, 3..9),
            any::<bool>(),
        ),
        1..4,
    )
    .prop_map(|rings| {
        rings
            .into_iter()
            .map(|(x, y, radii, open)| ring(DVec2::new(x, y), &radii, open))
            .collect()
    })
}

fn grid() -> vfgrid::Grid {
    vfgrid::Grid::from_origin(DVec2::new(-4.5, -4.25), DVec2::new(0.75, 0.7), 12, 13).unwrap()
}

fn fractions(polylines: Vec<Vec<DVec2>>, grid: vfgrid::Grid, flip: bool) -> Vec<f64> {
    Pipeline::new(polylines, GridSpec::Given(grid))
        .flip(flip)
        .run()
        .unwrap()
        .fractions
        .into_values()
}

fn assert_close(a: &[f64], b: &[f64], what: &str) -> Result<(), TestCaseError> {
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        prop_assert!((x - y).abs() <= TOLERANCE, "{what}: cell {k}: {x} vs {y}");
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn fractions_do_not_move_with_the_input_and_grid(s in soup(), dx in -1e3f64..1e3, dy in -1e3f64..1e3) {
        let base = fractions(s.clone(), grid(), false);
        let d = DVec2::new(dx, dy);
        let moved: Vec<Vec<DVec2>> = s.iter().map(|l| l.iter().map(|&p| p + d).collect()).collect();
        let g = grid();
        let shifted = vfgrid::Grid::from_origin(g.origin() + d, g.cell_size(), g.nx(), g.ny()).unwrap();
        // Translation by up to 1e3 costs up to 1e3 ulps of position: compare at that scale.
        let got = fractions(moved, shifted, false);
        for (k, (x, y)) in base.iter().zip(&got).enumerate() {
            prop_assert!((x - y).abs() <= 1e-9, "cell {k}: {x} vs {y}");
        }
    }

    #[test]
    fn fractions_do_not_depend_on_the_order_of_polylines(s in soup()) {
        let base = fractions(s.clone(), grid(), false);
        let mut rev = s.clone();
        rev.reverse();
        assert_close(&base, &fractions(rev, grid(), false), "permuted")?;
    }

    #[test]
    fn reversing_every_segment_and_flipping_changes_nothing(s in soup()) {
        let base = fractions(s.clone(), grid(), false);
        let reversed: Vec<Vec<DVec2>> = s.iter().map(|l| l.iter().rev().copied().collect()).collect();
        assert_close(&base, &fractions(reversed.clone(), grid(), true), "reversed + flip")?;
        // Without the flip every fraction changes sign.
        let negated: Vec<f64> = fractions(reversed, grid(), false).iter().map(|v| -v).collect();
        assert_close(&base, &negated, "reversed")?;
    }

    #[test]
    fn splitting_segments_changes_nothing(s in soup(), t in 0.05f64..0.95) {
        let base = fractions(s.clone(), grid(), false);
        let split: Vec<Vec<DVec2>> = s
            .iter()
            .map(|l| {
                let mut out = vec![l[0]];
                for w in l.windows(2) {
                    out.push(w[0].lerp(w[1], t));
                    out.push(w[1]);
                }
                out
            })
            .collect();
        assert_close(&base, &fractions(split, grid(), false), "split")?;
    }
}

#[test]
fn outputs_are_byte_identical_for_any_thread_count() {
    let dir = scratch("threads");
    let input = fixture("chesapeake_lite_messy.txt");
    let mut seen: Vec<[Vec<u8>; 3]> = Vec::new();
    for threads in ["1", "2", "3", "8"] {
        let (npy, json, vtu) = (dir.join("f.npy"), dir.join("d.json"), dir.join("m.vtu"));
        for args in [
            vec![
                "fractions",
                &input,
                "--cells",
                "96x160",
                "-o",
                npy.to_str().unwrap(),
            ],
            vec![
                "persistence",
                &input,
                "--cells",
                "96x160",
                "-o",
                json.to_str().unwrap(),
            ],
            vec![
                "mesh",
                &input,
                "--cells",
                "96x160",
                "--threshold",
                "0.4",
                "-o",
                vtu.to_str().unwrap(),
            ],
        ] {
            let mut a = args.clone();
            a.extend(["--threads", threads]);
            let r = run(&a);
            assert!(
                r.status.success(),
                "{a:?}: {}",
                String::from_utf8_lossy(&r.stderr)
            );
        }
        seen.push([npy, json, vtu].map(|p| std::fs::read(p).unwrap()));
    }
    for (k, s) in seen.iter().enumerate().skip(1) {
        for (f, name) in ["fractions.npy", "diagram.json", "mesh.vtu"]
            .iter()
            .enumerate()
        {
            assert!(
                s[f] == seen[0][f],
                "{name} differs between 1 thread and run {k}"
            );
        }
    }
}
