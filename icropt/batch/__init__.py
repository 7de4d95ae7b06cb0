"""Many objects at many frictions, in parallel on Dask.

:func:`solve_many` runs :func:`icropt.optimal_icr` (or, with ``fingers=3``,
:func:`icropt.three_finger_icr`) for every (object, friction, criterion) of a
batch on a Dask cluster -- by default a
``LocalCluster`` on this machine's cores, started and closed here -- and yields
one :class:`BatchRecord` per row as the tasks finish. An object that cannot be
read or solved gives an error record; the batch goes on.

:func:`read_objects` turns files, directories, globs and GeoJSON
FeatureCollections into :class:`BatchItem` objects, and :func:`scan_output`
reads back a JSON-lines file written from :meth:`BatchRecord.to_dict` so that a
rerun can skip the rows already there (``icropt batch`` does both).

One Dask task solves one object at all its frictions and criteria (its rings
built once), or several small objects (see :data:`JOBS_PER_TASK`); the time
limit applies to each (object, friction). See ``docs/batch.md`` for the
measurements behind that choice, the time limit and the retries.

The modules inside are private: ``_rows`` (the rows and their keys),
``_inputs`` (:func:`read_objects`), ``_watchdog`` (:func:`time_limit`, the
thread that stops a solve past its limit), ``_task`` (what a worker runs),
``_cluster`` (:func:`dask_client`; its servers without HTTP in
``_dask_servers``), ``_engine`` (:func:`solve_many`) and ``_output``
(:func:`scan_output`). Each imports only those before it in this list.
"""

# every name the module had before it was split stays importable from here (those
# outside __all__ too, hence no F401)
# ruff: noqa: F401
from ..errors import (
    ICRError,
    InputWarning,
    MissingExtraError,
    ParameterError,
    ParseError,
)
from ..results import ICR, SCHEMA_VERSION
from ._cluster import (
    ALLOWED_FAILURES,
    CONNECT_TIMEOUT,
    DASHBOARD_ADDRESS,
    MAX_CONNECT_TIMEOUT,
    OTHER_FILES,
    SCHEDULER_PORT,
    WORKER_FILES,
    WORKER_MEMORY,
    dashboard_address,
    dask_client,
    import_distributed,
)
from ._engine import (
    JOBS_PER_TASK,
    RETRIES,
    VERTEX_JOBS_PER_TASK,
    WINDOW_PER_THREAD,
    solve_many,
)
from ._inputs import read_objects
from ._output import MAX_ROW_BYTES, OutputScan, scan_lines, scan_output
from ._rows import (
    GRIPPER_FIELDS,
    KEY_FIELDS,
    THREE_FINGER_BOUNDS,
    THREE_FINGER_FIELDS,
    BatchItem,
    BatchRecord,
    record_key,
)
from ._watchdog import (
    HARD_KILL_GRACE,
    MAX_TASK_TIMEOUT,
    TaskTimeout,
    time_limit,
)

__all__ = [
    "BatchItem",
    "BatchRecord",
    "MissingExtraError",
    "OutputScan",
    "TaskTimeout",
    "read_objects",
    "record_key",
    "scan_output",
    "solve_many",
]

# the classes keep the name they had before the split (in reprs, tracebacks and pickles)
for _cls in (BatchItem, BatchRecord, OutputScan, TaskTimeout):
    _cls.__module__ = __name__
del _cls
