"""The soft bag with a loose bottle: the case's geometry and that its verdict can fail."""

from __future__ import annotations

import numpy as np
import pytest

from flexair.experiments.manipulation import MANIPULATION
from flexair.experiments.manipulation.grasp import grasp_verdict
from flexair.experiments.manipulation.grasp_cases import BAG_MASS_KG, BOTTLE_MASS_KG, bag_case


def test_bag_case_places_the_bottle_inside_the_soft_bag():
    assert "grasp-bag" in MANIPULATION
    for seed in range(20):
        case = bag_case(seed)
        (bottle,) = case.objects
        bag = case.soft_bag
        assert bottle.mass_kg == BOTTLE_MASS_KG and bag.mass_kg == pytest.approx(BAG_MASS_KG)
        offset = np.abs(np.array(bottle.position_m) - np.array(bag.centre_m))
        assert np.all(offset < np.array(bag.size_m) / 2)
    assert bag_case(1).objects[0].position_m != bag_case(2).objects[0].position_m


def test_bag_verdict_fails_when_the_bottle_leaves_the_bag():
    held = {"robot_status": "ok", "robot_reason": "", "flown_s": 1.0, "lifted_and_held": True,
            "slip_m": 0.01, "contacts_hold_median": 4, "contact_geoms_hold_median": 4,
            "flex_contact_geoms_hold_median": 2, "contained": ["bottle"],
            "inside_container_end": True}
    assert grasp_verdict(held)[0] == "reproduced"
    assert grasp_verdict({**held, "inside_container_end": False})[0] == "not-reproduced"
    assert grasp_verdict({**held, "slip_m": 0.08})[0] == "partial"
