r"""Plan grasp datasets from files to files with bounded memory: :func:`plan_file`.

The format: **npz shards**. A dataset is one ``.npz`` file or a directory of them (shards), each
holding arrays of B_k rows — ``points`` and ``normals`` (B_k, n, 3), ``mu`` (scalar, (B_k,) or
(B_k, n)), optional ``wrench`` ((6,) or (B_k, 6)), ``f_min``, ``f_max`` and
``torsional_friction`` (γ [m] of soft contacts, like μ) — as :func:`numpy.savez` writes them.
The results go to a directory: one ``part-KKKKK.npz`` per chunk (``forces`` (B, n, 3),
``status``, ``margin``, ``cone_margins`` (B, n), ``residual``, ``iterations``, ``cuts``,
``certified``, with torsional friction ``torsions`` (B, n), and ``rows``: where the chunk
starts in the input) and a ``summary.json``; :func:`load_results` joins them again.

Why npz shards (and not HDF5 or Parquet) for 10⁸ rows: they need nothing beyond numpy; every
worker reads its own rows and writes its own part file, so nothing but a few counters passes
through the scheduler and no file is written by two processes (HDF5 needs a single writer or
MPI; Parquet wants tables, not (B, n, 3) tensors); the members of an uncompressed ``.npz`` are
read by byte range — a chunk of rows is one ``seek`` and one ``read``, so memory is the chunk,
whatever the file's size; a run that stops is resumed by skipping the parts that exist; shards
live on any shared file system a cluster mounts. A dataset of 10⁸ four-contact grasps is ~34 GB
of input in, e.g., 400 shards of 250 000 rows; the results ~20 GB.
"""

from __future__ import annotations

import json
import os
import time
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from handctrl._validation import as_bool, as_int
from handctrl.errors import GraspError
from handctrl.planning.arrays import BatchInputs, BatchPlan, _measures, batch_inputs, plan_rows
from handctrl.planning.engines import chunk_rows, cpu_count, run_chunks
from handctrl.planning.options import PlanOptions

__all__ = ["FIELDS", "Shard", "load_results", "open_dataset", "peak_rss", "plan_file"]

#: The input arrays of a shard (the first two required).
FIELDS = ("points", "normals", "mu", "wrench", "f_min", "f_max", "torsional_friction")


@dataclass(frozen=True)
class _Member:
    """Where one array of an npz lies: a byte offset for a stored (uncompressed) member."""

    name: str
    shape: tuple[int, ...]
    dtype: str
    offset: int | None  #: None: compressed, read whole


@dataclass(frozen=True)
class Shard:
    """One input file: its rows, contacts and arrays."""

    path: str
    rows: int
    contacts: int
    members: tuple[_Member, ...]

    def read(self, lo: int, hi: int) -> BatchInputs:
        """Rows [lo, hi), validated (only those bytes are read from stored members)."""
        arrays: dict[str, Any] = {}
        with open(self.path, "rb") as fh:
            for m in self.members:
                arrays[m.name] = _read_member(self.path, fh, m, lo, hi, self.rows)
        try:
            return batch_inputs(**{k: arrays.get(k) for k in FIELDS if k in arrays or k in ("mu",)})
        except GraspError as err:
            raise GraspError(
                f"{self.path}: {err.argument}", err.expected, err.received, detail=err.detail
            ) from None


def _read_member(path: str, fh: Any, m: _Member, lo: int, hi: int, rows: int) -> np.ndarray:
    """Rows [lo, hi) of a member (a per-row array) or the whole of a shared one (scalar, (6,))."""
    per_row = (
        len(m.shape) >= 1 and m.shape[0] == rows and not (m.name == "wrench" and m.shape == (6,))
    )
    if m.offset is None:  # compressed: the whole member (bounded by the shard's size)
        with np.load(path) as z:
            a = np.asarray(z[m.name])
        return a[lo:hi] if per_row else a
    dtype = np.dtype(m.dtype)
    if not per_row:
        fh.seek(m.offset)
        count = int(np.prod(m.shape))
        return np.fromfile(fh, dtype=dtype, count=count).reshape(m.shape)
    row = int(np.prod(m.shape[1:])) if len(m.shape) > 1 else 1
    fh.seek(m.offset + lo * row * dtype.itemsize)
    a = np.fromfile(fh, dtype=dtype, count=(hi - lo) * row)
    return a.reshape((hi - lo, *m.shape[1:]))


