"""A catalogue of parts planned in one command, on one machine or a Dask cluster.

``sightline batch CATALOGUE -o OUT`` (or ``python3 -m sightline.batch``) plans every part of a
catalogue, one Dask task per part, on an embedded local cluster (the default) or on a running
Dask scheduler (``--scheduler tcp://HOST:8786``). Each task plans its part through this package
(the library's pipeline, like ``sightline plan``) and writes the part's outputs itself into
``OUT/parts/NAME/`` (a shared folder on a cluster); the client keeps the results table
``OUT/results.csv`` / ``OUT/results.json`` up to date as parts finish. A rerun skips every part
whose plan is complete and whose inputs (the mesh's content, its options, the sensor and cell
files and the sightline version: one SHA-256) did not change. Design and measurements:
docs/batch.md.

A catalogue is a folder of mesh files (each may have a ``NAME.yaml`` beside it with its
options), a CSV file (a header row; a ``mesh`` column, an optional ``name`` column, and one
column per option) or a YAML file (``parts:`` a list of mappings with ``mesh``, ``name`` and
options; ``defaults:`` options for every part). Options are the keywords of
:func:`sightline.prepare` and :func:`sightline.plan` (``delta``, ``fit``, ``sensor``, ``cell``,
``coverage``, ``seed``, ``refine``, ...; dashes or underscores), with values as on the command
line: a bare number of a length, angle or duration is millimetres, degrees or seconds.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import inspect
import io
import json
import logging
import math
import os
import re
import shutil
import signal
import sys
import tempfile
import time
import uuid
from typing import Callable, Dict, List, Optional, Sequence, TextIO, Tuple

FORMAT = "sightline-batch"
FORMAT_VERSION = 1
PART_MANIFEST = "part.json"  # written last: a part folder without it holds no complete plan
MESH_EXTENSIONS = (".ply", ".obj", ".stl", ".off", ".glb", ".gltf", ".fbx", ".dae", ".3mf",
                   ".step", ".stp", ".iges", ".igs")
RESULT_COLUMNS = ("part", "status", "views", "coverage", "tour_seconds", "cycle_seconds",
                  "seconds", "error", "mesh", "plan", "worker")
# Exit codes of the command (docs/batch.md).
EXIT_OK, EXIT_ERROR, EXIT_USAGE, EXIT_PARTS_FAILED, EXIT_INTERRUPTED = 0, 1, 2, 3, 130

_UMASK = os.umask(0o022)
os.umask(_UMASK)
_NAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_.+-]*$")
_NOT_OPTIONS = {"mesh", "part", "threads", "progress", "output", "name"}


class CatalogueError(Exception):
    """A catalogue (or output folder) the batch cannot start with; the message is one line
    naming the file and the problem."""


# ---------------------------------------------------------------------------------------------
# Options: the keywords of sightline.prepare and sightline.plan, read from their signatures (so
# the catalogue cannot drift from the Python API, which reads its defaults from the library).


def option_kinds() -> Dict[str, Tuple[str, Tuple[str, ...]]]:
    """{option: (kind, targets)}: kind is "Quantity", "int", "float", "bool" or "str"; targets
    the functions taking it ("prepare", "plan" or both, as for seed)."""
    import sightline

    kinds: Dict[str, Tuple[str, Tuple[str, ...]]] = {}
    for fn, target in ((sightline.prepare, "prepare"), (sightline.plan, "plan")):
        for p in inspect.signature(fn).parameters.values():
            if p.name in _NOT_OPTIONS:
                continue
            kind = str(p.annotation)
            if kind.startswith("Optional[") and kind.endswith("]"):
                kind = kind[len("Optional["):-1]
            old = kinds.get(p.name)
            kinds[p.name] = (kind, (old[1] if old else ()) + (target,))
    return kinds


def _is_file_value(value: str) -> bool:
    return value.endswith((".yaml", ".yml")) or "/" in value


def convert_option(key: str, value, kinds, base_dir: str, where: str):
    """The option `key` = `value` as the Python API takes it; raises CatalogueError naming
    `where` (file and row) for an unknown option or a value of the wrong type."""
    name = key.strip().replace("-", "_")
    if name not in kinds:
        raise CatalogueError(f"{where}: unknown option '{key}' (options: "
                             f"{', '.join(sorted(kinds))})")
    kind = kinds[name][0]
    flag = "--" + name.replace("_", "-")
    if kind == "bool":
        if isinstance(value, bool):
            return name, value
        text = str(value).strip().lower()
        if text in ("1", "true", "yes", "on"):
            return name, True
        if text in ("0", "false", "no", "off"):
            return name, False
        raise CatalogueError(f"{where}: {flag} must be true or false, got '{value}'")
    if kind == "int":
        if isinstance(value, int) and not isinstance(value, bool):
            return name, value
        if isinstance(value, str) and re.fullmatch(r"\s*\d+\s*", value):
            return name, int(value)
        raise CatalogueError(f"{where}: {flag} must be an integer, got '{value}'")
    if kind == "float":
        if isinstance(value, bool):
            raise CatalogueError(f"{where}: {flag} must be a number, got '{value}'")
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise CatalogueError(f"{where}: {flag} must be a number, got '{value}'") from None
        if not math.isfinite(number):
            raise CatalogueError(f"{where}: {flag} must be a finite number, got '{value}'")
        return name, number
    if isinstance(value, bool) or not isinstance(value, (str, int, float)):
        raise CatalogueError(f"{where}: {flag} must be a text or a number, got '{value}'")
    # A quantity stays text so that a bare number means what it means on the command line
    # (millimetres, degrees, seconds); a sensor or cell file is found beside the catalogue.
    text = str(value).strip()
    if name in ("sensor", "cell") and _is_file_value(text):
        text = os.path.abspath(os.path.join(base_dir, text))
    return name, text


def _options(raw: dict, kinds, base_dir: str, where: str) -> dict:
    out = {}
    for key, value in raw.items():
        if value is None or (isinstance(value, str) and value.strip() == ""):
            continue  # an empty CSV cell: the default
        name, converted = convert_option(str(key), value, kinds, base_dir, where)
        out[name] = converted
    return out


# ---------------------------------------------------------------------------------------------
# Catalogues


def _yaml():
    try:
        import yaml
    except ImportError:  # pragma: no cover (python3-yaml is a dependency)
        raise CatalogueError("reading a YAML catalogue needs PyYAML (Debian python3-yaml)")
    return yaml


def _read_yaml(path: str):
    yaml = _yaml()
    try:
        with open(path, encoding="utf-8") as f:
            return yaml.safe_load(f)
    except OSError as e:
        raise CatalogueError(f"{path}: {e.strerror.lower() if e.strerror else e}") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = f" (line {mark.line + 1})" if mark is not None else ""
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise CatalogueError(f"{path}: not valid YAML{line}: {problem}") from None


def _entry(mesh: str, name: Optional[str], options: dict, base_dir: str, where: str) -> dict:
    if not isinstance(mesh, str) or not mesh.strip():
        raise CatalogueError(f"{where}: no mesh (a 'mesh' path is needed)")
    mesh_path = os.path.abspath(os.path.join(base_dir, mesh.strip()))
    if name is None or str(name).strip() == "":
        name = os.path.splitext(os.path.basename(mesh_path))[0]
    name = str(name).strip()
    if not _NAME.match(name):
        raise CatalogueError(f"{where}: part name '{name}' must be letters, digits, '_', '-', "
                             "'.' or '+' (it names the part's output folder)")
    return {"name": name, "mesh": mesh_path, "options": options, "where": where}


def _folder_catalogue(folder: str, kinds) -> List[dict]:
    entries = []
    for file in sorted(os.listdir(folder)):
        path = os.path.join(folder, file)
        if not os.path.isfile(path) or not file.lower().endswith(MESH_EXTENSIONS):
            continue
        stem = os.path.splitext(file)[0]
        options = {}
        for sidecar in (os.path.join(folder, stem + ".yaml"), os.path.join(folder, stem + ".yml")):
            if os.path.exists(sidecar):
                data = _read_yaml(sidecar)
                if data is None:
                    data = {}
                if not isinstance(data, dict):
                    raise CatalogueError(f"{sidecar}: must be a mapping of options "
                                         "(e.g. 'delta: 2mm')")
                options = _options(data, kinds, folder, sidecar)
                break
        entries.append(_entry(path, stem, options, folder, path))
    if not entries:
        raise CatalogueError(f"{folder}: no mesh files in the folder "
                             f"({', '.join(MESH_EXTENSIONS)})")
    return entries


def _csv_catalogue(path: str, kinds) -> List[dict]:
    base = os.path.dirname(os.path.abspath(path))
    try:
        with open(path, encoding="utf-8", newline="") as f:
            text = f.read()
    except OSError as e:
        raise CatalogueError(f"{path}: {e.strerror.lower() if e.strerror else e}") from None
    except UnicodeDecodeError:
        raise CatalogueError(f"{path}: not a text file (UTF-8 CSV expected)") from None
    lines = [(n, l) for n, l in enumerate(text.splitlines(), 1)
             if l.strip() and not l.lstrip().startswith("#")]
    if not lines:
        raise CatalogueError(f"{path}: empty catalogue (a header row with a 'mesh' column, then "
                             "one row per part)")
    rows = list(csv.reader(io.StringIO("\n".join(l for _, l in lines))))
    header = [h.strip() for h in rows[0]]
    if "mesh" not in header:
        raise CatalogueError(f"{path}: line {lines[0][0]}: the header has no 'mesh' column")
    for h in header:
        if h not in ("mesh", "name") and h.replace("-", "_") not in kinds:
            raise CatalogueError(f"{path}: line {lines[0][0]}: unknown option '{h}' (options: "
                                 f"{', '.join(sorted(kinds))})")
    entries = []
    for (line, _), row in zip(lines[1:], rows[1:]):
        where = f"{path}: line {line}"
        if len(row) > len(header):
            raise CatalogueError(f"{where}: {len(row)} values for {len(header)} columns")
        values = dict(zip(header, [v.strip() for v in row]))
        mesh = values.pop("mesh", "")
        name = values.pop("name", None)
        entries.append(_entry(mesh, name, _options(values, kinds, base, where), base, where))
    if not entries:
        raise CatalogueError(f"{path}: no parts (only a header row)")
    return entries


def _yaml_catalogue(path: str, kinds) -> List[dict]:
    base = os.path.dirname(os.path.abspath(path))
    data = _read_yaml(path)
    defaults = {}
    if isinstance(data, dict):
        unknown = set(data) - {"parts", "defaults"}
        if unknown:
            raise CatalogueError(f"{path}: unknown key '{sorted(unknown)[0]}' (a catalogue has "
                                 "'parts' and optional 'defaults')")
        if data.get("defaults") is not None:
            if not isinstance(data["defaults"], dict):
                raise CatalogueError(f"{path}: 'defaults' must be a mapping of options")
            defaults = _options(data["defaults"], kinds, base, f"{path}: defaults")
        data = data.get("parts")
    if not isinstance(data, list) or not data:
        raise CatalogueError(f"{path}: no parts (a YAML catalogue is 'parts:' followed by a list "
                             "of '- mesh: FILE' entries)")
    entries = []
    for i, item in enumerate(data, 1):
        where = f"{path}: part {i}"
        if isinstance(item, str):
            item = {"mesh": item}
        if not isinstance(item, dict):
            raise CatalogueError(f"{where}: must be a mapping with a 'mesh' (or a mesh path)")
        item = dict(item)
        mesh = item.pop("mesh", None)
        name = item.pop("name", None)
        options = dict(defaults)
        options.update(_options(item, kinds, base, where))
        entries.append(_entry(mesh, name, options, base, where))
    return entries


def load_catalogue(path: str, defaults: Optional[dict] = None) -> List[dict]:
    """The parts of a catalogue (folder, .csv, .yaml/.yml): a list of {name, mesh (absolute),
    options, where}. `defaults` ({option: value}, as --set gives them) apply to every part that
    does not set its own. Raises CatalogueError with a one-line message."""
    kinds = option_kinds()
    if not os.path.exists(path):
        raise CatalogueError(f"{path}: no such file or folder")
    if os.path.isdir(path):
        entries = _folder_catalogue(os.path.abspath(path), kinds)
    elif path.lower().endswith(".csv"):
        entries = _csv_catalogue(path, kinds)
    elif path.lower().endswith((".yaml", ".yml")):
        entries = _yaml_catalogue(path, kinds)
    else:
        raise CatalogueError(f"{path}: a catalogue is a folder of parts, a .csv or a .yaml file")
    if defaults:
        base = os.getcwd()
        extra = _options(defaults, kinds, base, "--set")
        for e in entries:
            e["options"] = {**extra, **e["options"]}
    seen: Dict[str, str] = {}
    for e in entries:
        if e["name"] in seen:
            raise CatalogueError(f"{e['where']}: part name '{e['name']}' is also used by "
                                 f"{seen[e['name']]} (names must be unique: give a 'name')")
        seen[e["name"]] = e["where"]
    return entries


# ---------------------------------------------------------------------------------------------
# Files: everything is written to a temporary file beside its target, then renamed over it.


def write_atomically(path: str, text: str) -> None:
    directory = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".tmp", dir=directory)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as f:
            f.write(text)
        os.chmod(tmp, 0o666 & ~_UMASK)  # mkstemp's files are 0600; others' files are not
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _sha256_file(path: str) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def part_inputs(spec: dict) -> dict:
    """What a part's plan depends on: the mesh's content, the options, the sensor and cell files'
    content (when they are files) and the sightline version. Raises FileNotFoundError for a
    missing mesh."""
    if not os.path.isfile(spec["mesh"]):
        raise FileNotFoundError(f"{spec['mesh']}: no such file")
    inputs = {"mesh": spec["mesh"], "mesh_sha256": _sha256_file(spec["mesh"]),
              "options": spec["options"], "sightline_version": spec["version"]}
    for key in ("sensor", "cell"):
        value = spec["options"].get(key)
        if isinstance(value, str) and os.path.isfile(value):
            inputs[key + "_sha256"] = _sha256_file(value)
    return inputs


def inputs_hash(inputs: dict) -> str:
    return hashlib.sha256(json.dumps(inputs, sort_keys=True).encode()).hexdigest()


def read_manifest(part_dir: str) -> Optional[dict]:
    """The part's manifest when the folder holds a complete plan (every file it lists present),
    else None."""
    try:
        with open(os.path.join(part_dir, PART_MANIFEST), encoding="utf-8") as f:
            manifest = json.load(f)
    except (OSError, ValueError):
        return None
    if not isinstance(manifest, dict) or manifest.get("format") != FORMAT + "-part":
        return None
    files = manifest.get("files")
    if not isinstance(files, list) or not all(
            isinstance(f, str) and os.path.isfile(os.path.join(part_dir, f)) for f in files):
        return None
    return manifest


def _remove_part_dir(part_dir: str) -> None:
    """Moves an old part folder aside (one rename: no mix of old and new files) and deletes it."""
    if not os.path.lexists(part_dir):
        return
    parent, base = os.path.split(part_dir)
    aside = os.path.join(parent, f".{base}.old-{uuid.uuid4().hex[:12]}")
    os.rename(part_dir, aside)
    shutil.rmtree(aside, ignore_errors=True)


def _one_line(e: BaseException) -> str:
    text = str(e).strip()
    if isinstance(e, KeyError) or not text:
        text = f"{type(e).__name__}: {text}" if text else type(e).__name__
    return text.splitlines()[0]


def _cover_figures(doc: dict) -> dict:
    cell = doc.get("cell")
    selected = (cell or doc).get("selected") or {}
    tour = (cell or doc).get("tour") or {}
    return {
        "views": len(selected.get("views", [])),
        "coverage": selected.get("coverage"),
        "tour_seconds": tour.get("seconds"),
        "cycle_seconds": (cell or {}).get("cycle_time", {}).get("total_seconds"),
    }


# ---------------------------------------------------------------------------------------------
# The task: one part, on a worker. Takes and returns plain data (a dict).


def plan_part(spec: dict) -> dict:
    """Plans one part of the catalogue and writes OUT/parts/NAME/ (plan.json, the robot programs
    with a cell, plan.png with render, and part.json last); returns its results-table row.
    A part whose inputs did not change since a complete plan is skipped. Any error of the part
    becomes status "failed" with the one-line message (the batch goes on)."""
    import sightline

    started = time.time()
    t0 = time.perf_counter()
    cpu0 = time.process_time()  # every thread of the worker process while it runs this task
    name = spec["name"]
    part_dir = os.path.join(spec["out"], "parts", name)
    row = {c: None for c in RESULT_COLUMNS}
    row.update(part=name, mesh=spec["mesh"], worker=_worker_name())
    threads = int(spec.get("threads", 1))
    try:
        inputs = part_inputs(spec)
        key = inputs_hash(inputs)
        manifest = read_manifest(part_dir)
        if manifest is not None and manifest.get("inputs_sha256") == key:
            if spec.get("render") and "plan.png" not in manifest["files"]:
                manifest = _render_into(manifest, part_dir, spec, threads)
            row.update(manifest["row"])
            row.update(status="skipped", worker=_worker_name())
            row["started"], row["finished"] = started, time.time()
            row["cpu_seconds"] = time.process_time() - cpu0
            return row
        kinds = option_kinds()
        prep, plan_kw = {}, {}
        for k, v in spec["options"].items():
            targets = kinds[k][1]
            if "prepare" in targets:
                prep[k] = v
            if "plan" in targets:
                plan_kw[k] = v
        # The old plan (stale: its inputs changed, or incomplete) goes first, so the folder
        # never mixes an old plan's files with a new plan's.
        _remove_part_dir(part_dir)
        part = sightline.prepare(spec["mesh"], threads=threads, **prep)
        plan = sightline.plan(part, threads=threads, **plan_kw)
        os.makedirs(part_dir)
        plan_json = os.path.join(part_dir, "plan.json")
        files = ["plan.json"] + [os.path.relpath(f, part_dir) for f in plan.save(plan_json)]
        if spec.get("render"):
            size = tuple(spec.get("render_size") or (800, 600))
            sightline.render(plan_json, os.path.join(part_dir, "plan.png"), size=size,
                             threads=threads)
            files.append("plan.png")
        with open(plan_json, encoding="utf-8") as f:
            doc = json.load(f)
        row.update(_cover_figures(doc))
        row.update(status="planned", seconds=round(time.perf_counter() - t0, 3),
                   plan=os.path.join("parts", name, "plan.json"))
        manifest = {"format": FORMAT + "-part", "format_version": FORMAT_VERSION, "part": name,
                    "inputs_sha256": key, "inputs": inputs, "files": files,
                    "row": {k: row[k] for k in RESULT_COLUMNS if k not in ("worker",)},
                    "planned_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}
        write_atomically(os.path.join(part_dir, PART_MANIFEST), json.dumps(manifest, indent=1))
    except Exception as e:  # the part fails, the batch goes on
        row.update(status="failed", error=_one_line(e), seconds=round(time.perf_counter() - t0, 3))
        try:  # no plan of older inputs stays behind a failed part
            _remove_part_dir(part_dir)
        except OSError:
            pass
    row["started"], row["finished"] = started, time.time()
    row["cpu_seconds"] = time.process_time() - cpu0
    return row


def _render_into(manifest: dict, part_dir: str, spec: dict, threads: int) -> dict:
    import sightline

    size = tuple(spec.get("render_size") or (800, 600))
    sightline.render(os.path.join(part_dir, "plan.json"), os.path.join(part_dir, "plan.png"),
                     size=size, threads=threads)
    manifest = dict(manifest, files=manifest["files"] + ["plan.png"])
    write_atomically(os.path.join(part_dir, PART_MANIFEST), json.dumps(manifest, indent=1))
    return manifest


def _worker_name() -> Optional[str]:
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):
        return None


# ---------------------------------------------------------------------------------------------
# The results table


class ResultsTable:
    """OUT/results.csv and OUT/results.json, one row per part in catalogue order, rewritten
    atomically (at most every `interval` seconds while parts finish, and at the end)."""

    def __init__(self, out: str, entries: Sequence[dict], catalogue: str, interval: float = 1.0):
        self.out = out
        self.catalogue = catalogue
        self.interval = interval
        self.rows = {e["name"]: dict({c: None for c in RESULT_COLUMNS}, part=e["name"],
                                     mesh=e["mesh"], status="pending") for e in entries}
        self.order = [e["name"] for e in entries]
        self.last_write = -math.inf
        self.write_seconds = 0.0
        self.last_write_seconds = 0.0
        self.writes = 0

    def update(self, row: dict) -> None:
        self.rows[row["part"]] = {c: row.get(c) for c in RESULT_COLUMNS}

    def counts(self) -> Dict[str, int]:
        counts: Dict[str, int] = {}
        for r in self.rows.values():
            counts[r["status"]] = counts.get(r["status"], 0) + 1
        return counts

    def maybe_write(self, now: float) -> None:
        # At most once per `interval`, and never more than a tenth of the client's time (a
        # 10 000-row table takes about 0.1 s to write).
        if now - self.last_write >= max(self.interval, 10 * self.last_write_seconds):
            self.write(now)

    def write(self, now: Optional[float] = None) -> None:
        t0 = time.perf_counter()
        rows = [self.rows[n] for n in self.order]
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(RESULT_COLUMNS)
        for r in rows:
            w.writerow(["" if r[c] is None else r[c] for c in RESULT_COLUMNS])
        write_atomically(os.path.join(self.out, "results.csv"), buf.getvalue())
        doc = {"format": FORMAT + "-results", "format_version": FORMAT_VERSION,
               "catalogue": self.catalogue, "counts": self.counts(), "parts": rows}
        write_atomically(os.path.join(self.out, "results.json"), json.dumps(doc, indent=1))
        self.last_write = time.monotonic() if now is None else now
        self.last_write_seconds = time.perf_counter() - t0
        self.write_seconds += self.last_write_seconds
        self.writes += 1


# ---------------------------------------------------------------------------------------------
# Progress on stderr


class Progress:
    def __init__(self, total: int, stream: Optional[TextIO]):
        self.total = total
        self.stream = stream
        self.tty = bool(stream is not None and hasattr(stream, "isatty") and stream.isatty())
        self.start = time.monotonic()
        self.done = 0

    def say(self, text: str) -> None:
        if self.stream is None:
            return
        if self.tty:
            self.stream.write("\r\033[K")
        self.stream.write(f"sightline batch: {text}\n")
        self.stream.flush()

    def part(self, row: dict, counts: Dict[str, int]) -> None:
        self.done += 1
        if self.stream is None:
            return
        elapsed = time.monotonic() - self.start
        left = (elapsed / self.done) * (self.total - self.done) if self.done else 0.0
        head = (f"[{self.done}/{self.total}] {counts.get('planned', 0)} planned, "
                f"{counts.get('skipped', 0)} skipped, {counts.get('failed', 0)} failed, "
                f"{elapsed:.0f} s, ~{left:.0f} s left")
        if row["status"] == "failed":
            what = f"{row['part']} failed: {row['error']}"
        elif row["status"] == "skipped":
            what = f"{row['part']} unchanged, skipped"
        else:
            cov = row.get("coverage")
            what = (f"{row['part']} planned: {row.get('views')} views"
                    + (f", coverage {cov:.3f}" if isinstance(cov, float) else "")
                    + f", {row.get('seconds')} s")
        if self.tty:
            if row["status"] == "failed":
                self.stream.write(f"\r\033[Ksightline batch: {what}\n")
            width = shutil.get_terminal_size((100, 20)).columns - 1
            bar_n = 20
            filled = int(bar_n * self.done / max(self.total, 1))
            line = f"[{'#' * filled}{'.' * (bar_n - filled)}] {head}  {what}"
            self.stream.write("\r\033[K" + line[:width])
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(f"sightline batch: {head}: {what}\n")
        self.stream.flush()


# ---------------------------------------------------------------------------------------------
# The client


def _lock(out: str):
    import fcntl

    path = os.path.join(out, ".batch.lock")
    f = open(path, "a+")
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        f.close()
        raise CatalogueError(f"{out}: another sightline batch is writing this folder "
                             "(wait for it, or choose another -o)") from None
    return f


def _clean_leftovers(out: str) -> int:
    """Removes what an interrupted run may have left: part folders moved aside and temporary
    files of atomic writes. Returns how many were removed."""
    removed = 0
    parts = os.path.join(out, "parts")
    for parent in (out, parts):
        if not os.path.isdir(parent):
            continue
        for entry in os.listdir(parent):
            if not entry.startswith(".") or ".old-" not in entry and ".tmp" not in entry:
                continue
            path = os.path.join(parent, entry)
            if os.path.isdir(path):
                shutil.rmtree(path, ignore_errors=True)
            else:
                try:
                    os.unlink(path)
                except OSError:
                    continue
            removed += 1
    return removed


def _priority(entry: dict) -> float:
    """Largest parts first (fewer idle workers at the end): the mesh file's size over delta^2,
    or (fit / delta)^2 with --fit. A heuristic; it never changes a plan."""
    import sightline

    opts = entry["options"]
    try:
        delta = sightline.parse_length(str(opts.get("delta", "1mm")))
        if opts.get("fit"):
            return (sightline.parse_length(str(opts["fit"])) / delta) ** 2
        return os.path.getsize(entry["mesh"]) * (0.001 / delta) ** 2
    except (OSError, ValueError, ZeroDivisionError):
        return 0.0


# Dask settings for tasks of seconds to minutes (the embedded cluster; docs/batch.md gives them as
# environment variables for dask-scheduler and dask-worker). The defaults poll for interactive
# use (a 10 ms profiler, a 20 ms event-loop tick, a 100 ms memory monitor): an idle 2-worker
# cluster used 12 % of a core, 1.5 % with these. A dead worker is still noticed at once (its
# connection closes); the memory limit is checked every second.
DASK_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.worker.profile.interval": "1s",
    "distributed.admin.tick.interval": "1s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.scheduler.work-stealing-interval": "1s",
}


def start_client(scheduler: Optional[str], workers: int, local_directory: Optional[str] = None):
    """(client, cluster or None): a Client of `scheduler`, or of an embedded LocalCluster with
    `workers` processes of one task each, on the loopback interface, without a dashboard."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout="20s"), None
        except (OSError, TimeoutError) as e:
            raise CatalogueError(f"--scheduler {scheduler}: cannot connect ({_one_line(e)})"
                                 ) from None
    import dask

    dask.config.set(DASK_CONFIG)  # the nannies pass it on to the worker processes they start
    # The workers ignore Ctrl-C (inherited SIG_IGN): the client alone stops the batch and
    # closes the cluster, so nothing prints a worker's KeyboardInterrupt.
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None,
                               silence_logs=logging.CRITICAL,
                               local_directory=local_directory or tempfile.gettempdir())
    finally:
        signal.signal(signal.SIGINT, old)
    return Client(cluster), cluster


