"""Draws one ParaView frame of `hopper run --vtk` with VTK's renderer, as docs/paraview.md shows it.

Usage (Debian's python3-vtk9; without a display, under xvfb-run):
  xvfb-run -a python3 docs/figures/render-frame.py FRAMES_DIR STEM OUT.png
with STEM a frame's name without its part, e.g. discharge_00010.
"""
import sys

from vtkmodules.vtkCommonCore import vtkLookupTable
from vtkmodules.vtkFiltersSources import vtkSphereSource
from vtkmodules.vtkFiltersCore import vtkGlyph3D
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
from vtkmodules.vtkIOImage import vtkPNGWriter
from vtkmodules.vtkRenderingAnnotation import vtkScalarBarActor
from vtkmodules.vtkRenderingCore import (vtkActor, vtkPolyDataMapper, vtkRenderWindow,
                                         vtkRenderer, vtkWindowToImageFilter)
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401 (registers the renderer)


def reader(path):
    r = vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    return r


def coloured(data, array, by_cell, scalar_range, lookup_table=None):
    """A mapper and its actor that colour `data` by one of its point or cell arrays."""
    mapper = vtkPolyDataMapper()
    mapper.SetInputData(data)
    if lookup_table is not None:
        mapper.SetLookupTable(lookup_table)
    if by_cell:
        mapper.SetScalarModeToUseCellFieldData()
    else:
        mapper.SetScalarModeToUsePointFieldData()
    mapper.SetColorModeToMapScalars()  # a UInt8 array would otherwise be read as colours
    mapper.SelectColorArray(array)
    mapper.SetScalarRange(*scalar_range)
    actor = vtkActor()
    actor.SetMapper(mapper)
    return mapper, actor


def main():
    directory, stem, out = sys.argv[1:4]
    particles = reader(f"{directory}/{stem}_particles.vtp")
    bridges = reader(f"{directory}/{stem}_bridges.vtp")
    walls = reader(f"{directory}/{stem}_walls.vtp")

    sphere = vtkSphereSource()
    sphere.SetThetaResolution(12)
    sphere.SetPhiResolution(8)
    sphere.SetRadius(1)  # scaled by radius_m
    grains = particles.GetOutput()
    grains.GetPointData().SetActiveScalars("radius_m")
    glyphs = vtkGlyph3D()
    glyphs.SetInputData(grains)
    glyphs.SetSourceConnection(sphere.GetOutputPort())
    glyphs.SetScaleModeToScaleByScalar()
    glyphs.SetColorModeToColorByScalar()
    glyphs.SetScaleFactor(1)
    glyphs.Update()
    glyph_data = glyphs.GetOutput()
    glyph_data.GetPointData().SetActiveScalars("contacts")

    contact_colours = vtkLookupTable()
    contact_colours.SetHueRange(0.66, 0.0)
    contact_colours.SetTableRange(0, 8)
    contact_colours.Build()
    grain_mapper, grain_actor = coloured(glyph_data, "contacts", False, (0, 8), contact_colours)
    grain_actor.GetProperty().SetOpacity(0.6)
    bridge_data = bridges.GetOutput()
    forces = bridge_data.GetCellData().GetArray("capillary_force_n").GetRange()
    bridge_mapper, bridge_actor = coloured(bridge_data, "capillary_force_n", True, forces)
    bridge_actor.GetProperty().SetLineWidth(2)
    _, wall_actor = coloured(walls.GetOutput(), "kind", True, (0, 2))
    wall_actor.GetProperty().SetOpacity(0.5)

    renderer = vtkRenderer()
    renderer.SetBackground(1, 1, 1)
    for actor in (wall_actor, grain_actor, bridge_actor):
        renderer.AddActor(actor)
    for title, mapper, x in (("contacts", grain_mapper, 0.01), ("bridge force, N", bridge_mapper, 0.83)):
        bar = vtkScalarBarActor()
        bar.SetLookupTable(mapper.GetLookupTable())
        bar.SetTitle(title)
        bar.SetNumberOfLabels(5)
        bar.SetPosition(x, 0.1)
        bar.SetWidth(0.14)
        bar.SetHeight(0.8)
        for text in (bar.GetTitleTextProperty(), bar.GetLabelTextProperty()):
            text.SetColor(0, 0, 0)
            text.SetFontSize(14)
        renderer.AddActor2D(bar)
    # Seen from the front (-y), the bed and the outlet below it.
    bounds = grains.GetBounds()
    camera = renderer.GetActiveCamera()
    camera.SetPosition(0, -1, 0)
    camera.SetFocalPoint(0, 0, 0)
    camera.SetViewUp(0, 0, 1)
    renderer.ResetCamera(bounds[0], bounds[1], bounds[2], bounds[3], -0.004, bounds[5])
    camera.Zoom(0.95)
    window = vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.SetSize(1000, 640)
    window.AddRenderer(renderer)
    window.Render()
    image = vtkWindowToImageFilter()
    image.SetInput(window)
    image.Update()
    writer = vtkPNGWriter()
    writer.SetFileName(out)
    writer.SetInputConnection(image.GetOutputPort())
    writer.Write()


if __name__ == "__main__":
    main()
