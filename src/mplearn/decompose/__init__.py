"""Decomposition of complex trajectories with a primitive library (Ch. 7).

A :class:`PrimitiveLibrary` holds normalised primitives (paths from (0, 0) to (1, 0));
the matching criteria Eq. (7.1)-(7.4) score all of them at once on a segment; the
:class:`Decomposer` runs the iterative algorithm of Sec. 7.2 (Fig. 7.4) and returns a
:class:`Decomposition`, the segment table of Tab. 7.1, which reproduces as a path.

>>> from mplearn.data import load
>>> from mplearn.decompose import decompose
>>> result = decompose(load("words:Hello")[0], "mjm51")   # doctest: +SKIP
>>> result.n_segments, result.table()[0]["primitive"]     # doctest: +SKIP
"""

from mplearn.decompose._algorithm import (
                                          Decomposer,
                                          Decomposition,
                                          Segment,
                                          compose_primitives,
                                          decompose,
                                          drawing_size,
                                          join_primitives,
                                          perceive,
                                          validate_path,
)
from mplearn.decompose._compare import compare_libraries, library_name
from mplearn.decompose._criteria import (
                                          CRITERIA,
                                          area,
                                          criterion_cost,
                                          criterion_values,
                                          exits_reach,
                                          intersects,
                                          mpe,
                                          normal_offsets,
                                          parallelism,
                                          place,
                                          placed_pmse,
                                          pmse,
)
from mplearn.decompose._library import (
                                          BUILTIN_LIBRARIES,
                                          COUNTERS,
                                          ELM_SHAPES,
                                          MAX_PRECISION,
                                          Primitive,
                                          PrimitiveLibrary,
                                          builtin_library,
                                          check_precision,
                                          elm_library,
                                          load_library,
                                          minimum_jerk_curve,
                                          mjm7,
                                          mjm51,
                                          normalize_path,
)
from mplearn.decompose._optimal import optimal_segmentation, segment_costs
from mplearn.decompose._plot import plot_decomposition, plot_library, plot_library_cells

__all__ = ["BUILTIN_LIBRARIES", "COUNTERS", "CRITERIA", "MAX_PRECISION", "check_precision", "Decomposer", "Decomposition", "ELM_SHAPES", "Primitive",
           "PrimitiveLibrary", "Segment", "area", "builtin_library", "compare_libraries", "library_name", "compose_primitives",
           "criterion_cost", "criterion_values", "decompose", "drawing_size", "elm_library",
           "exits_reach", "intersects", "load_library", "minimum_jerk_curve", "mjm7", "mjm51",
           "mpe", "normal_offsets", "normalize_path", "optimal_segmentation", "parallelism", "perceive", "place", "placed_pmse",
           "plot_decomposition", "plot_library", "plot_library_cells", "pmse", "join_primitives", "segment_costs", "validate_path"]
