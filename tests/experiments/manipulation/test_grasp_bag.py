"""The bag-with-a-loose-bottle grasp (quick form), and that its verdict can fail."""

from __future__ import annotations

import numpy as np
import pytest

from flexair.experiments.manipulation import MANIPULATION
from flexair.experiments.manipulation.grasp import (
    BAG_MASS_KG,
    BOTTLE_MASS_KG,
    bag_case,
    grasp_verdict,
    report_grasp_bag,
    run_grasp,
    run_grasp_bag,
)
from flexair.report import Report


@pytest.fixture(scope="module")
def bag_result(tmp_path_factory):
    return run_grasp_bag(tmp_path_factory.mktemp("bag"), quick=True)


def test_bag_case_places_the_bottle_inside_the_bag():
    assert "grasp-bag" in MANIPULATION
    for seed in range(20):
        case = bag_case(seed)
        bag, bottle = case.objects
        assert bottle.mass_kg == BOTTLE_MASS_KG
        assert bag.mass_kg + sum(mass for *_, mass in case.extra_boxes) == pytest.approx(
            BAG_MASS_KG)
        name, half, centre = case.container
        offset = np.array(bottle.position_m) - (np.array(bag.position_m) + centre)
        assert name == "bag" and np.all(np.abs(offset) < np.array(half))
    assert bag_case(1).objects[1].position_m != bag_case(2).objects[1].position_m


def test_grasp_bag_lifts_bag_and_bottle(bag_result, tmp_path):
    m = bag_result["measurements"]
    assert bag_result["verdict"] in ("reproduced", "partial", "not-reproduced")
    assert bag_result["approximation"] and bag_result["placements"][0]["seed"] == 0
    assert m["objects"] == ["bag", "bottle"] and m["object_mass_kg"] == pytest.approx(0.55)
    assert m["lifted_and_held"] and m["inside_container_end"]
    assert min(m["object_bottom_end_m"]) > 0.2
    assert m["contacts_hold_median"] >= 2 and m["flex_contact_geoms_hold_median"] >= 1
    assert len(m["slip_by_object_m"]) == 2 and m["motion_in_container_hold_m"] < 0.1
    report = Report("bag")
    report_grasp_bag(report, bag_result)
    assert report.write(tmp_path)["md"].exists()


def test_grasp_bag_fails_when_the_loop_does_not_close(tmp_path):
    result = run_grasp(bag_case(0, close_rad=1.0), tmp_path, quick=True)
    assert result["verdict"] == "not-reproduced"
    assert not result["measurements"]["lifted_and_held"]


def test_bag_verdict_fails_when_the_bottle_leaves_the_bag():
    held = {"robot_status": "ok", "robot_reason": "", "flown_s": 1.0, "lifted_and_held": True,
            "slip_m": 0.01, "contacts_hold_median": 4, "contact_geoms_hold_median": 4,
            "flex_contact_geoms_hold_median": 2, "contained": ["bottle"],
            "inside_container_end": True}
    assert grasp_verdict(held)[0] == "reproduced"
    assert grasp_verdict({**held, "inside_container_end": False})[0] == "not-reproduced"
    assert grasp_verdict({**held, "slip_m": 0.08})[0] == "partial"
