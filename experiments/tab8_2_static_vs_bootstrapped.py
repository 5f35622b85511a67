"""Tab. 8.2: ``Hello`` with the static mjm51 set against the bootstrapped library.

Bootstrapping: Tab. 8.1 defaults, G = 100 iterations, 10 trials (seeds 0-9). The
static set is ``mjm51`` exactly as :mod:`mplearn.decompose` ships it, decomposed at the
same precision (p = 1 / epsilon = 40) and, for reference, at its own default p = 100.

A second table decomposes ``Hello`` once more with each trial's final library and with
mjm51 under identical decomposition settings at several tolerances (precision 40, 60,
100, and the max-error stop rule with epsilon = 0.025 read as an error threshold), and
adds a whole-word PMSE (Eq. 7.2 over the joined reproduction against the original
demonstration, both resampled at 1000 equal arc-length points), so that the comparison
does not hinge on one tolerance or on the per-segment PMSE.

A third table repeats the 10 trials with two variants of the cycle: the primitives'
read-outs fitted to the chunks' positions instead of their forcing terms
(``fit_target="trajectory"``, see :class:`mplearn.dmp.DMP`), and, departing from the
text, the chunks cut from the demonstration instead of the reproduction
(``chunks="demonstration"``, see :func:`mplearn.bootstrap.generate_chunks`).
Run with ``OPENBLAS_NUM_THREADS=1``.
"""

import sys
import time

import numpy as np

sys.path.insert(0, str(__import__("pathlib").Path(__file__).resolve().parent))
from _fig8 import mean_std, trials, write  # noqa: E402

from mplearn.data import load  # noqa: E402
from mplearn.decompose import Decomposer  # noqa: E402
from mplearn.trajectory import arc_length_path  # noqa: E402

ITERATIONS = 100
#: Decomposition settings of the same-settings table: (label, Decomposer keywords).
SETTINGS = [("p = 40", {"precision": 40}), ("p = 60", {"precision": 60}),
            ("p = 100", {"precision": 100}),
            ("max error 0.025, p = 40", {"precision": 40, "max_error": 0.025})]


def word_pmse(decomposition, demo, n_points: int = 1000) -> float:
    """Eq. (7.2) over the whole word: joined reproduction against the demonstration."""
    a = arc_length_path(np.asarray(demo.x, dtype=float), n_points)
    b = arc_length_path(decomposition.reproduce(100), n_points)
    return float(np.mean((a - b) ** 2))


def same_settings(hello, results) -> list[str]:
    """Rows of the same-settings table (both libraries, every setting)."""
    rows = []
    for label, kw in SETTINGS:
        static = Decomposer("mjm51", **kw).fit(hello).result_
        learned = [Decomposer(r.library.snapshot(), reach=2, **kw).fit(hello).result_ for r in results]
        lp = [d.pmse for d in learned]
        rows.append(f"| {label} | {static.pmse:.4f} | {mean_std(lp)} | **{np.mean(lp) / static.pmse:.2f}** | "
                    f"{word_pmse(static, hello):.3f} | {mean_std([word_pmse(d, hello) for d in learned])} | "
                    f"{static.n_via_points} | {mean_std([d.n_via_points for d in learned])} |")
    return rows


