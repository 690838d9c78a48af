//! `vfmesh report` against the other commands on the same input: the page's embedded
//! diagram and ranges are those `persistence` writes, and (b0, b1) (in 3D (b0, b1, b2))
//! computed from them as the page computes them equals `persistence --at`. The page itself is checked in a real
//! browser against the same library definitions by `crates/vfreport/tests/browser.rs`.

use crate::util::{fixture, json_of, scratch};

#[test]
fn the_report_embeds_what_persistence_computes() {
    let dir = scratch("report");
    let input = fixture("chesapeake_lite_messy.txt");
    let html = dir.join("r.html");
    let diagram = dir.join("d.json");
    json_of(&[
        "report",
        &input,
        "--cells",
        "128x200",
        "-o",
        html.to_str().unwrap(),
    ]);
    let thresholds = [0.05, 0.15, 0.3, 0.5, 0.7, 0.95, 1.0];
    let at: Vec<String> = thresholds.iter().map(f64::to_string).collect();
    let summary = json_of(&[
        "persistence",
        &input,
        "--cells",
        "128x200",
        "--at",
        &at.join(","),
        "-o",
        diagram.to_str().unwrap(),
    ]);
    let page =
        vfmesh::vfreport::Embedded::from_html(&std::fs::read_to_string(&html).unwrap()).unwrap();
    let (births, deaths, dims) = (
        page.f64s("birth").unwrap(),
        page.f64s("death").unwrap(),
        page.u8s("dim").unwrap(),
    );
    for (k, t) in thresholds.iter().enumerate() {
        // The page's rule: birth >= t and (no death, or t > death).
        let mut b = [0u64; 2];
        for ((&birth, &death), &dim) in births.iter().zip(deaths).zip(dims) {
            if birth >= *t && (death.is_nan() || *t > death) {
                b[dim as usize] += 1;
            }
        }
        assert_eq!(
            serde_json::json!(b),
            summary["at"][k][1],
            "(b0, b1) at {t}: page vs persistence --at"
        );
    }
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&diagram).unwrap()).unwrap();
    let ranges = page.ranges().unwrap();
    let intervals = written["betti_intervals"].as_array().unwrap();
    assert_eq!(ranges.len(), intervals.len());
    for (r, i) in ranges.iter().zip(intervals) {
        assert_eq!(r.at_most, i["at_most"].as_f64().unwrap());
        assert_eq!(r.above, i["above"].as_f64().unwrap());
        assert_eq!(
            [r.b0 as u64, r.b1 as u64],
            [i["b0"].as_u64().unwrap(), i["b1"].as_u64().unwrap()]
        );
    }
    assert_eq!(births.len(), written["pairs"].as_array().unwrap().len());
    // The command the page prints remakes this grid.
    let text = std::fs::read_to_string(&html).unwrap();
    assert!(
        text.contains("--cells 128x200"),
        "the grid options as typed"
    );
}

/// The 3D page of the torus: its embedded diagram is the one `persistence -o` writes, the
/// page's rule gives `persistence --at`, the torus shows (1, 1, 0), and the command remakes
/// the grid.
#[test]
fn the_3d_report_embeds_what_persistence_computes() {
    let dir = scratch("report3d");
    let torus = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/solid/torus.stl")
        .display()
        .to_string();
    let html = dir.join("r.html");
    let diagram = dir.join("d.json");
    let printed = json_of(&[
        "report",
        &torus,
        "--cells",
        "32x32x32",
        "-o",
        html.to_str().unwrap(),
    ]);
    assert_eq!(printed["grid"]["cells"], serde_json::json!([32, 32, 32]));
    let thresholds = [0.05, 0.15, 0.3, 0.5, 0.7, 0.95, 1.0];
    let at: Vec<String> = thresholds.iter().map(f64::to_string).collect();
    let summary = json_of(&[
        "persistence",
        &torus,
        "--cells",
        "32x32x32",
        "--at",
        &at.join(","),
        "-o",
        diagram.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&html).unwrap();
    let page = vfmesh::vfreport::Embedded3::from_html(&text).unwrap();
    let (births, deaths, dims) = (
        page.f64s("birth").unwrap(),
        page.f64s("death").unwrap(),
        page.u8s("dim").unwrap(),
    );
    for (k, t) in thresholds.iter().enumerate() {
        let mut b = [0u64; 3];
        for ((&birth, &death), &dim) in births.iter().zip(deaths).zip(dims) {
            if birth >= *t && (death.is_nan() || *t > death) {
                b[dim as usize] += 1;
            }
        }
        assert_eq!(
            serde_json::json!(b),
            summary["betti_at"][k][1],
            "(b0, b1, b2) at {t}: page vs persistence --at"
        );
    }
    assert_eq!(summary["betti_at"][3][1], serde_json::json!([1, 1, 0]));
    let written: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&diagram).unwrap()).unwrap();
    let pairs = written["pairs"].as_array().unwrap();
    assert_eq!(births.len(), pairs.len());
    for (k, p) in pairs.iter().enumerate() {
        assert_eq!(births[k], p["birth"].as_f64().unwrap());
        assert_eq!(u64::from(dims[k]), p["dim"].as_u64().unwrap());
    }
    assert_eq!(
        page.ranges().unwrap().len() as u64,
        summary["ranges"].as_u64().unwrap()
    );
    assert!(
        text.contains("--cells 32x32x32 --threshold"),
        "the grid options as typed"
    );
}
