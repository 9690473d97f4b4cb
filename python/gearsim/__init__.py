"""gearsim from Python: landing-gear runs, studies and optimisations.

Time histories come back as Arrow data through the Arrow PyCapsule interface
(``__arrow_c_stream__``), so ``polars.DataFrame``, ``pyarrow.table`` and DuckDB take them
without a copy; a study's Parquet dataset is read as pyarrow tables or scanned lazily as
polars LazyFrames. Cases run in Rust with the GIL released.

    import gearsim, polars as pl

    history, summary = gearsim.run("studies/configs/main_gear_drop_3p05_spinup.toml",
                                   set={"scenario.sink_rate": 3.66})
    df = pl.DataFrame(history)

    study = gearsim.Study("studies/drop_envelope.toml")
    study.run(progress=lambda done, total, failed: print(done, "/", total))
    study.envelope()            # pyarrow.Table
    study.cases(lazy=True)      # polars.LazyFrame over the hive-partitioned dataset

Bad input raises :class:`ConfigError`, which names the file, the field, the value and the
rule of each problem. Ctrl-C stops a study after its running cases; the finished batches
are kept, and ``study.run(resume=True)`` finishes it.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Optional, Sequence, Tuple, Union

from . import _gearsim
from ._errors import ConfigError
from ._gearsim import TimeHistory

__all__ = ["run", "check", "Study", "optimize", "report", "Run", "TimeHistory", "ConfigError", "__version__"]

__version__: str = _gearsim.__version__

PathLike = Union[str, "os.PathLike[str]"]


def _toml(v: Any) -> str:
    """A Python value as a TOML literal, for an override."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, Mapping):
        return "{" + ", ".join(f"{k} = {_toml(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} ({type(v).__name__}) as a configuration value")


def _overrides(set: Optional[Mapping[str, Any]]) -> list[str]:
    return [f"{k}={_toml(v)}" for k, v in (set or {}).items()]


class Run:
    """One case's results: ``history`` (a :class:`TimeHistory`, Arrow data), ``summary``
    (the scenario's summary, a dict), ``metrics`` (name → value) and ``status``.

    It unpacks as ``history, summary = gearsim.run(...)``, and is itself Arrow data
    (its history), so ``polars.DataFrame(gearsim.run(...))`` works too.
    """

    def __init__(self, history: TimeHistory, summary: dict, metrics: dict, status: dict):
        self.history = history
        self.summary = summary
        self.metrics = metrics
        self.status = status

    def __iter__(self) -> Iterator[Any]:
        return iter((self.history, self.summary))

    def to_arrow(self) -> Any:
        """The history as a pyarrow Table (its buffers shared, not copied)."""
        import pyarrow as pa

        return pa.table(self.history)

    def to_polars(self) -> Any:
        """The history as a polars DataFrame. (``pl.DataFrame(history)`` does the same;
        ``pl.from_arrow(history)`` gives one struct Series for a bare Arrow stream.)"""
        import polars as pl

        return pl.DataFrame(self.history)

    def to_pandas(self) -> Any:
        """The history as a pandas DataFrame (through pyarrow)."""
        return self.to_arrow().to_pandas()

    def __arrow_c_stream__(self, requested_schema: Any = None) -> Any:
        return self.history.__arrow_c_stream__(requested_schema)

    def __repr__(self) -> str:
        return f"Run({self.status.get('status', '?')}, {self.history!r}, {len(self.metrics)} metrics)"


def run(config: PathLike, set: Optional[Mapping[str, Any]] = None) -> Run:
    """Runs a configuration (trim, integrate) and returns its :class:`Run`.

    ``set`` overrides values by dotted path, as ``gearsim run --set`` does, e.g.
    ``{"scenario.sink_rate": 3.66, "gear.main.oleo.discharge_coefficient": 0.72}``.
    Raises :class:`ConfigError` on bad input. Ctrl-C stops the run (KeyboardInterrupt).
    """
    history, summary, metrics, status = _gearsim.run(os.fspath(config), _overrides(set))
    return Run(history, json.loads(summary), json.loads(metrics), json.loads(status))


def check(config: PathLike, set: Optional[Mapping[str, Any]] = None) -> str:
    """Checks a configuration and assembles its system; raises :class:`ConfigError` with
    every problem (file, field, value, rule), or returns a one-line confirmation."""
    return _gearsim.check(os.fspath(config), _overrides(set))


