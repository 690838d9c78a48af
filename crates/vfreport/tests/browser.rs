//! The page in a real browser: Debian's `chromium`, headless, driven by Playwright
//! (`playwright-core` from npm, `tests/browser/`), every network request blocked. Checks the
//! displayed (b0, b1) against `VfDiagram::betti`, the drawn kept cells against
//! `fraction >= t`, the most persistent hole's highlight against `dualcomplex::hole_at`, the
//! essential component's against `component_at`, targets against `dualcomplex::widest_with`,
//! the range the page is in, its table row and the Betti curve against `VfDiagram::ranges`,
//! the command, and times slider redraws at 1024². The 3D pages: (b0, b1, b2) against
//! `VfDiagram3::betti`, the drawn slice against `fraction >= t`, a diagram click moving the
//! slice to the feature's birth voxel, targets against `VfDiagram3::widest_range`, the Betti
//! curve against `VfDiagram3::ranges`. Screenshots go to `target/vfreport-screenshots/`
//! (the torus's 3D page: `report3d.png`).
//!
//! Needs `node`, `/usr/bin/chromium` (or `VFREPORT_CHROMIUM`) and `npm ci` run in
//! `tests/browser/`. Without them the test fails when `VFMESH_REQUIRE_PEERS=1` (CI) and is
//! skipped loudly otherwise.

use std::path::Path;
use std::process::Command;
use std::time::Instant;

use glam::DVec2;
use serde_json::{Value, json};
use vfgrid::{BBox, Grid, Method, VolumeFractions};
use vfreport::{Report3Options, ReportOptions};

use crate::util::{Case, Case3, fnv, target_dir};

fn harness_dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/browser"))
}

