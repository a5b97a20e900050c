"""cellsim from Python: colony simulations with the CellSim3D force field, the
kinetic-roughening analysis of ``cellsim analyze`` and the readers of cellsim's files.

Everything runs in the Rust library the command-line tool is built from, so a
``Simulation`` gives bit for bit what ``cellsim run`` gives for the same
configuration and seed, and ``analyze`` the numbers ``cellsim analyze`` writes.

>>> import cellsim
>>> sim = cellsim.Simulation("demo", steps=200)
>>> sim.run()
>>> sim.step_count
200
"""

from __future__ import annotations

import json
from typing import Any, Dict, Mapping, Optional

import numpy as np

from . import _cellsim
from ._cellsim import Error, Simulation, presets, read_checkpoint, read_trajectory

__all__ = [
    "Analysis",
    "Error",
    "Simulation",
    "analyze",
    "ensemble",
    "presets",
    "read_checkpoint",
    "read_trajectory",
    "resume",
    "run",
    "study",
]
__version__ = _cellsim.__version__


class Analysis:
    """The result of :func:`analyze`.

    ``report`` is the content of the ``exponents.json`` that ``cellsim analyze``
    writes (a dict, as ``json.load`` gives it); ``curves`` the curve CSVs it
    writes, as dicts of numpy arrays keyed by file name without ``.csv``
    (``timeseries``, ``local_width``, ``correlation``, ``structure_factor``,
    ``structure_factor_binned``, ``fluctuations``, ``covariance``,
    ``box_counts_front``, ``box_counts_colony``) and then by column; an empty
    CSV field (the standard error of a single run) is NaN. ``summary`` is the
    table the command prints.
    """

    def __init__(self, report: Dict[str, Any], curves: Dict[str, Dict[str, np.ndarray]], summary: str):
        self.report = report
        self.curves = curves
        self.summary = summary

    @property
    def exponents(self) -> Dict[str, Any]:
        """The exponents, as in ``exponents.json``."""
        return self.report["exponents"]

    def __getitem__(self, key: str) -> Any:
        return self.report[key]

    def __repr__(self) -> str:
        return f"Analysis(geometry={self.report['geometry']!r}, n_runs={self.report['n_runs']}, n_times={self.report['n_times']})"


def _wrap(result) -> Analysis:
    text, summary, curves = result
    return Analysis(json.loads(text), curves, summary)


def _is_table(data: Any) -> bool:
    return hasattr(data, "columns") and hasattr(data, "__getitem__") or isinstance(data, Mapping)


