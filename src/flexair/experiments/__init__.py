"""The paper's experiments as data, their execution and analysis, and ``reproduce``."""

from flexair.experiments.definitions import EXPERIMENTS, Arm, Experiment, PaperFigure
from flexair.experiments.reproduce import reproduce

__all__ = ["EXPERIMENTS", "Arm", "Experiment", "PaperFigure", "reproduce"]
