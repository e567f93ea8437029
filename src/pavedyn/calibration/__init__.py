"""Identification of case parameters from reported study results (issue 3).

:mod:`~pavedyn.calibration.targets` reads a targets file (parameters with bounds, target values),
:mod:`~pavedyn.calibration.problem` turns a trial point into residuals through a study,
:mod:`~pavedyn.calibration.fit` fits from several starts and summarises identifiability,
:mod:`~pavedyn.calibration.output` writes the results, :mod:`~pavedyn.calibration.command` is the CLI.
"""

from pavedyn.calibration.fit import CalibrationResult, Identifiability, calibrate, identifiability, jacobian
from pavedyn.calibration.problem import ParameterSpace, Problem
from pavedyn.calibration.targets import TargetsError, TargetsFile, load_targets, parse_targets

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
