import json

import pytest


def test_data_list_json_names_the_thirty_lasa_sources(cli):
    status, out, err = cli("data", "list", "--json")
    assert status == 0
    sources = json.loads(out)["sources"]  # exactly one JSON object on stdout
    lasa = [s for s in sources if s["uri"].startswith("lasa:")]
    assert len(lasa) == 30
    assert all(s["n_demos"] == 7 and s["n_dims"] == 2 for s in lasa)
    assert {"words:Hello", "words:Amarsi"} <= {s["uri"] for s in sources}


def test_export_then_show_gives_the_same_demos(cli, tmp_path):
    target = tmp_path / "a.csv"
    assert cli("data", "export", "lasa:Angle", "--out", str(target))[0] == 0
    _, original, _ = cli("data", "show", "lasa:Angle", "--json")
    status, exported, _ = cli("data", "show", f"file:{target}", "--json")
    assert status == 0
    original, exported = json.loads(original), json.loads(exported)
    assert exported["n_demos"] == 7
    assert exported["demos"] == original["demos"]


@pytest.mark.parametrize("content, needle", [
    (None, "unknown LASA shape"),
    ("", "is empty"),
    ("t,x,y\n0,1,nan\n1,2,3\n", "NaN"),
    ("t,x,y\n0,1,2\n", "at least 2 samples"),
])
def test_bad_data_gives_one_line_and_status_2(cli, tmp_path, content, needle):
    if content is None:
        uri = "lasa:NoSuchShape"
    else:
        (tmp_path / "bad.csv").write_text(content)
        uri = f"file:{tmp_path / 'bad.csv'}"
    status, out, err = cli("data", "show", uri, "--json")
    assert status == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1 and needle in err and "Traceback" not in err


def test_usage_errors_are_one_line_with_status_2(cli):
    for argv in (("data", "show"), ("bogus",), ("data", "list", "--nope")):
        status, out, err = cli(*argv)
        assert status == 2 and len(err.strip().splitlines()) == 1, argv


@pytest.mark.parametrize("command", [("seds", "fit", "--data", "lasa:Angle"), ("dmp", "fit", "--data", "lasa:Angle"),
                                     ("bootstrap", "--data", "words:Hi"), ("coarticulate", "--via", "0.6,-0.4")])
def test_a_negative_seed_is_a_usage_error(cli, command):
    status, out, err = cli(*command, "--seed", "-1", "--json")
    assert status == 2 and out == "" and "--seed" in err and len(err.strip().splitlines()) == 1


def test_plot_writes_a_picture(cli, tmp_path):
    status, out, _ = cli("data", "plot", "synthetic:via-point", "--out", str(tmp_path / "p.png"),
                         "--json")
    assert status == 0 and json.loads(out)["out"].endswith("p.png")
    assert (tmp_path / "p.png").read_bytes()[:4] == b"\x89PNG"


_FAULTS_OF_FRESH_ARRAYS = """
import resource, sys
import numpy as np
from mplearn.cli import _keep_freed_memory
if sys.argv[1] == "kept":
    assert _keep_freed_memory()
def rounds(n):
    for _ in range(n):
        a, b = np.ones((5000, 100)), np.ones((5000, 100))  # 4 MB each, freed every round
        (a + b).sum()
rounds(3)  # the first touch of the working set, and glibc's adaptive threshold settled
before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
rounds(20)
print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
"""


@pytest.mark.skipif(__import__("platform").libc_ver()[0] != "glibc", reason="glibc's mallopt")
def test_the_command_keeps_freed_memory_so_fresh_arrays_cost_no_page_faults():
    import subprocess
    import sys
    faults = {mode: int(subprocess.run([sys.executable, "-c", _FAULTS_OF_FRESH_ARRAYS, mode],
                                       capture_output=True, text=True, check=True).stdout)
              for mode in ("default", "kept")}
    # three 4 MB arrays a round are 3000 pages: by default most come fresh every round
    assert faults["default"] > 20 * 1000
    assert faults["kept"] < faults["default"] / 10
