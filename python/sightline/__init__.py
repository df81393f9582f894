"""Sightline from Python: view planning for robot-held 3-D scanners.

The same pipeline as the ``sightline`` command line, in one process::

    import sightline
    part = sightline.prepare(sightline.example_mesh("cup"), delta="3mm")
    plan = sightline.plan(part, coverage=0.9, seed=1)
    print(plan.auc, plan.selected, plan.tour_seconds)
    plan.save("plan.json")

Quantities: every length, angle and duration accepts either a number in SI units (metres,
radians, seconds) or a string with a unit as the command line takes it ("200mm", "70deg",
"10s"; a bare number inside a string is millimetres, degrees or seconds, as on the command line).

Arrays: ``Part.points`` / ``Part.normals`` / ``Mesh.vertices`` / ``Mesh.triangles`` are read-only
numpy views of the C++ arrays (no copy), and the visibility matrices are ``scipy.sparse``
CSC matrices whose row indices view the C++ array. Long calls release the GIL and can be stopped
with Ctrl-C (KeyboardInterrupt). Errors are ValueError (a setting), FileNotFoundError (a missing
file) or RuntimeError (anything else, e.g. "no plan: ..."), with the command line's messages.
Design notes: docs/python.md.
"""

from __future__ import annotations

import os as _os
from typing import Callable, Iterable, Optional, Union

from . import _sightline
from ._sightline import Mesh, Part, Plan, SimulationResult, parse_angle, parse_duration, parse_length

__all__ = [
    "Mesh",
    "Part",
    "Plan",
    "SimulationResult",
    "example_mesh",
    "parse_angle",
    "parse_duration",
    "parse_length",
    "plan",
    "prepare",
    "read_mesh",
    "render",
    "simulate",
    "view",
]
__version__ = _sightline.__version__

Quantity = Union[float, int, str]
Progress = Optional[Callable[[str], None]]

_PLAN = _sightline.plan_defaults()
_PART = _sightline.part_defaults()


def _quantity(flag: str, value: Quantity, parse: Callable[[str], float]) -> float:
    """A number (SI) or a string with a unit, parsed as the command line parses `flag`."""
    if isinstance(value, bool):
        raise ValueError(f"{flag} must be a number or a string with a unit, got {value!r}")
    if isinstance(value, str):
        try:
            return parse(value)
        except ValueError as e:  # named as the command line names it: "--fit '5parsecs': ..."
            raise ValueError(f"{flag} {e}") from None
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(
            f"{flag} must be a number or a string with a unit, got {value!r}"
        ) from None


def _length(flag: str, value: Quantity) -> float:
    return _quantity(flag, value, parse_length)


def _angle(flag: str, value: Quantity) -> float:
    return _quantity(flag, value, parse_angle)


def _duration(flag: str, value: Quantity) -> float:
    return _quantity(flag, value, parse_duration)


def _integer(flag: str, value) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        try:
            import numpy as _np

            if isinstance(value, _np.integer):
                return int(value)
        except ImportError:  # pragma: no cover
            pass
        raise ValueError(f"{flag} must be an integer, got {value!r}")
    return value


def _number(flag: str, value) -> float:
    if isinstance(value, bool):
        raise ValueError(f"{flag} must be a number, got {value!r}")
    try:
        return float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{flag} must be a number, got {value!r}") from None


def _face_ids(value) -> list:
    """--faces: None, or face ids (integers; numpy integers and arrays too)."""
    if value is None:
        return []
    if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
        raise ValueError(f"--faces must be a list of face ids (e.g. [3, 7]), got {value!r}")
    return [_integer("--faces", f) for f in value]


def _path(value) -> str:
    return _os.fspath(value)


def read_mesh(path, units: str = "mm", fit: Optional[Quantity] = None, orient: bool = False) -> Mesh:
    """Reads a mesh file (PLY, OBJ, STL, OFF; other formats through assimp), cleans it and scales
    it to metres, as ``sightline inspect`` does.

    Args:
        path: the mesh file.
        units: the file's units, "mm" (default) or "m".
        fit: None keeps the size; a length scales uniformly so the longest bounding-box side is
            it, centred at the origin (the benchmark convention), e.g. "200mm" or 0.2.
        orient: repair inconsistent triangle winding.

    Returns:
        A Mesh in metres (``units == "m"``) with ``stats`` (the plan document's mesh_stats).

    Raises:
        FileNotFoundError: "PATH: no such file".
        ValueError: a bad setting. RuntimeError: an empty, truncated or corrupt file.
    """
    fit_m = 0.0 if fit is None else _length("--fit", fit)
    return _sightline._read_mesh(_path(path), units, fit_m, bool(orient))


