"""How fast could NiVF's logistic be on this machine, and what would a compiled one cost?

About half of an NiVF fit is the hidden layer's logistic ``1 / (1 + exp(z))``
(``docs/results/performance.md``, where the time goes). numpy's float64 ``exp`` is a
loop over libm's scalar ``exp`` on CPUs without AVX-512 (the vectorised float64 loop
needs AVX-512F), so that kernel, not the algorithm, sets the fit's floor there. This
script measures what a faster logistic would buy and cost, on one scan block of L_ELM
(640 candidates x 300 neurons, the block of 5000 candidates):

1. numpy float64 in place, mplearn's kernel (``mplearn.elm._hidden._logistic_of_negated``);
2. numpy float32 (numpy vectorises float32 ``exp`` with AVX2), and its error;
3. a compiled float64 kernel: numba (the ``fast`` extra), ``exp`` by range reduction
   to ``|r| <= ln 2 / 2`` and a degree-13 Taylor polynomial, which LLVM vectorises;
   its error in units of the last place against numpy's;
4. what numba costs a fresh process before its first compiled call returns: the import
   and the loading of a function from its on-disk cache (fresh processes);
5. NiVF fits of ``lasa:Angle`` with the compiled kernel in place of numpy's, in one
   process, alternating with the numpy kernel (after a warm-up fit of each), so the
   fit's gain is measured rather than inferred from the profile.

Run: ``python benchmarks/logistic_floor.py [--fits 5]``; writes
``docs/results/logistic_floor.md``. Needs numba (``pip install 'mplearn[fast]'``).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numba
import numpy as np
from numba.core import types
from numba.extending import intrinsic

import mplearn.elm._hidden as hidden
import mplearn.stable._elm_field as elm_field
import mplearn.stable._lyapunov as lyapunov
from mplearn._atomic import atomic_write
from mplearn.data import load
from mplearn.stable import NiVF

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "experiments"))
from _jobs import cpu_flags, cpu_name, plain_environment  # noqa: E402
from _nivf_common import shell  # noqa: E402

RESULTS = HERE.parent / "docs" / "results" / "logistic_floor.md"
BLOCK = (640, 300)  # one block of a 5000-candidate scan of L_ELM's 300 neurons
#: the modules that call the logistic by name (patched together for the fits)
CALLERS = (hidden, elm_field, lyapunov)

_LOG2E = 1.4426950408889634
_LN2_HIGH = 6.93147180369123816490e-01  # ln 2 in two parts (fdlibm's): k ln2_high is exact
_LN2_LOW = 1.90821492927058770002e-10
_ROUND = 6755399441055744.0  # 1.5 * 2**52: adding and subtracting it rounds to an integer
_EXP_LIMIT = 700.0  # as mplearn's kernel


@intrinsic
def _as_float(typingctx, bits):
    """The float64 whose bits are the int64 ``bits`` (a bit cast LLVM can vectorise)."""
    def codegen(context, builder, signature, args):
        return builder.bitcast(args[0], context.get_value_type(types.float64))
    return types.float64(types.int64), codegen


@numba.njit(fastmath={"contract"}, cache=True, inline="always", error_model="numpy")
def _exp(v):
    """``exp(v)`` for ``|v| <= 700``: ``2^k exp(r)``, ``r = v - k ln 2``, Horner to degree 13."""
    v = min(max(v, -_EXP_LIMIT), _EXP_LIMIT)
    k = (v * _LOG2E + _ROUND) - _ROUND
    r = (v - k * _LN2_HIGH) - k * _LN2_LOW
    p = 1.0 / 6227020800.0
    p = p * r + 1.0 / 479001600.0
    p = p * r + 1.0 / 39916800.0
    p = p * r + 1.0 / 3628800.0
    p = p * r + 1.0 / 362880.0
    p = p * r + 1.0 / 40320.0
    p = p * r + 1.0 / 5040.0
    p = p * r + 1.0 / 720.0
    p = p * r + 1.0 / 120.0
    p = p * r + 1.0 / 24.0
    p = p * r + 1.0 / 6.0
    p = p * r + 0.5
    p = p * r + 1.0
    p = p * r + 1.0
    return p * _as_float((np.int64(k) + 1023) << 52)


@numba.njit(fastmath={"contract"}, cache=True, nogil=True, error_model="numpy")
def _compiled_in_place(flat):
    for i in range(flat.size):
        flat[i] = 1.0 / (1.0 + _exp(flat[i]))


def compiled_logistic_of_negated(negated: np.ndarray) -> np.ndarray:
    """Drop-in for ``_logistic_of_negated``: ``1 / (1 + exp(negated))`` in place, compiled."""
    _compiled_in_place(negated.reshape(-1))  # a block of rows is contiguous: a view
    return negated


def numpy_float32(negated: np.ndarray) -> np.ndarray:
    """numpy's float32 logistic in place (its ``exp`` is vectorised with AVX2)."""
    np.minimum(negated, 80.0, out=negated)
    np.exp(negated, out=negated)
    negated += 1.0
    np.reciprocal(negated, out=negated)
    return negated