def report(results: PathLike, out: Optional[PathLike] = None) -> Path:
    """Writes the self-contained HTML report of a results folder (a study, an
    optimisation or a run) to ``out`` (default ``results/report.html``); returns its path."""
    return Path(_gearsim.report(os.fspath(results), None if out is None else os.fspath(out)))


def optimize(problem: PathLike, out: Optional[PathLike] = None, threads: Optional[int] = None, report: bool = False) -> dict:
    """Runs an optimisation problem file (``gearsim optimize``) into ``out`` (default
    ``results/<name>``) and returns its report: termination, iterations, baseline and
    optimum objective, the variables and each load case's metrics."""
    out = Path(out) if out is not None else _gearsim.default_out(os.fspath(problem))
    r = json.loads(_gearsim.optimize(os.fspath(problem), os.fspath(out), threads, report))
    r["out"] = str(out)
    return r


Progress = Callable[[int, int, int], Any]


class Study:
    """A study file (``gearsim study``) and its results folder.

    Loading validates the study (raising :class:`ConfigError`); :meth:`run` runs it, and
    :meth:`cases`, :meth:`envelope`, :meth:`grouped` and :meth:`sensitivity` read what it
    wrote, as pyarrow tables or (``lazy=True``) polars LazyFrames over the Parquet files.
    """

    def __init__(self, path: PathLike, out: Optional[PathLike] = None):
        self.path = Path(path)
        self.name, self.case_count, self.plan = _gearsim.study_plan(os.fspath(self.path))
        self.out = Path(out) if out is not None else Path(_gearsim.default_out(os.fspath(self.path)))

    def __repr__(self) -> str:
        return f"Study({self.name!r}, {self.case_count} cases, out={str(self.out)!r})"

    def run(
        self,
        threads: Optional[int] = None,
        shard: Union[None, str, Tuple[int, int]] = None,
        resume: bool = False,
        progress: Optional[Progress] = None,
        report: bool = False,
    ) -> dict:
        """Runs the cases (or one shard, ``(i, n)`` or ``"i/n"``) on ``threads`` worker
        threads (default: all cores), with the GIL released. ``progress(done, total,
        failed)`` is called as cases finish (about ten times a second). After a complete
        run the envelopes, sensitivity indices and critical histories are written, and
        the HTML report with ``report=True``. Returns the run report (cases run, resumed,
        failed, wall time). Ctrl-C raises KeyboardInterrupt after the running cases
        stop; the finished batches are kept and ``resume=True`` finishes the study."""
        if shard is None:
            sh = (0, 1)
        elif isinstance(shard, str):
            i, _, n = shard.partition("/")
            sh = (int(i), int(n))
        else:
            sh = (int(shard[0]), int(shard[1]))
        return json.loads(_gearsim.study_run(os.fspath(self.path), os.fspath(self.out), threads, sh, resume, progress, report))

    def _table(self, path: Path, lazy: bool) -> Any:
        if not path.exists():
            raise FileNotFoundError(f"{path}: not written yet (run the study to completion first)")
        if lazy:
            import polars as pl

            return pl.scan_parquet(path)
        import pyarrow.parquet as pq

        return pq.read_table(path)

    def cases(self, lazy: bool = False) -> Any:
        """One row per case: parameters, metrics, status, message, wall time (and the
        ``shard`` partition column). A pyarrow Table, or a polars LazyFrame."""
        root = self.out / "cases"
        if not root.exists():
            raise FileNotFoundError(f"{root}: no cases yet (run the study first)")
        if lazy:
            import polars as pl

            return pl.scan_parquet(str(root / "**" / "*.parquet"), hive_partitioning=True)
        import pyarrow.dataset as ds

        return ds.dataset(root, format="parquet", partitioning="hive").to_table().sort_by("case_id")

    def envelope(self, lazy: bool = False) -> Any:
        """Each metric's maximum and minimum with its critical case and parameters."""
        return self._table(self.out / "envelope.parquet", lazy)

    def grouped(self, name: str, lazy: bool = False) -> Any:
        """A grouped envelope declared in the study (``[[envelopes]] name``)."""
        return self._table(self.out / f"envelope_{name}.parquet", lazy)

    def sensitivity(self, lazy: bool = False) -> Any:
        """Sobol' first-order and total indices with their intervals (Saltelli designs)."""
        return self._table(self.out / "sensitivity.parquet", lazy)

    def report(self, out: Optional[PathLike] = None) -> Path:
        """Writes the study's HTML report; returns its path."""
        return report(self.out, out)
