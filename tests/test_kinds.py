"""Registries of named kinds: the rules every registry keeps, and the docs' listings read from them."""

import re
from dataclasses import dataclass
from pathlib import Path

import pytest

from uvms_mission import api
from uvms_mission.errors import InputError, UnknownNameError
from uvms_mission.models.disturbances import DISTURBANCE_SHAPES
from uvms_mission.models.integrators import INTEGRATORS
from uvms_mission.models.kinds import Kinds
from uvms_mission.models.plants import PLANTS

DOCS = Path(__file__).parent.parent / "docs"
# Where each registry is listed in the docs: (page, listing name).
LISTINGS = {
    "integrators": (INTEGRATORS, "missions.md"),
    "disturbance shapes": (DISTURBANCE_SHAPES, "missions.md"),
    "plants": (PLANTS, "dynamics.md"),
}
# A mission field naming a kind, set to an unknown name: (override, where the problem is, registry).
UNKNOWN_NAMES = {
    "integrators": ("simulation.integrator=rk4", "simulation.integrator", INTEGRATORS),
    "disturbance shapes": (
        "disturbances=[{type: square, amplitude: [0, 0, 0, 0, 0, 0]}]",
        "disturbances[0].type",
        DISTURBANCE_SHAPES,
    ),
    "plants": ("plant=fancy", "plant", PLANTS),
}


@dataclass(frozen=True)
class Shape:
    name: str
    summary: str = "a kind"


def test_a_registry_keeps_declaration_order_and_the_first_is_the_default():
    kinds = Kinds("shape", Shape("round"), Shape("flat"))
    assert kinds.names == ("round", "flat")
    assert kinds.default == "round"
    assert kinds["flat"] == Shape("flat")
    assert "flat" in kinds and "square" not in kinds
    assert kinds.literal().__args__ == ("round", "flat")


def test_an_unknown_name_lists_the_valid_ones():
    with pytest.raises(UnknownNameError, match="unknown shape 'square'; valid choices: flat, round"):
        Kinds("shape", Shape("round"), Shape("flat"))["square"]


@pytest.mark.parametrize("names", [("round", "round"), ("Round",), ("two words",), ()])
def test_a_repeated_or_malformed_name_or_an_empty_registry_is_refused(names):
    with pytest.raises(ValueError):
        Kinds("shape", *(Shape(name) for name in names))


@pytest.mark.parametrize("listing", list(LISTINGS))
def test_the_docs_list_every_declared_kind(listing):
    kinds, page = LISTINGS[listing]
    text = (DOCS / page).read_text(encoding="utf-8")
    match = re.search(rf"<!-- listing: {listing} -->\n(.*?)<!-- end listing -->", text, re.S)
    assert match, f"docs/{page} has no listing of {listing}"
    assert match.group(1) == kinds.markdown(), f"docs/{page}: the listing of {listing} should read:\n{kinds.markdown()}"


@pytest.mark.parametrize("registry", list(UNKNOWN_NAMES))
def test_validating_an_unknown_kind_names_the_field_and_every_declared_kind(registry):
    override, where, kinds = UNKNOWN_NAMES[registry]
    with pytest.raises(InputError) as raised:
        api.load("missions/ex3.yaml", overrides=[override])
    [problem] = [str(problem) for problem in raised.value.problems]
    assert f"{where}: " in problem
    for name in kinds.names:
        assert f"'{name}'" in problem