def kernel_times(repeats: int = 300) -> dict:
    """Seconds per call on one block (the block's copy subtracted), kernels alternating."""
    rng = np.random.default_rng(0)
    z = 3.0 * rng.standard_normal(BLOCK)
    z32 = z.astype(np.float32)
    kernels = {"numpy float64": (hidden._logistic_of_negated, z), "numpy float32": (numpy_float32, z32),
               "compiled float64": (compiled_logistic_of_negated, z)}
    compiled_logistic_of_negated(z.copy())  # compile (or load from the cache) first
    times: dict = {name: [] for name in (*kernels, "copy float64", "copy float32")}
    work = {name: np.empty_like(source) for name, (_, source) in kernels.items()}
    for _ in range(repeats):
        for name, (kernel, source) in kernels.items():
            started = time.perf_counter()
            np.copyto(work[name], source)
            kernel(work[name])
            times[name].append(time.perf_counter() - started)
        for name, source in (("copy float64", z), ("copy float32", z32)):
            target = work["numpy float64" if source is z else "numpy float32"]
            started = time.perf_counter()
            np.copyto(target, source)
            times[name].append(time.perf_counter() - started)
    median = {name: statistics.median(values) for name, values in times.items()}
    return {name: median[name] - median["copy float32" if "32" in name else "copy float64"]
            for name in kernels}


def kernel_errors() -> dict:
    """Error of each kernel against numpy's float64: on a block's values (net inputs of a
    scan, ``3 N(0, 1)``) for both, and for the compiled kernel also on all of ``[-745, 745]``."""
    rng = np.random.default_rng(1)
    block = 3.0 * rng.standard_normal(BLOCK[0] * BLOCK[1])
    wide = np.concatenate([block, np.linspace(-745.0, 745.0, 200001)])

    def relative(kernel, z, dtype=float):
        reference = hidden._logistic_of_negated(z.copy())
        values = kernel(z.astype(dtype)).astype(float)
        normal = reference > 1e-300  # relative error where the value is a normal number
        return (float(np.max(np.abs(values[normal] - reference[normal]) / reference[normal])),
                float(np.mean(values == reference)))

    ulp = np.finfo(float).eps
    compiled_block, compiled_wide = relative(compiled_logistic_of_negated, block), \
        relative(compiled_logistic_of_negated, wide)
    return {"compiled float64": {"max_ulp": compiled_block[0] / ulp, "equal": compiled_block[1],
                                 "max_ulp_wide": compiled_wide[0] / ulp},
            "numpy float32": {"max_relative": relative(numpy_float32, block, np.float32)[0]}}


