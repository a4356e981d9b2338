"""Seeing what happened: figures of runs and sweeps, the 3D replay page, the shareable report.

Runs, sweeps and studies as pandas DataFrames (``dataframes``) live here too. It reads run
folders through ``runs.reading`` and imports the studies, sweeps and what they stand on; the
viewer, export and command line stand above it.
"""

from uvms_mission.runs.reading import RunData, read_run_data
from uvms_mission.viz.replay import replay_html, write_replay
from uvms_mission.viz.report import report_html, write_report
from uvms_mission.viz.run_figures import RUN_FIGURES, run_figures, save_figures
from uvms_mission.viz.study_figures import study_figures
from uvms_mission.viz.sweep_figures import sweep_figures

__all__ = [
    "RUN_FIGURES",
    "RunData",
    "read_run_data",
    "replay_html",
    "report_html",
    "run_figures",
    "save_figures",
    "study_figures",
    "sweep_figures",
    "write_replay",
    "write_report",
]