def _check_workers(client, version: str, say: Callable[[str], None]) -> None:
    if not client.scheduler_info().get("workers"):
        say(f"no workers yet on {client.scheduler.address}; waiting (start dask-worker there)")
        client.wait_for_workers(1)
    try:
        versions = client.run(eval, "__import__('sightline.batch').__version__")
    except Exception as e:  # a worker that cannot import the package
        raise CatalogueError(f"a worker cannot import sightline ({_one_line(e)}): set PYTHONPATH "
                             "on the workers to the build's python folder (docs/batch.md)"
                             ) from None
    for worker, v in versions.items():
        if v != version:
            raise CatalogueError(f"worker {worker} runs sightline {v}, this client {version}: "
                                 "the same build is needed everywhere")


def run_batch(catalogue: str, out: str, scheduler: Optional[str] = None,
              workers: Optional[int] = None, threads_per_worker: int = 1, render: bool = False,
              render_size: Tuple[int, int] = (800, 600), defaults: Optional[dict] = None,
              retries: int = 1, progress: Optional[TextIO] = sys.stderr,
              table_interval: float = 1.0, client=None) -> dict:
    """Plans the catalogue into `out`. Returns the summary: {"exit": code, "counts", "parts"
    (rows), "seconds", "timings"}. Raises CatalogueError before any work for a bad catalogue,
    output folder or scheduler. `client`: an existing distributed.Client to use (then neither
    `scheduler` nor `workers` is used and the client is left open)."""
    import sightline

    t_start = time.perf_counter()
    cpu_start = time.process_time()
    entries = load_catalogue(catalogue, defaults)
    if workers is None:
        workers = os.cpu_count() or 1
    if workers < 1 or threads_per_worker < 0:
        raise CatalogueError("--workers must be >= 1 and --threads-per-worker >= 0")
    out = os.path.abspath(out)
    if os.path.exists(out) and not os.path.isdir(out):
        raise CatalogueError(f"{out}: exists and is not a folder (-o names the output folder)")
    try:
        os.makedirs(os.path.join(out, "parts"), exist_ok=True)
    except OSError as e:
        raise CatalogueError(f"{out}: cannot create the output folder "
                             f"({e.strerror.lower() if e.strerror else e})") from None
    lock = _lock(out)
    prog = Progress(len(entries), progress)
    summary = {"exit": EXIT_OK, "catalogue": os.path.abspath(catalogue), "out": out}
    cluster = None
    own_client = client is None
    table = ResultsTable(out, entries, os.path.abspath(catalogue), table_interval)
    interrupted = False
    futures = []
    try:
        _clean_leftovers(out)
        table.write()
        t_cluster = time.perf_counter()
        if own_client:
            client, cluster = start_client(scheduler, workers)
        _check_workers(client, sightline.__version__, prog.say)
        n_workers = len(client.scheduler_info()["workers"])
        t_submit = time.perf_counter()
        version = sightline.__version__
        from distributed import as_completed

        # Largest first (fewer idle workers at the end); the table keeps the catalogue's order.
        names = {}
        for e in sorted(entries, key=_priority, reverse=True):
            spec = {"name": e["name"], "mesh": e["mesh"], "options": e["options"], "out": out,
                    "threads": threads_per_worker, "render": render,
                    "render_size": list(render_size), "version": version}
            key = f"sightline-{e['name']}-{uuid.uuid4().hex[:8]}"
            futures.append(client.submit(plan_part, spec, key=key, pure=False, retries=retries,
                                         priority=_priority(e)))
            names[key] = e["name"]
        prog.start = time.monotonic()
        rows = []
        for future in as_completed(futures):
            try:
                row = future.result()
            except Exception as e:  # the worker died too often on it, or the task could not run
                row = {c: None for c in RESULT_COLUMNS}
                row.update(part=names[future.key], status="failed", error=_task_error(e))
                row["mesh"] = table.rows[row["part"]]["mesh"]
            rows.append(row)
            table.update(row)
            prog.part(row, table.counts())
            table.maybe_write(time.monotonic())
        t_done = time.perf_counter()
        summary["timings"] = {"catalogue_seconds": t_cluster - t_start,
                              "cluster_seconds": t_submit - t_cluster,
                              "tasks_seconds": t_done - t_submit,
                              "workers": n_workers,
                              "tasks": [{k: r.get(k) for k in ("part", "status", "seconds",
                                                               "cpu_seconds", "started",
                                                               "finished", "worker")}
                                        for r in rows]}
    except KeyboardInterrupt:
        interrupted = True
    finally:
        try:
            pending = [f for f in futures if not f.done()]
            if pending and client is not None:
                try:
                    client.cancel(pending)
                except Exception:
                    pass
            if own_client and client is not None:
                client.close()
            if cluster is not None:
                cluster.close()
        except (Exception, KeyboardInterrupt):
            pass
        try:
            table.write()
        finally:
            lock.close()
    counts = table.counts()
    summary.update(counts=counts, parts=[table.rows[n] for n in table.order],
                   seconds=time.perf_counter() - t_start,
                   client_cpu_seconds=time.process_time() - cpu_start,
                   table_writes=table.writes, table_write_seconds=table.write_seconds)
    if interrupted:
        summary["exit"] = EXIT_INTERRUPTED
        prog.say(f"interrupted: {counts.get('planned', 0) + counts.get('skipped', 0)} of "
                 f"{len(entries)} parts are done; a rerun of the same command resumes")
    else:
        if counts.get("failed"):
            summary["exit"] = EXIT_PARTS_FAILED
        prog.say(f"{len(entries)} parts: {counts.get('planned', 0)} planned, "
                 f"{counts.get('skipped', 0)} skipped (unchanged), {counts.get('failed', 0)} "
                 f"failed, in {summary['seconds']:.1f} s; results: "
                 f"{os.path.join(out, 'results.csv')}")
    return summary


