# SPDX-License-Identifier: GPL-2.0-or-later
"""Open an fdem run in ParaView, the triangles coloured by the velocity magnitude of their nodes on
one colour scale over the whole run (the paper's Figs. 14 and 18).

The run is the ``.pvd`` collection of ``fdem.output.ParaviewWriter`` (e.g. ``scripts/paper/vaiont.py
--paraview DIR`` writes ``DIR/vaiont.pvd``). Its time steps have three parts; the triangles are
part 0 (``<name>_elements_<k>.vtu``, point data ``velocity``), so the script writes the collection
of that part alone next to the run (``<name>_elements.pvd``: ParaView then reads only the
triangles, whatever its version's block-extraction API) and shows that.

Run (ParaView's Python, not YADE's):
  pvpython scripts/paraview/velocity.py DIR/NAME.pvd                          # an interactive window
  xvfb-run -a pvbatch scripts/paraview/velocity.py DIR/NAME.pvd --png OUT.png  # the last step, saved
  xvfb-run -a pvbatch scripts/paraview/velocity.py DIR/NAME.pvd --png OUT.png --time 9.0
Debian's ParaView renders through X even off-screen: without a display, run pvbatch under
``xvfb-run -a`` (package xvfb); on a desktop, plain ``pvbatch`` works.
"""
import argparse
import os
import xml.etree.ElementTree as ET

ELEMENTS_PART = 0  # ParaviewWriter's part of the triangles
VELOCITY = "velocity"  # its point array of node velocities [m/s], 3 components (z = 0)
SUFFIX = "_elements.pvd"


def element_collection(pvd):
    """Write the collection of ``pvd``'s triangles alone next to it; returns its path. Raises
    ValueError naming the file if it is not a ParaviewWriter collection or has no triangles."""
    root = ET.parse(pvd).getroot()
    if root.get("type") != "Collection" or root.find("Collection") is None:
        raise ValueError(f"{pvd} is not a PVD collection (VTKFile type='Collection')")
    out = ET.Element("VTKFile", type="Collection", version=root.get("version", "0.1"))
    collection = ET.SubElement(out, "Collection")
    for d in root.iter("DataSet"):
        if int(d.get("part", "0")) == ELEMENTS_PART:
            ET.SubElement(collection, "DataSet", timestep=d.get("timestep"), part="0", file=d.get("file"))
    if not len(collection):
        raise ValueError(f"{pvd} has no data set of part {ELEMENTS_PART} (the triangles)")
    path = os.path.splitext(pvd)[0] + SUFFIX
    ET.ElementTree(out).write(path, xml_declaration=True, encoding="utf-8")
    return path


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("pvd", help="the run's collection, written by fdem.output.ParaviewWriter")
    p.add_argument("--png", help="save a picture here instead of opening a window")
    p.add_argument("--time", type=float, help="the time to show [s] (default: the last step)")
    args = p.parse_args()
    from paraview import simple  # pvpython only

    reader = simple.PVDReader(FileName=element_collection(os.path.abspath(args.pvd)))
    view = simple.GetActiveViewOrCreate("RenderView")
    display = simple.Show(reader, view)
    simple.ColorBy(display, ("POINTS", VELOCITY, "Magnitude"))
    display.RescaleTransferFunctionToDataRangeOverTime()  # one scale for every step
    lut = simple.GetColorTransferFunction(VELOCITY)
    lut.ApplyPreset("Jet", True)
    display.SetScalarBarVisibility(view, True)
    bar = simple.GetScalarBar(lut, view)
    # A short title: ParaView cuts a long one at the window's edge (a vertical bar's title runs along it).
    bar.Title, bar.ComponentTitle = "speed [m/s]", ""
    bar.WindowLocation = "Upper Right Corner"  # ParaView >= 5.10's name ('UpperRightCorner' before)
    view.InteractionMode = "2D"
    scene = simple.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    if args.time is None:
        scene.GoToLast()  # the last step, without reading reader.TimestepValues (its type varies)
    else:
        scene.AnimationTime = float(args.time)
    view.ResetCamera()
    simple.GetActiveCamera().Zoom(0.7)  # margins: the colour bar at the right stays off the bodies
    if args.png:
        simple.SaveScreenshot(args.png, view, ImageResolution=[1600, 900])
        print(f"wrote {args.png}")
    else:
        simple.Interact(view)


if __name__ == "__main__":
    main()
