//! Persistent homology over Z/2 of any filtered complex given as boundary columns, by
//! sparse column reduction (standard and twist), plus a union-find fast path for 2D grids.
