"""The Python package end to end, against the real simulator (no mocks): a run's history
reaches pyarrow, polars and DuckDB through the Arrow PyCapsule interface without a copy,
overrides change the physics, bad input raises ConfigError naming file, field, value and
rule, a study runs with progress and the GIL released, its tables read back, Ctrl-C stops
it cleanly and it resumes, and an optimisation returns its report."""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import duckdb
import polars as pl
import pyarrow as pa
import pytest

import gearsim

ROOT = Path(__file__).resolve().parents[2]
DROP = ROOT / "studies/configs/main_gear_drop_3p05_spinup.toml"


def small_study(tmp: Path, samples: int = 5, batch: int = 4, config: Path = DROP, extra: str = "") -> Path:
    """2 weight/sink rows × 2 speeds × `samples` Monte Carlo draws of C_d."""
    p = tmp / "small.toml"
    p.write_text(
        f"""name = "small"
config = "{config}"
seed = 11
batch_size = {batch}
{extra}
[[parameters]]
name = "drop_mass"
path = "aircraft.mass"
unit = "kg"
[[parameters]]
name = "sink_rate"
path = "scenario.sink_rate"
unit = "m/s"
[[parameters]]
name = "forward_speed"
path = "scenario.forward_speed"
values = [0.0, 70.0]
[[parameters]]
name = "cd"
path = "oleo.discharge_coefficient"
distribution = {{ kind = "normal", mean = 0.69, sd = 0.03 }}
[[design]]
kind = "list"
parameters = ["drop_mass", "sink_rate"]
rows = [[33370.0, 3.05], [38470.0, 1.83]]
[[design]]
kind = "grid"
parameters = ["forward_speed"]
[[design]]
kind = "monte_carlo"
parameters = ["cd"]
samples = {samples}
[[envelopes]]
name = "by_sink"
by = ["sink_rate"]
metrics = ["main_peak_vertical_load"]
[time_histories]
cases = "critical"
"""
    )
    return p


def test_run_history_is_arrow_without_a_copy():
    """pyarrow (pa.table), polars (pl.DataFrame) and DuckDB read the history through
    __arrow_c_stream__; two imports see the same buffer address (the Rust memory itself,
    not a copy); units ride in the field metadata; the summary's peak load is the recorded
    channel's maximum or a little above it: the metric locates the peak between recorded
    steps, by up to 1e-4 of it at the default tolerance (6e-5 on the shipped drop)."""
    r = gearsim.run(DROP, set={"output.every": 1})
    history, summary = r
    assert r.status["status"] == "completed"
    t1, t2 = pa.table(history), pa.table(history)
    assert t1.num_rows == history.num_rows > 100
    a1 = t1.column("gear.main.vertical_load").chunks[0].buffers()[1].address
    a2 = t2.column("gear.main.vertical_load").chunks[0].buffers()[1].address
    assert a1 == a2, "each import copied the data"
    assert t1.schema.field("gear.main.vertical_load").metadata[b"unit"] == b"N"
    df = pl.DataFrame(history)
    assert df.height == t1.num_rows and "time" in df.columns
    peak = summary["legs"][0]["peak_vertical_load"]
    row_max = df["gear.main.vertical_load"].max()
    assert row_max - 1e-9 * peak <= peak <= row_max + 1e-4 * peak
    assert r.metrics["main_peak_vertical_load"] == peak
    got = duckdb.sql('select max("gear.main.vertical_load") as p from history').fetchall()[0][0]
    assert got == df["gear.main.vertical_load"].max()
    # The Run itself is Arrow data too, with conversions.
    assert pl.DataFrame(r).height == df.height
    assert r.to_polars().equals(df) and r.to_arrow().equals(t1)
    assert r.to_pandas()["gear.main.vertical_load"].max() == df["gear.main.vertical_load"].max()


def test_overrides_change_the_physics():
    """A harder landing (3.66 against 3.05 m/s) gives a larger peak load."""
    soft = gearsim.run(DROP, set={"scenario.sink_rate": 3.05}).metrics["main_peak_vertical_load"]
    hard = gearsim.run(DROP, set={"scenario.sink_rate": 3.66}).metrics["main_peak_vertical_load"]
    assert hard > 1.1 * soft