def example_mesh(shape: str = "cup") -> Mesh:
    """The command line's generated example parts ("cup", "sphere", "cavity-box", "deep-hole"), in
    millimetres, exactly as ``sightline example --shape SHAPE`` writes them."""
    return _sightline._example_mesh(shape)


def prepare(
    mesh: Union[Mesh, str, "_os.PathLike[str]"],
    delta: Quantity = "1mm",
    fit: Optional[Quantity] = None,
    units: Optional[str] = None,
    orient: bool = False,
    sensor: str = _PART["sensor"],
    theta_max: Quantity = "70deg",
    seed: int = 1,
    threads: int = 0,
    name: Optional[str] = None,
    progress: Progress = None,
    chordal: Optional[Quantity] = None,
    angular: Quantity = "10deg",
    faces: Optional[Iterable[int]] = None,
) -> Part:
    """Prepares a part: reads (or takes) the mesh, cleans and scales it, loads the sensor, samples
    the surface at `delta` and builds the ray caster, as ``sightline plan`` does first.

    Args:
        mesh: a mesh file path (PLY, OBJ, STL, OFF, ...; or a CAD file, .step .stp .iges .igs,
            tessellated with `chordal` and `angular`, units from the file), or a Mesh (e.g.
            ``sightline.Mesh(vertices, triangles)``).
        delta: --delta, the largest allowed point spacing ("1mm" or 0.001).
        fit: --fit; None keeps the size.
        units: --units of the coordinates, "mm" or "m"; None: "mm" for a file, the Mesh's own
            ``units`` for a Mesh (so a Mesh from read_mesh, in metres, is not scaled again).
        orient: --orient, repair inconsistent winding.
        sensor: --sensor, a preset ("gocator3520") or a sensor YAML file.
        theta_max: --theta-max, the largest incidence angle ("70deg" or radians).
        seed: --seed of the surface sampling.
        threads: --threads (0 = all cores); never changes the result.
        name: the name that stands for the file in messages and plan.json (a Mesh only;
            default the Mesh's name).
        progress: optional callable receiving one-line progress messages (on this thread).
        chordal: --chordal, CAD tessellation: the largest facet-to-surface distance at the
            part's final size ("0.1mm" or 1e-4); None: delta / 10.
        angular: --angular, CAD tessellation: the largest angle between neighbouring facets.
        faces: --faces, the target faces (ids as ``Part.faces`` and ``sightline inspect`` list
            them, e.g. [3, 7]): only their points are planned for, the other faces still
            occlude; None or [] = every face.

    Returns:
        A Part (``Part.faces``: per face its area, triangles and points; ``Part.point_faces``:
        the face of every point; ``Part.cad``: how a CAD file was read). Raises ValueError,
        FileNotFoundError or RuntimeError with the command line's message; KeyboardInterrupt
        when interrupted.
    """
    settings = {
        "units": units if units is not None else (mesh.units if isinstance(mesh, Mesh) else "mm"),
        "fit": 0.0 if fit is None else _length("--fit", fit),
        "orient": bool(orient),
        "sensor": _path(sensor),
        "delta": _length("--delta", delta),
        "theta_max": _angle("--theta-max", theta_max),
        "seed": _integer("--seed", seed),
        "threads": _integer("--threads", threads),
        "chordal": 0.0 if chordal is None else _length("--chordal", chordal),
        "angular": _angle("--angular", angular),
        "faces": _face_ids(faces),
    }
    if isinstance(mesh, Mesh):
        return _sightline._prepare_mesh(mesh, settings, name if name else mesh.name, progress)
    if name is not None:
        raise ValueError("name= is only for a Mesh; a file's name is its path")
    return _sightline._prepare_path(_path(mesh), settings, progress)


def view(plan_json, output, progress: Progress = None) -> dict:
    """Write the self-contained 3-D viewer (one HTML file) of a saved plan.json, as
    `sightline view PLAN.json -o OUTPUT` does: the part is prepared again from the mesh the plan
    names (a changed or missing mesh raises ValueError / FileNotFoundError with the CLI's message).
    Returns the figures: coverage, never_measurable_fraction, never_measurable_area_m2."""
    return _sightline._view(_path(plan_json), _path(output), progress)


