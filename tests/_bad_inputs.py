"""A generated corpus of bad inputs for the ``mplearn`` CLI (hostile files, URIs, options).

:func:`build_corpus` writes the files into a folder and returns the cases: a name, the
command line and whether mplearn must accept or refuse it. ``tests/test_reliability.py``
runs them all in-process and asserts 0 tracebacks, 0 non-JSON outputs and 0 accepted
corrupt models; ``experiments/reliability_probe.py`` runs them to write the table of
``docs/reliability.md``. Every file is made by code here (none is copied in), seeded.
"""

from __future__ import annotations

import json
import os
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

SMALL_LIMITS = {"MPLEARN_LIMIT_ARRAY_BYTES": str(4 << 20)}  # so that an "over the limit" entry stays small


@dataclass
class Case:
    name: str
    argv: list
    accept: bool | None = False  # True: exit 0 expected (a valid but unusual input); None: either
    group: str = ""


def _csv(folder: Path, name: str, text, encoding="utf-8") -> Path:
    path = folder / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode(encoding))
    return path


def _good_rows(n=20, dims=2):
    t = np.linspace(0, 1, n)
    x = np.column_stack([np.cos(t * (k + 1)) for k in range(dims)])
    return t, x


def _csv_cases(folder: Path) -> list[Case]:
    t, x = _good_rows()
    body = "".join(f"{a!r},{b!r},{c!r}\n" for a, (b, c) in zip(t.tolist(), x.tolist()))
    good = "t,x,y\n" + body
    files = {
        "bom.csv": ("\ufeff" + good, True),
        "crlf.csv": (good.replace("\n", "\r\n"), True),
        "empty.csv": ("", False),
        "header_only.csv": ("t,x,y\n", False),
        "no_t.csv": ("a,x,y\n" + body, False),
        "no_coordinates.csv": ("t,a,b\n" + body, False),
        "missing_y.csv": ("t,x,z\n" + body, False),
        "non_numeric.csv": (good + "abc,1,2\n", False),
        "nan.csv": (good + "2.0,nan,1\n", False),
        "inf.csv": (good + "2.0,inf,1\n", False),
        "huge_number.csv": (good + "2.0,1e400,1\n", False),
        "one_row.csv": ("t,x,y\n0,1,2\n", False),
        "decreasing_t.csv": ("t,x,y\n1,0,0\n0,1,1\n", False),
        "repeated_t.csv": ("t,x,y\n0,0,0\n0,1,1\n", False),
        "ragged.csv": (good + "3,4\n", False),
        "demo_not_integer.csv": ("demo,t,x,y\n" + "".join(f"0.5,{line}" for line in body.splitlines(True)), False),
        "huge_field.csv": ("t,x,y\n0," + "1" * 200_000 + ",2\n1,2,3\n", False),
        "unterminated_quote.csv": ('t,x,y\n0,"1,2\n1,2,3\n', False),
        "nul_bytes.csv": (b"t,x,y\n0,\x00,1\n", False),
        "latin1.csv": ("t,x,y\n0,1,2\xe9\n".encode("latin-1"), False),
        "random_bytes.csv": (np.random.default_rng(0).bytes(4096), False),
        "too_many_dims.csv": ("t," + ",".join(f"x{i}" for i in range(70)) + "\n"
                              + "".join(f"{k}," + ",".join(str(k * i) for i in range(70)) + "\n" for k in range(3)), False),
    }
    cases = []
    for name, (text, accept) in files.items():
        path = _csv(folder, name, text)
        cases.append(Case(f"CSV {name}", ["data", "show", f"file:{path}", "--json"], accept, "CSV"))
    return cases


def _npy_bytes(array, header_shape=None) -> bytes:
    """An .npy entry; ``header_shape`` makes its header lie about the shape."""
    import io
    stream = io.BytesIO()
    np.lib.format.write_array(stream, np.asarray(array), allow_pickle=True)
    data = stream.getvalue()
    if header_shape is not None:
        header = np.lib.format.header_data_from_array_1_0(np.asarray(array))
        header["shape"] = header_shape
        head = io.BytesIO()
        np.lib.format.write_array_header_1_0(head, header)
        data = head.getvalue() + np.asarray(array).tobytes()
    return data


def _zip(path: Path, entries: dict, compression=zipfile.ZIP_DEFLATED) -> Path:
    with zipfile.ZipFile(path, "w", compression) as archive:
        for name, data in entries.items():
            archive.writestr(name, data)
    return path