def start_costs(runs: int = 3) -> dict:
    """Median seconds a fresh process spends importing numba and on the first call of the
    cached kernel (its compilation loaded from disk), against numpy's first call."""
    probe = ("import sys, time\n"
             f"sys.path.insert(0, {str(HERE)!r})\n"
             "t0 = time.perf_counter(); import numba; t1 = time.perf_counter()\n"
             "import numpy as np\n"
             "from logistic_floor import compiled_logistic_of_negated, hidden\n"
             "x = np.zeros((640, 300)); t2 = time.perf_counter()\n"
             "compiled_logistic_of_negated(x); t3 = time.perf_counter()\n"
             "hidden._logistic_of_negated(np.zeros((640, 300))); t4 = time.perf_counter()\n"
             "print(t1 - t0, t3 - t2, t4 - t3)\n")
    samples = [tuple(map(float, subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                                                env=plain_environment(), check=True,
                                                timeout=300).stdout.split()))
               for _ in range(runs)]
    return {"import": statistics.median(s[0] for s in samples),
            "first_call": statistics.median(s[1] for s in samples),
            "numpy_first_call": statistics.median(s[2] for s in samples), "runs": runs}


def _use(kernel) -> None:
    for module in CALLERS:
        module._logistic_of_negated = kernel


def fit_times(lyapunov_name: str, fits: int) -> dict:
    """Median ``train_seconds`` of NiVF fits of lasa:Angle, numpy's kernel against the
    compiled one, alternating, each after a warm-up fit; and how far the fits differ."""
    demos = load("lasa:Angle")
    numpy_kernel = hidden._logistic_of_negated
    kernels = {"numpy": numpy_kernel, "compiled": compiled_logistic_of_negated}
    seconds: dict = {name: [] for name in kernels}
    models: dict = {}
    try:
        for round_index in range(fits + 1):
            for name, kernel in kernels.items():
                _use(kernel)
                model = NiVF(lyapunov=lyapunov_name, random_state=0).fit(demos)
                if round_index:  # the first round is the warm-up
                    seconds[name].append(model.train_seconds_)
                models[name] = model
    finally:
        _use(numpy_kernel)
    a, b = models["numpy"], models["compiled"]
    return {"numpy": statistics.median(seconds["numpy"]), "compiled": statistics.median(seconds["compiled"]),
            "fits": fits, "stable": (bool(a.stable_), bool(b.stable_)),
            "coef_difference": float(np.max(np.abs(a.coef_ - b.coef_)) / np.max(np.abs(a.coef_))),
            "constraints": (sum(a.n_constraints_.values()), sum(b.n_constraints_.values()))}