def render(plan_json, output, size=(1600, 1200), camera: str = "iso", threads: int = 0,
           progress: Progress = None) -> None:
    """Write a ray-traced PNG picture of a saved plan.json, as `sightline render` does.
    size: (width, height) in pixels; camera: iso, front, top, bottom or view:N."""
    width, height = size
    _sightline._render(_path(plan_json), _path(output), _integer("--size", width),
                       _integer("--size", height), str(camera), _integer("--threads", threads),
                       progress)


def simulate(part: Part, positions, quaternions, threads: int = 0, progress: Progress = None) -> SimulationResult:
    """Dense simulation of scanner poses against the part's points, as ``sightline simulate``.

    Args:
        part: a prepared Part.
        positions: (n, 3) scanner positions in metres (part frame).
        quaternions: (n, 4) scanner orientations (x, y, z, w), as in plan.json.
        threads: 0 = all cores; never changes the result.
        progress: optional callable receiving progress messages.

    Returns:
        A SimulationResult: ``visibility`` (points x views scipy.sparse CSC), ``visible_counts``.
    """
    if not isinstance(part, Part):
        raise TypeError("simulate() needs a Part (sightline.prepare)")
    import numpy as np

    return part._simulate(np.asarray(positions, dtype=np.float64),
                          np.asarray(quaternions, dtype=np.float64),
                          _integer("--threads", threads), progress)


def plan(
    part: Part,
    method: str = _PLAN["method"],
    coverage: float = _PLAN["coverage"],
    cell: Optional[str] = None,
    seed: int = 1,
    threads: int = 0,
    progress: Progress = None,
    output=None,
    *,
    kappa: float = _PLAN["kappa"],
    min_cov: float = _PLAN["min_cov"],
    delta_d: Quantity = _PLAN["delta_d"],
    delta_beta: Quantity = _PLAN["delta_beta"],
    refine: int = _PLAN["refine"],
    refine_starts: int = _PLAN["refine_starts"],
    race_rounds: int = _PLAN["race_rounds"],
    climb: int = _PLAN["climb"],
    refine_sample: float = _PLAN["refine_sample"],
    refine_sample_cap: int = _PLAN["refine_sample_cap"],
    depth_shift: Quantity = _PLAN["depth_shift"],
    refine_shift: Quantity = _PLAN["refine_shift"],
    refine_tilt: Quantity = _PLAN["refine_tilt"],
    eval_views: int = _PLAN["eval_views"],
    scp_rounds: int = _PLAN["scp_rounds"],
    bound_nodes: int = _PLAN["bound_nodes"],
    scp_time: Quantity = _PLAN["scp_time"],
    tour_rounds: int = _PLAN["tour_rounds"],
    tour_time: Quantity = _PLAN["tour_time"],
    certify: bool = False,
    certify_time: Quantity = _PLAN["certify_time"],
    certify_method: str = _PLAN["certify_method"],
    capture_time: Quantity = _PLAN["capture_time"],
    path_iterations: int = _PLAN["path_iterations"],
    path_time: Quantity = _PLAN["path_time"],
) -> Plan:
    """Plans the part's viewpoints, as ``sightline plan`` does (the same library call, so the same
    seed and options give the same plan.json).

    Every keyword is the command-line option of the same name (underscores for dashes); lengths,
    angles and durations take SI numbers or strings with units ("80mm", "15deg", "10s").

    Args:
        part: a prepared Part (sightline.prepare).
        method: --method: "sparse", "offset-dof" or "potential-field".
        coverage: --coverage, eta_vis of the set cover; 0 skips selection and tour.
        cell: --cell: None, a bundled cell ("abb-dual", "single-turntable") or a cell YAML.
        seed: --seed of every randomized step.
        threads: --threads (0 = all cores); never changes the result.
        progress: optional callable receiving one-line progress messages (on this thread).
        output: optional plan.json path written when the plan is done (the folder is checked
            before any work, as the command line does; nothing is written when interrupted).
        kappa: --kappa (0 = 0.25, or 0.2 with a cell). min_cov: --min-cov (0 = 15, or 35).
        delta_d, delta_beta: --delta-d, --delta-beta (0 = eq. 3, min FOV / 4).
        refine, refine_starts, race_rounds, climb, refine_sample, refine_sample_cap: the greedy
            refinement (refine=0: the paper's method).
        depth_shift, refine_shift, refine_tilt: refinement steps.
        eval_views: --eval-views, the length of the coverage curve.
        scp_rounds, bound_nodes, scp_time: the set cover's stop rules and safety cap.
        tour_rounds, tour_time: the tour's stop rule and safety cap.
        certify, certify_time, certify_method: also solve the set cover exactly.
        capture_time, path_iterations, path_time: the cell's cycle time and RRT-Connect budgets.

    Returns:
        A Plan. Raises ValueError (a setting, with the command line's message),
        FileNotFoundError, RuntimeError ("PART: no plan: ...") or KeyboardInterrupt.
    """
    if not isinstance(part, Part):
        raise TypeError("plan() needs a Part (sightline.prepare)")
    settings = {
        "method": method,
        "kappa": _number("--kappa", kappa),
        "min_cov": _number("--min-cov", min_cov),
        "delta_d": _length("--delta-d", delta_d),
        "delta_beta": _angle("--delta-beta", delta_beta),
        "refine": _integer("--refine", refine),
        "refine_starts": _integer("--refine-starts", refine_starts),
        "race_rounds": _integer("--race-rounds", race_rounds),
        "climb": _integer("--climb", climb),
        "refine_sample": _number("--refine-sample", refine_sample),
        "refine_sample_cap": _integer("--refine-sample-cap", refine_sample_cap),
        "depth_shift": _length("--depth-shift", depth_shift),
        "refine_shift": _length("--refine-shift", refine_shift),
        "refine_tilt": _angle("--refine-tilt", refine_tilt),
        "eval_views": _integer("--eval-views", eval_views),
        "coverage": _number("--coverage", coverage),
        "scp_rounds": _integer("--scp-rounds", scp_rounds),
        "bound_nodes": _integer("--bound-nodes", bound_nodes),
        "scp_time": _duration("--scp-time", scp_time),
        "tour_rounds": _integer("--tour-rounds", tour_rounds),
        "tour_time": _duration("--tour-time", tour_time),
        "certify": bool(certify),
        "certify_time": _duration("--certify-time", certify_time),
        "certify_method": certify_method,
        "cell": "" if cell is None else _path(cell),
        "capture_time": _duration("--capture-time", capture_time),
        "path_iterations": _integer("--path-iterations", path_iterations),
        "path_time": _duration("--path-time", path_time),
        "seed": _integer("--seed", seed),
        "threads": _integer("--threads", threads),
    }
    return _sightline._plan(part, settings, progress, "" if output is None else _path(output))


