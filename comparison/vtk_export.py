"""`python3 -m comparison vtk RUN_DIR`: a run's snapshots as VTK PolyData for ParaView.

For each snapshot <t> (either engine: run output v1), RUN_DIR/vtk/ gets
- `<t>.grains.vtp`: one point per disc at its centre (z = 0) with point data `id`,
  `parent`, `generation`, `radius`, `velocity` (vx, vy, 0), `omega` and `stress` (the
  grain's 3x3 tensor, sxx sxy 0 / sxy syy 0 / 0 0 0; compression negative); a vertex
  cell per point, so Glyph (a sphere scaled by `radius`) or Point Gaussian shows discs;
- `<t>.contacts.vtp`: one line per contact carrying a normal force, centre to centre
  (centre to contact point for a wall), with cell data `fn`, `ft`, `normal`, `i`, `j`;
and `run.pvd` the time series of both (part 0 grains, part 1 contacts, timestep = the
snapshot's actual time), which ParaView opens as one item. Written with python3-vtk9's
vtkXMLPolyDataWriter (binary, zlib).
"""
import sys
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from .runio import RunFormatError, read_run


def _vtk():
    try:
        import vtk
        from vtk.util import numpy_support as ns
    except ImportError as e:
        raise SystemExit(f"comparison vtk: python3-vtk9 is missing ({e}): apt-get install "
                         f"python3-vtk9") from None
    return vtk, ns


def _array(ns, name, values, kind=None):
    a = ns.numpy_to_vtk(np.ascontiguousarray(values), deep=True, array_type=kind)
    a.SetName(name)
    return a


def grains_polydata(g):
    vtk, ns = _vtk()
    n = len(g)
    pts = vtk.vtkPoints()
    pts.SetData(_array(ns, "points", np.c_[g["x"], g["y"], np.zeros(n)]))
    verts = vtk.vtkCellArray()
    for k in range(n):
        verts.InsertNextCell(1)
        verts.InsertCellPoint(k)
    pd = vtk.vtkPolyData()
    pd.SetPoints(pts)
    pd.SetVerts(verts)
    z = np.zeros(n)
    stress = np.c_[g["sxx"], g["sxy"], z, g["sxy"], g["syy"], z, z, z, z].astype(float)
    pdat = pd.GetPointData()
    for name in ("id", "parent", "generation"):
        pdat.AddArray(_array(ns, name, g[name].to_numpy(np.int64), vtk.VTK_ID_TYPE))
    pdat.AddArray(_array(ns, "radius", g["radius"].to_numpy(float)))
    pdat.AddArray(_array(ns, "velocity", np.c_[g["vx"], g["vy"], z].astype(float)))
    pdat.AddArray(_array(ns, "omega", g["omega"].to_numpy(float)))
    pdat.AddArray(_array(ns, "stress", stress))
    pdat.SetActiveScalars("radius")
    return pd


def contacts_polydata(g, c):
    vtk, ns = _vtk()
    where = {int(i): (x, y) for i, x, y in zip(g["id"], g["x"], g["y"])}
    ends = []
    for i, j, x, y in zip(c["i"], c["j"], c["x"], c["y"]):
        a = where.get(int(i), (x, y))
        b = where.get(int(j), (x, y)) if j >= 0 else (x, y)
        ends += [(a[0], a[1], 0.0), (b[0], b[1], 0.0)]
    pts = vtk.vtkPoints()
    pts.SetData(_array(ns, "points", np.array(ends, dtype=float).reshape(-1, 3)))
    lines = vtk.vtkCellArray()
    for k in range(len(c)):
        lines.InsertNextCell(2)
        lines.InsertCellPoint(2 * k)
        lines.InsertCellPoint(2 * k + 1)
    pd = vtk.vtkPolyData()
    pd.SetPoints(pts)
    pd.SetLines(lines)
    cd = pd.GetCellData()
    cd.AddArray(_array(ns, "fn", c["fn"].to_numpy(float)))
    cd.AddArray(_array(ns, "ft", c["ft"].to_numpy(float)))
    cd.AddArray(_array(ns, "normal", np.c_[c["nx"], c["ny"], np.zeros(len(c))].astype(float)))
    for name in ("i", "j"):
        cd.AddArray(_array(ns, name, c[name].to_numpy(np.int64), vtk.VTK_ID_TYPE))
    cd.SetActiveScalars("fn")
    return pd


def _write(pd, path):
    vtk, _ = _vtk()
    w = vtk.vtkXMLPolyDataWriter()
    w.SetFileName(str(path))
    w.SetInputData(pd)
    w.SetDataModeToBinary()
    w.SetCompressorTypeToZLib()
    if w.Write() != 1:
        raise OSError(f"{path}: vtkXMLPolyDataWriter failed")


def export(run_dir, out=None):
    """Writes the .vtp files and run.pvd; returns the .pvd path."""
    run = read_run(run_dir)
    out = Path(out) if out else Path(run_dir) / "vtk"
    out.mkdir(parents=True, exist_ok=True)
    entries = []
    for snap in run.meta["snapshots"]:
        g, c = run.snapshots[snap["requested"]]
        stem = snap["file"]
        for part, (kind, pd) in enumerate((("grains", grains_polydata(g)),
                                           ("contacts", contacts_polydata(g, c)))):
            name = f"{stem}.{kind}.vtp"
            _write(pd, out / name)
            entries.append(f'    <DataSet timestep="{snap["time"]!r}" group="" part="{part}" '
                           f'file={quoteattr(name)}/>')
    pvd = out / "run.pvd"
    pvd.write_text('<?xml version="1.0"?>\n<VTKFile type="Collection" version="0.1">\n'
                   '  <Collection>\n' + "\n".join(entries) + "\n  </Collection>\n</VTKFile>\n")
    return pvd


def main(run_dir, out=None):
    try:
        pvd = export(run_dir, out)
    except RunFormatError as e:
        print(f"comparison vtk: {e}", file=sys.stderr)
        return 2
    n = len(read_run(run_dir, snapshots=False).meta["snapshots"])
    print(f"written: {pvd} ({n} snapshots, {2 * n} .vtp files)")
    return 0
