//! vfmesh: mesh ugly planar geometry the way Sandia's Sculpt does, and see and choose the
//! topology of the mesh before it is built.

pub use dualcomplex;
pub use phom;
pub use quadout;
pub use vfgrid;
pub use winding;
