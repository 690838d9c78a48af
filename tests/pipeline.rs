//! The CLI on every input format: JSON summaries (insta), predicted Betti numbers against
//! the written meshes, `--betti` and `--keep`.

use serde_json::Value;

use crate::util::{fixture, json_of, scratch};

/// Rounds every float to 9 significant digits so snapshots do not hinge on the last bits.
fn rounded(v: Value) -> Value {
    match v {
        Value::Number(n) if n.is_f64() => {
            let x = n.as_f64().unwrap();
            let r = if x == 0.0 {
                0.0
            } else {
                format!("{x:.8e}").parse::<f64>().unwrap()
            };
            serde_json::json!(r)
        }
        Value::Array(a) => Value::Array(a.into_iter().map(rounded).collect()),
        Value::Object(o) => Value::Object(o.into_iter().map(|(k, v)| (k, rounded(v))).collect()),
        other => other,
    }
}

/// The summary `persistence --json` prints: the grid, counts, the most persistent pairs,
/// Betti numbers at 0.5 and 0.15, the widest ranges and the raw out-of-range cells.
fn persistence_summary(input: &str, cells: &str) -> Value {
    let mut args = vec!["persistence", input];
    if cells != "given" {
        args.extend(["--cells", cells]);
    }
    rounded(json_of(&args))
}

#[test]
fn persistence_summaries_of_every_input_format() {
    insta::assert_yaml_snapshot!(
        "txt_chesapeake_lite_messy",
        persistence_summary(&fixture("chesapeake_lite_messy.txt"), "64x96")
    );
    insta::assert_yaml_snapshot!(
        "svg_chesapeake_lite_messy",
        persistence_summary(&fixture("chesapeake_lite_messy.svg"), "64x96")
    );
    insta::assert_yaml_snapshot!(
        "geojson_chesapeake_lite_messy",
        persistence_summary(&fixture("chesapeake_lite_messy.geojson"), "64x96")
    );
    insta::assert_yaml_snapshot!(
        "svg_glyphs",
        persistence_summary(&fixture("glyphs_sans_clean.svg"), "96x24")
    );
    let dir = scratch("npy");
    let npy = dir.join("vf.npy");
    json_of(&[
        "fractions",
        &fixture("glyphs_sans_clean.txt"),
        "--cells",
        "96x24",
        "-o",
        npy.to_str().unwrap(),
    ]);
    insta::assert_yaml_snapshot!(
        "npy_glyphs",
        persistence_summary(npy.to_str().unwrap(), "given")
    );
}

#[test]
fn predicted_betti_numbers_equal_those_of_the_written_mesh() {
    // `persistence --at` predicts from the diagram; `mesh` counts on the mesh it wrote.
    let dir = scratch("predict");
    for (input, cells) in [
        ("chesapeake_lite_messy.txt", "96x160"),
        ("puget_messy.txt", "64x112"),
        ("glyphs_sans_clean.geojson", "120x30"),
        ("chesapeake_lite_messy.svg", "48x80"),
    ] {
        let p = json_of(&[
            "persistence",
            &fixture(input),
            "--cells",
            cells,
            "--at",
            "0.2,0.5,0.8,1",
        ]);
        for (k, t) in ["0.2", "0.5", "0.8", "1"].iter().enumerate() {
            let out = dir.join("m.msh");
            let m = json_of(&[
                "mesh",
                &fixture(input),
                "--cells",
                cells,
                "--threshold",
                t,
                "-o",
                out.to_str().unwrap(),
            ]);
            assert_eq!(p["at"][k][1], m["mesh_betti"], "{input} at {t}");
        }
    }
}

#[test]
fn betti_option_picks_a_threshold_with_those_numbers() {
    let dir = scratch("betti");
    let out = dir.join("m.vtu");
    let input = fixture("chesapeake_lite_messy.txt");
    let summary = json_of(&["persistence", &input, "--cells", "96x160"]);
    let widest = &summary["widest_ranges"][0];
    let target = format!("{},{}", widest["b0"], widest["b1"]);
    let m = json_of(&[
        "mesh",
        &input,
        "--cells",
        "96x160",
        "--betti",
        &target,
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(
        m["mesh_betti"],
        serde_json::json!([widest["b0"], widest["b1"]])
    );
    assert_eq!(
        m["chosen_interval"], *widest,
        "the widest range of the summary"
    );
    let chosen = &m["chosen_interval"];
    let t = m["threshold"].as_f64().unwrap();
    assert!(t <= chosen["at_most"].as_f64().unwrap());
    assert!(t > chosen["above"].as_f64().unwrap());
    assert_eq!(m["predicted_betti"], m["mesh_betti"]);
}

#[test]
fn keep_produces_exactly_the_requested_topology() {
    let dir = scratch("keep");
    let out = dir.join("m.obj");
    for (b0, b1) in [(1, 0), (1, 3), (2, 5)] {
        let keep = format!("{b0},{b1}");
        let m = json_of(&[
            "mesh",
            &fixture("chesapeake_lite_messy.txt"),
            "--cells",
            "96x160",
            "--threshold",
            "0.5",
            "--keep",
            &keep,
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(
            m["mesh_betti"],
            serde_json::json!([b0, b1]),
            "--keep {keep}"
        );
    }
}

#[test]
fn sweep_flags_offset_dependence_of_a_grid_sized_gap() {
    // Two unit blocks with a gap of 0.75 cells at h = 1: open or closed by shift (figure 4).
    let dir = scratch("sweep");
    let input = dir.join("gap.txt");
    std::fs::write(
        &input,
        "0 0 4 0 4 4 0 4 0 0\n4.75 0 8.75 0 8.75 4 4.75 4 4.75 0\n",
    )
    .unwrap();
    let s = json_of(&[
        "sweep",
        input.to_str().unwrap(),
        "--cell-sizes",
        "2,1,0.25",
        "--offsets",
        "8",
    ]);
    let rows = s["rows"].as_array().unwrap();
    assert_eq!(rows[1]["offset_dependent"], Value::Bool(true), "{s}");
    assert_eq!(rows[2]["offset_dependent"], Value::Bool(false), "{s}");
}
