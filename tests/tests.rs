//! Integration tests of the `vfmesh` pipeline. One module per topic.
