"""Studies: tuning a mission's parameters with Optuna, trials run like sweep points.

It imports the sweeps (its trials run on their executors) and what they stand on; figures,
viewer, export and the command line stand above it.
"""

from uvms_mission.study.loader import LoadedStudy, is_study_file, load_study, study_from_options
from uvms_mission.study.runner import StudyReport, TrialRow, run_study
from uvms_mission.study.schema import StudySpec

__all__ = [
    "LoadedStudy",
    "StudyReport",
    "StudySpec",
    "TrialRow",
    "is_study_file",
    "load_study",
    "run_study",
    "study_from_options",
]
