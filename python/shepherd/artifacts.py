"""The runner's artifact store from Python: every stage's tables as polars frames.

An experiment's store (``artifacts/<experiment>/``, written by ``shepherd run``) holds one
directory per cell, ``<stage>/<cell path>/``, with its resolved ``config.toml``, its Parquet
tables, other outputs (``policy.bin``, recordings) and ``manifest.json``: the config hash
(the SHA-256 of ``config.toml``), the inputs it read (each upstream cell's outputs digest),
and the size and SHA-256 of every other file. Before anything is read, every cell is
checked as ``shepherd verify`` checks it: a manifest, every listed file present with its size
and checksum, no unlisted file, the config hash, the outputs digest, and every input's digest
against the upstream cell's manifest. (``verify`` also compares each cell's config with the
spec's plan; without the spec this cannot, so a stale or missing cell is not detected here.)
Any mismatch raises ``ArtifactError`` naming the cell and the file.

``read_experiment(path)["mode-eval"]["evaluation"]`` is then one frame of every
``mode-eval`` cell's ``evaluation.parquet``, with ``cell`` and the cell's axes (its
``condition``, its grid axes and those of the cell it was made from, e.g. ``seed``,
``actions``, ``options.drive_offset``) as leading columns.
"""

from __future__ import annotations

import hashlib
import json
import tomllib
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

MANIFEST = "manifest.json"
CONFIG = "config.toml"
#: The manifest format this reader knows (``shepherd-runner``'s ``manifest::FORMAT``).
MANIFEST_FORMAT = 1


class ArtifactError(Exception):
    """A store that fails verification; ``problems`` lists every mismatch found."""

    def __init__(self, problems: list[str]) -> None:
        self.problems = problems
        super().__init__("\n".join(problems))


@dataclass(frozen=True)
class Cell:
    """One complete, verified cell."""

    #: Its id, e.g. ``mode-eval/curriculum/seed-00/actions-sample``.
    id: str
    stage: str
    kind: str
    path: Path
    #: Its parsed ``config.toml`` and ``manifest.json``.
    config: dict[str, Any]
    manifest: dict[str, Any]
    #: Its axis values (see the module's docs).
    axes: dict[str, Any] = field(default_factory=dict)

    def file(self, name: str) -> Path:
        """A file of the cell."""
        return self.path / name


def sha256_file(path: Path) -> tuple[str, int]:
    """SHA-256 (lowercase hex) and size of a file."""
    digest, size = hashlib.sha256(), 0
    with open(path, "rb") as f:
        while chunk := f.read(1 << 16):
            digest.update(chunk)
            size += len(chunk)
    return digest.hexdigest(), size


def outputs_digest(files: Mapping[str, Mapping[str, Any]]) -> str:
    """SHA-256 over the sorted ``name sha256`` lines of a manifest's files."""
    lines = "".join(f"{name} {files[name]['sha256']}\n" for name in sorted(files))
    return hashlib.sha256(lines.encode()).hexdigest()


def cell_dirs(root: Path) -> Iterator[Path]:
    """Every cell directory under a store: one holding a ``config.toml`` or a manifest,
    outside the runner's own ``.partial``, ``.claims`` and ``.slurm`` directories."""
    for stage in sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith(".")):
        for d in sorted([stage, *stage.rglob("*")]):
            if d.is_dir() and ((d / CONFIG).is_file() or (d / MANIFEST).is_file()):
                yield d


@contextmanager
def _reading(path: Path) -> Iterator[None]:
    """Turns what a damaged file raises while it is read (a value, type, key or index that
    is not what the runner writes, or an OS error) into an ``ArtifactError`` naming it."""
    try:
        yield
    except ArtifactError:
        raise
    except (ValueError, TypeError, KeyError, AttributeError, IndexError, OSError) as e:
        raise ArtifactError([f"{path}: unreadable ({type(e).__name__}: {e})"]) from e


def check_cell(path: Path) -> tuple[dict[str, Any], list[str]]:
    """The manifest of the cell at ``path`` and every problem with its files."""
    try:
        with _reading(path / MANIFEST):
            return _check_cell(path)
    except ArtifactError as e:
        return {}, e.problems


