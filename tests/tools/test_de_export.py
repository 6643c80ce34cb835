"""de-export: centre lines and tubelet surfaces as VTK PolyData, read back with VTK itself (the
pip package, tests only): counts of points, cells and arrays, and values checked against the
built-in scenes' geometry (the helix's centre line, the torus's round tube of radius 3)."""
import math

import numpy as np
import pytest
import vtk  # the pip package, installed by deploy/setup.sh for the tests
from vtk.util.numpy_support import vtk_to_numpy


def read(path):
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    assert reader.GetErrorCode() == 0
    return reader.GetOutput()


def arrays(data):
    return {data.GetArrayName(i): vtk_to_numpy(data.GetArray(i)) for i in range(data.GetNumberOfArrays())}


def make(run, tmp_path, scene):
    dee = tmp_path / f"{scene}.dee"
    assert run("de-scene", "make", scene, "-o", dee).returncode == 0
    return dee


def test_centre_lines_carry_every_sample(run, tmp_path):
    dee = make(run, tmp_path, "helix")
    out = tmp_path / "helix.vtp"
    res = run("de-export", dee, "-o", out)
    assert res.returncode == 0, res.stderr
    poly = read(out)
    assert poly.GetNumberOfPoints() == 61 and poly.GetNumberOfLines() == 1 and poly.GetNumberOfPolys() == 0
    p = vtk_to_numpy(poly.GetPoints().GetData())
    a = arrays(poly.GetPointData())
    assert set(a) == {"r1", "r2", "q1", "q2", "sigma", "phi", "element_id"}
    # The helix of the built-in scene: radius 12, 3 turns of pitch 10, radii 2.5 and 1 (the .dee
    # file holds single precision).
    u = np.arange(61) / 60
    np.testing.assert_allclose(np.hypot(p[:, 0], p[:, 1]), 12, rtol=1e-6)
    np.testing.assert_allclose(p[:, 2], 30 * u, atol=1e-5)
    np.testing.assert_allclose(np.cos(np.arctan2(p[:, 1], p[:, 0]) - 2 * math.pi * 3 * u), 1, atol=1e-9)
    np.testing.assert_allclose(a["r1"], 2.5, rtol=1e-6)
    np.testing.assert_allclose(a["r2"], 1.0, rtol=1e-6)
    assert a["q1"].shape == (61, 3) and a["q2"].shape == (61, 3)
    np.testing.assert_allclose(np.linalg.norm(a["q1"], axis=1), 1, atol=1e-6)
    np.testing.assert_allclose(np.einsum("ij,ij->i", a["q1"], a["q2"]), 0, atol=1e-6)
    tangents = np.diff(p, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1)[:, None]
    np.testing.assert_allclose(np.einsum("ij,ij->i", a["q1"][:-1], tangents), 0, atol=1e-5)
    assert a["sigma"][0] == 0 and a["sigma"][-1] == 1 and np.all(np.diff(a["sigma"]) >= 0)
    assert np.all(a["element_id"] == 1)
    assert vtk_to_numpy(poly.GetCellData().GetArray("element_id")).tolist() == [1]


def test_selected_elements_of_a_population(run, tmp_path):
    dee = make(run, tmp_path, "population")
    out = tmp_path / "some.vtp"
    res = run("de-export", dee, "-o", out, "--elements", "1003,1017,1042")
    assert res.returncode == 0, res.stderr
    poly = read(out)
    assert poly.GetNumberOfLines() == 3
    assert vtk_to_numpy(poly.GetCellData().GetArray("element_id")).tolist() == [1003, 1017, 1042]
    ids = vtk_to_numpy(poly.GetPointData().GetArray("element_id"))
    assert sorted(set(ids.tolist())) == [1003, 1017, 1042] and len(ids) == poly.GetNumberOfPoints()


