"""CAD parts (STEP) from Python: the tessellation options chordal and angular, faces= restricting
planning, and the per-face figures, against the command line and the part's analytic geometry
(the example bored box: 160 x 120 x 80 mm, a 50 mm bore along z)."""

import json
import math

import numpy as np
import pytest

import sightline
from test_errors import cli_message
from test_plan import cli_plan, strip_run_dependent

SIZE = (0.16, 0.12, 0.08)
BORE_R = 0.025


def exact_areas():
    x, y, z = SIZE
    hole = math.pi * BORE_R**2
    return sorted([y * z, y * z, x * z, x * z, x * y - hole, x * y - hole,
                   2 * math.pi * BORE_R * z])


def bore_id(part):
    bores = [f["id"] for f in part.faces if f["surface"] == "cylinder"]
    assert len(bores) == 1, part.faces
    return bores[0]


def test_faces_points_and_cad_input(bored_step):
    part = sightline.prepare(bored_step, delta="4mm", seed=3)
    assert part.cad["format"] == "step"
    assert part.cad["file_unit"] == "millimetre"
    assert part.cad["dropped_faces"] == 0
    assert part.warnings == []  # a closed solid: nothing dropped or repaired
    assert part.cad["chordal_m"] == pytest.approx(4e-4)  # default: delta / 10
    assert part.cad["angular_deg"] == pytest.approx(10)
    faces = part.faces
    assert [f["id"] for f in faces] == list(range(7))
    np.testing.assert_allclose(sorted(f["area_m2"] for f in faces), exact_areas(), rtol=1e-9)
    assert sorted(f["surface"] for f in faces) == ["cylinder"] + ["plane"] * 6
    assert all(f["target"] and f["triangles"] > 0 for f in faces)
    # the face of every point, and the per-face counts are those of the points
    pf = part.point_faces
    assert pf.dtype == np.uint32 and len(pf) == len(part) and not pf.flags.writeable
    np.testing.assert_array_equal(np.bincount(pf, minlength=7), [f["points"] for f in faces])
    # points follow the areas (Poisson-disk sampling at one spacing)
    density = np.array([f["points"] / f["mesh_area_m2"] for f in faces])
    assert density.max() / density.min() < 1.25, density


def test_faces_restrict_planning_as_the_command_line_does(cli, bored_step, tmp_path):
    whole = sightline.prepare(bored_step, delta="4mm", seed=3)
    bore = bore_id(whole)
    part = sightline.prepare(bored_step, delta="4mm", seed=3, faces=[bore])
    # only the bore's points are targets: the same points the whole part has on it
    assert len(part) == whole.faces[bore]["points"]
    assert set(part.point_faces.tolist()) == {bore}
    assert [f["target"] for f in part.faces] == [f["id"] == bore for f in part.faces]
    # the other faces keep their triangles (they occlude) and report their points
    assert [f["triangles"] for f in part.faces] == [f["triangles"] for f in whole.faces]
    assert [f["points"] for f in part.faces] == [f["points"] for f in whole.faces]

    plan = sightline.plan(part, seed=3, refine=0, coverage=0.9, threads=1)
    faces = plan.faces
    assert faces[bore]["points"] == len(part)
    assert faces[bore]["covered"] == round(faces[bore]["coverage"] * len(part))
    py_doc = json.loads(plan.document())
    # the set cover's target is met on the bore's points alone
    assert py_doc["status"]["target_met"]
    assert faces[bore]["coverage"] >= 0.9
    assert all(f["coverage"] is None for f in faces if f["id"] != bore)

    # the same plan as `sightline plan --faces`
    doc = cli_plan(cli, bored_step, str(tmp_path / "cli.json"), "--delta", "4mm", "--seed", "3",
                   "--faces", str(bore), "--refine", "0", "--coverage", "0.9", "--threads", "2")
    assert doc["input"]["settings"]["faces"] == [bore]
    for d in (py_doc, doc):  # wall-clock times of the CAD reading
        for key in ("read_seconds", "tessellation_seconds"):
            del d["input"]["cad"][key]
    assert strip_run_dependent(py_doc) == strip_run_dependent(doc)


def test_chordal_and_angular_set_the_tessellation(bored_step):
    def bore_triangles(part):
        return part.faces[bore_id(part)]["triangles"]

    fine = sightline.prepare(bored_step, delta="8mm", chordal="0.01mm")
    coarse = sightline.prepare(bored_step, delta="8mm", chordal=1e-3)
    assert fine.cad["chordal_m"] == pytest.approx(1e-5)
    assert coarse.cad["chordal_m"] == pytest.approx(1e-3)
    # a finer chordal deviation: more triangles, a tessellated area closer to the exact one
    assert len(fine.mesh) > len(coarse.mesh)
    assert bore_triangles(fine) > bore_triangles(coarse)
    exact = sum(exact_areas())
    assert abs(fine.mesh.area - exact) < abs(coarse.mesh.area - exact)

    # At 1 mm chordal the bore (r = 25 mm) needs 2 acos(1 - 1/25) = 32.5 deg steps: the angular
    # deviation decides. At 5 deg: at least 72 segments around, two triangles each.
    steep = sightline.prepare(bored_step, delta="8mm", chordal="1mm", angular="5deg")
    flat = sightline.prepare(bored_step, delta="8mm", chordal="1mm", angular=math.radians(30))
    assert steep.cad["angular_deg"] == pytest.approx(5)
    assert bore_triangles(steep) >= 2 * 72
    assert bore_triangles(flat) < bore_triangles(steep)
    assert bore_triangles(flat) >= 2 * 12


@pytest.mark.parametrize(
    "cli_args, kwargs",
    [
        (["--chordal", "-1mm"], {"chordal": "-1mm"}),
        (["--chordal", "abc"], {"chordal": "abc"}),
        (["--angular", "100deg"], {"angular": "100deg"}),
        (["--angular", "0deg"], {"angular": 0}),
        (["--faces", "99"], {"faces": [99]}),
    ],
)
def test_bad_cad_settings(cli, bored_step, cli_args, kwargs):
    with pytest.raises(ValueError) as e:
        sightline.prepare(bored_step, delta="4mm", **kwargs)
    assert str(e.value) == cli_message(cli, bored_step, "--delta", "4mm", *cli_args)


def test_bad_face_ids(cli, bored_step, cup_ply):
    with pytest.raises(ValueError, match="--faces takes face ids >= 0"):
        sightline.prepare(bored_step, delta="4mm", faces=[-1])
    with pytest.raises(ValueError, match="--faces must be a list of face ids"):
        sightline.prepare(bored_step, delta="4mm", faces="6")
    with pytest.raises(ValueError, match="--faces must be an integer"):
        sightline.prepare(bored_step, delta="4mm", faces=[1.5])
    # a mesh has no faces to choose from
    with pytest.raises(ValueError) as e:
        sightline.prepare(cup_ply, delta="3mm", faces=[0])
    assert str(e.value) == cli_message(cli, cup_ply, "--delta", "3mm", "--faces", "0")
    assert "--faces needs a part with faces" in str(e.value)


def test_a_mesh_part_has_no_faces(small_part):
    assert small_part.faces == []
    assert small_part.cad is None
    assert len(small_part.point_faces) == 0
