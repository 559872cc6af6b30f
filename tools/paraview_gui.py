"""Open the pressurised hemisphere's VTK series in the ParaView GUI itself (not pvpython), as a user
would with File > Open on the grouped `hemisphere_..vtk` (the shell part's name; PART= another), render the last frame warped by its
displacement and save a screenshot of the GUI's render view:

    porous-fsi run fixtures/scenes/hemisphere_pressure.toml --out OUT
    Xvfb :77 -screen 0 1280x1024x24 &
    DISPLAY=:77 paraview --dr --script=tools/paraview_gui.py --exit    # VTK_DIR=OUT/vtk PNG=gui.png

`--dr` skips the saved settings and the welcome dialog (without it the GUI waits at a modal dialog
under Xvfb). Not run by CI: ParaView is an optional system package.
"""
import glob
import os

from paraview.simple import *  # noqa: F403

vtk_dir = os.environ.get("VTK_DIR", "OUT/vtk")
png = os.environ.get("PNG", "hemisphere_gui.png")
part = os.environ.get("PART", "hemisphere")
files = sorted(glob.glob(os.path.join(vtk_dir, f"{part}_*.vtk")))
src = OpenDataFile(files)
Show(src)
print("GUI source:", src.GetXMLName(), "time steps:", len(src.TimestepValues))
view = GetActiveViewOrCreate("RenderView")
scene = GetAnimationScene()
scene.UpdateAnimationUsingDataTimeSteps()
scene.AnimationTime = src.TimestepValues[-1]
warp = WarpByVector(Input=src)
warp.Vectors = ["POINTS", "displacement"]
warp.ScaleFactor = 100.0
shown = Show(warp, view)
ColorBy(shown, ("POINTS", "displacement", "Magnitude"))
shown.RescaleTransferFunctionToDataRange(True)
shown.SetScalarBarVisibility(view, True)
view.ResetCamera()
Render()
SaveScreenshot(png, view, ImageResolution=[1000, 800])
print("saved", png)
