"""The HTML page of ``mplearn demo``: what bootstrapping bought, readable without the thesis."""

from __future__ import annotations

import html

__all__ = ["render_demo_report"]

_STYLE = """body{font-family:sans-serif;max-width:1060px;margin:2em auto;line-height:1.4;color:#222}
table{border-collapse:collapse;margin:1em 0}td,th{padding:3px 10px;border-bottom:1px solid #ddd;text-align:right}
td:first-child,th:first-child{text-align:left}.win{color:#1a7f37;font-weight:bold}.lose{color:#b42318}
.box{background:#f4f7f4;border-left:4px solid #1a7f37;padding:.6em 1em;margin:1em 0}
.defs{background:#f6f6f6;padding:.6em 1em}img{max-width:100%;border:1px solid #eee}figcaption{font-size:.92em;color:#444}"""


def _verdict(wins: bool) -> str:
    return '<span class="win">learned wins</span>' if wins else '<span class="lose">mjm51 wins</span>'


def _row(r: dict) -> str:
    mjm51, e = r["static"]["mjm51"], r["equal_via_points"]
    kind = "training" if r["trained"] else ("LASA, unseen" if r["word"].startswith("LASA") else "unseen")
    return (f"<tr><td>{html.escape(r['word'])}</td><td>{kind}</td>"
            f"<td>{r['pmse']:.3f} &plusmn; {r['pmse_std']:.3f}</td><td>{mjm51['pmse']:.3f}</td>"
            f"<td>{r['n_via_points']:.1f} &plusmn; {r['n_via_points_std']:.1f}</td>"
            f"<td>{mjm51['n_via_points']:g}</td><td>{_verdict(r['wins'])}</td>"
            f"<td>{e['via_points']:g}</td><td>{e['pmse']:.4f} &plusmn; {e['pmse_std']:.4f}</td>"
            f"<td>{e['baselines']['one_pass']['pmse']:.4f}</td>"
            f"<td>{e['static']['mjm51']['pmse']:.4f}</td><td>{e['pmse_ratio_one_pass']:.2f}</td>"
            f"<td>{e['pmse_ratio_mjm51']:.2f}</td><td>{_verdict(e['wins'])}</td></tr>")


_GROUPS = (("training", "training words"), ("unseen", "words it never saw"),
           ("lasa", "LASA recordings it never saw (human handwriting on a tablet)"))


def _headline(s: dict) -> str:
    items = []
    for key, label in _GROUPS:
        g = s.get(key)
        if not g:
            continue
        e = g["equal_via_points"]
        items.append(f"<li>On the {g['n']} {label}, given the via points mjm51 needs: PMSE <b>"
                     f"{e['pmse_ratio_mjm51']:.2f}&times;</b> mjm51's and <b>{e['pmse_ratio_one_pass']:.2f}&times;"
                     f"</b> the one-pass library's of the same size (geometric means; it beats mjm51 on "
                     f"{e['n_wins']} of {g['n']}). Under the thesis's stop rule: {g['pmse_ratio_mjm51']:.2f}&times; "
                     f"mjm51's PMSE with {g['n_via_points']:.1f} via points against {g['n_via_points_mjm51']:.1f} "
                     f"(better on both counts on {g['n_wins']} of {g['n']}).</li>")
    bad = [label for key, label in _GROUPS[1:]
           if s.get(key) and s[key]["equal_via_points"]["pmse_ratio_one_pass"] > 1]
    verdict = ("Good: below 1 against the one-pass library on what it never saw means the cycle bought accuracy "
               "that cutting the training words once does not (on the training words themselves the one-pass "
               "library holds their very pieces). " +
               (f"Bad: on the {' and the '.join(bad)} the library cut once is better: there the cycle does not "
                "earn its keep." if bad else
                "Bad: under the thesis's stop rule the learned library stops at longer, looser segments on "
                "handwriting it never saw, so it wins there less often than at equal via points."))
    return f"<ul>{''.join(items)}</ul><p>{verdict}</p>"


