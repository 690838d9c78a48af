//! Writes the report of a segment-soup file: `cargo run -p vfreport --example report --
//! fixtures/real/chesapeake_lite_messy.txt 256 report.html` (cells per axis, output path).
//!
//! The same sequence as `vfmesh report`: soup, its bounding box, an `N × N` grid, exact
//! fractions, the diagram of the clamped fractions, the page.

use std::error::Error;

use vfgrid::{Grid, Method, VolumeFractions};
use vfreport::{MeshCommand, ReportInput, ReportOptions};

fn main() -> Result<(), Box<dyn Error>> {
    let mut args = std::env::args().skip(1);
    let input = args
        .next()
        .ok_or("usage: report INPUT.txt [CELLS] [OUTPUT.html]")?;
    let cells: usize = args.next().map_or(Ok(256), |s| s.parse())?;
    let output = args.next().unwrap_or_else(|| "report.html".into());

    let polylines = winding::text::parse_polylines(&std::fs::read_to_string(&input)?)
        .map_err(|e| format!("{input}:{}: {}", e.line, e.message))?;
    let (soup, _warnings) = winding::Soup::from_polylines(&polylines)?;
    let grid = Grid::new(soup.bbox(), cells, cells)?;
    let fractions = VolumeFractions::compute(&soup, &grid, Method::Exact)?;
    let diagram = dualcomplex::persistence(&fractions)?;

    let report = ReportInput::new(&fractions, &diagram)
        .polylines(&polylines)
        .title(&input)
        .command(MeshCommand::new(
            &input,
            ["--cells".to_string(), cells.to_string()],
        ));
    let file = std::io::BufWriter::new(std::fs::File::create(&output)?);
    vfreport::write_html(file, &report, &ReportOptions::default())?;
    println!("wrote {output}: open it in a browser");
    Ok(())
}
