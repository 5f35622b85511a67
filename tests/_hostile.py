"""A second corpus of hostile inputs, written from scratch: the edges of numbers and sizes.

Where :mod:`_bad_inputs` holds malformed files and options, this corpus holds inputs that
are well-formed but at the edge of what a float, an integer, a file system or a minute
can hold: integers beyond a float in model metadata (``10**400``), values near 1e308 or
below the smallest normal float, metadata of the wrong JSON type, ids beyond SQLite's
integers, sizes that would run for hours, seeds beyond 2**32. Each case is refused with
one line (exit 2) or accepted with finite results; none may exit 70, print a traceback,
report a non-finite number as a success or run unbounded (every refusal comes from a
check made before the work, so each case returns in about a second).

:func:`build_hostile` writes the files into a folder and returns :class:`_bad_inputs.Case`
objects that :func:`_bad_inputs.run_case` runs.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from _bad_inputs import Case, _read_raw, _write_raw

HUGE_INT = 10 ** 400          # no float holds it: json.loads gives a Python int
NEAR_MAX = 1e308               # finite, but any arithmetic on it overflows
SUBNORMAL = 1e-310             # below the smallest normal float


def _write_csv(path: Path, rows: np.ndarray, header: str = "t,x,y") -> Path:
    t = np.arange(len(rows)) * 0.01
    body = "\n".join(",".join(repr(float(v)) for v in (ti, *row)) for ti, row in zip(t, rows))
    path.write_text(f"{header}\n{body}\n")
    return path


def _arc(n: int = 60) -> np.ndarray:
    s = np.linspace(0.0, np.pi, n)
    return np.column_stack([np.cos(s), np.sin(s)]) * 10.0


def _data_cases(folder: Path) -> list[Case]:
    """Coordinates at the edges of the floats, degenerate paths, wide and many-demo files."""
    files = {
        "subnormal.csv": _write_csv(folder / "subnormal.csv", _arc() * 1e-311),
        "near_max.csv": _write_csv(folder / "near_max.csv", _arc() * 1e307),
        "out_and_back.csv": _write_csv(folder / "out_and_back.csv",
                                       np.concatenate([_arc(30), _arc(30)[::-1]])),
    }
    wide = folder / "wide.csv"
    wide.write_text(",".join(["t", "x", "y", *[f"c{k}" for k in range(100_000)]]) + "\n"
                    + ",".join(["0"] * 100_003) + "\n" + ",".join(["1"] * 100_003) + "\n")
    many = folder / "many_pairs.csv"
    rows = ["demo,t,x,y"] + [f"{d},{t},{d + t},{t}" for d in range(5000) for t in (0, 1)]
    many.write_text("\n".join(rows) + "\n")
    negative = folder / "negative_ids.csv"
    arc = _arc(40)
    rows = ["demo,t,x,y"] + [f"{-1 - (k % 2)},{k // 2 * 0.01},{x},{y}" for k, (x, y) in enumerate(np.repeat(arc, 2, 0).tolist())]
    negative.write_text("\n".join(rows) + "\n")
    dims = folder / "dims64.csv"
    t = np.linspace(0, 1, 50)
    dims.write_text("t," + ",".join(f"x{k}" for k in range(64)) + "\n"
                    + "\n".join(",".join([str(ti), *[str(np.cos(ti * (k + 1))) for k in range(64)]]) for ti in t.tolist())
                    + "\n")
    fit = ["--n-hidden", "20", "--n-candidates", "200"]
    out = folder / "m.npz"
    cases = [
        Case("nivf fit on subnormal coordinates", ["nivf", "fit", "--data", f"file:{files['subnormal.csv']}",
                                                   *fit, "--out", out, "--json"], None, "data"),
        Case("data plot of coordinates near 1e308", ["data", "plot", f"file:{files['near_max.csv']}",
                                                     "--out", folder / "p.png", "--json"], None, "data"),
        Case("decompose of coordinates near 1e308", ["decompose", "--data", f"file:{files['near_max.csv']}",
                                                     "--json"], None, "data"),
        Case("nivf fit on a path back to its start", ["nivf", "fit", "--data", f"file:{files['out_and_back.csv']}",
                                                      *fit, "--out", out, "--json"], None, "data"),
        Case("data show of 100 000 columns", ["data", "show", f"file:{wide}", "--json"], None, "data"),
        Case("dmp fit on 100 000 columns", ["dmp", "fit", "--data", f"file:{wide}", "--out", out, "--json"],
             None, "data"),
        Case("data show of 5 000 two-sample demos", ["data", "show", f"file:{many}", "--json"], None, "data"),
        Case("nivf fit on 5 000 two-sample demos", ["nivf", "fit", "--data", f"file:{many}", *fit, "--out", out,
                                                    "--json"], None, "data"),
        Case("nivf fit on interleaved negative demo ids", ["nivf", "fit", "--data", f"file:{negative}", *fit,
                                                           "--out", out, "--json"], None, "data"),
        Case("nivf fit in 64 dimensions", ["nivf", "fit", "--data", f"file:{dims}", *fit, "--out", out, "--json"],
             None, "data"),
        Case("nivf fit on a two-sample stroke", ["nivf", "fit", "--data", "synthetic:stroke?n=2", *fit, "--out", out,
                                                 "--json"], None, "data"),
        Case("dmp fit on 10 000 letters", ["dmp", "fit", "--data", "words:" + "a" * 10_000, "--out", out, "--json"],
             None, "data"),
        Case("data show of a noise of 1e308",
             ["data", "show", "synthetic:corners?points=0,0;1,1;0,0&noise=1e308", "--json"], None, "data"),
        Case("synthetic duration of 1e308", ["data", "show", "synthetic:stroke?duration=1e308", "--json"], False,
             "data"),
        Case("synthetic dt of 1e-320", ["data", "show", "synthetic:stroke?dt=1e-320", "--json"], False, "data"),
        Case("corners at 1e140", ["data", "show", "synthetic:corners?points=0,0;1e140,1e140", "--json"], False, "data"),
        Case("nivf fit on a demo spanning 1e-11", ["nivf", "fit", "--data", "synthetic:corners?points=0,0;1e-11,1e-11",
                                                   *fit, "--out", out, "--json"], False, "data"),
        Case("a file: path with a NUL byte", ["data", "show", "file:a\x00b.csv", "--json"], False, "data"),
    ]
    return cases


def _option_cases(folder: Path) -> list[Case]:
    """Options at the edges: tiny, huge, beyond int64, typos; work that would run for hours."""
    out = folder / "B"
    boot = ["bootstrap", "--data", "words:Hello", "--out", out, "--json"]
    nivf = ["nivf", "fit", "--data", "lasa:Angle", "--n-hidden", "20", "--n-candidates", "200"]
    return [
        Case("bootstrap --precision 1e308", [*boot, "--precision", "1e308"], False, "options"),
        Case("bootstrap --scheduler bogus-address", [*boot, "--scheduler", "bogus-address"], False, "options"),
        Case("bootstrap --trials 100000", [*boot, "--trials", "100000"], False, "options"),
        Case("bootstrap --trials 1e20", [*boot, "--trials", "99999999999999999999"], False, "options"),
        Case("bootstrap --iterations 1e20", [*boot, "--iterations", "99999999999999999999"], False, "options"),
        # a budget is an upper bound: one beyond the path's samples buys nothing more, and runs as that
        Case("decompose --via-points 1e20", ["decompose", "--data", "words:Hello", "--via-points",
                                             "99999999999999999999", "--json"], True, "options"),
        Case("decompose --via-points 100000", ["decompose", "--data", "words:Hello", "--via-points", "100000",
                                               "--json"], True, "options"),
        Case("dmp fit --n-basis 5000", ["dmp", "fit", "--data", "lasa:Angle", "--n-basis", "5000",
                                        "--out", folder / "d.npz", "--json"], False, "options"),
        Case("nivf fit --epsilon 1e-320", [*nivf, "--epsilon", "1e-320", "--out", folder / "n.npz", "--json"],
             False, "options"),
        Case("nivf fit --seed 2**32", [*nivf, "--seed", str(2 ** 32), "--out", folder / "n.npz", "--json"],
             False, "options"),
        *[Case(f"coarticulate {flag} {value}", ["coarticulate", "--via", "1,1", flag, value, "--json"], False,
               "options")
          for flag, value in (("--samples", "99999999999999999999"), ("--settle", "1e308"), ("--noise", "1e308"),
                              ("--start", "1e308,0"), ("--goal", "0,-1e300"))],
        Case("robot fish --iterations 1e20", ["robot", "fish", "--iterations", "99999999999999999999", "--json"],
             False, "options"),
        Case("robot kinesthetic --rate 1e9", ["robot", "kinesthetic", "--rate", "1e9", "--json"], False, "options"),
    ]


def _limit_cases() -> list[Case]:
    """``MPLEARN_LIMIT_*`` values a user may type: infinity, nan, words."""
    fit = ["dmp", "fit", "--data", "lasa:Angle", "--n-basis", "20", "--json"]
    return [Case(f"MPLEARN_LIMIT_N_BASIS={value}", ["env", f"MPLEARN_LIMIT_N_BASIS={value}", *fit], accept, "limits")
            for value, accept in (("inf", False), ("nan", False), ("-inf", False), ("1e400", False),
                                  ("twenty", False), ("1e3", True))]


def _model_cases(folder: Path) -> list[Case]:
    """Every number of a saved model's metadata as 10**400; arrays with 1e308; wrong types of the version."""
    from mplearn.baselines import SEDS
    from mplearn.data import load
    from mplearn.dmp import DMP
    from mplearn.stable import NiVF
    demos = load("lasa:Angle")
    models = {"DMP": DMP(n_basis=20, random_state=0).fit(demos),
              "NiVF": NiVF("quadratic", n_hidden=20, n_candidates=200, random_state=0, on_unstable="ignore",
                           verify=False).fit(demos),
              "SEDS": SEDS(n_components=2, max_iter=20, random_state=0).fit(demos)}
    cases = []
    for kind, model in models.items():
        good = folder / f"{kind}.npz"
        model.save(good)
        raw = _read_raw(good)
        meta = json.loads(str(raw["__meta__"]))
        arrays = {k: v for k, v in raw.items() if k != "__meta__"}
        variants = {}
        for section in ("params", "fitted", "stats", "report"):
            for key, value in meta.get(section, {}).items():
                if isinstance(value, (int, float)) and not isinstance(value, bool):
                    variants[f"{section}.{key}=10**400"] = (arrays, {**meta, section: {**meta[section],
                                                                                       key: HUGE_INT}})
        for key, value in arrays.items():
            if value.dtype.kind == "f" and value.size:
                broken = value.astype(float).copy()
                broken.flat[0] = NEAR_MAX
                variants[f"{key} with 1e308"] = ({**arrays, key: broken}, meta)
        for version in (True, 1.0, "1", None):
            variants[f"version={version!r}"] = (arrays, {**meta, "version": version})
        for label, (a, m) in variants.items():
            path = _write_raw(folder / f"{kind}-hostile-{len(cases)}.npz", a, m)
            cases.append(Case(f"{kind} model: {label}", ["load", kind, str(path)], None, f"{kind} models"))
        plot = (["nivf", "plot", "--model"] if kind == "NiVF" else
                ["dmp", "plot", "--data", "lasa:Angle", "--model"] if kind == "DMP" else None)
        if plot:
            for label in (f"params.{next(iter(meta['params']))}=10**400",
                          "goal with 1e308" if kind == "DMP" else "stats.violation=10**400"):
                if label in variants:
                    a, m = variants[label]
                    path = _write_raw(folder / f"{kind}-hostile-cli-{len(cases)}.npz", a, m)
                    cases.append(Case(f"{kind} model through the CLI: {label}",
                                      [*plot, str(path), "--out", folder / f"{kind}.png", "--json"], None,
                                      f"{kind} models"))
    return cases


