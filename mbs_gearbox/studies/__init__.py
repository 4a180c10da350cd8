"""Studies: operating-point grids, run-up series and parameter variations on a Dask cluster.

- ``spec``: the study (file, command line) and its list of points.
- ``variation``: set model-file values by key path, validated like a file.
- ``runner``: :func:`run_study` on a local or remote Dask cluster, index, resume, fault tolerance.
- ``results``: the key numbers of one recorded run (read through :class:`mbs_gearbox.record.Run`).
- ``figures``: maps over speed x torque and sensitivities (matplotlib).
- ``surrogate``: a cheap torsional single-mesh point function for tests and benchmarks.

Format and behaviour: ``docs/studies.md``. Studies orchestrate ``simulate`` and read its recordings; they
know nothing of plots outside ``figures``.
"""

from .runner import StudyResult, read_index, run_study, simulate_point, warm_caches
from .spec import Runup, StudyPoint, StudySpec, load_study, parse_values, spec_from_args
from .variation import get_value, set_value, variant_model


def study_figures(study_dir, keys=None, max_variants: int = 4):
    """See :func:`mbs_gearbox.studies.figures.study_figures` (imported on use: matplotlib)."""
    from .figures import study_figures as _figures

    return _figures(study_dir, keys, max_variants)


__all__ = [
    "StudyResult",
    "StudySpec",
    "StudyPoint",
    "Runup",
    "run_study",
    "simulate_point",
    "warm_caches",
    "read_index",
    "load_study",
    "spec_from_args",
    "parse_values",
    "set_value",
    "get_value",
    "variant_model",
    "study_figures",
]