def test_surfaces_of_the_torus_are_its_round_tube(run, tmp_path):
    dee = make(run, tmp_path, "torus")
    lines, surface = tmp_path / "torus.vtp", tmp_path / "torus-surface.vtp"
    res = run("de-export", dee, "-o", lines, "--surfaces", surface, "--ring-points", 24, "--rings", 3)
    assert res.returncode == 0, res.stderr
    tubelets = int(run("de-scene", "inspect", dee).stdout.split(" samples, ")[1].split(" tubelets")[0])
    poly = read(surface)
    # Two triangles for each of 24 quads between each pair of the 3 rings, and a cap polygon at
    # each closed element end.
    assert poly.GetNumberOfPolys() == tubelets * 2 * 24 * 2 + 2
    assert poly.GetNumberOfPoints() == tubelets * 3 * 24
    cells = arrays(poly.GetCellData())
    assert set(cells) == {"element_id", "segment"} and np.all(cells["element_id"] == 1)
    assert cells["segment"].min() == 0 and cells["segment"].max() == 47
    # Every surface point lies 3 from the centre line (its polyline), a little more only beyond
    # a segment's end on the outer side of a bend, where the mitre plane is. The element's two
    # flat ends meet where the loop closes, so their rings (the first and the last 24 points)
    # come nearer the other end's segment. Each tubelet reaches a hair (10⁻⁶ of its magnitudes,
    # kJoinOverlap) past its joint planes, into its neighbour: points there lie just inside 3.
    centre = vtk_to_numpy(read(lines).GetPoints().GetData())
    pts = vtk_to_numpy(poly.GetPoints().GetData())[24:-24]
    a, b = centre[:-1], centre[1:]
    ab = b - a
    t = np.clip(np.einsum("pkj,kj->pk", pts[:, None, :] - a[None], ab) / np.einsum("kj,kj->k", ab, ab), 0, 1)
    nearest = np.linalg.norm(pts[:, None, :] - (a[None] + t[..., None] * ab[None]), axis=2).min(axis=1)
    assert nearest.min() > 3 - 1e-4 and nearest.max() < 3.02, (nearest.min(), nearest.max())


def test_bad_arguments_and_files(run, tmp_path):
    dee = make(run, tmp_path, "helix")
    assert run("de-export", dee, "-o", tmp_path / "x.vtp", "--elements", "99").returncode == 2
    assert run("de-export", dee, "-o", tmp_path / "x.vtp", "--ring-points", 2, "--surfaces", tmp_path / "s.vtp").returncode == 2
    truncated = tmp_path / "truncated.dee"
    truncated.write_bytes(dee.read_bytes()[:100])
    res = run("de-export", truncated, "-o", tmp_path / "t.vtp")
    assert res.returncode == 1 and "truncated.dee" in res.stderr
    assert not (tmp_path / "t.vtp").exists()
    assert not (tmp_path / "x.vtp").exists()


def test_outputs_never_overwrite_the_input_or_each_other(run, tmp_path):
    """-o equal to the input replaced the .dee file and exited 0; -o X --surfaces X wrote one
    output over the other."""
    dee = make(run, tmp_path, "helix")
    before = dee.read_bytes()
    for args in (["-o", dee], ["-o", tmp_path / "." / dee.name], ["-o", tmp_path / "l.vtp", "--surfaces", dee],
                 ["-o", tmp_path / "l.vtp", "--surfaces", tmp_path / "l.vtp"]):
        res = run("de-export", dee, *args)
        assert res.returncode == 2 and "name the same file" in res.stderr, (args, res.stderr)
    assert dee.read_bytes() == before and not (tmp_path / "l.vtp").exists()
    # A hard link is the same file too.
    link = tmp_path / "link.dee"
    link.hardlink_to(dee)
    res = run("de-export", dee, "-o", link)
    assert res.returncode == 2 and dee.read_bytes() == before


@pytest.mark.parametrize("ids", ["-1", "1.5", "x", "", "1,", "+1", "99999999999999999999"])
def test_element_ids_are_decimal_integers(run, tmp_path, ids):
    """--elements -1 became 2^64 - 1."""
    dee = make(run, tmp_path, "helix")
    res = run("de-export", dee, "-o", tmp_path / "x.vtp", "--elements", ids)
    assert res.returncode == 2 and "not an element id" in res.stderr, res.stderr
    assert not (tmp_path / "x.vtp").exists()
