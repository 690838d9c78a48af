//! Fits the mesh of a segment-soup text file (one polyline per line, `x0 y0 x1 y1 …`) on an
//! `NX × NY` grid over its bounding box at a threshold, and writes the fitted mesh (VTU), a
//! picture of it over the input curves and one of the staircase it came from (SVG).
//!
//! `cargo run --release -p meshfit --example fit_fixture -- fixtures/real/glyphs_sans_clean.txt 240x60 0.5 out/glyphs`
//!
//! writes `out/glyphs.vtu`, `out/glyphs_fitted.svg`, `out/glyphs_staircase.svg` and prints
//! the report. An optional fifth argument `x0,y0,x1,y1` crops the pictures to that window.

use std::time::Instant;

use glam::DVec2;
use meshfit::{FitOptions, SoupInterface};
use quadout::svg::MeshSvgOptions;
use quadout::{DefectOptions, Format};
use vfgrid::{BBox, Grid, Method, VolumeFractions};
use winding::Soup;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let usage = "usage: fit_fixture FILE NXxNY THRESHOLD OUT_PREFIX [x0,y0,x1,y1]";
    let path = args.next().ok_or(usage)?;
    let cells = args.next().ok_or(usage)?;
    let (nx, ny) = match cells.split_once('x') {
        Some((a, b)) => (a.parse::<usize>()?, b.parse::<usize>()?),
        None => (cells.parse()?, cells.parse()?),
    };
    let threshold: f64 = args.next().ok_or(usage)?.parse()?;
    let out = args.next().ok_or(usage)?;
    let window = match args.next() {
        Some(w) => {
            let v: Vec<f64> = w.split(',').map(str::parse).collect::<Result<_, _>>()?;
            if v.len() != 4 {
                return Err("window: x0,y0,x1,y1".into());
            }
            Some(BBox::new(DVec2::new(v[0], v[1]), DVec2::new(v[2], v[3])))
        }
        None => None,
    };
    let text = std::fs::read_to_string(&path)?;
    let lines = winding::text::parse_polylines(&text).map_err(|e| format!("{path}: {e}"))?;
    let (soup, _) = Soup::from_polylines(&lines)?;
    let grid = Grid::new(soup.bbox(), nx, ny)?;

    let t0 = Instant::now();
    let vf = VolumeFractions::compute(&soup, &grid, Method::Exact)?;
    let mask: bitvec::vec::BitVec = vf.values().iter().map(|&f| f >= threshold).collect();
    let (staircase, defects) =
        quadout::build_mesh(&grid, &mask, Some(vf.values()), &DefectOptions::default())?;
    let t_stair = t0.elapsed().as_secs_f64();
    let interface = SoupInterface::new(&soup, &grid);
    let exact_area = vf.values().iter().sum::<f64>() * grid.cell_area();
    let options = FitOptions {
        exact_area: Some(exact_area),
        ..FitOptions::default()
    };
    let t1 = Instant::now();
    let fitted = meshfit::fit(&staircase, &interface, &options)?;
    let t_fit = t1.elapsed().as_secs_f64();
    println!(
        "{path}: {nx}x{ny} cells at {threshold}: {defects}\nstaircase: {} elements, {:.3} s; fit {:.3} s\n{}",
        staircase.num_elements(),
        t_stair,
        t_fit,
        fitted.report
    );

    if let Some(dir) = std::path::Path::new(&out).parent() {
        std::fs::create_dir_all(dir)?;
    }
    quadout::write_atomically(format!("{out}.vtu"), |w| {
        quadout::write_mesh(w, &fitted.mesh, Format::Vtu)
    })?;
    let svg = |name: &str, mesh: &quadout::QuadMesh, title: String| {
        let o = MeshSvgOptions {
            window,
            highlight_below: Some(0.3),
            title: Some(title),
            ..MeshSvgOptions::default()
        };
        quadout::write_atomically(format!("{out}_{name}.svg"), |w| {
            quadout::svg::write_mesh(w, mesh, &lines, &o)
        })
    };
    svg(
        "fitted",
        &fitted.mesh,
        format!(
            "fitted: min SJ {:.3}, {nx}x{ny} cells, fraction >= {threshold}",
            fitted.report.quality.min_scaled_jacobian.unwrap_or(0.0)
        ),
    )?;
    svg(
        "staircase",
        &staircase,
        format!("staircase: {nx}x{ny} cells, fraction >= {threshold}"),
    )?;
    Ok(())
}
