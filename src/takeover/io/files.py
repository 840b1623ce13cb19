"""Output directories and atomic writes."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

from takeover.errors import ConfigError

__all__ = ["prepare_out_dir", "atomic_write_text", "atomic_write_json"]


def prepare_out_dir(path: str | os.PathLike, field: str = "out") -> Path:
    """Create ``path`` if needed and check that files can be written there."""
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(dir=p, prefix=".probe-")
        os.close(fd)
        os.unlink(probe)
    except OSError as e:
        raise ConfigError(f"{field}: cannot write to directory {str(p)!r} ({e.strerror or e})") from None
    return p


def atomic_write_text(path: str | os.PathLike, text: str) -> None:
    """Write via a temporary file in the same directory, then rename."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException as e:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if isinstance(e, OSError) and e.filename is None:
            e.filename = str(path)  # name the output, not the temporary file
        raise


def atomic_write_json(path: str | os.PathLike, obj) -> None:
    """JSON version of :func:`atomic_write_text` (NaN written as null)."""
    atomic_write_text(path, json.dumps(_clean(obj), indent=2, sort_keys=True) + "\n")


def _clean(o):
    if isinstance(o, float) and o != o:
        return None
    if isinstance(o, dict):
        return {k: _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    return o
