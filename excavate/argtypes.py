"""argparse types shared by the analysis tools run as modules (``probe``, ``stop_timing``)."""

from __future__ import annotations

import argparse
import math

__all__ = ["positive_float", "non_negative_float"]


def positive_float(text: str) -> float:
    """An argparse type: a number above 0.

    Args:
        text: the argument as typed.

    Returns:
        The number.

    Raises:
        argparse.ArgumentTypeError: it is not a finite number above 0 (argparse exits 2 with
            the message).
    """
    value = float(text)
    if not (value > 0.0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"must be a finite number above 0, got {text}")
    return value


def non_negative_float(text: str) -> float:
    """An argparse type: a number of 0 or more.

    Args:
        text: the argument as typed.

    Returns:
        The number.

    Raises:
        argparse.ArgumentTypeError: it is below 0, infinite or not a number.
    """
    value = float(text)
    if not (value >= 0.0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"must be a finite number of 0 or more, got {text}")
    return value
