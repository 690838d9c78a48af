//! Generalized winding numbers of planar segment soups (Jacobson et al. 2013), so that
//! "inside" is defined for open chains, gaps, overlaps and duplicated edges.

mod bbox;

pub use bbox::BBox;
