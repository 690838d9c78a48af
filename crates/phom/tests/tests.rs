//! Tests of `phom`. A table of contents:
