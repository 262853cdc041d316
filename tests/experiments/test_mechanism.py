"""The model-level mechanism: thrust-difference feeds a twist of u5 back into lambda5 less."""

from flexair.experiments.mechanism import twist_sensitivity


def test_thrust_difference_answers_a_twist_with_less_thrust5_change():
    for robot, shape in (("serial-link", {"q4": 0.5, "q5": 0.5}),
                         ("loop-link", {"q1": 1.5, "q3": 1.5})):
        result = twist_sensitivity(robot, shape)
        minimum = abs(result["thrust_min"]["dlambda5_n_per_rad"])
        difference = abs(result["thrust_difference"]["dlambda5_n_per_rad"])
        assert minimum > 0.1  # a twist of the measured axis does move the minimum-thrust answer
        assert difference < minimum