def _library_cases(folder: Path) -> list[Case]:
    """A library file whose metadata has the wrong types or values, through both commands that read it."""
    from mplearn.decompose import load_library
    good = folder / "library.npz"
    load_library("mjm7").save(good)
    raw = _read_raw(good)
    meta = json.loads(str(raw["__meta__"]))
    arrays = {k: v for k, v in raw.items() if k != "__meta__"}
    variants = {}
    for bad in ([1, 2], {"a": 1}, None, "many", True, -1, HUGE_INT, 1e300):
        primitives = [dict(p) for p in meta["primitives"]]
        primitives[1] = {**primitives[1], "metadata": {**primitives[1].get("metadata", {}), "usage": bad}}
        variants[f"usage={bad!r:.20}"] = (arrays, {**meta, "primitives": primitives})
    for bad in (1e300, HUGE_INT, True, 0, -40, "forty", None, 1e-300):
        variants[f"precision={bad!r:.20}"] = (arrays, {**meta, "precision": bad})
    path_key = next(k for k in arrays if k.startswith("path_") and k != "path_0")
    broken = arrays[path_key].astype(float).copy()
    broken[len(broken) // 2] = 1e300
    variants["interior path point at 1e300"] = ({**arrays, path_key: broken}, meta)
    cases = []
    for label, (a, m) in variants.items():
        path = _write_raw(folder / f"library-{len(cases)}.npz", a, m)
        for command in (["library", "show", str(path), "--json"],
                        ["decompose", "--data", "words:dog", "--library", str(path), "--json"]):
            cases.append(Case(f"library {label}: {command[0]}", command, None, "libraries"))
    return cases


def build_hostile(folder) -> list[Case]:
    """Write the hostile corpus into ``folder`` and return its cases (about 170)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    return (_data_cases(folder) + _option_cases(folder) + _limit_cases() + _model_cases(folder)
            + _library_cases(folder))
