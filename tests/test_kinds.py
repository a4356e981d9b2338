"""Registries of named kinds: the rules every registry keeps, and the docs' listings read from them."""

import re
from dataclasses import dataclass
from pathlib import Path

import pytest

from uvms_mission.disturbances import DISTURBANCE_SHAPES
from uvms_mission.errors import UnknownNameError
from uvms_mission.integrators import INTEGRATORS
from uvms_mission.kinds import Kinds
from uvms_mission.plants import PLANTS

DOCS = Path(__file__).parent.parent / "docs"
# Where each registry is listed in the docs: (page, listing name).
LISTINGS = {
    "integrators": (INTEGRATORS, "missions.md"),
    "disturbance shapes": (DISTURBANCE_SHAPES, "missions.md"),
    "plants": (PLANTS, "dynamics.md"),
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
