import csv
import io
import math
from pathlib import Path

import numpy as np

from uvms_mission.results import results_csv_text
from uvms_mission.run_result import RunResult

from .conftest import run_mission

ASSETS = Path(__file__).parent / "assets"


def csv_module_text(result: RunResult) -> str:
    """results.csv as the csv module writes the cells: what the file has always held."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(result.columns)
    phase = result.columns.index("phase")
    for row in result.data:
        cells = ["" if math.isnan(value) else f"{value:.10g}" for value in row]
        cells[phase] = result.phase_names[int(row[phase])]
        writer.writerow(cells)
    return buffer.getvalue()


def test_results_csv_is_the_csv_modules_text_byte_for_byte():
    result = run_mission(ASSETS / "small.yaml")
    assert results_csv_text(result) == csv_module_text(result)
    odd = RunResult(
        ["t", "phase", "x"],
        np.array([[0.0, 0.0, math.nan], [0.1, 1.0, math.inf], [1e-12, 1.0, -123456.789012345]]),
        ['go, then "stop"', "stop"],
        {},
    )
    assert results_csv_text(odd) == csv_module_text(odd)
    assert results_csv_text(odd).splitlines()[1] == '0,"go, then ""stop""",'
