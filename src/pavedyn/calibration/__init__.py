"""Identification of case parameters from reported study results (issue 3).

:mod:`~pavedyn.calibration.targets` reads a targets file (parameters with bounds, target values),
:mod:`~pavedyn.calibration.problem` turns a trial point into residuals through a study,
:mod:`~pavedyn.calibration.fit` fits from several starts and summarises identifiability,
:mod:`~pavedyn.calibration.output` writes the results, :mod:`~pavedyn.calibration.command` is the CLI.
"""

from importlib import import_module
from typing import Any

# Loaded on first use, so that the command line does not pay for scipy.optimize on every start.
_WHERE = {
    "CalibrationResult": "fit",
    "Identifiability": "fit",
    "calibrate": "fit",
    "identifiability": "fit",
    "jacobian": "fit",
    "ParameterSpace": "problem",
    "Problem": "problem",
    "TargetsError": "targets",
    "TargetsFile": "targets",
    "load_targets": "targets",
    "parse_targets": "targets",
}


def __getattr__(name: str) -> Any:
    if name in _WHERE:
        return getattr(import_module(f"pavedyn.calibration.{_WHERE[name]}"), name)
    raise AttributeError(f"module 'pavedyn.calibration' has no attribute {name!r}")


__all__ = [
    "CalibrationResult",
    "Identifiability",
    "ParameterSpace",
    "Problem",
    "TargetsError",
    "TargetsFile",
    "calibrate",
    "identifiability",
    "jacobian",
    "load_targets",
    "parse_targets",
]
