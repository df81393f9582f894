"""Type stubs of the sightline package (the C++ classes come from sightline._sightline)."""

import os
from typing import Any, Callable, Iterable, List, Optional, Union

import numpy as np
import numpy.typing as npt
import scipy.sparse

Quantity = Union[float, int, str]
Progress = Optional[Callable[[str], None]]
PathLike = Union[str, os.PathLike[str]]

__version__: str

def parse_length(text: str) -> float:
    """'200mm', '0.2 m' -> metres; a bare number in the text is millimetres."""

def parse_angle(text: str) -> float:
    """'70deg', '1.2rad' -> radians; a bare number in the text is degrees."""

def parse_duration(text: str) -> float:
    """'10s', '500ms', '2min' -> seconds."""

class Mesh:
    """A triangle mesh; vertices and triangles are read-only views of the C++ arrays."""

    def __init__(
        self, vertices: npt.ArrayLike, triangles: npt.ArrayLike, units: str = "mm"
    ) -> None:
        """From (n, 3) float vertices in `units` and (m, 3) integer triangles (0-based)."""
    @property
    def vertices(self) -> npt.NDArray[np.float64]:
        """(n, 3) read-only view, in `units`."""
    @property
    def triangles(self) -> npt.NDArray[np.uint32]:
        """(m, 3) read-only view of vertex indices."""
    @property
    def stats(self) -> Optional[dict]:
        """Mesh statistics when read from a file or taken from a part."""
    @property
    def units(self) -> str:
        """'mm' or 'm'."""
    @property
    def name(self) -> str:
        """The file it was read from, or 'mesh'."""
    @property
    def area(self) -> float:
        """Surface area in squared `units`."""
    def save(self, path: str) -> None:
        """Writes binary PLY (atomically)."""
    def __len__(self) -> int: ...

class SimulationResult:
    """Dense simulation of scanner poses."""

    @property
    def visibility(self) -> scipy.sparse.csc_matrix:
        """Points x views, bool; indices view the C++ array."""
    @property
    def visible_counts(self) -> npt.NDArray[np.int64]:
        """Points measured per view."""
    @property
    def coverage(self) -> float:
        """Union coverage of the views."""
    @property
    def rays_cast(self) -> int: ...
    @property
    def candidates(self) -> int: ...
    @property
    def seconds(self) -> float: ...

class Part:
    """A prepared part (sightline.prepare); points and normals are zero-copy views."""

    @property
    def points(self) -> npt.NDArray[np.float64]:
        """(n, 3) surface points, metres (read-only view)."""
    @property
    def normals(self) -> npt.NDArray[np.float64]:
        """(n, 3) unit normals (read-only view)."""
    @property
    def point_triangles(self) -> npt.NDArray[np.uint32]:
        """(n,) the triangle of each point."""
    @property
    def mesh(self) -> Mesh:
        """The cleaned, scaled mesh (metres), sharing the part's memory."""
    @property
    def name(self) -> str: ...
    @property
    def scanner(self) -> str:
        """The sensor's name."""
    @property
    def delta(self) -> float:
        """delta_max, m."""
    @property
    def theta_max(self) -> float:
        """theta_max, rad."""
    @property
    def sampling_seconds(self) -> float: ...
    @property
    def mesh_stats(self) -> dict: ...
    @property
    def faces(self) -> List[dict]:
        """Per CAD face: id, surface, area_m2, mesh_area_m2, triangles, points, target, solid."""
    @property
    def point_faces(self) -> npt.NDArray[np.uint32]:
        """(n,) read-only view: the face of each point."""
    @property
    def cad(self) -> Optional[dict]:
        """How the CAD file was read (plan.json input.cad), or None for a mesh."""
    @property
    def warnings(self) -> List[str]: ...
    def view(plan_json: str | os.PathLike, output: str | os.PathLike,
         progress: Progress = ...) -> dict:
    """Write the self-contained 3-D viewer (HTML) of a saved plan.json; returns its figures."""
    ...

def render(plan_json: str | os.PathLike, output: str | os.PathLike,
           size: tuple[int, int] = ..., camera: str = ..., threads: int = ...,
           progress: Progress = ...) -> None:
    """Write a ray-traced PNG picture of a saved plan.json."""
    ...

def simulate(
        self,
        positions: npt.ArrayLike,
        quaternions: npt.ArrayLike,
        threads: int = 0,
        progress: Progress = None,
    ) -> SimulationResult:
        """Dense simulation of poses (positions m, quaternions x, y, z, w)."""
    def __len__(self) -> int: ...

