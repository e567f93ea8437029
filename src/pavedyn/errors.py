"""Exceptions of pavedyn, with the exit code the command line gives each."""

from __future__ import annotations


class PavedynError(Exception):
    """Base class of pavedyn's errors."""

    exit_code = 1


class InputError(PavedynError, ValueError):
    """Bad input: a case, a key or a value that cannot be used (exit code 2)."""

    exit_code = 2


class StepTooLargeError(InputError):
    """The time step lies beyond the stability limit of the fixed-step integrator (exit code 2)."""


class ComputationError(PavedynError, RuntimeError):
    """A failure while computing (exit code 1)."""


class NumericalBlowUpError(ComputationError):
    """A passage whose state stopped being finite: reported, never written out as a result."""

    def __init__(self, message: str, *, speed_kmh: float, variant: str, time: float) -> None:
        super().__init__(message)
        self.speed_kmh = speed_kmh
        self.variant = variant
        self.time = time

    def __reduce__(self) -> tuple[object, ...]:
        # Keyword-only arguments: pickle (a process pool returning the error) needs to be told them.
        return (_blow_up, (str(self), self.speed_kmh, self.variant, self.time))


def _blow_up(message: str, speed_kmh: float, variant: str, time: float) -> NumericalBlowUpError:
    return NumericalBlowUpError(message, speed_kmh=speed_kmh, variant=variant, time=time)


class OutputError(PavedynError):
    """The outputs could not be written (a directory that cannot be created, a full disk; exit code 1).
    Nothing is left half-written."""
