"""containment: robust containment control of uncertain Euler-Lagrange networks (Klotz, Cheng &
Dixon, IJRNC 2016), from Python. The same Rust core as the `containment` CLI and app, so a run
here has the CLI's bits (its ``summary["state_digest"]`` equals ``containment run``'s).

    >>> import containment
    >>> s = containment.Scenario.from_preset("paper")
    >>> r = containment.run(s, t_end=20.0)
    >>> r["e1_norm"][-1] < r["e1_norm"][0]
    True

``run`` returns numpy arrays (``t``, ``q``, ``qd``, ``e1``, ``tau``, ``hull_distance``, ...) and the
summary dict; ``check`` the check report; ``sweep`` a sweep file's results as a dict of columns,
here or on a Dask cluster (``backend="dask"``).
Bad input raises ``ValueError`` naming the field and the fix.
"""

from __future__ import annotations

import os
from typing import Any, Dict, Iterable, List, Optional

import numpy as np

from ._core import Scenario, run, run_digest
from ._core import check_scenario as check
from ._core import presets_list as presets
from ._core import sweep_text as _sweep_text

__all__ = ["Scenario", "presets", "run", "run_digest", "check", "sweep"]


def _read_spec(spec: str) -> tuple[str, str]:
    """A sweep file path, or the sweep's TOML text itself; returns (text, base directory)."""
    if "\n" not in spec and os.path.exists(spec):
        with open(spec, encoding="utf-8") as f:
            return f.read(), os.path.dirname(os.path.abspath(spec))
    return spec, os.getcwd()


def _run_chunk(text: str, base_dir: str, runs: List[int]) -> Dict[str, Any]:
    """One cluster task: the rows of `runs` (module level, so workers can import it), on one
    thread: the cluster's workers are the parallelism."""
    return _sweep_text(text, base_dir, runs, 1)


def _concat(parts: List[Dict[str, Any]]) -> Dict[str, Any]:
    out: Dict[str, Any] = {}
    for key in parts[0]:
        if key == "num_runs":
            out[key] = parts[0][key]
        elif isinstance(parts[0][key], np.ndarray):
            out[key] = np.concatenate([p[key] for p in parts])
        else:
            out[key] = [v for p in parts for v in p[key]]
    return out


def _sweep_dask(text: str, base_dir: str, runs: Optional[List[int]], address: Optional[str],
                n_workers: int, chunk_size: Optional[int]) -> Dict[str, Any]:
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ValueError("backend='dask' needs Dask's distributed scheduler: "
                         "pip install 'dask[distributed]'") from e
    # Validates the sweep here, before any worker starts, and counts its runs.
    total = _sweep_text(text, base_dir, [])["num_runs"]
    todo = list(range(total)) if runs is None else runs
    if not todo:
        return _sweep_text(text, base_dir, [])
    size = chunk_size or max(1, len(todo) // (4 * max(1, n_workers)))
    chunks = [todo[i:i + size] for i in range(0, len(todo), size)]
    cluster = None
    if address is None:
        # A local cluster on the loopback interface only, one single-threaded process per worker.
        cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True,
                               host="127.0.0.1", dashboard_address=None)
        client = Client(cluster)
    else:
        client = Client(address)
    try:
        futures = client.map(_run_chunk, [text] * len(chunks), [base_dir] * len(chunks), chunks,
                             pure=False)
        parts = client.gather(futures)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return _concat(parts)


def sweep(spec: str, runs: Optional[Iterable[int]] = None, backend: str = "local", *,
          address: Optional[str] = None, n_workers: int = 2,
          chunk_size: Optional[int] = None, threads: Optional[int] = None) -> Dict[str, Any]:
    """Run a sweep (a sweep file's path or its TOML text, as for ``containment sweep``).

    Returns a dict of columns, one entry per run in the order of ``runs`` (all runs in run order
    by default): ``run``, each axis path, ``seed``, each metric (numpy float arrays, NaN where
    undefined), ``completed``, ``error`` and ``state_digest``.

    ``backend="local"`` runs in this process, on ``threads`` threads (all cores by default), without
    holding the GIL; Ctrl-C stops it with ``KeyboardInterrupt``. ``backend="dask"`` spreads chunks of runs over a Dask
    cluster: the scheduler at ``address`` (e.g. ``"tcp://10.0.0.5:8786"``), or, without one, a
    ``LocalCluster`` of ``n_workers`` single-threaded processes on 127.0.0.1, closed afterwards.
    The rows are the same bits either way. A file ``base`` must be readable by every worker.
    """
    text, base_dir = _read_spec(spec)
    selected = None if runs is None else [int(k) for k in runs]
    if backend == "local":
        cols = _sweep_text(text, base_dir, selected, threads)
    elif backend == "dask":
        if n_workers < 1:
            raise ValueError(f"n_workers = {n_workers}: give at least 1")
        cols = _sweep_dask(text, base_dir, selected, address, n_workers, chunk_size)
    else:
        raise ValueError(f"backend={backend!r}: use 'local' or 'dask'")
    cols["run"] = np.asarray(cols["run"], dtype=np.int64)
    return cols
