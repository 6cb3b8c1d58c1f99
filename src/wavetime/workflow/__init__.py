"""The workflow's own layer: settings, run discovery and batching, with no science in it.

The Snakefile imports this package (and :mod:`wavetime.errors`) alone, so building the DAG
never imports numba, statsmodels, scipy or matplotlib
(``tests/test_settings.py::test_workflow_imports_no_science``):

* :mod:`.settings` — one frozen dataclass per config section (:class:`Settings`), built once
  from the validated config; each default written once;
* :mod:`.steps` — the settings of each step, exactly what its outputs depend on (a rule's
  ``params``);
* :mod:`.config` — the schema check, ``null`` entries, references between sections;
* :mod:`.discovery` — the runs of every data set and the cached piece lists;
* :mod:`.batching` — the runs cut into batches, one job per step and batch.
"""

from .settings import Settings, from_params, to_params

__all__ = ["Settings", "from_params", "to_params"]