def test_bad_input_raises_config_error_with_file_field_value_rule():
    with pytest.raises(gearsim.ConfigError) as e:
        gearsim.check(DROP, set={"gear.main.wheel_count": 0})
    err = e.value
    assert "wheel_count" in err.field and err.value == "0" and err.rule, err.problems
    assert err.file.endswith(".toml")
    assert isinstance(err, ValueError)
    assert gearsim.check(DROP).endswith("ok (main_gear_drop_3p05_spinup)")
    with pytest.raises(gearsim.ConfigError) as e:
        gearsim.run(DROP, set={"oleo.discharge_coefficient": -1.0})
    assert "discharge_coefficient" in e.value.field and "-1" in e.value.value, e.value.problems
    with pytest.raises(gearsim.ConfigError):
        gearsim.Study(ROOT / "studies/configs/does_not_exist.toml")


def test_study_runs_with_progress_and_reads_back(tmp_path):
    """20 cases on two threads: progress reaches the callback up to the total; cases,
    envelope and grouped envelopes read as pyarrow tables and polars LazyFrames; the
    envelope's maximum is the cases' maximum; the HTML report is written."""
    s = gearsim.Study(small_study(tmp_path), out=tmp_path / "out")
    assert s.case_count == 20 and any("monte_carlo" in l for l in s.plan)
    seen = []
    r = s.run(threads=2, progress=lambda done, total, failed: seen.append((done, total, failed)), report=True)
    assert r["ran"] == 20 and r["failed"] == 0
    assert seen and seen[-1] == (20, 20, 0), seen
    cases = s.cases()
    assert cases.num_rows == 20 and cases.column("case_id").to_pylist() == list(range(20))
    lazy = s.cases(lazy=True).filter(pl.col("status") == "ok").select(pl.col("main_peak_vertical_load").max()).collect()
    env = pl.from_arrow(s.envelope()).filter((pl.col("metric") == "main_peak_vertical_load") & (pl.col("stat") == "max"))
    assert env["value"][0] == lazy.item()
    assert s.envelope(lazy=True).collect().height == s.envelope().num_rows
    assert s.grouped("by_sink").num_rows == 2
    assert (s.out / "report.html").stat().st_size > 10_000
    with pytest.raises(FileNotFoundError):
        s.sensitivity()


def test_the_gil_is_released_while_cases_run(tmp_path):
    """A Python thread keeps running while a study runs in another: it could not if the
    study held the GIL."""
    s = gearsim.Study(small_study(tmp_path, samples=40, batch=16), out=tmp_path / "out")
    ticks = 0
    done = threading.Event()

    def work():
        s.run(threads=1)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    assert ticks > 50, ticks


def test_ctrl_c_stops_a_study_cleanly_and_it_resumes(tmp_path):
    """SIGINT to a Python process running a study: it raises KeyboardInterrupt after the
    running cases, naming resume=True; the finished batches are kept, and resume finishes
    the study with exactly one row per case."""
    study = small_study(tmp_path, samples=150, batch=10)
    out = tmp_path / "out"
    code = f"import gearsim; gearsim.Study({str(study)!r}, out={str(out)!r}).run(threads=1)"
    p = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True)
    parts = out / "cases" / "shard=0"
    deadline = time.time() + 60
    while time.time() < deadline and not (parts.exists() and any(parts.glob("part-*.parquet"))):
        time.sleep(0.02)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode != 0, "the study was not interrupted (it finished first?)"
    assert "KeyboardInterrupt" in err and "resume=True" in err, err
    kept = len(list(parts.glob("part-*.parquet")))
    assert 0 < kept < 60, kept
    s = gearsim.Study(study, out=out)
    r = s.run(threads=2, resume=True)
    assert r["resumed"] == kept * 10 and r["ran"] + r["resumed"] == 600, r
    ids = s.cases().column("case_id").to_pylist()
    assert ids == list(range(600))


def test_optimize_returns_its_report(tmp_path):
    """The shipped oleo-tuning problem: the optimum is feasible and no worse than the
    baseline, and its report is written."""
    r = gearsim.optimize(ROOT / "studies/oleo_tune.toml", out=tmp_path / "opt", report=True)
    assert r["feasible"] and r["optimum_objective"] <= r["baseline_objective"]
    assert (tmp_path / "opt" / "history.parquet").exists() and (tmp_path / "opt" / "report.html").exists()


def test_example_runs(tmp_path):
    """python/examples/envelope_study.py runs the envelope study and saves its figure."""
    ex = ROOT / "python/examples/envelope_study.py"
    out = tmp_path / "envelope"
    o = subprocess.run([sys.executable, str(ex), "--out", str(out)], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert o.returncode == 0, o.stderr
    png = out / "peak_vertical_load_vs_sink_rate.png"
    assert png.read_bytes()[:4] == b"\x89PNG" and png.stat().st_size > 20_000
