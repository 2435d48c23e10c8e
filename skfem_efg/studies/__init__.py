"""Parameter studies: many independent runs of one scene, on any executor.

A *scene* is a top-level (picklable) callable ``scene(params, folder) ->
dict`` that runs one simulation with the parameters ``params`` (a dict of
JSON scalars), writes its artefacts into ``folder`` (an empty directory of
its own) and returns summary metrics (a flat dict of JSON scalars).

:func:`run_study` runs a list of parameter sets (or a :func:`grid`)
through a :class:`concurrent.futures.Executor` — a local process pool by
default, or a Dask ``distributed.Client`` — and keeps everything on disk::

    folder/
      study.json            scene name, parameter sets
      runs/<run_id>/        one folder per run (id = hash of its parameters)
        params.json
        result.json         written atomically when the run ends (ok or failed)
        traceback.txt       when it failed
        ...                 the scene's artefacts
      results.csv           the tidy table (one row per run)
      results.parquet       the same, when pyarrow is importable
      study.lock            held while a process runs the study

A run counts as finished once its ``result.json`` exists; re-running a
study skips finished runs (``force=True`` repeats them; failed runs are
repeated unless ``retry_failed=False``), so an interrupted study resumes
where it stopped. Workers must see ``folder`` (a shared file system on a
cluster).
"""

from .cluster import local_dask
from .runner import run_study
from .runs import RESERVED, Scene, execute, grid, normalise, read_record, run_id, scene_name
from .table import StudyResult, read_table, write_table

__all__ = ["RESERVED", "Scene", "StudyResult", "execute", "grid", "local_dask", "normalise",
           "read_record", "read_table", "run_id", "run_study", "scene_name", "write_table"]
