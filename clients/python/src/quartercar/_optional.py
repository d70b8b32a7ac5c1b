"""The optional libraries (pandas, numpy, tqdm), imported only when present."""

from __future__ import annotations

from typing import Any, Optional


def numpy() -> Optional[Any]:
    """numpy, or None when it is not installed."""
    try:
        import numpy as np
    except ImportError:
        return None
    return np


def pandas() -> Optional[Any]:
    """pandas, or None when it is not installed."""
    try:
        import pandas as pd
    except ImportError:
        return None
    return pd


def require_pandas(what: str) -> Any:
    """pandas, or an ImportError that says which call needed it."""
    pd = pandas()
    if pd is None:
        raise ImportError(f"{what} with as_frame=True needs pandas: pip install pandas")
    return pd


def tqdm() -> Optional[Any]:
    """tqdm's progress bar class, or None when it is not installed."""
    try:
        from tqdm.auto import tqdm as bar
    except ImportError:
        return None
    return bar