def render_demo_report(s: dict, thesis: str) -> str:
    """The page for the summary ``s`` of :func:`mplearn.demo.run_demo`."""
    p, settings = s["pictures"], s["settings"]
    rows = "".join(_row(r) for r in s["words"])
    stop = ("a segment is final once the word does not cross its primitive by more than the primitive's "
            "thickness" if settings["stop_rule"] == "intersection" else
            f"a segment is final once its largest error is at most {settings['max_error']:g} of the drawing size")
    return f"""<!doctype html><html><head><meta charset="utf-8"><title>mplearn demo: bootstrapping</title>
<style>{_STYLE}</style></head><body>
<h1>Bootstrapping movement primitives from complex trajectories</h1>
<p>The system of {thesis} (Ch. 8): a library that starts with <b>one straight primitive</b> decomposes
handwritten words into primitives, makes candidates of the pieces it finds and keeps the
{s['n_library']:.0f} primitives that reproduce the training words best at a budget of via points
({s['n_iterations']:.1f} iterations on average, at most {s['iterations']}; Fig. 8.1 with the compact
consolidation). Trained on {', '.join(html.escape(w) for w in s['train'])}; {s['trials']} trial(s) with
different seeds; {s['seconds']:.0f} s in all.</p>
<div class="box">{_headline(s)}</div>
<div class="defs"><b>How to read the numbers.</b> A word is <i>decomposed</i> into a sequence of library
primitives, each rotated and scaled onto a piece of the word (Ch. 7).
<b>PMSE</b> (point-wise mean squared error, Eq. 7.2) is the mean squared distance between the word and
its reproduction by the primitives, in mm&sup2; (letters are 25 mm high): <b>lower is better</b>.
<b>Via points</b> are the points inside the word where one primitive hands over to the next: <b>fewer is
more compact</b>. Both libraries are judged under identical settings: precision p = {settings['precision']:g}
(the primitives' thickness is 1/p of the drawing's height) and stop rule '{settings['stop_rule']}' ({stop}).
mjm51 and mjm7 are the hand-made minimum-jerk sets of Ch. 7 (51 and 7 primitives). The <b>one-pass
library</b> is what the cycle must beat: no cycle at all, the training words decomposed once by mjm51, every
segment and pair of segments cut out and encoded as the cycle encodes a primitive, a random subset of the
learned library's size ({s['n_baseline']:.0f} primitives).
<b>Two comparisons.</b> Under the stop rule a library of many handwriting pieces stops at longer, looser
segments: it spends what it learned on compactness, and its PMSE answers a different question than
mjm51's. <i>At equal via points</i> each word gets the number of via points mjm51 needs, and every
library the decomposition with the least PMSE within that budget (a dynamic program; not in the thesis):
then only accuracy differs.</div>
<h2>What the learned library buys</h2>
<table><tr><th colspan="7" style="text-align:left">the cycle's stop rule (each library finds its own via
points)</th><th colspan="7" style="text-align:left">at equal via points K (the number mjm51 needs)</th></tr>
<tr><th>word</th><th></th><th>learned PMSE [mm&sup2;]</th><th>mjm51 PMSE</th><th>learned via points</th>
<th>mjm51 via points</th><th></th><th>K</th><th>learned PMSE</th><th>one-pass PMSE</th><th>mjm51 PMSE</th>
<th>learned / one-pass</th><th>learned / mjm51</th><th></th></tr>{rows}</table>
<figure><img src="{p['payoff']}" alt="PMSE and via points per word">
<figcaption>Left and middle: PMSE (log scale) and via points per word under the cycle's stop rule; right:
PMSE when every library gets the same number of via points. Good: a green bar (learned) lower than the
blue one (one pass, no cycle) and the grey one (mjm51). Bad: a word where the learned library needs more via
points or has a larger PMSE; words and recordings marked * were never seen in training.</figcaption></figure>
<h2>Decompositions side by side</h2>
<figure><img src="{p['decompositions']}" alt="decompositions">
<figcaption>Grey: the written word; green: its reproduction by the placed primitives; purple dots: the via
points and the two ends. Left the learned library, right mjm51, under the same settings: the training word
under the cycle's stop rule, an unseen word and a LASA recording at equal via points. Good: the green line
covers the grey one with few dots.</figcaption></figure>
<h2>The learned library</h2>
<figure><img src="{p['library']}" alt="library">
<figcaption>Every primitive in its own frame, from its start (dot) to its end at distance 1 (dashed chord
for scale). The first is the straight primitive the cycle started from; the others are pieces of
handwriting that the cycle kept (Sec. 8.2). u = how often the budget decompositions used it, a = iterations
in the library, l = life counter (a primitive is deleted when it drops below 1, Sec. 8.2.3).</figcaption></figure>
<h2>Learning curves</h2>
<figure><img src="{p['learning_curves']}" alt="learning curves">
<figcaption>Per iteration, mean &plusmn; std of the trials. Left: primitives in the library and used by the
decomposition; middle: the reproduction's RMSE (&radic;PMSE); right: via points. With only the straight
primitive (iteration 1) the {len(s['train'])} training word(s) need {s['before']['n_via_points']} via points in all,
for a mean PMSE of {s['before']['pmse']:.3f} mm&sup2;. Within a few iterations learned primitives replace runs of short segments:
the via points drop from {s['history'][0]['n_via_points']:.0f} to {s['history'][-1]['n_via_points']:.0f} and the error <i>rises</i> to the decomposition's tolerance (under the
stop rule the cycle buys compactness). The accuracy at equal via points in the table above is what the
cycle optimises: the least PMSE of the training words at a budget of via points. Curves end where the
cycle stopped (no lower training PMSE for 3 iterations); a trial that stopped early holds its last value.</figcaption></figure>
<h2>Where this departs from the thesis</h2>
<p>The cycle's defaults depart from the text where measurement showed it pays off: the consolidation keeps
the primitives a least-PMSE decomposition at a via-point budget uses most, instead of refining by OS-ELM and
deleting by the life counter alone, since that cycle bought nothing over a library cut once (each departure,
its measurement and the text's reading, which stays available as <code>mplearn bootstrap --cycle thesis</code>,
are listed in the documentation of <code>mplearn.bootstrap.Bootstrapper</code> and in
<code>docs/results/fig8_ablation.md</code>). The training words are Hershey font renderings, not the
thesis's tablet recordings; the LASA recordings are human handwriting.</p>
</body></html>"""