def _table(data: Any, name: str, options: Dict[str, Any]) -> Analysis:
    names = list(data.columns) if hasattr(data, "columns") else list(data.keys())
    lower = [str(n).strip().lower() for n in names]
    if "run" not in lower or "t" not in lower:
        missing = [c for c in ("run", "t") if c not in lower]
        raise Error(
            f"{name}: missing column(s) {', '.join(missing)}; the columns are [{','.join(lower)}]; "
            "valid layouts are 'run,t,x,h' (linear profiles), 'run,t,theta,r' (radial fronts) "
            "and 'run,t,x,y' (point sets), in any order, extra columns ignored"
        )
    columns: Dict[str, np.ndarray] = {}
    run = None
    for n, low in zip(names, lower):
        col = np.asarray(data[n])
        if low == "run":
            run = col
            continue
        if low in ("t", "x", "h", "theta", "r", "y"):
            if col.dtype.kind not in "fiu":
                raise Error(
                    f"{name}: column '{n}' has dtype {col.dtype}; expected numbers (float or int)"
                )
            columns[low] = np.ascontiguousarray(col, dtype=np.float64)
    if run is None or run.ndim != 1:
        raise Error(f"{name}: the 'run' column must be one-dimensional")
    # Run labels as the CSV reader has them: the text of each value, in order of first appearance.
    labels = np.array([str(v) for v in run.tolist()]) if run.dtype.kind != "U" else run
    uniq, first, index = np.unique(labels, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    runs = [str(uniq[i]) for i in order]
    return _wrap(
        _cellsim.analyze_table(
            [str(n) for n in names], columns, runs, rank[index.reshape(-1)].astype(np.int64), name=name, **options
        )
    )


def analyze(
    data: Any,
    times: Optional[Any] = None,
    *,
    x: Optional[Any] = None,
    x0: float = 0.0,
    name: Optional[str] = None,
    **options: Any,
) -> Analysis:
    """Kinetic-roughening analysis, as ``cellsim analyze`` does it.

    ``data`` is either

    * a float64 array of shape (runs, times, positions): heights h(x, t)
      (``geometry="linear"``, the default) or radii r(theta, t)
      (``geometry="radial"``) at ``times``, on a uniform grid given by ``x``
      (its first value and ``(x[-1] - x[0]) / (n - 1)``, as the CSV reader
      reads a grid) or by ``x0`` and ``dx`` (default 1 for linear fronts,
      2 pi / positions for radial ones); or
    * a table with the columns of a CSV layout, ``run,t,x,h``,
      ``run,t,theta,r`` or ``run,t,x,y`` (a pandas DataFrame, or a dict of
      arrays), read exactly as the CSV file with those rows would be.

    The options are those of ``cellsim analyze``, with underscores:
    ``geometry``, ``layout`` ("profiles", "radial", "points"), ``dx``,
    ``x_range``, ``bins``, ``arc_length``, ``max_empty``, ``open``, the windows
    ``velocity_window``, ``beta_window``, ``alpha_loc_window``,
    ``zeta_window``, ``crossover_window``, ``lambda_window``, ``k_window``,
    ``df_window``, ``df_colony_window`` as pairs ``(A, B)``, ``detrend``
    ("mean" or "linear"), ``time``, ``all_times``, ``class_sigma``,
    ``class_tolerance``, ``per_decade``. ``name`` is the ``input`` of the
    report. Invalid input raises :class:`cellsim.Error` (a ValueError) with the
    command's message.
    """
    if _is_table(data) and not isinstance(data, np.ndarray):
        if times is not None or x is not None:
            raise Error("a table carries its own times and grid; pass times and x only with an array")
        return _table(data, name or "<table>", options)
    if times is None:
        raise Error(
            "times is missing: an array of heights (runs, times, positions) needs the times of its axis 1"
        )
    return _wrap(
        _cellsim.analyze_heights(data, times, x=x, x0=x0, name=name or "<array>", **options)
    )


def run(
    config: Any = None,
    out: Any = "cellsim-out",
    *,
    seed: Optional[int] = None,
    steps: Optional[int] = None,
    checkpoint_every: int = 0,
    vtp_every: int = 0,
    xyz_every: int = 0,
    xyz_nodes: bool = False,
    traj_every: int = 0,
    max_speed: Optional[float] = None,
    run_id: int = 0,
    overwrite: bool = False,
) -> Dict[str, Any]:
    """Runs ``config`` (as :class:`Simulation` takes it) into the folder ``out``
    with the files ``cellsim run`` writes there and the same options (its
    ``--checkpoint-every``, ``--vtp-every``, ...), bit for bit as the command
    writes them. Returns the run's ``run.json`` as a dict. A folder holding an
    earlier run is refused unless ``overwrite``; Ctrl-C stops after a whole step
    with every output complete (a checkpointed run continues with
    :func:`resume`)."""
    text = _cellsim.run_to(
        config, out, seed=seed, steps=steps, checkpoint_every=checkpoint_every,
        vtp_every=vtp_every, xyz_every=xyz_every, xyz_nodes=xyz_nodes,
        traj_every=traj_every, max_speed=max_speed, run_id=run_id, overwrite=overwrite,
    )
    return json.loads(text)


def resume(out: Any) -> Dict[str, Any]:
    """Continues the checkpointed run in the folder ``out`` from its newest
    checkpoint to its end, as ``cellsim resume OUT`` does; returns its
    ``run.json`` as a dict."""
    return json.loads(_cellsim.resume_run(out))


def ensemble(
    config: Any = None,
    out: Any = "cellsim-ensemble",
    runs: int = 10,
    *,
    seed: Optional[int] = None,
    steps: Optional[int] = None,
    output_every: Optional[int] = None,
    threads: Optional[int] = None,
) -> str:
    """Runs the ``runs`` replicates of ``config`` (as :class:`Simulation` takes
    it; ``seed`` is the master seed) into the folder ``out`` as ``cellsim
    ensemble`` does: the same replicate seeds, files and bits, one replicate per
    thread, finished replicates skipped. Ctrl-C stops every replicate after a
    whole step with its outputs complete; the same call continues them from
    their checkpoints. Returns the path of the combined cell centres
    (``centres.csv``, ``run,t,x,y``)."""
    return str(_cellsim.ensemble_to(
        config, out, runs, seed=seed, steps=steps, output_every=output_every,
        threads=threads,
    ))


def study(
    config: Any = None,
    out: Any = "cellsim-study",
    runs: int = 10,
    *,
    seed: Optional[int] = None,
    steps: Optional[int] = None,
    output_every: Optional[int] = None,
    threads: Optional[int] = None,
    dx: Optional[float] = None,
    max_empty: float = 0.25,
) -> Dict[str, Any]:
    """Runs the ensemble as :func:`ensemble` does, then its roughening analysis
    as ``cellsim study`` writes it into ``out``: ``table.md`` and
    ``table.json`` (the paper's Table III form, with the paper's values for its
    presets), ``replicates.csv``, ``analysis/``, the plots, the first
    replicate's pictures and, for a colony of several cell types, the
    composition of its front. ``dx`` and ``max_empty`` are ``cellsim study``'s
    ``--dx`` and ``--max-empty``. Returns a dict: ``table`` (the Markdown
    table) and ``files`` (every file written)."""
    result = _cellsim.study_to(
        config, out, runs, seed=seed, steps=steps, output_every=output_every,
        threads=threads, dx=dx, max_empty=max_empty,
    )
    return {"table": result["table"], "files": [str(f) for f in result["files"]]}
