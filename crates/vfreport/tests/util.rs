//! Fixture reports and expectations: the one place the tests build reports.

use std::path::{Path, PathBuf};

use dualcomplex::{VfDiagram, VfDiagram3};
use glam::DVec2;
use vfgrid::{Grid, Method, VolumeFractions};
use vfgrid3d::{Grid3, VolumeFractions3};
use vfreport::{MeshCommand, Report3Options, ReportInput, ReportInput3, ReportOptions};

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

/// The workspace's `fixtures/solid/NAME`.
pub fn solid(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/solid")
        .join(name)
}

/// A solid fixture through the 3D pipeline as `vfmesh::volume::Pipeline3::run` does it: the
/// surface's bounding box, an `[nx, ny, nz]` grid, exact fractions; then their diagram by
/// `dualcomplex::persistence3` (of the fractions clamped to `[0, 1]`), as `vfmesh mesh`
/// computes it.
pub struct Case3 {
    pub name: String,
    pub fractions: VolumeFractions3,
    /// The raw fractions clamped to `[0, 1]` (what the page embeds and compares with `t`).
    pub clamped: Vec<f64>,
    pub diagram: VfDiagram3,
    pub command: MeshCommand,
}

impl Case3 {
    pub fn new(file: &str, n: [usize; 3]) -> Case3 {
        Case3::with_method(file, n, vfgrid3d::Method::Exact)
    }

    /// As `vfmesh report FILE --cells N --samples K`: `k³` winding numbers per voxel (the
    /// fast way on open surfaces).
    pub fn sampled(file: &str, n: [usize; 3], k: usize) -> Case3 {
        let mut case = Case3::with_method(file, n, vfgrid3d::Method::Sampled { k });
        case.command
            .args
            .extend(["--samples".to_string(), k.to_string()]);
        case
    }

    fn with_method(file: &str, n: [usize; 3], method: vfgrid3d::Method) -> Case3 {
        let bytes = std::fs::read(solid(file)).expect("fixture readable");
        let list = winding3d::io::read_stl(&bytes).expect("fixture parses");
        let (soup, _) = winding3d::Soup::from_triangles(&list.triangles).expect("soup");
        let grid = Grid3::new(soup.bbox(), n[0], n[1], n[2]).expect("grid");
        let fractions = VolumeFractions3::compute(&soup, &grid, method).expect("fractions");
        Case3::from_fractions(file, fractions)
    }

    pub fn from_fractions(file: &str, fractions: VolumeFractions3) -> Case3 {
        let clamped = clamp(fractions.values());
        let diagram = dualcomplex::persistence3(fractions.grid().counts(), fractions.values())
            .expect("diagram");
        let [nx, ny, nz] = fractions.grid().counts();
        let command = MeshCommand::new(
            format!("fixtures/solid/{file}"),
            ["--cells".to_string(), format!("{nx}x{ny}x{nz}")],
        );
        Case3 {
            name: file.trim_end_matches(".stl").to_string(),
            fractions,
            clamped,
            diagram,
            command,
        }
    }

    pub fn shape(&self) -> [usize; 3] {
        self.fractions.grid().counts()
    }

    /// The linear index of voxel `[i, j, k]`.
    pub fn index(&self, [i, j, k]: [usize; 3]) -> usize {
        let [nx, ny, _] = self.shape();
        (k * ny + j) * nx + i
    }

    pub fn html(&self, options: &Report3Options) -> String {
        let [nx, ny, nz] = self.shape();
        let input = ReportInput3::new(&self.fractions, &self.diagram)
            .title(format!("{} ({nx} x {ny} x {nz})", self.name))
            .command(self.command.clone());
        let mut out = Vec::new();
        vfreport::write_html3(&mut out, &input, options).expect("report");
        String::from_utf8(out).expect("utf-8")
    }

    /// The most persistent feature of dimension `dim`, as its index into `intervals()`
    /// (the page's feature number).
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
