"""`comparison vtk RUN_DIR`: ParaView's reader (vtkXMLPolyDataReader) reads back what the
snapshots hold, in either engine's run."""
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from comparison.runio import read_run
from robust_helpers import ENGINES, PYTHON, REPO, run

vtk = pytest.importorskip("vtk")
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402


def _read(path):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(str(path))
    r.Update()
    return r.GetOutput()


@pytest.mark.parametrize("engine", ENGINES)
def test_vtk_files_read_back_with_the_snapshots_values(engine, tmp_path):
    out = tmp_path / "r"
    r = run(engine, out, ["duration=5e-4", "snapshot_times=[0.0,0.0005]"])
    assert r.returncode == 0, r.stderr
    p = subprocess.run([PYTHON, "-m", "comparison", "vtk", str(out)], cwd=REPO,
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    runv = read_run(out)
    pvd = ET.parse(out / "vtk" / "run.pvd").getroot()
    sets = pvd.findall("./Collection/DataSet")
    assert len(sets) == 2 * len(runv.meta["snapshots"])
    for snap in runv.meta["snapshots"]:
        g, c = runv.snapshots[snap["requested"]]
        mine = [d for d in sets if float(d.get("timestep")) == snap["time"]]
        assert sorted(d.get("part") for d in mine) == ["0", "1"]
        gp = _read(out / "vtk" / f"{snap['file']}.grains.vtp")
        assert gp.GetNumberOfPoints() == len(g) and gp.GetNumberOfVerts() == len(g)
        pd = gp.GetPointData()
        np.testing.assert_array_equal(vtk_to_numpy(pd.GetArray("radius")), g["radius"])
        np.testing.assert_array_equal(vtk_to_numpy(pd.GetArray("id")), g["id"])
        np.testing.assert_array_equal(vtk_to_numpy(gp.GetPoints().GetData())[:, 0], g["x"])
        s = vtk_to_numpy(pd.GetArray("stress"))
        np.testing.assert_array_equal(s[:, 0], g["sxx"])
        np.testing.assert_array_equal(s[:, 4], g["syy"])
        np.testing.assert_array_equal(s[:, 1], g["sxy"])
        np.testing.assert_array_equal(vtk_to_numpy(pd.GetArray("velocity"))[:, 1], g["vy"])
        cp = _read(out / "vtk" / f"{snap['file']}.contacts.vtp")
        assert cp.GetNumberOfLines() == len(c) > 0
        np.testing.assert_array_equal(vtk_to_numpy(cp.GetCellData().GetArray("fn")), c["fn"])
    if engine == "reference":   # the folder with its vtk/ is still a run: a re-run replaces it
        assert run(engine, out, ["duration=5e-4", "snapshot_times=[]"]).returncode == 0
        assert not (out / "vtk").exists()
