"""Sphinx configuration of the mplearn documentation (``make docs``).

Everything is built offline: MathJax is copied from the ``sphinx-mathjax-offline``
wheel, the theme bundles its fonts and scripts, intersphinx is not used. The API pages
are written here from each subpackage's ``__all__``, so every public name is in the
reference; the gallery runs ``examples/*.py`` at build time (sphinx-gallery).
"""

from __future__ import annotations

import importlib
import pkgutil
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import mplearn

DOCS = Path(__file__).parent
ROOT = DOCS.parent

project = "mplearn"
author = "the mplearn developers"
copyright = "the mplearn developers; the methods: A. Lemme's thesis (see References)"
version = release = mplearn.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.extlinks",
    "sphinx-mathjax-offline",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "myst_parser",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "README.md", "sg_execution_times.rst", "gallery/*.ipynb", "gallery/*.py", "gallery/*.zip",
                    "gallery/*.md5", "gallery/*.json", "**/*.codeobj.json"]
templates_path = ["_templates"]
nitpicky = False
suppress_warnings = ["myst.header"]

# API reference --------------------------------------------------------------------
#: the subpackages (and modules) of the reference, each with a one-line title
API_MODULES = {
    "mplearn.trajectory": "Trajectories",
    "mplearn.data": "Demonstration data",
    "mplearn.io": "Trajectory files",
    "mplearn.elm": "Extreme learning machines",
    "mplearn.stable": "Stable vector fields (NiVF)",
    "mplearn.baselines": "SEDS, CLF-DM, TP-GMM",
    "mplearn.dmp": "Dynamic movement primitives",
    "mplearn.coarticulation": "Co-articulation",
    "mplearn.decompose": "Decomposition",
    "mplearn.bootstrap": "Bootstrapping",
    "mplearn.benchmark": "Benchmark",
    "mplearn.robot": "Robot applications",
    "mplearn.serve": "Drawing pad",
    "mplearn.plot": "Plotting",
    "mplearn.metrics": "Error measures",
}
#: the guide page that writes out the equations a module's docstrings cite by number
GUIDE_PAGES = {"mplearn.trajectory": "trajectories", "mplearn.data": "trajectories",
               "mplearn.io": "trajectories", "mplearn.elm": "elm", "mplearn.stable": "stable",
               "mplearn.baselines": "stable", "mplearn.dmp": "dmp", "mplearn.coarticulation": "coarticulation",
               "mplearn.decompose": "decompose", "mplearn.bootstrap": "bootstrap",
               "mplearn.benchmark": "benchmark", "mplearn.robot": "robot", "mplearn.serve": "pad"}


def public_names(module_name: str) -> list[str]:
    """The names a module exports (``__all__``), sorted: classes and functions first."""
    module = importlib.import_module(module_name)
    names = [n for n in module.__all__ if not n.startswith("__")]
    return sorted(names, key=lambda n: (not callable(getattr(module, n)), n.lower()))


def describe(value) -> str:
    """A constant's type in words, e.g. ``ndarray, shape (3,)`` or ``dict (30 entries)``."""
    if hasattr(value, "shape") and hasattr(value, "dtype"):
        return f"ndarray, shape {tuple(value.shape)}"
    if isinstance(value, (dict, list, tuple, set, frozenset)):
        return f"{type(value).__name__} ({len(value)} entries)"
    return type(value).__name__


def constant_doc(module_name: str, name: str) -> list[str]:
    """The ``#:`` comment above a constant in the module (or private submodule) defining it."""
    from sphinx.pycode import ModuleAnalyzer
    module = importlib.import_module(module_name)
    candidates = [module_name]
    if hasattr(module, "__path__"):
        candidates += [f"{module_name}.{info.name}" for info in pkgutil.iter_modules(module.__path__)]
    for candidate in candidates:
        try:
            docs = ModuleAnalyzer.for_module(candidate).find_attr_docs()
        except Exception:  # a module without source (none today) has no comments to show
            continue
        if ("", name) in docs:
            return [line for line in docs[("", name)] if line.strip()]
    return []


def write_api_pages(out: Path = DOCS / "api") -> None:
    """Write ``<out>/<module>.rst`` for every module of :data:`API_MODULES` (unchanged pages are kept)."""
    for name, title in API_MODULES.items():
        module = importlib.import_module(name)
        callables = [n for n in public_names(name) if callable(getattr(module, n))]
        data = [n for n in public_names(name) if not callable(getattr(module, n))]
        heading = f"``{name}``: {title}"
        lines = [heading, "=" * len(heading), "", f".. automodule:: {name}", "   :no-members:", "",
                 f".. currentmodule:: {name}", ""]
        if name in GUIDE_PAGES:
            lines += [f"The concepts and the equations cited below by number: :doc:`../guide/{GUIDE_PAGES[name]}`.", ""]
        if callables:
            lines += ["Classes and functions", "---------------------", "",
                      ".. autosummary::", "   :toctree: generated", "   :nosignatures:", ""]
            lines += [f"   {n}" for n in callables] + [""]
        if data:
            lines += ["Constants", "---------", ""]
            for n in data:
                lines += [f".. py:data:: {n}", f"   :type: {describe(getattr(module, n))}", ""]
                lines += [f"   {line}" for line in constant_doc(name, n)] + [""]
        text = "\n".join(lines)
        path = out / f"{name}.rst"
        if not path.exists() or path.read_text() != text:
            path.write_text(text)


# Sphinx executes this file with ``tags`` defined; the pages must exist before it looks for
# source files, so they are written here (tests import write_api_pages without this side effect)
if "tags" in globals():
    write_api_pages()

autosummary_generate = True
autosummary_imported_members = True
autodoc_typehints = "none"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
# numpydoc's validation is left to the code's owners (docstring style is reviewed there);
# the build fails on any Sphinx warning, which catches broken markup
numpydoc_validation_checks = set()

# gallery ----------------------------------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": str(ROOT / "examples"),
    "gallery_dirs": "gallery",
    "filename_pattern": r"/plot_",
    "ignore_pattern": r"^_|__init__\.py",
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "matplotlib_animations": False,
    "image_scrapers": ("matplotlib",),
    "reset_modules": ("matplotlib",),
    "show_memory": False,
    # its page loads jQuery and DataTables from the web: the site must work offline
    "write_computation_times": False,
    "abort_on_example_error": True,
    "only_warn_on_example_error": False,
    "default_thumb_file": None,
    "capture_repr": (),
    "plot_gallery": "True",
}

# HTML -------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"mplearn {release}"
html_static_path = ["_static"]
html_css_files = ["mplearn.css"]
html_show_sourcelink = False
html_theme_options = {
    "navigation_with_keys": False,
    "show_prev_next": True,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
html_context = {"default_mode": "light"}
myst_heading_anchors = 3

# :doi:`10.1109/TRO.2011.2159412` in docstrings and pages
extlinks = {"doi": ("https://doi.org/%s", "doi:%s")}