def _npz_cases(folder: Path) -> list[Case]:
    t, x = _good_rows()
    good = {"format.npy": _npy_bytes(np.array("mplearn.trajectories")), "version.npy": _npy_bytes(np.array(1)),
            "t_0.npy": _npy_bytes(t), "x_0.npy": _npy_bytes(x)}
    variants = {
        "valid.npz": (good, True),
        "plain_t_x.npz": ({"t.npy": _npy_bytes(t), "x.npy": _npy_bytes(x)}, True),
        "pickled_object.npz": ({**good, "x_0.npy": _npy_bytes(np.array([{"a": 1}] * 3, dtype=object))}, False),
        "complex.npz": ({**good, "x_0.npy": _npy_bytes(x + 1j)}, False),
        "structured.npz": ({**good, "x_0.npy": _npy_bytes(np.zeros(3, dtype=[("a", "f8"), ("b", "i4")]))}, False),
        "strings.npz": ({**good, "x_0.npy": _npy_bytes(np.array(["a", "b"]))}, False),
        "nan.npz": ({**good, "x_0.npy": _npy_bytes(np.where(x > 0.5, np.nan, x))}, False),
        "inf_time.npz": ({**good, "t_0.npy": _npy_bytes(np.r_[t[:-1], np.inf])}, False),
        "wrong_length.npz": ({**good, "t_0.npy": _npy_bytes(t[:5])}, False),
        "3d_x.npz": ({**good, "x_0.npy": _npy_bytes(x[None])}, False),
        "lying_header.npz": ({**good, "x_0.npy": _npy_bytes(np.zeros(4), header_shape=(1 << 30, 8))}, False),
        "over_limit.npz": ({**good, "unused.npy": _npy_bytes(np.zeros(1 << 20))}, False),
        "wrong_format.npz": ({**good, "format.npy": _npy_bytes(np.array("something.else"))}, False),
        "version_2.npz": ({**good, "version.npy": _npy_bytes(np.array(2))}, False),
        "version_matrix.npz": ({**good, "version.npy": _npy_bytes(np.ones((2, 2)))}, False),
        "no_arrays.npz": ({"other.npy": _npy_bytes(np.zeros(3))}, False),
        "not_npy_entry.npz": ({**good, "readme.txt": b"hello"}, False),
        "empty_zip.npz": ({}, False),
    }
    cases = []
    for name, (entries, accept) in variants.items():
        path = _zip(folder / name, entries)
        cases.append(Case(f"NPZ {name}", ["data", "show", f"file:{path}", "--json"], accept, "NPZ"))
    raw = folder / "random_bytes.npz"
    raw.write_bytes(np.random.default_rng(1).bytes(4096))
    truncated = folder / "truncated.npz"
    truncated.write_bytes((folder / "valid.npz").read_bytes()[:300])
    for path in (raw, truncated):
        cases.append(Case(f"NPZ {path.name}", ["data", "show", f"file:{path}", "--json"], False, "NPZ"))
    return cases


def _json_cases(folder: Path) -> list[Case]:
    t, x = _good_rows()
    demo = {"t": t.tolist(), "x": x.tolist()}
    good = {"format": "mplearn.trajectories", "version": 1, "demos": [demo]}
    texts = {
        "valid.json": (json.dumps(good), True),
        "bom.json": ("\ufeff" + json.dumps(good), True),
        "single_object.json": (json.dumps(demo), True),
        "deep_nesting.json": ("[" * 100_000 + "]" * 100_000, False),
        "deep_nesting_object.json": ('{"a":' * 50_000 + "1" + "}" * 50_000, False),
        "moderately_deep.json": (json.dumps({**good, "extra": json.loads("[" * 200 + "]" * 200)}), False),
        "list.json": (json.dumps([demo]), False),
        "demos_not_list.json": (json.dumps({**good, "demos": 3}), False),
        "demo_not_object.json": (json.dumps({**good, "demos": [3]}), False),
        "strings.json": (json.dumps({**good, "demos": [{"t": ["a"] * 3, "x": [[1, 2]] * 3}]}), False),
        "huge_int.json": ('{"t": [0, 1, 1' + "0" * 400 + '], "x": [[0, 0], [1, 1], [2, 2]]}', False),
        "nan_literal.json": ('{"t": [0, 1, 2], "x": [[0, 0], [NaN, 1], [2, 2]]}', False),
        "ragged.json": (json.dumps({"t": [0, 1, 2], "x": [[0, 0], [1], [2, 2]]}), False),
        "missing_x.json": (json.dumps({**good, "demos": [{"t": [0, 1]}]}), False),
        "wrong_format.json": (json.dumps({**good, "format": "x"}), False),
        "version_2.json": (json.dumps({**good, "version": 2}), False),
        "truncated.json": (json.dumps(good)[:50], False),
        "not_utf8.json": ('{"t": "\xe9"}'.encode("latin-1"), False),
        "null.json": ("null", False),
    }
    cases = []
    for name, (text, accept) in texts.items():
        path = _csv(folder, name, text)
        cases.append(Case(f"JSON {name}", ["data", "show", f"file:{path}", "--json"], accept, "JSON"))
    return cases


