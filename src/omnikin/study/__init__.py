"""Studies: many runs of one scenario over varied designs, gains, limits and poses — on this
machine or on a Dask cluster, resumable, with every finished chunk saved.

>>> from omnikin.study import study_from_mapping
>>> study = study_from_mapping({
...     "scenario": {"robot": {"preset": "four_mecanum"},
...                  "controller": {"type": "exponential", "gain": 1.0},
...                  "target": {"type": "static", "x": 1.0, "y": 0.5, "theta_deg": 30},
...                  "initial_pose": {"x": 0, "y": 0, "theta_deg": 0},
...                  "duration": 5, "dt": 0.01, "wheel_speed_limit": 40},
...     "parameters": {"wheels[*].beta_deg": {"grid": [30, 45], "signs": [-1, 1, -1, 1]},
...                    "controller.gain": {"linspace": [0.5, 2.0, 4]}}})
>>> study.n_cases, len(study.chunks)           # one chunk per robot (batch engine)
(8, 2)
>>> study.cases[0].params
{'wheels[*].beta_deg': 30.0, 'controller.gain': 0.5}

A base scenario with sensors, an estimator or slip, or a parameter such as
``sensors.encoders.noise`` or ``slip.events[0].fraction``, makes a sensing study: each case is its
own closed loop with its own sensor seed (``omnikin.study.sensing``).

Importing this package imports neither Dask nor pyarrow nor matplotlib; see ``docs/studies.md``.
"""

from .cluster import (
    CONNECT_TIMEOUT,
    INSTALL_HINT,
    ClusterUnavailableError,
    dashboard_link,
    dask_available,
    dask_client,
)
from .execute import chunk_payload, chunk_table, chunk_task, run_chunk, table_columns
from .metrics import METRICS, StudyMetric, top_speed_slowest
from .parameters import FAMILIES, RESERVED, Parameter
from .run import DEFAULT_MAX_CASES, StudyRun, check_cost, run_study
from .sensing import SENSING_FAMILIES, estimation_metrics, sensor_seed
from .spec import (
    DEFAULT_BUDGET,
    DEFAULT_CHUNK_SIZE,
    MAX_CASES,
    PLANTS,
    Case,
    Chunk,
    Study,
    canonical_json,
    case_id,
    load_study,
    study_from_mapping,
)
from .store import FORMATS, StudyStore, open_store, read_table, write_table
from .summary import (
    best_design_region,
    metric_figure,
    pareto_figure,
    pareto_front,
    region_figure,
    summarize,
    summary_markdown,
)

__all__ = [
    "Study",
    "Case",
    "Chunk",
    "Parameter",
    "StudyMetric",
    "StudyRun",
    "StudyStore",
    "load_study",
    "study_from_mapping",
    "canonical_json",
    "case_id",
    "check_cost",
    "run_study",
    "run_chunk",
    "chunk_task",
    "chunk_payload",
    "chunk_table",
    "table_columns",
    "open_store",
    "read_table",
    "write_table",
    "summarize",
    "summary_markdown",
    "metric_figure",
    "pareto_figure",
    "pareto_front",
    "best_design_region",
    "region_figure",
    "top_speed_slowest",
    "dask_client",
    "dask_available",
    "dashboard_link",
    "ClusterUnavailableError",
    "METRICS",
    "FAMILIES",
    "RESERVED",
    "PLANTS",
    "FORMATS",
    "MAX_CASES",
    "DEFAULT_MAX_CASES",
    "DEFAULT_BUDGET",
    "DEFAULT_CHUNK_SIZE",
    "INSTALL_HINT",
    "CONNECT_TIMEOUT",
    "SENSING_FAMILIES",
    "sensor_seed",
    "estimation_metrics",
]