def _members(path: str) -> tuple[_Member, ...]:
    """The arrays of an npz and their byte offsets (numpy's .npy header parsed in place)."""
    out = []
    with zipfile.ZipFile(path) as zf, open(path, "rb") as fh:
        for info in zf.infolist():
            name = info.filename.removesuffix(".npy")
            with zf.open(info) as member:
                version = np.lib.format.read_magic(member)
                read = (
                    np.lib.format.read_array_header_1_0
                    if version == (1, 0)
                    else np.lib.format.read_array_header_2_0
                )
                shape, fortran, dtype = read(member)
                header = member.tell()
            if fortran or dtype.hasobject:
                raise GraspError(name, "a C-ordered numeric array", f"{dtype} in {path}")
            offset = None
            if info.compress_type == zipfile.ZIP_STORED:
                fh.seek(info.header_offset + 26)
                lengths = np.frombuffer(fh.read(4), dtype="<u2")
                offset = info.header_offset + 30 + int(lengths[0]) + int(lengths[1]) + header
            out.append(_Member(name, tuple(shape), dtype.str, offset))
    return tuple(out)


def open_dataset(path: str | os.PathLike[str]) -> list[Shard]:
    """The shards of a dataset: one ``.npz`` or a directory of them (sorted by name)."""
    p = Path(path)
    files = sorted(p.glob("*.npz")) if p.is_dir() else [p]
    if not files or not all(f.is_file() for f in files):
        raise GraspError("input", "an .npz file or a directory of .npz shards", str(path))
    shards = []
    for f in files:
        try:
            members = _members(str(f))
        except (zipfile.BadZipFile, ValueError, OSError) as err:
            raise GraspError(
                "input", "an .npz file written by numpy.savez", f"{f} ({err})"
            ) from None
        names = {m.name: m for m in members}
        for need in ("points", "normals", "mu"):
            if need not in names:
                raise GraspError(
                    "input", f"arrays {FIELDS[:3]} in every shard", f"{f} lacks {need!r}"
                )
        shape = names["points"].shape
        if len(shape) != 3 or shape[2] != 3:
            raise GraspError(f"{f}: points", "shape (B, n, 3)", f"shape {shape}")
        extra = sorted(set(names) - set(FIELDS))
        if extra:
            raise GraspError("input", f"only the arrays {FIELDS}", f"{f} has {extra}")
        shards.append(Shard(str(f), shape[0], shape[1], members))
    return shards


def _file_task(
    shard: Shard, lo: int, hi: int, start: int, part: str, options: PlanOptions
) -> dict[str, Any]:
    """One chunk in a worker: read rows [lo, hi) of ``shard``, plan them, write ``part``;
    only counters come back.
    """
    t0 = time.perf_counter()
    inputs = shard.read(lo, hi)
    out = plan_rows(inputs, options)
    tau = out.get("torsions")
    resid, cone = _measures(
        inputs, np.nan_to_num(out["forces"]), None if tau is None else np.nan_to_num(tau)
    )
    empty = out["status"] >= 2
    resid[empty], cone[empty] = np.nan, np.nan
    tmp = part + ".tmp.npz"
    arrays: dict[str, Any] = {"rows": np.array([start, hi - lo]), "residual": resid, **out}
    np.savez(tmp, cone_margins=cone, **arrays)
    os.replace(tmp, part)
    counts = np.bincount(out["status"].astype(np.int64), minlength=4)
    return {
        "rows": hi - lo,
        "counts": counts.tolist(),
        "seconds": time.perf_counter() - t0,
        "peak_rss": peak_rss(),
    }