fn chromium() -> String {
    std::env::var("VFREPORT_CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into())
}

fn peers_available() -> bool {
    let node = Command::new("node")
        .arg("--version")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    let browser = Path::new(&chromium()).exists();
    let modules = harness_dir().join("node_modules/playwright-core").exists();
    peers::present("node", node)
        && peers::present(&format!("chromium at {}", chromium()), browser)
        && peers::present(
            "playwright-core (run `npm ci` in crates/vfreport/tests/browser)",
            modules,
        )
}

/// The expectations for one report: thresholds, a hole, the essential component, targets.
fn expectations(
    case: &Case,
    html: &Path,
    name: &str,
    thresholds: &[f64],
    timing: bool,
    exact: bool,
) -> Value {
    let (nx, ny) = (case.nx(), case.ny());
    let kept = |t: f64| {
        let cells: Vec<usize> = (0..nx * ny).filter(|&c| case.clamped[c] >= t).collect();
        json!({"count": cells.len(), "fnv": fnv(cells)})
    };
    // The project's ranges (a partition of (0, 1], from the top down) and the one holding t.
    let ranges = case.diagram.ranges();
    let range_of = |t: f64| ranges.iter().position(|r| r.above < t && t <= r.at_most);
    let at = |t: f64| {
        let mut e = json!({"t": t, "betti": case.diagram.betti(t), "range": range_of(t),
            "command": case.command.render(t)});
        if exact {
            e["kept"] = kept(t);
        }
        e
    };

    // Thresholds: the given ones (slider steps) alternating with exact event values and
    // range midpoints, which only the number field can reach.
    let mut ts = Vec::new();
    let pick = |k: usize| &ranges[(k * 7919) % ranges.len()];
    for (k, &t) in thresholds.iter().enumerate() {
        ts.push(at(t));
        let r = pick(k);
        ts.push(at(if k % 2 == 0 {
            r.at_most
        } else {
            r.representative_threshold()
        }));
    }
    // The slider's lowest step, and a threshold the page prints with an exponent (number field).
    ts.push(at(0.0005));
    ts.push(at(3e-7));
    // Slider entries are the even ones: keep the slider values first in each pair.

    // Arrow keys on the slider from 0.5: to the midpoint of the next lower range, and of the
    // next higher one (past the first range: t = 1).
    let from = 0.5;
    let k = range_of(from).expect("0.5 is in a range");
    let mut arrows = Vec::new();
    if let Some(lower) = ranges.get(k + 1) {
        arrows.push(
            json!({"from": from, "key": "ArrowLeft", "to": at(lower.representative_threshold())}),
        );
    }
    let higher = if k > 0 {
        ranges[k - 1].representative_threshold()
    } else {
        1.0
    };
    arrows.push(json!({"from": from, "key": "ArrowRight", "to": at(higher)}));

    let iv = case.diagram.intervals();
    // The most persistent hole at 0.5 when present there, else the middle of its range; then at
    // the lowest fraction of the kept cells around it (a threshold equal to a cell's fraction:
    // that cell must count as kept, not void).
    let idx = |v: &[[usize; 2]]| v.iter().map(|&[i, j]| j * nx + i).collect::<Vec<usize>>();
    let mut holes = Vec::new();
    if let Some(k) = case.most_persistent(1) {
        let h = iv[k];
        let death = h.death.expect("holes die");
        let t_mid = if h.is_alive_at(0.5) {
            0.5
        } else {
            0.5 * (h.birth + death)
        };
        let dc = h.death_cell.unwrap();
        let at_t = |t: f64| {
            dualcomplex::hole_at(nx, ny, &case.clamped, t, dc)
                .expect("hole_at")
                .expect("a hole alive at t")
        };
        let first = at_t(t_mid);
        let edge = idx(&first.boundary)
            .iter()
            .map(|&c| case.clamped[c])
            .fold(f64::INFINITY, f64::min);
        let mut ts = vec![t_mid];
        if edge <= h.birth && edge > death && edge != t_mid {
            ts.push(edge);
        }
        for (n, t) in ts.into_iter().enumerate() {
            let cells = at_t(t);
            holes.push(json!({
                "feature": k, "t": t, "birth": h.birth, "death": death,
                "death_cell": dc[1] * nx + dc[0],
                "click": if name.contains("glyphs") { "barcode" } else { "diagram" },
                "interior": if exact { json!(idx(&cells.interior)) } else { Value::Null },
                "boundary": idx(&cells.boundary),
                "screenshot": n == 0,
            }));
        }
    }
    // The essential component at 0.3, and at the lowest fraction of its cells there.
    let mut components = Vec::new();
    if exact {
        let k = case.most_persistent(0).expect("a component");
        let at_t =
            |t: f64| dualcomplex::component_at(nx, ny, &case.clamped, t, iv[k].birth_cell).unwrap();
        let low = idx(&at_t(0.3))
            .iter()
            .map(|&c| case.clamped[c])
            .fold(f64::INFINITY, f64::min);
        for t in [0.3, low] {
            let cells = idx(&at_t(t));
            components.push(json!({"feature": k, "t": t, "count": cells.len(), "fnv": fnv(cells)}));
        }
    }

    // Targets: the pair at 0.15 through the select, the pair at 0.5 through the fields, pairs
    // of several ranges through the select (equally wide ones first: the first must win), and
    // an unachievable one. Each lands on widest_with's midpoint, as `vfmesh mesh --betti`.
    let target = |b0: usize, b1: usize, via: &str| {
        dualcomplex::widest_with(&ranges, b0, b1)
            .map(|r| json!({"b0": b0, "b1": b1, "via": via, "t": r.representative_threshold()}))
    };
    let mut targets = Vec::new();
    for (t, via) in [(0.15, "select"), (0.5, "fields")] {
        let [b0, b1] = case.diagram.betti(t);
        targets.push(target(b0, b1, via).expect("a pair seen at t is achievable"));
    }
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    for r in &ranges {
        if !pairs.contains(&(r.b0, r.b1)) {
            pairs.push((r.b0, r.b1));
        }
    }
    let widths = |(b0, b1): (usize, usize)| -> Vec<f64> {
        ranges
            .iter()
            .filter(|r| (r.b0, r.b1) == (b0, b1))
            .map(|r| r.width())
            .collect()
    };
    let tied = |p: (usize, usize)| {
        let w = widths(p);
        let max = w.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        w.iter().filter(|&&x| x == max).count() > 1
    };
    let mut several: Vec<(usize, usize)> = pairs
        .iter()
        .copied()
        .filter(|&p| widths(p).len() > 1)
        .collect();
    several.sort_by_key(|&p| !tied(p));
    let ties = several.iter().filter(|&&p| tied(p)).count();
    for &(b0, b1) in several.iter().take(6) {
        targets.extend(target(b0, b1, "select"));
    }
    let last_t = targets.last().and_then(|t| t["t"].as_f64()).unwrap_or(0.5);
    targets.push(json!({"b0": 99999, "b1": 77777, "via": "fields", "t": null, "before": last_t}));

    let mut page_says = vec![];
    if !exact {
        page_says.push("Downsampled view".to_string());
        page_says.push("b0 and b1 are exact".to_string());
    }
    json!({
        "name": name,
        "html": html,
        "nx": nx,
        "thresholds": ts,
        "arrows": arrows,
        "ranges": ranges
            .iter()
            .map(|r| json!({"at_most": r.at_most, "above": r.above, "b0": r.b0, "b1": r.b1}))
            .collect::<Vec<_>>(),
        "pairs": pairs.len(),
        "tied_pairs": ties,
        "holes": holes,
        "components": components,
        "targets": targets,
        "timing": if timing { json!((0..24).map(|k| 0.02 + 0.04 * k as f64).map(|t| (t * 2000.0).round() / 2000.0).collect::<Vec<_>>()) } else { Value::Null },
        "page_says": page_says,
        "defects": (exact && case.fractions.values().iter().any(|&v| !(0.0..=1.0).contains(&v))).then(|| {
            let raw = case.fractions.values();
            [raw.iter().filter(|&&v| v > 1.0).count(), raw.iter().filter(|&&v| v < 0.0).count()]
        }),
    })
}

/// The expectations for one 3D report: the live (b0, b1, b2) by `VfDiagram3::betti` at
/// slider values, range edges and midpoints, births and deaths; the retained voxels of the
/// drawn slice; the feature to click and its birth voxel; targets by
/// `VfDiagram3::widest_range`; the ranges for the Betti curve.
fn expectations3(case: &Case3, html: &Path, name: &str, click_dim: u8) -> Value {
    let [nx, ny, nz] = case.shape();
    let ranges = case.diagram.ranges();
    let range_of = |t: f64| ranges.iter().position(|r| r.above < t && t <= r.at_most);
    // The voxels of a slice across `axis` at `index` retained at t, in increasing order.
    let slice_retained = |axis: char, index: usize, t: f64| {
        let cells: Vec<usize> = (0..nx * ny * nz)
            .filter(|&c| {
                let (i, j, k) = (c % nx, c / nx % ny, c / nx / ny);
                let on = match axis {
                    'x' => i,
                    'y' => j,
                    _ => k,
                } == index;
                on && case.clamped[c] >= t
            })
            .collect();
        json!({"axis": axis.to_string(), "index": index, "count": cells.len(), "fnv": fnv(cells)})
    };
    let at = |t: f64, via: &str| {
        json!({"t": t, "via": via, "betti": case.diagram.betti(t), "range": range_of(t),
            "command": case.command.render(t), "slice": slice_retained('z', nz / 2, t)})
    };
    let mut ts = Vec::new();
    for t in [0.05, 0.15, 0.3, 0.5, 0.77, 0.95] {
        ts.push(at(t, "slider"));
    }
    // Exact values only the number field reaches: range edges and midpoints, every birth
    // and death of the most persistent features (a feature is present at its birth, gone at
    // its death).
    for r in ranges.iter().take(12) {
        ts.push(at(r.at_most, "number"));
        ts.push(at(r.representative_threshold(), "number"));
    }
    for iv in case.diagram.most_persistent(6, None) {
        ts.push(at(iv.birth, "number"));
        if let Some(d) = iv.death.filter(|&d| d > 0.0) {
            ts.push(at(d, "number"));
        }
    }
    ts.push(at(3e-7, "number"));

    let k = range_of(0.5).expect("0.5 is in a range");
    let mut arrows = Vec::new();
    if let Some(lower) = ranges.get(k + 1) {
        arrows.push(json!({"from": 0.5, "key": "ArrowLeft", "to": at(lower.representative_threshold(), "key")}));
    }
    let higher = if k > 0 {
        ranges[k - 1].representative_threshold()
    } else {
        1.0
    };
    arrows.push(json!({"from": 0.5, "key": "ArrowRight", "to": at(higher, "key")}));

    // The feature to click: the most persistent of `click_dim`, at a threshold where it is
    // present; its slice across z, then across x, must hold its birth voxel.
    let feature = case.most_persistent(click_dim).expect("a feature to click");
    let iv = case.diagram.intervals()[feature];
    let t = iv.death.map_or(iv.birth, |d| 0.5 * (iv.birth + d));
    let [bi, _, bk] = iv.birth_cell;
    let click = json!({
        "feature": feature, "dim": iv.dim, "t": t, "birth": iv.birth, "death": iv.death,
        "birth_cell": iv.birth_cell, "betti": case.diagram.betti(t),
        "slices": [slice_retained('z', bk, t), slice_retained('x', bi, t)],
    });

    // Targets: every achievable triple of several ranges (up to 6) through the select, the
    // triple at 0.5 through the fields, and an unachievable one.
    let mut triples: Vec<[usize; 3]> = Vec::new();
    for r in &ranges {
        if !triples.contains(&r.betti()) {
            triples.push(r.betti());
        }
    }
    let target = |b: [usize; 3], via: &str| {
        case.diagram
            .widest_range(b[0], b[1], b[2])
            .map(|r| json!({"b": b, "via": via, "t": r.representative_threshold()}))
    };
    let mut targets: Vec<Value> = triples
        .iter()
        .take(6)
        .filter_map(|&b| target(b, "select"))
        .collect();
    targets.extend(target(case.diagram.betti(0.5), "fields"));
    let before = targets.last().and_then(|t| t["t"].as_f64()).unwrap_or(0.5);
    targets.push(json!({"b": [9999, 7777, 5555], "via": "fields", "t": null, "before": before}));

    json!({
        "name": name,
        "html": html,
        "shape": [nx, ny, nz],
        "thresholds": ts,
        "arrows": arrows,
        "click": click,
        "targets": targets,
        "triples": triples.len(),
        "ranges": ranges
            .iter()
            .map(|r| json!({"at_most": r.at_most, "above": r.above, "b": r.betti()}))
            .collect::<Vec<_>>(),
    })
}

#[test]
fn reports_in_chromium() {
    if !peers_available() {
        return;
    }
    let out = target_dir("vfreport-browser");
    let shots = target_dir("vfreport-screenshots");
    let slider = [0.05, 0.15, 0.3, 0.5, 0.77, 0.95];
    let mut reports = Vec::new();
    let mut sizes = Vec::new();
    let cases: [(&str, usize, usize, &str, bool); 4] = [
        (
            "chesapeake_lite_messy.txt",
            256,
            256,
            "chesapeake_lite_messy_256",
            false,
        ),
        (
            "glyphs_sans_clean.txt",
            192,
            48,
            "glyphs_sans_clean_192x48",
            false,
        ),
        (
            "chesapeake_lite_messy.txt",
            1024,
            1024,
            "chesapeake_lite_messy_1024",
            true,
        ),
        (
            "glyphs_sans_clean.txt",
            384,
            96,
            "glyphs_sans_clean_blocks",
            false,
        ),
    ];
    for (file, nx, ny, name, timing) in cases {
        let built = Instant::now();
        let case = Case::new(file, nx, ny);
        let mut options = ReportOptions::default();
        let exact = !name.ends_with("blocks");
        if !exact {
            options.max_exact_cells = 10_000;
            options.max_view_side = 128;
        }
        let html = case.html(&options);
        let path = out.join(format!("{name}.html"));
        std::fs::write(&path, &html).expect("write report");
        sizes.push(format!(
            "{name}: {} bytes ({:.1} s to build)",
            html.len(),
            built.elapsed().as_secs_f64()
        ));
        reports.push(expectations(&case, &path, name, &slider, timing, exact));
    }
    // Equally wide ranges with the same numbers: on 3 × 1 cells [1, 0.25, 0.75], (1, 0) holds
    // on (0.75, 1] and on (0, 0.25], both 0.25 wide (exact in binary); the page must take the
    // first, as `vfmesh mesh --betti 1,0` does.
    {
        let grid = Grid::new(BBox::new(DVec2::ZERO, DVec2::new(3.0, 1.0)), 3, 1).unwrap();
        let vf = VolumeFractions::from_values(grid, Method::Given, vec![1.0, 0.25, 0.75]);
        let case = Case::from_fractions("ties.txt", Vec::new(), vf.unwrap());
        let path = out.join("ties_3x1.html");
        std::fs::write(&path, case.html(&ReportOptions::default())).expect("write report");
        let e = expectations(&case, &path, "ties_3x1", &slider, false, true);
        assert!(
            e["tied_pairs"].as_u64() >= Some(1),
            "the fixture has no tie"
        );
        reports.push(e);
    }
    // The 3D reports: the torus (a tunnel over (0, 1]; its screenshot is report3d.png), the
    // nested spheres (a cavity) and the messy torus.
    let mut reports3d = Vec::new();
    // The messy torus (sampled, as on open surfaces) has dozens of ranges and triples.
    for (file, n, samples, name, click_dim) in [
        ("torus.stl", [32, 32, 32], None, "report3d", 1),
        (
            "nested_spheres.stl",
            [32, 32, 32],
            None,
            "report3d-nested_spheres",
            2,
        ),
        (
            "torus_messy.stl",
            [32, 32, 8],
            Some(3),
            "report3d-torus_messy",
            1,
        ),
    ] {
        let built = Instant::now();
        let case = match samples {
            Some(k) => Case3::sampled(file, n, k),
            None => Case3::new(file, n),
        };
        let html = case.html(&Report3Options::default());
        let path = out.join(format!("{name}.html"));
        std::fs::write(&path, &html).expect("write report");
        sizes.push(format!(
            "{name}: {} bytes ({:.1} s to build)",
            html.len(),
            built.elapsed().as_secs_f64()
        ));
        reports3d.push(expectations3(&case, &path, name, click_dim));
    }
    let spec = json!({"chromium": chromium(), "screenshots": shots, "reports": reports,
        "reports3d": reports3d});
    let spec_path = out.join("expectations.json");
    std::fs::write(&spec_path, spec.to_string()).expect("write expectations");

    let started = Instant::now();
    let run = Command::new("node")
        .arg(harness_dir().join("check_reports.mjs"))
        .arg(&spec_path)
        .current_dir(harness_dir())
        .output()
        .expect("run node");
    let stdout = String::from_utf8_lossy(&run.stdout);
    let stderr = String::from_utf8_lossy(&run.stderr);
    let summary = format!(
        "report sizes:\n  {}\nbrowser checks took {:.1} s\n{}",
        sizes.join("\n  "),
        started.elapsed().as_secs_f64(),
        stdout
            .lines()
            .filter(|l| !l.starts_with("ok "))
            .collect::<Vec<_>>()
            .join("\n")
    );
    std::fs::write(
        out.join("summary.txt"),
        format!("{summary}\n--- full output\n{stdout}"),
    )
    .ok();
    {
        use std::io::Write;
        let _ = writeln!(std::io::stderr(), "{summary}");
    }
    assert!(
        run.status.success(),
        "browser checks failed\n--- stdout\n{stdout}\n--- stderr\n{stderr}"
    );
    let ok = stdout.lines().filter(|l| l.starts_with("ok ")).count();
    assert!(ok >= 60, "only {ok} checks ran\n{stdout}");
    let ok3 = stdout
        .lines()
        .filter(|l| l.starts_with("ok report3d"))
        .count();
    assert!(
        ok3 >= 150,
        "only {ok3} checks of the 3D pages ran\n{stdout}"
    );
}
