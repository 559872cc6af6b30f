"""Open a shell VTK series (DIR/vtk/PART_NNNN.vtk, PART the shell's name, default hemisphere) in ParaView headless, report every frame and
render the last one, warped by its displacement, to a PNG.

    xvfb-run -a -s "-screen 0 1280x1024x24" pvpython tools/paraview_series.py OUT/vtk shell.png [scale] [part]

(Debian's ParaView renders through X: without a display, under Xvfb as here; Mesa's llvmpipe is
enough). Not run by CI: ParaView is an optional
system package (Debian: `apt-get install paraview python3-paraview`). Exits 1 if a frame cannot be
read or lacks the shell's fields. spec/shell.md says what it checked.
"""
import glob
import os
import sys

from paraview.simple import *  # noqa: F403

vtk_dir, png = sys.argv[1], sys.argv[2]
scale = float(sys.argv[3]) if len(sys.argv) > 3 else 100.0
part = sys.argv[4] if len(sys.argv) > 4 else "hemisphere"
files = sorted(glob.glob(os.path.join(vtk_dir, f"{part}_*.vtk")))
if not files:
    sys.exit(f"no {part}_*.vtk in {vtk_dir}")
# The GUI groups hemisphere_0000.vtk, hemisphere_0001.vtk, ... into this one time-dependent reader.
# The view first: Debian's build fails to make its GL context current if the pipeline ran before.
view = GetActiveViewOrCreate("RenderView")
reader = LegacyVTKReader(FileNames=files)
times = list(reader.TimestepValues) if reader.TimestepValues else [0.0]
print(f"{len(files)} files, {len(times)} time steps")
need_point = {"displacement", "velocity"}
need_cell = {"membrane_stress_local"}
bad = 0
for k, t in enumerate(times):
    UpdatePipeline(time=t, proxy=reader)
    d = reader.GetDataInformation()
    pts = {k: reader.PointData[k].GetRange(-1) for k in reader.PointData.keys()}
    cls = {k: reader.CellData[k].GetRange(-1) for k in reader.CellData.keys()}
    umax = pts.get("displacement", (0.0, float("nan")))[1]
    vmax = pts.get("velocity", (0.0, float("nan")))[1]
    print(f"  frame {k:3d} t={t:g}: {d.GetNumberOfPoints()} points, {d.GetNumberOfCells()} cells, "
          f"|u| max {umax:.4e} m, |v| max {vmax:.3e} m/s, point fields {sorted(pts)}, cell fields {sorted(cls)}")
    if d.GetNumberOfCells() == 0 or not need_point <= set(pts) or not need_cell <= set(cls):
        bad += 1
view.ViewTime = times[-1]
warp = WarpByVector(Input=reader)
warp.Vectors = ["POINTS", "displacement"]
warp.ScaleFactor = scale
shown = Show(warp, view)
ColorBy(shown, ("POINTS", "displacement", "Magnitude"))
shown.RescaleTransferFunctionToDataRange(True)
shown.SetScalarBarVisibility(view, True)
bar = GetScalarBar(GetColorTransferFunction("displacement"), view)
bar.Title, bar.ComponentTitle = "|u| [m]", ""
bar.TitleFontSize, bar.LabelFontSize = 10, 10
bar.WindowLocation = "Lower Right Corner"
view.CameraPosition = [1.6, -1.6, 1.2]
view.CameraFocalPoint = [0.0, 0.0, 0.2]
view.CameraViewUp = [0.0, 0.0, 1.0]
view.ResetCamera()
Render(view)
SaveScreenshot(png, view, ImageResolution=[900, 700])
print(f"wrote {png} (last frame, displacement x {scale:g})", flush=True)
# os._exit: Debian's pvpython 5.11 crashes in its own teardown after sys.exit.
os._exit(1 if bad else 0)
