//! Fixture reports and expectations: the one place the tests build reports.

use std::path::{Path, PathBuf};

use dualcomplex::VfDiagram;
use glam::DVec2;
use vfgrid::{Grid, Method, VolumeFractions};
use vfreport::{MeshCommand, ReportInput, ReportOptions};

/// The workspace's `fixtures/real/NAME`.
pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/real")
        .join(name)
}

/// A fixture through the pipeline as `vfmesh::Pipeline::run` does it: soup, its bounding
/// box, an `nx × ny` grid, exact fractions; then their diagram by `dualcomplex::persistence`
/// (of the fractions clamped to `[0, 1]`), as `vfmesh mesh` computes it.
pub struct Case {
    pub name: String,
    pub polylines: Vec<Vec<DVec2>>,
    pub fractions: VolumeFractions,
    /// The raw fractions clamped to `[0, 1]` (what the page embeds and compares with `t`).
    pub clamped: Vec<f64>,
    pub diagram: VfDiagram,
    pub command: MeshCommand,
}

impl Case {
    pub fn new(file: &str, nx: usize, ny: usize) -> Case {
        let text = std::fs::read_to_string(fixture(file)).expect("fixture readable");
        let polylines = winding::text::parse_polylines(&text).expect("fixture parses");
        let (soup, _) = winding::Soup::from_polylines(&polylines).expect("soup");
        let grid = Grid::new(soup.bbox().expanded_by_fraction(0.0), nx, ny).expect("grid");
        let fractions = VolumeFractions::compute(&soup, &grid, Method::Exact).expect("fractions");
        Case::from_fractions(file, polylines, fractions)
    }

    pub fn from_fractions(
        file: &str,
        polylines: Vec<Vec<DVec2>>,
        fractions: VolumeFractions,
    ) -> Case {
        let clamped = clamp(fractions.values());
        let diagram = dualcomplex::persistence(&fractions).expect("diagram");
        let g = fractions.grid();
        let cells = if g.nx() == g.ny() {
            g.nx().to_string()
        } else {
            format!("{}x{}", g.nx(), g.ny())
        };
        let command = MeshCommand::new(
            format!("fixtures/real/{file}"),
            ["--cells".to_string(), cells],
        );
        Case {
            name: file.trim_end_matches(".txt").to_string(),
            polylines,
            fractions,
            clamped,
            diagram,
            command,
        }
    }

    pub fn nx(&self) -> usize {
        self.fractions.grid().nx()
    }

    pub fn ny(&self) -> usize {
        self.fractions.grid().ny()
    }

    pub fn html(&self, options: &ReportOptions) -> String {
        let input = ReportInput::new(&self.fractions, &self.diagram)
            .polylines(&self.polylines)
            .title(format!("{} ({} x {})", self.name, self.nx(), self.ny()))
            .command(self.command.clone());
        let mut out = Vec::new();
        vfreport::write_html(&mut out, &input, options).expect("report");
        String::from_utf8(out).expect("utf-8")
    }

    /// The most persistent feature of dimension `dim` by `VfDiagram::most_persistent`, as
    /// its index into `intervals()` (the page's feature number).
    pub fn most_persistent(&self, dim: u8) -> Option<usize> {
        let best = *self.diagram.most_persistent(1, Some(dim)).first()?;
        self.diagram.iter().position(|iv| iv == best)
    }
}

/// `values` clamped to `[0, 1]`, `-0.0` written `0.0` (NaN stays NaN).
pub fn clamp(values: &[f64]) -> Vec<f64> {
    values.iter().map(|v| v.clamp(0.0, 1.0) + 0.0).collect()
}

/// FNV-1a (32-bit) of the little-endian bytes of increasing cell indices, as the page hashes.
pub fn fnv(cells: impl IntoIterator<Item = usize>) -> u32 {
    let mut h: u32 = 0x811c_9dc5;
    for c in cells {
        for b in (c as u32).to_le_bytes() {
            h ^= b as u32;
            h = h.wrapping_mul(0x0100_0193);
        }
    }
    h
}

/// Where test outputs go: `target/vfreport-*`.
pub fn target_dir(what: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .expect("target/tmp has a parent")
        .join(what);
    std::fs::create_dir_all(&dir).expect("create output dir");
    dir
}
