"""numpy round trips and zero-copy views."""

import gc

import numpy as np
import pytest

import sightline


def test_mesh_from_arrays_round_trip():
    cup = sightline.example_mesh("cup")
    v = np.array(cup.vertices)  # a copy, independent of the C++ mesh
    t = np.array(cup.triangles).astype(np.int64)
    mesh = sightline.Mesh(v, t)
    assert mesh.vertices.dtype == np.float64 and mesh.vertices.shape == v.shape
    assert mesh.triangles.dtype == np.uint32 and mesh.triangles.shape == t.shape
    np.testing.assert_array_equal(mesh.vertices, v)
    np.testing.assert_array_equal(mesh.triangles, t)
    assert mesh.units == "mm" and len(mesh) == len(t)


def test_mesh_file_round_trip(tmp_path):
    cup = sightline.example_mesh("cup")
    path = tmp_path / "cup.ply"
    cup.save(str(path))
    back = sightline.read_mesh(path)  # millimetres in the file -> metres
    assert back.units == "m"
    np.testing.assert_array_equal(back.triangles, cup.triangles)
    np.testing.assert_allclose(back.vertices * 1000, cup.vertices, rtol=0, atol=1e-9)
    assert back.stats["triangles"] == len(cup) and back.stats["format"] == "ply"
    fitted = sightline.read_mesh(path, fit="200mm")
    extent = fitted.vertices.max(axis=0) - fitted.vertices.min(axis=0)
    assert extent.max() == pytest.approx(0.2)


def test_prepare_from_arrays_equals_prepare_from_file(tmp_path):
    cup = sightline.example_mesh("cup")
    path = tmp_path / "cup.ply"
    cup.save(str(path))
    a = sightline.prepare(sightline.Mesh(cup.vertices, cup.triangles), delta="4mm")
    b = sightline.prepare(path, delta="4mm")
    np.testing.assert_array_equal(a.points, b.points)
    np.testing.assert_array_equal(a.normals, b.normals)
    # a read mesh is in metres and is not scaled again
    c = sightline.prepare(sightline.read_mesh(path), delta="4mm")
    np.testing.assert_allclose(c.points, b.points, atol=1e-12)


def test_points_are_views_without_copy(small_part):
    pts = small_part.points
    assert pts.shape == (len(small_part), 3) and pts.dtype == np.float64
    assert pts.__array_interface__["data"][0] == small_part._points_address()
    assert not pts.flags.writeable and not pts.flags.owndata
    np.testing.assert_allclose(np.linalg.norm(small_part.normals, axis=1), 1.0, atol=1e-9)
    with pytest.raises(ValueError):
        pts[0, 0] = 1.0


def test_views_keep_the_part_alive():
    part = sightline.prepare(sightline.example_mesh("sphere"), delta="5mm")
    pts = part.points
    expected = pts.copy()
    del part
    gc.collect()
    np.testing.assert_array_equal(pts, expected)  # the view still owns a reference


def test_part_mesh_shares_memory(small_part):
    m = small_part.mesh
    assert m.units == "m" and m.stats["triangles"] == len(m)
    assert np.shares_memory(m.vertices, small_part.mesh.vertices)


def test_visibility_is_scipy_csc_without_copy_of_indices(small_part):
    import scipy.sparse

    plan = sightline.plan(small_part, coverage=0, refine=0)
    a = plan.visibility
    assert scipy.sparse.isspmatrix_csc(a)
    assert a.shape == (len(small_part), len(plan.positions))
    assert a.indices.__array_interface__["data"][0] == plan._indices_address()
    np.testing.assert_array_equal(np.asarray(a.sum(axis=0)).ravel(), plan.visible_counts)
    # the simulation of the same poses gives the same matrix
    sim = small_part.simulate(plan.positions, plan.quaternions)
    assert (sim.visibility != a).nnz == 0
    np.testing.assert_array_equal(sim.visible_counts, plan.visible_counts)
    assert sim.visibility.indices.__array_interface__["data"][0] == sim._indices_address()
    assert np.linalg.norm(plan.quaternions, axis=1) == pytest.approx(1.0)
