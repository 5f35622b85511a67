"""``mplearn demo``: the main job."""

from __future__ import annotations

from pathlib import Path

import typer

from mplearn.cli._common import JsonOption, QuietOption, emit, output_option, progress


def demo(out: Path = output_option(Path("out"), "--out", "-o", help="Output folder.", folder=True),
         quick: bool = typer.Option(False, "--quick", help="One short trial of 3 iterations on two words (seconds)."),
         quiet: bool = QuietOption, as_json: bool = JsonOption):
    """The main job: bootstrap a primitive library from shipped words; write OUT/report.html.

    The learned library, the one-pass library of its size (no cycle) and the hand-made
    mjm51 set decompose the training words, unseen words and LASA recordings under
    identical settings, under the cycle's stop rule and at equal via points; the report
    shows the PMSE ratios and the via points side by side.
    """
    from mplearn.demo import run_demo
    with progress(quiet) as bar:
        summary = run_demo(out, quick=quick, progress=bar)
    lines = [f"bootstrapped {summary['iterations']} iterations x {summary['trials']} trial(s) on "
             f"{', '.join(summary['train'])} in {summary['seconds']:.0f} s "
             f"(p = {summary['settings']['precision']:g}, stop rule '{summary['settings']['stop_rule']}')"]
    for key, label in (("training", "training words"), ("unseen", "unseen words"), ("lasa", "LASA recordings")):
        totals = summary.get(key)
        if totals:
            equal = totals["equal_via_points"]
            lines.append(f"{label} ({totals['n']}): at equal via points PMSE {equal['pmse_ratio_mjm51']:.2f} x "
                         f"mjm51's and {equal['pmse_ratio_one_pass']:.2f} x the one-pass library's of the same "
                         f"size (no cycle); under the cycle's rule {totals['pmse_ratio_mjm51']:.2f} x mjm51's with "
                         f"{totals['n_via_points']:.1f} via points against {totals['n_via_points_mjm51']:.1f}, "
                         f"wins on both on {totals['n_wins']} of {totals['n']}")
    lines.append(f"report: {Path(summary['out']) / summary['report']}")
    emit(summary, as_json, lines)