def _part_simulate(self: Part, positions, quaternions, threads: int = 0, progress: Progress = None) -> SimulationResult:
    """Dense simulation of scanner poses (positions (n, 3) m, quaternions (n, 4) x, y, z, w)
    against the part's points; see sightline.simulate."""
    return simulate(self, positions, quaternions, threads, progress)


def _plan_dict(self: Plan):
    import json

    cached = getattr(self, "_document_cache", None)
    if cached is None:
        cached = json.loads(self.document())
        try:
            self._document_cache = cached
        except AttributeError:  # pragma: no cover (pybind11 classes without a __dict__)
            pass
    return cached


def _plan_cover(self: Plan) -> Optional[dict]:
    """The set cover as plan.json reports it (count, coverage, stop, optimal, lower_bound, ...,
    and the selected views), or None with coverage=0."""
    doc = _plan_dict(self)
    if "cell" in doc:
        return doc["cell"]["selected"]
    return doc.get("selected")


def _plan_tour(self: Plan) -> Optional[dict]:
    """The tour as plan.json reports it (order, seconds, leg_seconds, stop, ...), or None."""
    doc = _plan_dict(self)
    if "cell" in doc:
        return doc["cell"]["tour"]
    return doc.get("tour")


def _plan_cell(self: Plan) -> Optional[dict]:
    """The cell object of plan.json (reachability, configurations, legs with waypoints, cycle
    time), or None without a cell."""
    return _plan_dict(self).get("cell")


def _plan_faces(self: Plan) -> list:
    """Per face of a CAD part, as plan.json's input.faces: id, surface, area_m2, mesh_area_m2,
    triangles, points, target, solid, and covered / coverage by the selected views (None for a
    face outside faces=, or without a selection); [] for a mesh without faces."""
    return _plan_dict(self)["input"].get("faces", [])


Part.simulate = _part_simulate
Plan.faces = property(_plan_faces)
Plan.cover = property(_plan_cover)
Plan.tour = property(_plan_tour)
Plan.cell = property(_plan_cell)