class Plan:
    """The result of sightline.plan()."""

    @property
    def part(self) -> Part: ...
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """(N, 3) candidate positions, m."""
    @property
    def quaternions(self) -> npt.NDArray[np.float64]:
        """(N, 4) candidate orientations (x, y, z, w)."""
    @property
    def visible_counts(self) -> npt.NDArray[np.int64]:
        """(N,) points measured per candidate."""
    @property
    def visibility(self) -> scipy.sparse.csc_matrix:
        """Points x candidates, bool; indices view the C++ array."""
    @property
    def coverage_curve(self) -> List[float]: ...
    @property
    def auc(self) -> float: ...
    @property
    def c2(self) -> float: ...
    @property
    def c4(self) -> float: ...
    @property
    def c6(self) -> float: ...
    @property
    def greedy(self) -> List[int]:
        """Candidate indices of the greedy evaluation."""
    @property
    def selected(self) -> List[int]:
        """Selected candidate indices in tour order."""
    @property
    def tour_seconds(self) -> Optional[float]: ...
    @property
    def cycle_time(self) -> Optional[float]: ...
    @property
    def configurations(self) -> Optional[List[List[float]]]: ...
    @property
    def paths(self) -> Optional[List[List[List[float]]]]: ...
    @property
    def seconds(self) -> float:
        """Wall time of the library's plan_part."""
    @property
    def has_cell(self) -> bool: ...
    @property
    def cover(self) -> Optional[dict]:
        """The set cover as plan.json reports it."""
    @property
    def faces(self) -> List[dict]:
        """Per CAD face as plan.json input.faces, with covered / coverage."""
    @property
    def tour(self) -> Optional[dict]:
        """The tour as plan.json reports it."""
    @property
    def cell(self) -> Optional[dict]:
        """The cell object of plan.json, or None."""
    def document(self) -> str:
        """The plan document as JSON text."""
    def save(self, path: str) -> List[str]:
        """Writes plan.json (and robot programs with a cell); returns the program files."""
    def write_programs(self, dir: str, stem: str = "plan") -> List[str]:
        """Writes the RAPID modules and STEM_trajectory.csv into dir."""

def read_mesh(
    path: PathLike, units: str = "mm", fit: Optional[Quantity] = None, orient: bool = False
) -> Mesh:
    """Reads, cleans and scales a mesh file (to metres)."""

def example_mesh(shape: str = "cup") -> Mesh:
    """'cup', 'sphere', 'cavity-box' or 'deep-hole', in millimetres (as `sightline example` writes them)."""

def prepare(
    mesh: Union[Mesh, PathLike],
    delta: Quantity = "1mm",
    fit: Optional[Quantity] = None,
    units: Optional[str] = None,
    orient: bool = False,
    sensor: str = "gocator3520",
    theta_max: Quantity = "70deg",
    seed: int = 1,
    threads: int = 0,
    name: Optional[str] = None,
    progress: Progress = None,
    chordal: Optional[Quantity] = None,
    angular: Quantity = "10deg",
    faces: Optional[Iterable[int]] = None,
) -> Part:
    """Prepares a part: mesh (or CAD file), sensor, surface points, ray caster."""

def simulate(
    part: Part,
    positions: npt.ArrayLike,
    quaternions: npt.ArrayLike,
    threads: int = 0,
    progress: Progress = None,
) -> SimulationResult:
    """Dense simulation of scanner poses against the part's points."""

def plan(
    part: Part,
    method: str = "sparse",
    coverage: float = 0.9,
    cell: Optional[PathLike] = None,
    seed: int = 1,
    threads: int = 0,
    progress: Progress = None,
    output: Optional[PathLike] = None,
    *,
    kappa: float = 0.0,
    min_cov: float = 0.0,
    delta_d: Quantity = 0.0,
    delta_beta: Quantity = 0.0,
    refine: int = 20,
    refine_starts: int = 4,
    race_rounds: int = 2,
    climb: int = 30,
    refine_sample: float = 0.25,
    refine_sample_cap: int = 0,
    depth_shift: Quantity = 0.06,
    refine_shift: Quantity = 0.08,
    refine_tilt: Quantity = 0.2617993877991494,
    eval_views: int = 20,
    scp_rounds: int = 200,
    bound_nodes: int = 200000,
    scp_time: Quantity = 10.0,
    tour_rounds: int = 1000,
    tour_time: Quantity = 10.0,
    certify: bool = False,
    certify_time: Quantity = 60.0,
    certify_method: str = "branch-and-bound",
    capture_time: Quantity = 1.0,
    path_iterations: int = 20000,
    path_time: Quantity = 5.0,
) -> Plan:
    """Plans the part's viewpoints (the CLI's `plan`, every option by name)."""
