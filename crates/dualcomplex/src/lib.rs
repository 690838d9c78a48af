//! The filtration of a volume-fraction grid as the note builds it: cells ordered by fraction,
//! the dual grid triangulated around centre vertices, every simplex after its faces.