def _path_cases(folder: Path) -> list[Case]:
    directory = folder / "a_folder.csv"
    directory.mkdir()
    cases = [Case("a folder named .csv", ["data", "show", f"file:{directory}", "--json"], group="paths")]
    if hasattr(os, "mkfifo"):
        fifo = folder / "fifo.csv"
        os.mkfifo(fifo)
        cases.append(Case("a FIFO named .csv", ["data", "show", f"file:{fifo}", "--json"], group="paths"))
    cases += [
        Case("missing file", ["data", "show", f"file:{folder / 'missing.csv'}", "--json"], group="paths"),
        Case("unsupported suffix", ["data", "show", f"file:{folder / 'x.exe'}", "--json"], group="paths"),
        Case("http URI", ["data", "show", "http://example.org/demos.csv", "--json"], group="URIs"),
        Case("unknown scheme", ["data", "show", "ftp:x", "--json"], group="URIs"),
        Case("empty spec", ["data", "show", "lasa:", "--json"], group="URIs"),
        Case("unknown LASA shape", ["data", "show", "lasa:Nope", "--json"], group="URIs"),
        Case("synthetic n=1e12", ["data", "show", "synthetic:stroke?n=1000000000000", "--json"], group="URIs"),
        Case("synthetic dt=1e-12", ["data", "show", "synthetic:stroke?dt=1e-12", "--json"], group="URIs"),
        Case("synthetic duration=inf", ["data", "show", "synthetic:stroke?duration=inf", "--json"], group="URIs"),
        Case("synthetic duration=-1", ["data", "show", "synthetic:stroke?duration=-1", "--json"], group="URIs"),
        Case("synthetic unknown key", ["data", "show", "synthetic:stroke?foo=1", "--json"], group="URIs"),
        Case("synthetic bad point", ["data", "show", "synthetic:stroke?start=a,b", "--json"], group="URIs"),
    ]
    return cases


def _option_cases(folder: Path) -> list[Case]:
    a_file = folder / "a_file"
    a_file.write_text("x")
    fit = ["--data", "lasa:Angle", "--json"]
    return [
        Case("dmp fit --n-basis 1e8", ["dmp", "fit", *fit, "--n-basis", "100000000"], group="options"),
        Case("nivf fit --n-hidden 1e6", ["nivf", "fit", *fit, "--n-hidden", "1000000"], group="options"),
        Case("nivf fit --n-candidates 1e12", ["nivf", "fit", *fit, "--n-candidates", "1000000000000"], group="options"),
        Case("nivf fit --out under a file", ["nivf", "fit", *fit, "--out", f"{a_file}/m.npz"], group="options"),
        Case("nivf fit --out m.txt", ["nivf", "fit", *fit, "--out", str(folder / "m.txt")], group="options"),
        Case("nivf fit --candidate-members 0", ["nivf", "fit", *fit, "--lyapunov", "elm", "--candidate-members", "0"],
             group="options"),
        Case("nivf fit --candidate-members with L_P", ["nivf", "fit", *fit, "--candidate-members", "2"],
             group="options"),
        Case("dmp fit --out a folder", ["dmp", "fit", *fit, "--out", str(folder)], group="options"),
        Case("seds fit --components 1e6", ["seds", "fit", *fit, "--components", "1000000"], group="options"),
        Case("seds fit --max-iter -1", ["seds", "fit", *fit, "--max-iter", "-1"], group="options"),
        Case("seds fit --restarts 0", ["seds", "fit", *fit, "--restarts", "0"], group="options"),
        Case("seds fit --select best", ["seds", "fit", *fit, "--select", "best"], group="options"),
        Case("data export --out x.exe", ["data", "export", "lasa:Angle", "--out", str(folder / "x.exe"), "--json"],
             group="options"),
        Case("data plot --out x.txt", ["data", "plot", "lasa:Angle", "--out", str(folder / "x.txt"), "--json"],
             group="options"),
        Case("bench run --draws 1e9", ["bench", "run", "--out", str(folder / "B"), "--draws", "1000000000", "--json"],
             group="options"),
        Case("bench run --jobs 0", ["bench", "run", "--out", str(folder / "B"), "--jobs", "0", "--json"], group="options"),
        Case("bench run --out a file", ["bench", "run", "--out", str(a_file), "--models", "dmp", "--json"],
             group="options"),
        Case("bench run unknown model", ["bench", "run", "--out", str(folder / "B"), "--models", "nope", "--json"],
             group="options"),
        Case("bench report empty folder", ["bench", "report", str(folder), "--json"], group="options"),
        Case("--seed -1", ["dmp", "fit", *fit, "--seed", "-1"], group="options"),
        Case("--n-basis abc", ["dmp", "fit", *fit, "--n-basis", "abc"], group="options"),
    ]


