//! From a mask to files: a disc with a hole and a stray pinch, meshed with defects resolved,
//! written in every format plus two SVG pictures.
//!
//! ```text
//! cargo run -p quadout --example quickstart -- /tmp/quadout-demo
//! ```

use bitvec::prelude::*;
use glam::DVec2;
use quadout::svg::{self, SvgOptions};
use quadout::{DefectOptions, Format, PinchResolution};
use vfgrid::{BBox, Grid, Method, VolumeFractions};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::path::PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "quadout-demo".into()),
    );
    std::fs::create_dir_all(&dir)?;

    // An annulus sampled on a 48 x 40 grid: fraction by 4 x 4 point sampling.
    let grid = Grid::new(BBox::new(DVec2::ZERO, DVec2::new(12.0, 10.0)), 48, 40)?;
    let centre = DVec2::new(6.0, 5.0);
    // The annulus, a speck (a small component) and two squares touching at a corner (a
    // pinch point at (11, 8.5)).
    let square = |p: DVec2, lo: DVec2| p.cmpge(lo).all() && p.cmplt(lo + 0.5).all();
    let inside = |p: DVec2| {
        let r = p.distance(centre);
        (2.0..4.5).contains(&r)
            || p.distance(DVec2::new(10.6, 1.4)) < 0.2
            || square(p, DVec2::new(10.5, 8.0))
            || square(p, DVec2::new(11.0, 8.5))
    };
    let h = grid.cell_size();
    let values: Vec<f64> = (0..grid.len())
        .map(|c| {
            let (i, j) = grid.cell_coords(c);
            let o = grid.node(i, j);
            let hits = (0..16)
                .filter(|k| {
                    let s = DVec2::new((k % 4) as f64 + 0.5, (k / 4) as f64 + 0.5) / 4.0;
                    inside(o + s * h)
                })
                .count();
            hits as f64 / 16.0
        })
        .collect();
    let fractions = VolumeFractions::from_values(grid, Method::Sampled { k: 4 }, values)?;
    let mask: BitVec = fractions.values().iter().map(|&f| f >= 0.5).collect();

    let options = DefectOptions {
        pinches: PinchResolution::Fill,
        min_component_cells: 4,
    };
    let resolved = quadout::resolve_defects(&grid, &mask, Some(fractions.values()), &options)?;
    println!("{}", resolved.report);
    let mut mesh = resolved.extract(&grid)?;
    mesh.add_cell_field("volume_fraction", fractions.values())?;
    println!("{}", quadout::quality(&mesh));

    for format in Format::ALL {
        let name = match format {
            Format::VtkAscii => "mesh_ascii.vtk".to_string(),
            f => format!("mesh.{}", f.extension()),
        };
        quadout::write_atomically(dir.join(&name), |w| quadout::write_mesh(w, &mesh, format))?;
        println!("wrote {}", dir.join(name).display());
    }
    let circle = |r: f64| -> Vec<DVec2> {
        (0..=64)
            .map(|k| centre + r * DVec2::from_angle(k as f64 / 64.0 * std::f64::consts::TAU))
            .collect()
    };
    let curves = vec![circle(2.0), circle(4.5)];
    let svg_options = SvgOptions {
        title: Some("quadout quickstart".into()),
        ..SvgOptions::default()
    };
    quadout::write_atomically(dir.join("cells.svg"), |w| {
        svg::write_cells(
            w,
            &grid,
            &resolved.mask,
            Some(fractions.values()),
            Some(&resolved.report),
            &curves,
            &svg_options,
        )
    })?;
    quadout::write_atomically(dir.join("fractions.svg"), |w| {
        svg::write_fractions(w, &fractions, &curves, &svg_options)
    })?;
    println!("wrote {}", dir.join("cells.svg").display());
    Ok(())
}