def peak_rss() -> int:
    """The peak resident memory of this process [bytes] (Linux: VmHWM; else ru_maxrss)."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) * 1024
    except OSError:  # pragma: no cover - not Linux
        pass
    import resource  # pragma: no cover

    return int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) * 1024  # pragma: no cover


def plan_file(
    src: str | os.PathLike[str],
    dst: str | os.PathLike[str],
    options: PlanOptions | None = None,
    *,
    workers: int | None = None,
    engine: str = "process",
    chunk: int | None = None,
    progress: bool | None = None,
    resume: bool = False,
    **overrides: Any,
) -> dict[str, Any]:
    """Plan every grasp of the dataset ``src`` into the result directory ``dst`` (module
    docstring) and return the summary (also written to ``dst/summary.json``).

    Memory stays that of one chunk per worker (``chunk`` rows, default
    :data:`~handctrl.planning.engines.CHUNK`), whatever the size of the dataset. With
    ``resume`` the parts already in ``dst`` are kept and skipped.
    """
    t0 = time.perf_counter()
    opts = PlanOptions.resolve(options, overrides)
    workers = cpu_count() if workers is None else as_int("workers", workers, minimum=1)
    resume = as_bool("resume", resume)
    size = None if chunk is None else as_int("chunk", chunk, minimum=1)
    shards = open_dataset(src)
    out = Path(dst)
    if out.exists() and not out.is_dir():
        raise GraspError("output", "a directory for the result parts", f"{dst} is a file")
    out.mkdir(parents=True, exist_ok=True)
    if not resume and any(out.glob("part-*.npz")):
        raise GraspError("output", "an empty directory (or resume=True)", f"{dst} has parts")
    total = sum(s.rows for s in shards)
    calls: list[tuple[Any, ...]] = []
    sizes: list[int] = []
    start = 0
    for s in shards:
        for lo, hi in chunk_rows(s.rows, workers, size if size else min(s.rows, 4096) or 1):
            part = str(out / f"part-{len(sizes):05d}.npz")
            sizes.append(hi - lo)
            if not (resume and os.path.exists(part)):
                calls.append((s, lo, hi, start + lo, part, opts))
        start += s.rows
    bar = None
    if (progress is None and total >= 10_000 and os.isatty(2)) or progress:
        from tqdm import tqdm

        bar = tqdm(total=total, initial=total - sum(c[2] - c[1] for c in calls), unit="grasp")
    try:
        done = run_chunks(
            _file_task,
            calls,
            [c[2] - c[1] for c in calls],
            engine=engine,
            workers=workers,
            progress=None if bar is None else bar.update,
        )
    finally:
        if bar is not None:
            bar.close()
    counts = np.sum([d["counts"] for d in done], axis=0) if done else np.zeros(4, dtype=int)
    names = ("stable", "unstable", "infeasible", "failed")
    summary = {
        "input": str(src),
        "output": str(dst),
        "rows": total,
        "planned": int(sum(d["rows"] for d in done)),
        "parts": len(sizes),
        "counts": {k: int(v) for k, v in zip(names, counts, strict=True)},
        "engine": engine,
        "workers": workers,
        "seconds": time.perf_counter() - t0,
        "worker_seconds": float(sum(d["seconds"] for d in done)),
        "worker_peak_rss": max((d["peak_rss"] for d in done), default=0),
        "peak_rss": peak_rss(),
        "options": {k: _plain(v) for k, v in vars(opts).items()},
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n", encoding="utf-8")
    return summary


def _plain(value: Any) -> Any:
    """A JSON value of an option."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    return value


def load_results(src: str | os.PathLike[str], dst: str | os.PathLike[str]) -> BatchPlan:
    """The :class:`~handctrl.planning.arrays.BatchPlan` of a finished :func:`plan_file` run
    (inputs read again from ``src``; all in memory: for datasets that fit).
    """
    shards = open_dataset(src)
    inputs = [s.read(0, s.rows) for s in shards]
    soft = any(x.torsional_friction is not None for x in inputs)
    if soft:  # a shard without γ: hard contacts, γ = 0
        inputs = [
            x
            if x.torsional_friction is not None
            else x._replace(torsional_friction=np.zeros(x.mu.shape))
            for x in inputs
        ]
    pts, nrm, mu, w, lo, hi = (
        np.concatenate([getattr(x, f) for x in inputs]) for f in BatchInputs._fields[:6]
    )
    gamma = np.concatenate([x.torsional_friction for x in inputs]) if soft else None
    joined = BatchInputs(pts, nrm, mu, w, lo, hi, gamma)
    parts = sorted(Path(dst).glob("part-*.npz"))
    keys = ("forces", "status", "margin", "iterations", "cuts", "certified")
    arrays: dict[str, list[np.ndarray]] = {k: [] for k in (*keys, "torsions")}
    for p in parts:
        with np.load(p) as z:
            for k in keys:
                arrays[k].append(z[k])
            if soft:  # the parts of hard shards have none: 0 where there are forces
                hard = np.where((z["status"] <= 1)[:, None], 0.0, np.nan)
                arrays["torsions"].append(
                    z["torsions"] if "torsions" in z else hard * np.ones(z["forces"].shape[:2])
                )
    if not soft:
        del arrays["torsions"]
    summary = json.loads((Path(dst) / "summary.json").read_text(encoding="utf-8"))
    options = PlanOptions(**summary["options"])
    return BatchPlan.from_arrays(joined, options, {k: np.concatenate(v) for k, v in arrays.items()})