def main():
    hello = load("words:Hello")[0]
    started = time.perf_counter()
    results = trials(hello, ITERATIONS)
    wall = time.perf_counter() - started
    statics = {p: Decomposer("mjm51", precision=p).fit(hello).result_ for p in (40, 100)}
    pmse = [r.pmse for r in results]
    rows = [f"| static mjm51, p = {p} | {d.pmse:.4f} | 51 | {d.iterations} | {d.n_via_points} |"
            for p, d in statics.items()]
    rows.append(f"| bootstrapped (G = {ITERATIONS}, 10 trials), p = 40 | {mean_std(pmse)} | "
                f"{mean_std([len(r.library) for r in results])} | {mean_std([r.iterations for r in results])} | "
                f"{mean_std([r.n_via_points for r in results])} |")
    ratio = np.mean(pmse) / statics[40].pmse
    sweep = same_settings(hello, results)
    variants = [("thesis: forcing fit, chunks from the reproduction", results, wall)]
    for label, params in (("read-outs fitted to the positions", {"fit_target": "trajectory"}),
                          ("chunks from the demonstration (departure)", {"chunks": "demonstration"})):
        started = time.perf_counter()
        variants.append((label, trials(hello, ITERATIONS, **params), time.perf_counter() - started))
    table = []
    for label, runs, seconds in variants:
        values = [r.pmse for r in runs]
        table.append(f"| {label} | {mean_std(values)} | **{np.mean(values) / statics[40].pmse:.2f}** | "
                     f"{mean_std([len(r.library) for r in runs])} | {mean_std([r.iterations for r in runs])} | "
                     f"{mean_std([r.n_via_points for r in runs])} | "
                     f"{np.mean([r.seconds for r in runs]):.0f} ({seconds:.0f} wall) |")
    per_seed = "; ".join(f"{runs[0].seed}: " + " / ".join(f"{r.pmse / statics[40].pmse:.2f}" for r in runs)
                         for runs in zip(*(v[1] for v in variants)))
    demo_chunks = variants[2][1]
    demo_ratio = np.mean([r.pmse for r in demo_chunks]) / statics[40].pmse
    demo_vp = np.mean([r.n_via_points for r in demo_chunks])
    demo_iterations = np.mean([r.iterations for r in demo_chunks])
    demo_halved = sum(r.pmse <= 0.5 * statics[40].pmse for r in demo_chunks)
    lines = [
        "# Tab. 8.2: static mjm51 set against the bootstrapped library (`Hello`)",
        "",
        "Made by `experiments/tab8_2_static_vs_bootstrapped.py` (`OPENBLAS_NUM_THREADS=1`, "
        f"2 worker processes; {wall:.0f} s wall for the 10 trials). `words:Hello` is the Hershey "
        "rendering (25 mm letters), so PMSE is in mm²; the thesis's unit is not stated.",
        "Bootstrapping: Tab. 8.1 defaults (epsilon = 0.025 read as the primitive thickness, i.e. "
        "precision p = 40; delta = 2, R = 15, lambda = 1e-10, weights/biases in [-1, 1], K = 20, "
        "tau = 200, theta = 0.98, gamma = 1), starting from the straight primitive.",
        "",
        "| library | PMSE [mm²] | #primitives | #iterations | #via points |",
        "|---|---|---|---|---|",
        *rows,
        "",
        "## Beside the thesis",
        "",
        "| | PMSE | #primitives | #iterations | #via points |",
        "|---|---|---|---|---|",
        "| thesis, static | 6.9984 | 51 | 25 | 21 |",
        "| thesis, learned | 3.65 ± 1.92 | 52.10 ± 11.59 | 16.9 ± 1.66 | 14.2 ± 1.4 |",
        "",
        f"Measured: bootstrapped PMSE / static PMSE (both p = 40) = **{ratio:.2f}** (target ≤ 0.5; "
        f"thesis 0.52); via points {np.mean([r.n_via_points for r in results]):.1f} against "
        f"{statics[40].n_via_points} (thesis 14.2 against 21).",
        "",
        "Why the PMSE target is missed: the decomposition stops splitting a segment when the "
        "word stays within the primitive's thickness (1/40 of the drawing size, 0.63 mm here; "
        "one-sided excursions up to 2 thicknesses). Both libraries are held to that tolerance; "
        "the 51 hand-made curves can be matched more exactly per segment, while the learned "
        "primitives are co-articulated (smoothed) copies of the current reproduction, so the "
        "cycle spends its gain on fewer, longer segments (fewer via points and decomposition "
        "iterations, as in the thesis) rather than on a lower PMSE.",
        "",
        "## Same decomposition settings for both libraries, several tolerances",
        "",
        "Each trial's final library and mjm51 decompose `Hello` with identical settings "
        "(reach 2, PMSE criterion); 'max error' is the alternative stop rule of Sec. 7.2.3 "
        "(split while the maximum error exceeds 0.025 of the drawing size), the other reading "
        "of Tab. 8.1's 'error margin'. Segment PMSE is the length-weighted per-segment Eq. (7.2) "
        "(the table above); word PMSE is Eq. (7.2) over the whole joined reproduction against "
        "the original demonstration (1000 equal arc-length points), in mm².",
        "",
        "| setting | static segment PMSE | learned segment PMSE | learned / static | static word PMSE | "
        "learned word PMSE | static via points | learned via points |",
        "|---|---|---|---|---|---|---|---|",
        *sweep,
        "",
        "At no tolerance and under neither stop rule or PMSE definition does the learned library "
        "reach half the static set's PMSE: at equal settings it trades accuracy for fewer "
        "segments at p = 40 and is less accurate at equal via-point counts. Bootstrapping "
        "itself under the max-error stop rule (probe, seeds 0-1, G = 100; not in this script) "
        "gave learned PMSE 0.042 and 0.031 against mjm51's 0.047 under the same rule, with 23 "
        "and 28 via points against 25: the ratio (about 0.8) misses 0.5 too, and the via points "
        "are no longer fewer. The literal intersection test of Sec. 7.2.3 (`deviation=None`, no "
        "split of one-sided excursions), with which mjm51 gives the thesis's 21 via points "
        "(22 iterations, PMSE 0.214), makes it worse: bootstrapped under it (probe, seed 0, "
        "G = 100) the library learns broad primitives that cover whole letters from one side "
        "without crossing them, PMSE 10.6 with 13 via points.",
        "",
        "Per trial (seed: PMSE, via points, library size, seconds): " + "; ".join(
            f"{r.seed}: {r.pmse:.3f}, {r.n_via_points}, {len(r.library)}, {r.seconds:.0f}" for r in results),
        "",
        "## Variants of the cycle",
        "",
        "The same 10 trials (seeds 0-9, G = 100, p = 40; ratio against mjm51 at p = 40) with the "
        "cycle as the thesis describes it (above), with each primitive's read-out fitted to the "
        "chunk's positions through the rollouts of the features (`fit_target=\"trajectory\"`, "
        "over the movement and the run-out of 0.5 durations that defines the primitive's path; "
        "OS-ELM refinement accumulates the same rows), and with the training chunks cut from the "
        "demonstration between the segmentation points instead of from the placed primitives "
        "(`chunks=\"demonstration\"`; Sec. 8.2.1 and Fig. 8.2 say the *reproduced* trajectory).",
        "",
        "| cycle | PMSE [mm²] | learned / static | #primitives | #iterations | #via points | s per trial |",
        "|---|---|---|---|---|---|---|",
        *table,
        "| thesis, learned (Tab. 8.2) | 3.65 ± 1.92 | 0.52 | 52.10 ± 11.59 | 16.9 ± 1.66 | 14.2 ± 1.4 | |",
        "",
        f"Per seed, learned / static PMSE (thesis cycle / positions / demonstration chunks): {per_seed}.",
        "",
        "The trajectory fit fits single chunks somewhat more closely (probe on the chunks of "
        "iterations 5-30 of seed 0, each fitted alone: largest path error median 0.037 against "
        "0.050 chord lengths, at most 2.8 against 7.5; without the run-out rows it is worse than "
        "the forcing fit, median 0.087, and bootstrapping with it gave 1.87 and 2.62 for seeds 0 "
        "and 1), yet it does not lower the word's PMSE. Our reading, not isolated by an "
        "experiment: a pair chunk is two placed primitives meeting at a corner, and it is the "
        "smoothing of that corner by the primitive (the co-articulation of Sec. 8.2.1) that "
        "brings a learned primitive closer to the handwriting than the pair it came from; a "
        "closer fit keeps more of the corner. Consistent with it, a closer forcing fit (probe: "
        "lambda = 1e-14 instead of 1e-10, seeds 0-1) gave learned / static 1.80 with 16 via "
        "points. Under the other tolerance readings (probes, seeds 0-1, both libraries "
        "decomposed alike) the fit target does not decide either: max-error stop rule 0.79 "
        "(forcing) and 0.82 (trajectory) with 25.5 and 27 via points against mjm51's 25; "
        "one-sided excursions split at one thickness (`deviation=1`) 1.39 and 1.15 with 24 and "
        "26.5 via points against 25.",
        "",
        "Chunks cut from the demonstration change the picture: the ratio falls to "
        f"**{demo_ratio:.2f}** with {demo_vp:.1f} via points and {demo_iterations:.1f} decomposition "
        "iterations, next to the thesis's 0.52 (its spread, 1.92 / 6.998 = 0.27, covers ours), 14.2 "
        f"and 16.9; {demo_halved} of the 10 trials reach half the static PMSE. A primitive then learns the "
        "handwriting between two segmentation points, not the current reproduction of it, so the "
        "library holds pieces of the word itself. That the thesis's numbers match this reading "
        "and not the text's suggests, without proving, that its implementation cut the chunks "
        "from the demonstration. The default stays with the text (`chunks=\"reproduction\"`).",
    ]
    write("tab8_2_static_vs_bootstrapped", lines)


if __name__ == "__main__":
    main()
