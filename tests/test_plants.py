"""The plant registry: every declared plant is offered by the schema and runs a mission's steps."""

import numpy as np
import pytest

from uvms_mission import api
from uvms_mission.errors import UnknownNameError
from uvms_mission.formats.mission.schema import MissionSpec
from uvms_mission.models.plants import PLANTS, PlantKind

DECLARED = pytest.mark.parametrize("kind", list(PLANTS), ids=PLANTS.names)
STEPS = 40


@DECLARED
def test_every_plant_runs_steps_of_a_shipped_mission(kind: PlantKind):
    # ex3 on each plant for 40 steps of 5 ms: it advances every step, the motion is finite, the
    # vehicle moves, and a dynamic plant is packed into the plan and logs its actual velocity.
    overrides = [f"plant={kind.name}", f"simulation.duration={STEPS * 0.005}", "simulation.log_every=1"]
    plan = api.compile(api.load("missions/ex3.yaml", overrides=overrides))
    assert (plan.plant is not None) == kind.dynamic
    result = api.run("missions/ex3.yaml", output=None, overrides=overrides)
    assert result.summary["steps"] == STEPS
    assert np.all(np.isfinite(result.data))
    pose = np.column_stack([result.column(name) for name in ("x", "y", "z")])
    assert np.linalg.norm(pose[-1] - pose[0]) > 1e-4  # the command moved the vehicle
    assert ("actual_vx" in result.columns) == kind.dynamic
    assert ("plant" in result.summary) == kind.dynamic


def test_the_schema_offers_the_declared_plants_the_first_by_default():
    properties = MissionSpec.model_json_schema(by_alias=True)["properties"]["plant"]
    names = next(option["enum"] for option in properties["oneOf"] if "enum" in option)
    assert names == list(PLANTS.names)
    assert properties["default"] == PLANTS.default == "kinematic"  # a mission without plant is the course's
    for kind in PLANTS:
        assert f"{kind.name}, {kind.summary}" in properties["description"]


def test_an_unknown_plant_lists_the_valid_ones():
    with pytest.raises(UnknownNameError, match="unknown plant 'fancy'; valid choices: dynamic, kinematic"):
        PLANTS["fancy"]
