"""JSON text of results and metadata: NaN and inf become null, NumPy values plain Python."""

import json
import math
from pathlib import Path

import numpy as np


def json_safe(obj):
    """A JSON-ready copy of ``obj``: dicts, lists, numbers, text; NaN/inf -> None; NumPy -> Python."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, Path):
        return str(obj)
    if hasattr(obj, "item") and not isinstance(obj, (str, bytes)):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def to_json(obj, **kw):
    """``json.dumps`` of :func:`json_safe` (``obj``)."""
    return json.dumps(json_safe(obj), **kw)
