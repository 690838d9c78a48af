"""Renders a hex mesh written by quadout (VTU) offscreen with VTK: the element faces on the
surface, edges drawn, coloured by the cell field `volume_fraction`.

Usage: python3 render_hex.py MESH.vtu OUT.png
(`cargo run -p quadout --example hex_torus -- /tmp/torus.vtu` writes the torus of
docs/hex_torus.png.) Needs the `vtk` package from PyPI; no display.
"""

import sys

import vtk


def main():
    src, out = sys.argv[1], sys.argv[2]
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(src)
    reader.Update()
    grid = reader.GetOutput()
    print(f"{src}: {grid.GetNumberOfPoints()} points, {grid.GetNumberOfCells()} cells")

    surface = vtk.vtkDataSetSurfaceFilter()
    surface.SetInputData(grid)
    mapper = vtk.vtkDataSetMapper()
    mapper.SetInputConnection(surface.GetOutputPort())
    mapper.SetScalarModeToUseCellFieldData()
    mapper.SelectColorArray("volume_fraction")
    mapper.SetScalarRange(0.5, 1.0)
    lut = vtk.vtkLookupTable()
    lut.SetHueRange(0.6, 0.0)
    lut.Build()
    mapper.SetLookupTable(lut)
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    prop = actor.GetProperty()
    prop.EdgeVisibilityOn()
    prop.SetEdgeColor(0.1, 0.1, 0.1)
    prop.SetLineWidth(1.0)

    bar = vtk.vtkScalarBarActor()
    bar.SetLookupTable(lut)
    bar.SetTitle("volume fraction")
    bar.SetNumberOfLabels(3)
    bar.SetWidth(0.08)
    bar.SetHeight(0.5)
    bar.GetTitleTextProperty().SetColor(0, 0, 0)
    bar.GetLabelTextProperty().SetColor(0, 0, 0)

    ren = vtk.vtkRenderer()
    ren.SetBackground(1, 1, 1)
    ren.AddActor(actor)
    ren.AddViewProp(bar)
    cam = ren.GetActiveCamera()
    cam.SetPosition(0, -4.0, 3.0)
    cam.SetFocalPoint(0, 0, 0)
    cam.SetViewUp(0, 0, 1)
    ren.ResetCamera()
    cam.Zoom(1.3)

    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.AddRenderer(ren)
    win.SetSize(900, 600)
    win.Render()
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.Update()
    png = vtk.vtkPNGWriter()
    png.SetFileName(out)
    png.SetInputConnection(grab.GetOutputPort())
    png.Write()
    print("wrote", out)


if __name__ == "__main__":
    main()