def _check_cell(path: Path) -> tuple[dict[str, Any], list[str]]:
    where = lambda name: path / name  # noqa: E731
    manifest_path = where(MANIFEST)
    # A cell's directory and files are the store's own, as the runner reads them: a
    # symbolic link is never read as part of a cell (its files are listed from the
    # directory, never taken from the manifest's names).
    for linked in (path, manifest_path):
        if linked.is_symlink():
            return {}, [f"{linked}: a symbolic link where the store keeps its own files"]
    if not manifest_path.is_file():
        return {}, [f"{manifest_path}: missing, the cell is incomplete"]
    try:
        manifest = json.loads(manifest_path.read_bytes())
    except ValueError as e:
        return {}, [f"{manifest_path}: unreadable: {e}"]
    if not isinstance(manifest, dict) or not isinstance(manifest.get("files"), dict):
        return {}, [f"{manifest_path}: unreadable: not a manifest (no table of files)"]
    if manifest.get("format") != MANIFEST_FORMAT:
        return manifest, [
            f"{manifest_path}: format {manifest.get('format')!r}, this reader knows {MANIFEST_FORMAT}"
        ]
    problems = []
    listed: dict[str, Any] = manifest.get("files", {})
    present = {}
    for entry in sorted(path.iterdir()):
        if entry.name == MANIFEST:
            continue
        if entry.is_symlink() or not entry.is_file() or entry.name.endswith(".tmp"):
            problems.append(f"{entry}: unexpected entry in the cell")
            continue
        present[entry.name] = entry
    for name, want in sorted(listed.items()):
        if name not in present:
            problems.append(f"{where(name)}: missing (listed in {MANIFEST})")
            continue
        sha, size = sha256_file(present[name])
        if (size, sha) != (want["bytes"], want["sha256"]):
            problems.append(
                f"{where(name)}: fails its checksum: {MANIFEST} says {want['bytes']} bytes, "
                f"sha256 {want['sha256']}; found {size} bytes, sha256 {sha}"
            )
    for name in sorted(set(present) - set(listed)):
        problems.append(f"{where(name)}: not in {MANIFEST}")
    if listed.get(CONFIG, {}).get("sha256") != manifest.get("config_hash"):
        problems.append(f"{where(CONFIG)}: does not match the manifest's config hash")
    if outputs_digest(listed) != manifest.get("outputs_digest"):
        problems.append(f"{manifest_path}: its outputs digest does not match its file list")
    return manifest, problems


def _verified_cells(root: Path) -> tuple[dict[str, Cell], list[str]]:
    cells: dict[str, Cell] = {}
    problems: list[str] = []
    for path in cell_dirs(root):
        manifest, found = check_cell(path)
        problems += found
        if found:
            continue
        with _reading(path / CONFIG):
            config = tomllib.loads((path / CONFIG).read_text())
        with _reading(path / MANIFEST):
            cells[manifest["cell"]] = Cell(
                id=manifest["cell"],
                stage=manifest["stage"],
                kind=manifest["kind"],
                path=path,
                config=config,
                manifest=manifest,
            )
    for cell in cells.values():
        with _reading(cell.path / MANIFEST):
            for rule in cell.manifest.get("inputs", []):
                for ref in rule["cells"]:
                    upstream = cells.get(ref["cell"])
                    if upstream is None:
                        problems.append(
                            f"{cell.path / MANIFEST}: input {ref['cell']} is not a complete cell of the store"
                        )
                    elif upstream.manifest["outputs_digest"] != ref["outputs_digest"]:
                        problems.append(
                            f"{cell.path / MANIFEST}: input {ref['cell']} changed since "
                            f"({upstream.path / MANIFEST} has another outputs digest)"
                        )
    return cells, problems


def _axes(cell: Cell, cells: Mapping[str, Cell]) -> dict[str, Any]:
    """The cell's condition and grid axes, then those of its ``each`` input's chain."""
    axes: dict[str, Any] = {}
    current: Cell | None = cell
    while current is not None:
        config = current.config
        if "condition" in config:
            axes.setdefault("condition", config["condition"])
        for name, value in config.get("axes", {}).items():
            axes.setdefault(name, value)
        upstream = config.get("each_input")
        current = cells.get(upstream) if upstream else None
    return axes


def _checked_cells(root: Path) -> dict[str, Cell]:
    """Every cell of the store at ``root``, verified; ``ArtifactError`` on any mismatch."""
    if not root.is_dir():
        raise ArtifactError([f"{root}: nothing to verify, no such directory"])
    cells, problems = _verified_cells(root)
    if problems:
        raise ArtifactError(problems)
    if not cells:
        raise ArtifactError([f"{root}: no cells (is this artifacts/<experiment>?)"])
    return cells


def verify_experiment(path: str | Path) -> list[str]:
    """Checks every cell of a store; returns one ``ok <cell>`` line per cell, or raises
    ``ArtifactError`` listing every mismatch."""
    return [f"ok {cell_id}" for cell_id in sorted(_checked_cells(Path(path)))]


