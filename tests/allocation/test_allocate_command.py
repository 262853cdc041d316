"""``flexair allocate``: an unreachable demand degrades to the same best effort, JSON is strict."""

import json

import pytest

from flexair.cli import main


def _allocate(capsys, *wrench: str) -> dict:
    assert main(["allocate", "loop-link", "--wrench", *wrench, "--json"]) == 0
    text = capsys.readouterr().out

    def refuse(constant: str) -> None:
        raise AssertionError(f"non-JSON constant {constant} in the output")

    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize("magnitude", ["1e11", "1e20", "1e300", "1e308"])
def test_an_unreachable_lift_gets_the_same_full_thrust_at_every_magnitude(capsys, magnitude):
    reference = _allocate(capsys, "0", "0", "1e4", "0", "0", "0")
    out = _allocate(capsys, "0", "0", magnitude, "0", "0", "0")
    assert out["status"] == "saturated"
    assert sum(t["lambda_total"] for t in out["thrusters"]) > 80.0
    assert out["lambda_full"] == pytest.approx(reference["lambda_full"], abs=1e-6)