def _task_error(e: BaseException) -> str:
    try:
        from distributed.scheduler import KilledWorker
    except ImportError:  # pragma: no cover
        KilledWorker = ()
    if KilledWorker and isinstance(e, KilledWorker):
        return ("the worker died each time it planned this part (a crash or out of memory; "
                "see the worker's log)")
    return _one_line(e)


def _parse_set(values: Sequence[str]) -> dict:
    out = {}
    for v in values:
        if "=" not in v:
            raise CatalogueError(f"--set {v}: must be KEY=VALUE (e.g. --set delta=2mm)")
        k, value = v.split("=", 1)
        out[k.strip()] = value
    return out


def _parse_size(text: str) -> Tuple[int, int]:
    m = re.fullmatch(r"(\d+)x(\d+)", text)
    if not m or int(m.group(1)) < 1 or int(m.group(2)) < 1:
        raise argparse.ArgumentTypeError(f"must be WIDTHxHEIGHT in pixels, got '{text}'")
    return int(m.group(1)), int(m.group(2))


def _nonneg_int(text: str) -> int:
    if not re.fullmatch(r"\d+", text):
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got '{text}'")
    return int(text)


def _pos_int(text: str) -> int:
    value = _nonneg_int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got '{text}'")
    return value


def _terminate(signum, frame):
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # a second SIGTERM ends the process at once
    raise KeyboardInterrupt


