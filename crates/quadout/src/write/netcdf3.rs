//! The netCDF classic file format, 64-bit offset variant (CDF-2), written by hand: only what
//! Exodus II needs, streaming, with the header laid out first so that every variable's
//! offset is known before its data are written.
//!
//! Layout (NetCDF Classic Format Specification, "netcdf_file = header data"): the magic
//! `CDF\x02`, `numrecs`, the dimension, global attribute and variable lists (each `ABSENT` =
//! 8 zero bytes when empty), then the fixed-size variables in definition order, then the
//! records. All values big-endian; names, attribute values and each variable's data padded
//! to 4 bytes; `begin` offsets are 64-bit.

use std::io::Write;

use super::Out;
use crate::error::{Error, ErrorKind};

const NC_DIMENSION: u32 = 0x0A;
const NC_VARIABLE: u32 = 0x0B;
const NC_ATTRIBUTE: u32 = 0x0C;

/// External data types used here.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum NcType {
    Char,
    Int,
    Float,
    Double,
}

impl NcType {
    fn code(self) -> u32 {
        match self {
            NcType::Char => 2,
            NcType::Int => 4,
            NcType::Float => 5,
            NcType::Double => 6,
        }
    }

    fn size(self) -> u64 {
        match self {
            NcType::Char => 1,
            NcType::Int | NcType::Float => 4,
            NcType::Double => 8,
        }
    }
}

/// A scalar or text attribute.
#[derive(Clone, Debug)]
pub(crate) enum Attr {
    Text(String),
    Int(i32),
    Float(f32),
}

/// A variable: name, dimension ids, attributes, type.
#[derive(Clone, Debug)]
pub(crate) struct Var {
    pub name: String,
    pub dims: Vec<usize>,
    pub attrs: Vec<(String, Attr)>,
    pub ty: NcType,
}

/// Dimensions (length 0 marks the record dimension), global attributes and variables.
#[derive(Clone, Debug, Default)]
pub(crate) struct Header {
    pub dims: Vec<(String, u64)>,
    pub attrs: Vec<(String, Attr)>,
    pub vars: Vec<Var>,
    pub numrecs: u32,
}

/// Where each variable's data go.
pub(crate) struct Layout {
    /// Offset of each variable's data (of its first record for record variables).
    pub begins: Vec<u64>,
    /// Bytes of each variable's data (per record for record variables), unpadded.
    pub raw: Vec<u64>,
}

fn pad4(n: u64) -> u64 {
    n.div_ceil(4) * 4
}

impl Header {
    /// Adds a dimension and returns its id.
    pub fn dim(&mut self, name: &str, len: u64) -> usize {
        self.dims.push((name.to_string(), len));
        self.dims.len() - 1
    }

    /// Adds a variable.
    pub fn var(&mut self, name: &str, ty: NcType, dims: &[usize], attrs: Vec<(String, Attr)>) {
        self.vars.push(Var {
            name: name.to_string(),
            dims: dims.to_vec(),
            attrs,
            ty,
        });
    }

    fn is_record(&self, v: &Var) -> bool {
        v.dims.first().is_some_and(|&d| self.dims[d].1 == 0)
    }

    fn raw_len(&self, v: &Var) -> u64 {
        v.dims
            .iter()
            .map(|&d| self.dims[d].1)
            .filter(|&l| l != 0)
            .product::<u64>()
            * v.ty.size()
    }