# ---------------------------------------------------------------------- models
def _read_raw(path: Path) -> dict:
    with np.load(path, allow_pickle=False) as archive:
        return {name: archive[name] for name in archive.files}


def _write_raw(path: Path, arrays: dict, meta=None) -> Path:
    arrays = dict(arrays)
    if meta is not None:
        arrays["__meta__"] = np.array(json.dumps(meta) if not isinstance(meta, str) else meta)
    np.savez(path, **arrays)
    return path


def _model_mutations(raw: dict) -> dict:
    """name -> (arrays, meta) of corrupt variants of one saved model."""
    meta = json.loads(str(raw["__meta__"]))
    arrays = {k: v for k, v in raw.items() if k != "__meta__"}
    floats = [k for k, v in arrays.items() if v.dtype.kind == "f" and v.size]
    variants = {}
    for key in floats:
        for label, fill in (("inf", np.inf), ("nan", np.nan)):
            broken = arrays[key].copy()
            broken.flat[0] = fill
            variants[f"{key} with {label}"] = ({**arrays, key: broken}, meta)
        variants[f"{key} complex"] = ({**arrays, key: arrays[key] + 0.5j}, meta)
        variants[f"{key} wrong shape"] = ({**arrays, key: np.zeros(arrays[key].shape + (2,))}, meta)
        variants[f"{key} missing"] = ({k: v for k, v in arrays.items() if k != key}, meta)
    variants["version 2"] = (arrays, {**meta, "version": 2})
    variants["foreign kind"] = (arrays, {**meta, "kind": "Other"})
    variants["metadata not an object"] = (arrays, [1, 2])
    variants["deep metadata"] = (arrays, "[" * 100_000 + "]" * 100_000)
    variants["2 MB metadata"] = (arrays, {**meta, "padding": "x" * (2 << 20)})
    variants["unknown parameter"] = (arrays, {**meta, "params": {**meta["params"], "bogus": 1}})
    for key, value in meta["params"].items():
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            variants[f"params.{key}='abc'"] = (arrays, {**meta, "params": {**meta["params"], key: "abc"}})
    for section in ("fitted", "stats", "report"):
        for key, value in meta.get(section, {}).items():
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                for bad in (0, -1, 1e12, 1e-7, "abc", None):
                    section_meta = {**meta[section], key: bad}
                    variants[f"{section}.{key}={bad!r}"] = (arrays, {**meta, section: section_meta})
    return variants


#: metadata that is only reported or tunes a later check: odd values there are usable
_HARMLESS = {"stats.train_seconds", "stats.violation", "stats.speed_scale", "stats.sim_dt", "stats.epsilon",
             "report.fit_seconds", "report.objective_value", "fitted.n_seen", "report.n_iter", "report.n_constraints"}


def _harmless(label: str) -> bool:
    key, _, value = label.partition("=")
    return key in _HARMLESS and value in ("1000000000000.0", "1e-07", "0", "-1")


#: mutations also run through a command that reads the model (the others through ``<class>.load``)
_THROUGH_CLI = {"coef with inf", "fitted.dt=1e-07", "fitted.dt=0", "stats.sim_steps=1000000000000.0",
                "deep metadata", "2 MB metadata", "coef complex"}


