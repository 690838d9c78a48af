//! Everything the commands print: human summaries or JSON, on standard output (or standard
//! error when an output file is standard output itself). Every write returns its error, so
//! a closed pipe or a full disk ends the command instead of panicking.

use std::fmt::Display;
use std::io::{self, Write};

use serde::Serialize;
use vfmesh::MeshOutcome;
use vfmesh::report::{OutOfRangeInfo, PersistenceSummary};
use vfmesh::sweep::SweepRow;

/// Where summaries go.
pub struct Printer {
    out: Box<dyn Write>,
    /// Print JSON instead of text.
    pub json: bool,
}

impl Printer {
    /// Standard output, or standard error when standard output carries an output file.
    pub fn new(json: bool, stdout_taken: bool) -> Printer {
        let out: Box<dyn Write> = if stdout_taken {
            Box::new(io::stderr())
        } else {
            Box::new(io::BufWriter::new(io::stdout()))
        };
        Printer { out, json }
    }

    /// One line of text.
    pub fn line(&mut self, text: impl Display) -> io::Result<()> {
        writeln!(self.out, "{text}")
    }

    /// A JSON document.
    pub fn json(&mut self, value: &impl Serialize) -> io::Result<()> {
        serde_json::to_writer_pretty(&mut self.out, value).map_err(io::Error::from)?;
        writeln!(self.out)
    }

    /// Flushes what is buffered.
    pub fn finish(mut self) -> io::Result<()> {
        self.out.flush()
    }
}

fn ending(death: Option<f64>) -> String {
    death.map_or("never".to_string(), |d| format!("{d:.4}"))
}

/// The raw-fraction defects line, if any cell leaves [0, 1].
pub fn out_of_range(p: &mut Printer, r: &OutOfRangeInfo) -> io::Result<()> {
    if r.above_one == 0 && r.below_zero == 0 {
        return Ok(());
    }
    let mut parts = Vec::new();
    if let Some((v, [i, j])) = r.max {
        parts.push(format!(
            "{} cells above 1 (overlapping or duplicated geometry; max {v:.4} at cell [{i}, {j}])",
            r.above_one
        ));
    }
    if let Some((v, [i, j])) = r.min {
        parts.push(format!(
            "{} cells below 0 (reversed pieces; min {v:.4} at cell [{i}, {j}])",
            r.below_zero
        ));
    }
    p.line(format!(
        "  raw fractions outside [0, 1]: {} (clamped for the filtration)",
        parts.join(", ")
    ))
}

/// The persistence summary as text.
pub fn persistence(p: &mut Printer, s: &PersistenceSummary) -> io::Result<()> {
    p.line(format!(
        "persistence: {} components and {} holes with nonzero persistence ({} + {} zero-length pairs left out)",
        s.features[0], s.features[1], s.zero_persistence[0], s.zero_persistence[1]
    ))?;
    p.line("  most persistent (dim, born at fraction -> dies at fraction, birth cell):")?;
    for i in &s.most_persistent {
        p.line(format!(
            "    H{} {:.4} -> {}  cell {:?}",
            i.dim,
            i.birth,
            ending(i.death),
            i.birth_cell
        ))?;
    }
    for (t, [b0, b1]) in &s.at {
        p.line(format!("  fraction >= {t}: b0 = {b0}, b1 = {b1}"))?;
    }
    let [b0, b1] = s.all_cells;
    p.line(format!("  all cells: b0 = {b0}, b1 = {b1}"))?;
    p.line("  widest threshold ranges of constant (b0, b1):")?;
    for r in &s.widest_ranges {
        p.line(format!(
            "    ({:.4}, {:.4}]  b0 = {}, b1 = {}",
            r.above, r.at_most, r.b0, r.b1
        ))?;
    }
    out_of_range(p, &s.out_of_range)
}

/// What `mesh` did, as text.
pub fn mesh(p: &mut Printer, outputs: &[&std::path::Path], o: &MeshOutcome) -> io::Result<()> {
    for n in &o.notes {
        p.line(n)?;
    }
    if let Some(k) = &o.keep {
        p.line(format!(
            "kept {} of {} components and {} of {} holes ({} cells removed, {} filled)",
            k.components[1],
            k.components[0],
            k.holes[1],
            k.holes[0],
            k.cells_removed,
            k.cells_filled
        ))?;
    }
    let predicted = match o.predicted_betti {
        Some([b0, b1]) => format!(
            "predicted b0 = {b0}, b1 = {b1} at fraction >= {}; ",
            o.threshold
        ),
        None => format!("fraction >= {}; ", o.threshold),
    };
    let names: Vec<String> = outputs.iter().map(|o| o.display().to_string()).collect();
    p.line(format!(
        "wrote {}: {} nodes, {} elements; {predicted}mesh has b0 = {}, b1 = {}",
        names.join(", "),
        o.mesh.num_nodes(),
        o.mesh.num_elements(),
        o.mesh_betti[0],
        o.mesh_betti[1]
    ))?;
    p.line(o.defects.to_string().trim_end())?;
    match &o.fit {
        Some(fit) => p.line(format!(
            "fitted to the geometry:\n{}",
            fit.to_string().trim_end()
        )),
        None => p.line(format!("mesh quality (staircase):\n{}", o.quality)),
    }
}

/// A sweep table as text.
pub fn sweep(
    p: &mut Printer,
    rows: &[SweepRow],
    threshold: f64,
    offsets: usize,
    non_monotone: bool,
) -> io::Result<()> {
    p.line(format!(
        "Betti numbers (b0, b1) at fraction >= {threshold}, grid shifted by k/{offsets} of a cell:"
    ))?;
    for row in rows {
        let cells: Vec<String> = row
            .betti_by_offset
            .iter()
            .map(|x| format!("({}, {})", x[0], x[1]))
            .collect();
        p.line(format!(
            "  h = {:<10} {}{}",
            vfmesh::number(row.cell_size),
            cells.join(" "),
            if row.offset_dependent {
                "   <- depends on the shift"
            } else {
                ""
            }
        ))?;
    }
    if non_monotone {
        p.line("  non-monotone under refinement: the topology goes up and down as h shrinks")?;
    }
    Ok(())
}
