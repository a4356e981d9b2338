"""Studies: tuning a mission's parameters with Optuna, trials run like sweep points."""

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