class Experiment(Mapping[str, dict[str, Any]]):
    """A verified store: ``experiment[stage][table]`` is a polars DataFrame."""

    def __init__(self, path: Path, cells: dict[str, Cell], tables: dict[str, dict[str, Any]]):
        self.path = path
        self.cells = cells
        self.tables = tables

    def __getitem__(self, stage: str) -> dict[str, Any]:
        try:
            return self.tables[stage]
        except KeyError:
            raise KeyError(f"no stage {stage!r} with tables; stages: {sorted(self.tables)}") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self.tables)

    def __len__(self) -> int:
        return len(self.tables)

    def cell_frame(self) -> Any:
        """One row per cell: stage, cell, kind, seed, config hash, wall time, git revision
        and its axes."""
        import polars as pl

        rows = []
        for cell in self.cells.values():
            m = cell.manifest
            rows.append({
                "stage": cell.stage,
                "cell": cell.id,
                "kind": cell.kind,
                "seed": m["seed"],
                "config_hash": m["config_hash"],
                "wall_s": m["timings"]["wall_s"],
                "git_revision": m["provenance"].get("git_revision"),
                **{f"axis.{k}": v for k, v in cell.axes.items()},
            })
        return pl.DataFrame(rows, schema_overrides={"seed": pl.UInt64}, infer_schema_length=None)

    def __repr__(self) -> str:
        shown = ", ".join(f"{s}: {sorted(t)}" for s, t in sorted(self.tables.items()))
        return f"Experiment({str(self.path)!r}, {len(self.cells)} cells; {shown})"


def _with_axes(frame: Any, cell: Cell) -> Any:
    import polars as pl

    columns = [pl.lit(cell.id).alias("cell")]
    for name, value in cell.axes.items():
        label = name if name not in frame.columns and name != "cell" else f"axis.{name}"
        columns.append(pl.lit(value).alias(label))
    return frame.select(*columns, pl.all())


def read_experiment(path: str | Path, *, verify: bool = True) -> Experiment:
    """Reads every Parquet table of every cell of the store at ``path``
    (``artifacts/<experiment>``), after verifying it (``verify=False`` skips the store's
    checks but for each table's own checksum, taken before it is decoded; incomplete cells
    are still left out)."""
    import polars as pl

    root = Path(path)
    cells = _checked_cells(root) if verify else _unverified_cells(root)
    with_axes = {}
    for cid, c in cells.items():
        with _reading(c.path / CONFIG):
            with_axes[cid] = Cell(**{**c.__dict__, "axes": _axes(c, cells)})
    cells = with_axes
    parts: dict[str, dict[str, list[Any]]] = {}
    for cell in cells.values():
        for name in sorted(cell.manifest["files"]):
            if name.endswith(".parquet"):
                path = cell.file(name)
                # Never decode a table whose bytes are not the manifest's, even unverified:
                # polars' decoder can abort the process on a damaged page (it reserved
                # 2^61 bytes for one in the fuzz tests), which no `except` can catch.
                with _reading(path):
                    want = cell.manifest["files"][name]["sha256"]
                    if sha256_file(path)[0] != want:
                        raise ArtifactError([f"{path}: fails its checksum ({MANIFEST} says {want})"])
                try:
                    frame = _with_axes(pl.read_parquet(path), cell)
                except Exception as e:  # polars' errors for a damaged file are many kinds
                    raise ArtifactError([f"{path}: unreadable table ({e})"]) from e
                parts.setdefault(cell.stage, {}).setdefault(name[: -len(".parquet")], []).append(frame)
    tables = {
        stage: {t: pl.concat(frames, how="diagonal_relaxed") for t, frames in sorted(by.items())}
        for stage, by in sorted(parts.items())
    }
    return Experiment(root, cells, tables)


def _unverified_cells(root: Path) -> dict[str, Cell]:
    cells = {}
    for path in cell_dirs(root):
        manifest_path = path / MANIFEST
        if not manifest_path.is_file():
            continue
        with _reading(path):
            manifest = json.loads(manifest_path.read_bytes())
            config = tomllib.loads((path / CONFIG).read_text())
            if not isinstance(manifest.get("files"), dict):
                raise ValueError(f"{MANIFEST} holds no table of files")
            cells[manifest["cell"]] = Cell(
                id=manifest["cell"], stage=manifest["stage"], kind=manifest["kind"],
                path=path, config=config, manifest=manifest,
            )
    return cells
