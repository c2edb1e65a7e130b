"""Parameter studies: grids, zips and random samples over scenario fields, run on any executor,
stored case by case so that an interrupted study resumes without losing or redoing work.

Entry points: `run_study` (a study TOML file) and `run_paper` (the seed paper's study with its
figures and comparison table). See docs/studies.md.
"""

from .executors import EXECUTORS
from .paper import run_paper
from .run import execute_study, run_study, validate_study
from .runner import run_case
from .spec import Study, load_study, study_from_dict
from .storage import build_dataset, open_study, read_records

__all__ = [
    "EXECUTORS",
    "Study",
    "build_dataset",
    "execute_study",
    "load_study",
    "open_study",
    "read_records",
    "run_case",
    "run_paper",
    "run_study",
    "study_from_dict",
    "validate_study",
]
