//! The quad mesh of the retained cells of a grid, its defects and quality, and writers for
//! the formats analysts load (VTK, VTU, Gmsh, Abaqus, OBJ, Exodus II) plus SVG pictures.