def _model_cases(folder: Path) -> list[Case]:
    from mplearn.baselines import SEDS
    from mplearn.data import load
    from mplearn.dmp import DMP
    from mplearn.stable import NiVF
    demos = load("lasa:Angle")
    models = {
        "DMP": (DMP(n_basis=20, random_state=0).fit(demos),
                lambda p: ["dmp", "plot", "--data", "lasa:Angle", "--model", str(p),
                           "--out", str(folder / "dmp.png"), "--json"]),
        "NiVF": (NiVF("quadratic", n_hidden=20, n_candidates=200, random_state=0, on_unstable="ignore",
                      verify=False).fit(demos),
                 lambda p: ["nivf", "plot", "--model", str(p), "--out", str(folder / "nivf.png"), "--json"]),
        "SEDS": (SEDS(n_components=2, max_iter=20, random_state=0).fit(demos), None),
    }
    cases = []
    for kind, (model, command) in models.items():
        good = folder / f"{kind}.npz"
        model.save(good)
        raw = _read_raw(good)
        for label, (arrays, meta) in _model_mutations(raw).items():
            path = _write_raw(folder / f"{kind}-{len(cases)}.npz", arrays, meta)
            through_cli = command is not None and label in _THROUGH_CLI
            argv = command(path) if through_cli else ["load", kind, str(path)]
            cases.append(Case(f"{kind} model: {label}", argv, None if _harmless(label) else False,
                              f"{kind} models"))
        truncated = folder / f"{kind}-truncated.npz"
        truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
        for path, label in ((truncated, "truncated"), (good, "intact (control)")):
            argv = ["load", kind, str(path)]
            cases.append(Case(f"{kind} model: {label}", argv, path == good, f"{kind} models"))
    return cases


def build_corpus(folder) -> list[Case]:
    """Write the corpus into ``folder`` (empty) and return its cases.

    A case whose ``argv`` starts with ``"load"`` is not a command line: it names a model
    class and a file to be read with ``<class>.load`` (most model mutations, for speed;
    a few also run through ``dmp plot`` / ``nivf plot``).
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    return (_csv_cases(folder) + _npz_cases(folder) + _json_cases(folder) + _path_cases(folder)
            + _option_cases(folder) + _model_cases(folder))


def run_case(case: Case) -> dict:
    """Run one case in this process: ``{"status", "stdout", "stderr", "problem"}``.

    ``problem`` is ``None`` when the outcome is clean: the expected exit status (0 or 2),
    no traceback, one line on stderr for a refusal, one strict JSON object on stdout
    for a ``--json`` success and nothing there for a refusal.
    """
    import contextlib
    import io

    from mplearn.cli import main
    out, err = io.StringIO(), io.StringIO()
    previous = {key: os.environ.get(key) for key in SMALL_LIMITS}
    os.environ.update(SMALL_LIMITS)
    argv = [str(arg) for arg in case.argv]
    while argv[0] == "env":          # ["env", "NAME=VALUE", ...]: the case runs with that variable
        name, _, value = argv[1].partition("=")
        previous.setdefault(name, os.environ.get(name))
        os.environ[name] = value
        argv = argv[2:]
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            if argv[0] == "load":
                status = _load(*argv[1:])
            else:
                try:
                    main(argv)
                    status = 0
                except SystemExit as stop:
                    status = stop.code
    finally:
        for key, value in previous.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
    stdout, stderr = out.getvalue(), err.getvalue()
    return {"status": status, "stdout": stdout, "stderr": stderr, "problem": _problem(case, status, stdout, stderr)}


def _load(kind: str, path: str) -> int:
    """``<kind>.load(path)`` through the API: a refusal must be an ``MplearnError`` (anything else
    escapes as a traceback, which the caller counts)."""
    import traceback

    from mplearn import MplearnError
    from mplearn.baselines import SEDS
    from mplearn.dmp import DMP
    from mplearn.stable import NiVF
    try:
        {"SEDS": SEDS, "DMP": DMP, "NiVF": NiVF}[kind].load(path)
    except MplearnError as error:
        print(f"mplearn: error: {error}", file=__import__("sys").stderr)
        return 2
    except Exception:
        traceback.print_exc()
        return 70
    return 0


def _strict(text: str):
    def refuse(constant):
        raise ValueError(f"non-standard JSON constant {constant}")
    return json.loads(text, parse_constant=refuse)


def _problem(case: Case, status, stdout: str, stderr: str):
    if "Traceback" in stderr or "Traceback" in stdout:
        return "traceback"
    if status not in (0, 2):
        return f"exit status {status}"
    if case.accept is True and status != 0:
        return f"refused a valid input: {stderr.strip()[:200]}"
    if case.accept is False and status == 0:
        return "accepted a bad input"
    if status == 2:
        lines = stderr.strip().splitlines()
        if len(lines) != 1 or not lines[0].startswith("mplearn: error:"):
            return f"not one error line: {stderr[:200]!r}"
        if stdout:
            return "output on stdout with an error"
    elif "--json" in case.argv:
        try:
            document = _strict(stdout)
        except ValueError as error:
            return f"not strict JSON: {error}"
        if not isinstance(document, dict) or stdout.count("\n") != 1:
            return "not exactly one JSON object"
    return None
