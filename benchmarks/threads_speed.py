"""Speed as users get it: a plain shell against ``OPENBLAS_NUM_THREADS=1``, in one run.

1. The issue's command, ``mplearn nivf fit --data lasa:Angle --lyapunov elm --json``, run
   ``--repeats`` times in each environment (interleaved, each a fresh process):
   ``train_seconds`` in a plain shell (no thread variable set) against the same command
   under ``OPENBLAS_NUM_THREADS=1``; target: plain <= 0.5 s and <= 1.5x the single-thread run.
2. Every main job (``benchmarks/_jobs.py``) in three settings: plain shell, plain shell
   with ``OPENBLAS_NUM_THREADS=1``, plain shell with mplearn's single-thread guard
   switched off (the thread pools as the environment leaves them: do BLAS threads help?),
   and plain shell with mplearn's block scans on one thread (``set_scan_threads(1)``: what
   do the scans' threads, one per core, bring?).

3. The block scans' threads in one process (``job_nivf_scans``): NiVF fits with the scans
   on one thread alternating with fits on the default threads, after a warm-up fit, so
   that the host's drift between fresh processes does not hide a gain of a few percent.

Run: ``python benchmarks/threads_speed.py [--repeats 3]``. The ratios are what counts on a
shared machine; :mod:`benchmarks.performance` includes these tables.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _jobs import plain_environment, run

CLI = ["nivf", "fit", "--data", "lasa:Angle", "--lyapunov", "elm", "--json"]

#: (label, spec) of the jobs compared across the thread settings
JOBS = (
    ("NiVF L_P fit, lasa:Angle", {"job": "nivf", "lyapunov": "pquadratic"}),
    ("NiVF L_ELM fit, lasa:Angle", {"job": "nivf", "lyapunov": "elm"}),
    ("SEDS fit, lasa:Angle", {"job": "seds"}),
    ("DMP fit + 100 roll-outs, lasa:Angle", {"job": "dmp", "reference": False}),
    ("decomposition, words:Amarsi", {"job": "decompose"}),
    ("bootstrapping, 5 iterations, words:Hello", {"job": "bootstrap", "iterations": 5}),
)
SETTINGS = (("plain shell", {}), ("OPENBLAS_NUM_THREADS=1", {"OPENBLAS_NUM_THREADS": "1"}),
            ("guard off (threads on)", {"guard": False}), ("scans on one thread", {"scan_threads": 1}))
#: settings that are job options, not environment variables
JOB_OPTIONS = ("guard", "scan_threads")


def cli_seconds(**env) -> float:
    """``train_seconds`` of one run of the issue's command in a fresh process."""
    mplearn = Path(sys.executable).with_name("mplearn")
    done = subprocess.run([str(mplearn), *CLI], env=plain_environment(**env), capture_output=True,
                          text=True, check=True, timeout=600)
    return float(json.loads(done.stdout)["train_seconds"])


def cli_comparison(repeats: int) -> dict:
    plain, single = [], []
    for _ in range(repeats):
        plain.append(cli_seconds())
        single.append(cli_seconds(OPENBLAS_NUM_THREADS="1"))
    out = {"plain": statistics.median(plain), "single": statistics.median(single),
           "plain_all": plain, "single_all": single}
    out["ratio"] = out["plain"] / out["single"]
    out["met"] = out["plain"] <= 0.5 and out["ratio"] <= 1.5
    return out


def job_comparison(repeats: int) -> list[dict]:
    rows = []
    for label, spec in JOBS:
        times = {name: [] for name, _ in SETTINGS}
        for _ in range(repeats):
            for name, setting in SETTINGS:
                env = {k: v for k, v in setting.items() if k not in JOB_OPTIONS}
                job = {**spec, **{k: v for k, v in setting.items() if k in JOB_OPTIONS}}
                times[name].append(run(job, **env)["seconds"])
        rows.append({"job": label, "repeats": repeats,
                     **{name: statistics.median(t) for name, t in times.items()}})
    return rows


#: (shape, candidate) of the in-process comparison of the scans' threads
SCAN_FITS = (("Angle", "pquadratic"), ("Angle", "elm"), ("JShape_2", "pquadratic"), ("JShape_2", "elm"))


def scan_comparison(pairs: int) -> list[dict]:
    return [{"shape": shape, "lyapunov": lyapunov,
             **run({"job": "nivf_scans", "data": f"lasa:{shape}", "lyapunov": lyapunov, "pairs": pairs})}
            for shape, lyapunov in SCAN_FITS]


def scan_lines(rows: list[dict]) -> list[str]:
    out = ["", f"The block scans' threads, in one process per row ({rows[0]['pairs']} fits each way, alternating, "
           "after a warm-up fit; median `train_seconds`):", "",
           "| shape | candidate | scans on one thread [s] | default threads [s] | one thread / default |",
           "|---|---|---|---|---|"]
    for row in rows:
        out.append(f"| {row['shape']} | {row['lyapunov']} | {row['one_thread']:.3f} | {row['default']:.3f} | "
                   f"{row['one_thread'] / row['default']:.2f} |")
    return out


def lines(cli: dict, rows: list[dict]) -> list[str]:
    out = [
        "## Threads: a plain shell against OPENBLAS_NUM_THREADS=1",
        "",
        f"`mplearn {' '.join(CLI)}`, {len(cli['plain_all'])} runs each, interleaved, fresh processes: "
        f"`train_seconds` median **{cli['plain']:.3f} s** in a plain shell against "
        f"{cli['single']:.3f} s under `OPENBLAS_NUM_THREADS=1`: ratio **{cli['ratio']:.2f}** "
        f"(target <= 0.5 s and <= 1.5: {'met' if cli['met'] else 'MISSED'}; "
        f"runs: plain {', '.join(f'{t:.2f}' for t in cli['plain_all'])}; "
        f"single {', '.join(f'{t:.2f}' for t in cli['single_all'])}).",
        "",
        "Every number of this report outside the `OPENBLAS_NUM_THREADS=1` and guard-off columns is from a "
        "plain shell, as users run mplearn; those columns exist only for the issue's ratio and the question "
        "whether BLAS threads help.",
        "",
        f"Main jobs (median of {rows[0]['repeats']} run(s) per setting, seconds of the work alone; ratios to the",
        "plain shell; on a loaded machine one run varies by up to 2x, see the command's runs above):",
        "",
        "| job | plain shell [s] | OPENBLAS_NUM_THREADS=1 [s] | guard off, threads on [s] "
        "| scans on one thread [s] | plain / single | guard off / plain | one scan thread / plain |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        plain, single, off, serial = (row[name] for name, _ in SETTINGS)
        out.append(f"| {row['job']} | {plain:.3f} | {single:.3f} | {off:.3f} | {serial:.3f} | "
                   f"{plain / single:.2f} | {off / plain:.2f} | {serial / plain:.2f} |")
    out += ["", "A ratio above 1 in the last column is the time the block scans' threads save; "
            "below 1, what they cost."]
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    print("\n".join(lines(cli_comparison(args.repeats), job_comparison(args.repeats))
                    + scan_lines(scan_comparison(7))))


if __name__ == "__main__":
    main()
