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


def test_demo_quick_writes_pictures_and_a_summary(cli, tmp_path):
    status, out, _ = cli("demo", "--quick", "--out", str(tmp_path), "--json")
    assert status == 0
    summary = json.loads(out)
    assert summary["history"][0]["n_library"] == 1 and summary["n_library"] > 1
    trained = [row for row in summary["words"] if row["trained"]]
    unseen = [row for row in summary["words"] if not row["trained"]]
    assert [row["word"] for row in trained] == summary["train"] and len(unseen) == len(summary["test"]) > 0
    # the learned library needs fewer via points than the straight primitive it grew from
    assert sum(row["n_via_points"] for row in trained) < summary["before"]["n_via_points"]
    for row in summary["words"]:        # every learned number beside mjm51's, under the same settings
        assert row["pmse_ratio_mjm51"] == pytest.approx(row["pmse"] / row["static"]["mjm51"]["pmse"])
    assert summary["training"]["n_wins"] == sum(row["wins"] for row in trained)
    for row in summary["words"]:        # at equal via points: mjm51's count under the cycle's rule, for all
        equal = row["equal_via_points"]
        assert equal["via_points"] == row["static"]["mjm51"]["n_via_points"]
        assert equal["n_via_points"] <= equal["via_points"] and equal["static"]["mjm51"]["n_via_points"] <= equal["via_points"]
    assert summary["unseen"]["equal_via_points"]["n_wins"] == sum(row["equal_via_points"]["wins"] for row in unseen)
    assert summary["settings"]["precision"] == 40 and summary["settings"]["stop_rule"] == "intersection"
    assert set(summary["pictures"]) == {"library", "decompositions", "learning_curves", "payoff"}
    assert all((tmp_path / name).read_bytes()[:4] == b"\x89PNG" for name in summary["pictures"].values())
    assert "<img" in (tmp_path / "report.html").read_text()
    assert json.loads((tmp_path / "summary.json").read_text()) == summary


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