def main(argv: Optional[Sequence[str]] = None) -> int:
    parser = argparse.ArgumentParser(
        prog="sightline batch",
        description="Plan every part of a catalogue (a folder of meshes, a CSV or a YAML file) "
                    "on an embedded local Dask cluster or on a running scheduler. A rerun skips "
                    "parts whose inputs did not change. docs/batch.md")
    parser.add_argument("catalogue", help="folder of parts, or a .csv / .yaml catalogue")
    parser.add_argument("-o", "--output", required=True,
                        help="output folder: parts/NAME/ and results.csv / results.json")
    parser.add_argument("--scheduler", help="Dask scheduler address (tcp://HOST:8786); "
                        "default: an embedded local cluster")
    parser.add_argument("--workers", type=_pos_int,
                        help="local cluster: worker processes, one part at a time each "
                        "(default: the number of cores)")
    parser.add_argument("--threads-per-worker", type=_nonneg_int, default=1,
                        help="library threads of each part's plan (0 = all cores; default 1); "
                        "never changes a plan")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="an option for every part that does not set its own "
                        "(e.g. --set delta=2mm --set cell=abb-dual)")
    parser.add_argument("--render", action="store_true",
                        help="also write each part's picture (parts/NAME/plan.png)")
    parser.add_argument("--render-size", type=_parse_size, default=(800, 600),
                        metavar="WxH", help="picture size (default 800x600)")
    parser.add_argument("--retries", type=_nonneg_int, default=1,
                        help="retries of a task that raised outside the planner (default 1); "
                        "a task whose worker died is rescheduled by Dask in any case")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON on stdout")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    args = parser.parse_args(argv)
    # Ctrl-C and SIGTERM stop the batch cleanly (as the command line's other commands), even when
    # the process was started with SIGINT ignored (a background job of a script).
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, _terminate)
    # distributed 2022.12's Client.close can leave an internal timeout future unretrieved, which
    # asyncio reports on stderr at exit ("Future exception was never retrieved"): not ours to say.
    logging.getLogger("asyncio").setLevel(logging.CRITICAL)
    if args.scheduler and args.workers:
        parser.error("--workers is for the embedded cluster; with --scheduler the cluster's "
                     "workers are used")
    try:
        summary = run_batch(args.catalogue, args.output, scheduler=args.scheduler,
                            workers=args.workers, threads_per_worker=args.threads_per_worker,
                            render=args.render, render_size=args.render_size,
                            defaults=_parse_set(args.set), retries=args.retries,
                            progress=None if args.quiet else sys.stderr)
    except CatalogueError as e:
        print(f"sightline batch: error: {e}", file=sys.stderr)
        return EXIT_ERROR
    except KeyboardInterrupt:
        print("sightline batch: interrupted before any part started", file=sys.stderr)
        return EXIT_INTERRUPTED
    if args.json:
        public = {k: v for k, v in summary.items() if k != "timings"}
        print(json.dumps(public, indent=1))
    return summary["exit"]


if __name__ == "__main__":
    sys.exit(main())
