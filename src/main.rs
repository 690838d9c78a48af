//! The `vfmesh` command line.

fn main() -> anyhow::Result<()> {
    Ok(())
}
