"""The layout and the run state: one numba type for every mission, known before any of them."""

import pytest
from numba import typeof

from uvms_mission import api
from uvms_mission.simulation.layout import lay_out, layout_type, new_run_state, run_state_type

from .trajectories import shipped_missions


@pytest.mark.parametrize("path", list(shipped_missions().values()), ids=list(shipped_missions()))
def test_every_mission_lays_out_to_the_declared_types(path):
    # The step loop and the units that take the layout are compiled for these types before any
    # plan exists: a field of another type would compile the step loop again, or not at all.
    plan = api.compile(api.load(path))
    layout = lay_out(plan)
    assert typeof(layout) == layout_type()
    assert typeof(new_run_state(plan, layout)) == run_state_type()
