use super::Column;

/// A column as a sorted vector of row indices; additions merge into a scratch buffer.
#[derive(Clone, Debug, Default)]
pub struct VecColumn {
    entries: Vec<u32>,
    scratch: Vec<u32>,
}

impl VecColumn {
    /// The entries, increasing.
    pub fn entries(&self) -> &[u32] {
        &self.entries
    }
}

impl Column for VecColumn {
    const NAME: &'static str = "veccol";

    fn new(_capacity: usize) -> Self {
        VecColumn::default()
    }

    fn load(&mut self, entries: &[u32]) {
        self.entries.clear();
        self.entries.extend_from_slice(entries);
    }

    fn add(&mut self, other: &[u32]) {
        let a = &self.entries;
        let out = &mut self.scratch;
        out.clear();
        out.reserve(a.len() + other.len());
        let (mut i, mut j) = (0, 0);
        while i < a.len() && j < other.len() {
            let (x, y) = (a[i], other[j]);
            if x < y {
                out.push(x);
                i += 1;
            } else if y < x {
                out.push(y);
                j += 1;
            } else {
                i += 1;
                j += 1;
            }
        }
        out.extend_from_slice(&a[i..]);
        out.extend_from_slice(&other[j..]);
        std::mem::swap(&mut self.entries, &mut self.scratch);
    }

    fn pivot(&self) -> Option<u32> {
        self.entries.last().copied()
    }

    fn drain_sorted(&mut self, out: &mut Vec<u32>) {
        out.extend_from_slice(&self.entries);
        self.entries.clear();
    }
}
