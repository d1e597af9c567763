"""Experiment configuration: Pydantic models, YAML loading with line numbers, overrides."""

from excavate.config.experiment import Condition, Experiment
from excavate.config.loader import ConfigError, LoadedExperiment, Problem, load_experiment

__all__ = [
    "Condition",
    "ConfigError",
    "Experiment",
    "LoadedExperiment",
    "Problem",
    "load_experiment",
]
