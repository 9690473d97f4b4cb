"""Notebook-style example: run the shipped drop-test envelope study from Python, look at
its envelope, and plot the peak vertical load against sink rate with polars and
matplotlib.

Run from the repository root after `pip install ./python`:

    python python/examples/envelope_study.py            # writes results/drop_envelope/
    python python/examples/envelope_study.py --out /tmp/envelope
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt
import polars as pl

import gearsim

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--study", default="studies/drop_envelope.toml")
parser.add_argument("--out", default=None, help="results folder (default results/<study name>)")
args = parser.parse_args()

# %% Run the study: 600 drops on every core, with a progress line.
study = gearsim.Study(args.study, out=args.out)
print(study, *study.plan, sep="\n")


def progress(done, total, failed):
    print(f"\r{done}/{total} cases, {failed} failed", end="", flush=True)


report = study.run(progress=progress, report=True)
print(f"\n{report['ran']} cases in {report['wall_time_s']:.1f} s")

# %% The envelope: each metric's extremes and the case that reaches them.
envelope = pl.from_arrow(study.envelope())
print(envelope.filter(pl.col("metric") == "main_peak_vertical_load").select("stat", "value", "case_id", "drop_mass", "sink_rate"))

# %% Peak vertical load against sink rate, one colour per drop mass, from the lazy dataset.
cases = (
    study.cases(lazy=True)
    .filter(pl.col("status") == "ok")
    .select("sink_rate", "drop_mass", "forward_speed", (pl.col("main_peak_vertical_load") / 1e3).alias("peak_kN"))
    .collect()
)
fig, ax = plt.subplots(figsize=(7, 4.5))
for (mass,), group in cases.group_by(["drop_mass"], maintain_order=True):
    ax.scatter(group["sink_rate"], group["peak_kN"], s=12, alpha=0.6, label=f"drop mass {mass / 1e3:.1f} t")
worst = cases.group_by("sink_rate").agg(pl.col("peak_kN").max()).sort("sink_rate")
ax.plot(worst["sink_rate"], worst["peak_kN"], "k--", lw=1, label="envelope")
ax.set_xlabel("sink rate (m/s)")
ax.set_ylabel("peak vertical ground load (kN)")
ax.set_title("Main gear drop envelope (CS/FAR 25.473): peak load against sink rate")
ax.grid(alpha=0.3)
ax.legend()
figure = Path(study.out) / "peak_vertical_load_vs_sink_rate.png"
fig.savefig(figure, dpi=120, bbox_inches="tight")
print(f"figure: {figure}")
print(f"report: {Path(study.out) / 'report.html'}")