def report(times, errors, start, fits, started_load, seconds) -> str:
    numpy_time = times["numpy float64"]
    n = BLOCK[0] * BLOCK[1]
    flags = cpu_flags()
    lines = [
        "# The logistic's floor: what a faster kernel would buy NiVF, and cost",
        "",
        f"Generated by {shell('python benchmarks/logistic_floor.py')}, {seconds:.0f} s in all "
        f"(load average {started_load:.1f} at the start). Its fresh processes run in a plain shell's "
        "environment, whatever the caller's.",
        "",
        f"- machine: {cpu_name()}, {os.cpu_count()} cores, AVX2 {'yes' if 'avx2' in flags else 'no'}, "
        f"AVX-512F {'yes' if 'avx512f' in flags else 'no'}; Python {platform.python_version()}, "
        f"numpy {np.__version__}, numba {numba.__version__}",
        "",
        f"## One scan block ({BLOCK[0]} x {BLOCK[1]}), median of alternating calls, the block's copy subtracted",
        "",
        "| kernel | time per call [ms] | per value [ns] | numpy float64 / kernel | error against numpy float64 |",
        "|---|---|---|---|---|",
    ]
    described = {
        "numpy float64": "(mplearn's kernel)",
        "numpy float32": f"max relative {errors['numpy float32']['max_relative']:.1e}",
        "compiled float64": f"max relative {errors['compiled float64']['max_ulp']:.2f} eps "
                            f"({errors['compiled float64']['max_ulp_wide']:.2f} on all of [-745, 745]); "
                            f"{100 * errors['compiled float64']['equal']:.1f} % of values equal",
    }
    for name, value in times.items():
        lines.append(f"| {name} | {1e3 * value:.3f} | {1e9 * value / n:.2f} | {numpy_time / value:.2f} | "
                     f"{described[name]} |")
    lines += [
        "",
        f"## A fresh process (median of {start['runs']})",
        "",
        f"- `import numba`: {start['import']:.2f} s; the first call of the compiled kernel, loaded from numba's "
        f"on-disk cache: {start['first_call']:.2f} s; numpy's first call: {1e3 * start['numpy_first_call']:.1f} ms.",
        f"- So numba costs every process {start['import'] + start['first_call']:.2f} s before its first "
        "compiled call returns.",
        "",
        f"## NiVF fits of lasa:Angle (median `train_seconds` of {next(iter(fits.values()))['fits']} fits each, "
        "alternating, one process)",
        "",
        "Pairs are (numpy kernel, compiled kernel); `coef_` apart is the largest difference of the read-outs "
        "over the largest read-out.",
        "",
        "| candidate | numpy [s] | compiled [s] | saved [s] | numba's start [s] | stable | constraints | "
        "`coef_` apart |",
        "|---|---|---|---|---|---|---|---|",
    ]
    start_total = start["import"] + start["first_call"]
    for name, out in fits.items():
        lines.append(f"| {name} | {out['numpy']:.3f} | {out['compiled']:.3f} | {out['numpy'] - out['compiled']:.3f} | "
                     f"{start_total:.2f} | {', '.join('yes' if ok else 'no' for ok in out['stable'])} | "
                     f"{out['constraints'][0]}, {out['constraints'][1]} | {out['coef_difference']:.1e} |")
    elm = fits["elm"]
    saved = elm["numpy"] - elm["compiled"]
    lines += [
        "",
        "## Reading",
        "",
        f"- The compiled kernel is {numpy_time / times['compiled float64']:.1f}x numpy's float64 logistic, "
        f"within {errors['compiled float64']['max_ulp']:.1f} eps (relative; eps = 2^-52) of it, and makes the L_ELM fit "
        f"{elm['numpy'] / elm['compiled']:.2f}x faster ({elm['numpy']:.2f} s against {elm['compiled']:.2f} s): "
        "the logistic is a share of the fit, not all of it.",
        f"- numba's start ({start_total:.2f} s per process) is "
        + (f"more than it saves one L_ELM fit ({saved:.2f} s): a one-shot `mplearn nivf fit` would take longer, "
           "and its `train_seconds`, which would hold the first compiled call, too. It would pay only in a "
           "process that fits many times (sweeps, the benchmark, bootstrapping)."
           if start_total > saved else
           f"less than it saves one L_ELM fit ({saved:.2f} s)."),
        "- The compiled kernel's values differ from libm's `exp` in their last bits, and the QP carries that "
        f"into the fit: coefficients {elm['coef_difference']:.0e} apart (relative), and a sampled constraint "
        "can change where two candidates nearly tie, so every Ch. 3 page would have to be computed again. "
        "numpy float32 is faster "
        f"still but up to {errors['numpy float32']['max_relative']:.0e} off, "
        f"{errors['numpy float32']['max_relative'] / np.finfo(float).eps:.0e} times float64's rounding.",
        f"- With the compiled kernel the L_ELM fit takes {elm['compiled']:.2f} s here: "
        + ("still above issue 14's 0.5 s." if elm["compiled"] > 0.5 else "within issue 14's 0.5 s."),
        "",
    ]
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fits", type=int, default=5, help="timed fits per kernel and candidate (default 5)")
    args = parser.parse_args(argv)
    started, started_load = time.perf_counter(), os.getloadavg()[0]
    times = kernel_times()
    errors = kernel_errors()
    start = start_costs()
    fits = {name: fit_times(name, args.fits) for name in ("pquadratic", "elm")}
    text = report(times, errors, start, fits, started_load, time.perf_counter() - started)
    with atomic_write(RESULTS) as stream:
        stream.write(text)
    print(text)


if __name__ == "__main__":
    main()