    fn encode(&self, begins: &[u64]) -> Vec<u8> {
        let mut b = Vec::new();
        let u32_ = |b: &mut Vec<u8>, x: u32| b.extend_from_slice(&x.to_be_bytes());
        let name = |b: &mut Vec<u8>, s: &str| {
            b.extend_from_slice(&(s.len() as u32).to_be_bytes());
            b.extend_from_slice(s.as_bytes());
            b.resize(pad4(b.len() as u64) as usize, 0);
        };
        let attrs = |b: &mut Vec<u8>, list: &[(String, Attr)]| {
            if list.is_empty() {
                b.extend_from_slice(&[0; 8]);
                return;
            }
            b.extend_from_slice(&NC_ATTRIBUTE.to_be_bytes());
            b.extend_from_slice(&(list.len() as u32).to_be_bytes());
            for (n, a) in list {
                name(b, n);
                match a {
                    Attr::Text(s) => {
                        b.extend_from_slice(&NcType::Char.code().to_be_bytes());
                        b.extend_from_slice(&(s.len() as u32).to_be_bytes());
                        b.extend_from_slice(s.as_bytes());
                        b.resize(pad4(b.len() as u64) as usize, 0);
                    }
                    Attr::Int(x) => {
                        b.extend_from_slice(&NcType::Int.code().to_be_bytes());
                        b.extend_from_slice(&1u32.to_be_bytes());
                        b.extend_from_slice(&x.to_be_bytes());
                    }
                    Attr::Float(x) => {
                        b.extend_from_slice(&NcType::Float.code().to_be_bytes());
                        b.extend_from_slice(&1u32.to_be_bytes());
                        b.extend_from_slice(&x.to_be_bytes());
                    }
                }
            }
        };
        b.extend_from_slice(b"CDF\x02");
        u32_(&mut b, self.numrecs);
        if self.dims.is_empty() {
            b.extend_from_slice(&[0; 8]);
        } else {
            u32_(&mut b, NC_DIMENSION);
            u32_(&mut b, self.dims.len() as u32);
            for (n, len) in &self.dims {
                name(&mut b, n);
                u32_(&mut b, *len as u32);
            }
        }
        attrs(&mut b, &self.attrs);
        if self.vars.is_empty() {
            b.extend_from_slice(&[0; 8]);
        } else {
            u32_(&mut b, NC_VARIABLE);
            u32_(&mut b, self.vars.len() as u32);
            for (v, &begin) in self.vars.iter().zip(begins) {
                name(&mut b, &v.name);
                u32_(&mut b, v.dims.len() as u32);
                for &d in &v.dims {
                    u32_(&mut b, d as u32);
                }
                attrs(&mut b, &v.attrs);
                u32_(&mut b, v.ty.code());
                u32_(&mut b, pad4(self.raw_len(v)) as u32);
                b.extend_from_slice(&begin.to_be_bytes());
            }
        }
        b
    }

    /// Writes the header and returns where each variable's data must go. Data must follow
    /// in variable order (fixed-size first, then the record variables record by record),
    /// each through [`write_var`].
    pub fn write<W: Write>(&self, o: &mut Out<W>) -> Result<Layout, Error> {
        for v in &self.vars {
            if pad4(self.raw_len(v)) > u32::MAX as u64 - 4 {
                return Err(Error::new(ErrorKind::FormatLimit(format!(
                    "netCDF-3 variable {} of {} bytes exceeds the 4 GiB limit",
                    v.name,
                    self.raw_len(v)
                ))));
            }
            if self.dims.iter().any(|(_, l)| *l > i32::MAX as u64) {
                return Err(Error::new(ErrorKind::FormatLimit(
                    "netCDF-3 dimension longer than 2^31 - 1".into(),
                )));
            }
        }
        let header_len = self.encode(&vec![0; self.vars.len()]).len() as u64;
        let mut begins = vec![0; self.vars.len()];
        let mut at = header_len;
        for (k, v) in self.vars.iter().enumerate() {
            if !self.is_record(v) {
                begins[k] = at;
                at += pad4(self.raw_len(v));
            }
        }
        for (k, v) in self.vars.iter().enumerate() {
            if self.is_record(v) {
                begins[k] = at;
                at += pad4(self.raw_len(v));
            }
        }
        let bytes = self.encode(&begins);
        debug_assert_eq!(bytes.len() as u64, header_len);
        o.bytes(&bytes)?;
        let raw = self.vars.iter().map(|v| self.raw_len(v)).collect();
        Ok(Layout { begins, raw })
    }
}

/// Writes variable `k`'s data (its only record, for a record variable) through `data`,
/// checking it starts where the header says and has the declared size, then pads it.
pub(crate) fn write_var<W: Write>(
    o: &mut Out<W>,
    layout: &Layout,
    k: usize,
    data: impl FnOnce(&mut Out<W>) -> std::io::Result<()>,
) -> Result<(), Error> {
    let start = o.position();
    assert_eq!(start, layout.begins[k], "netCDF variables written in order");
    data(o)?;
    let len = o.position() - start;
    assert_eq!(
        len, layout.raw[k],
        "netCDF variable data of the declared size"
    );
    let pad = pad4(len) - len;
    o.bytes(&[0u8; 4][..pad as usize])?;
    Ok(())
}
