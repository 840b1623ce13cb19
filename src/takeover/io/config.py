"""TOML loading with one-line validation errors."""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import TypeVar

from pydantic import BaseModel, ValidationError

from takeover.errors import ConfigError

__all__ = ["validation_message", "load_toml_model", "read_toml"]

M = TypeVar("M", bound=BaseModel)


def validation_message(err: ValidationError, where: str) -> str:
    """First validation error as ``where: field 'a.b': message (got X)``."""
    e = err.errors()[0]
    loc = ".".join(str(x) for x in e["loc"])
    msg = e["msg"]
    if e["type"] == "extra_forbidden":
        msg = "unknown field"
    more = f" [+{len(err.errors()) - 1} more]" if len(err.errors()) > 1 else ""
    if e["type"] == "value_error":
        msg = msg.removeprefix("Value error, ")
        if not loc:  # model-level check: its message names the field itself
            return f"{where}: {msg}{more}"
    got = e.get("input")
    got_s = "" if isinstance(got, dict) or e["type"] == "missing" else f" (got {got!r})"
    return f"{where}: field '{loc or '(root)'}': {msg}{got_s}{more}"


def read_toml(path: str | Path) -> dict:
    """Parse a TOML file, raising :class:`ConfigError` with a one-line message."""
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"config: file not found: {p}")
    try:
        return tomllib.loads(p.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise ConfigError(f"{p}: not valid TOML ({e})") from None


def load_toml_model(cls: type[M], path: str | Path | None) -> M:
    """Validate a TOML file (or defaults when ``path`` is None) into ``cls``."""
    if path is None:
        return cls()
    data = read_toml(path)
    try:
        return cls.model_validate(data)
    except ValidationError as e:
        raise ConfigError(validation_message(e, str(path))) from None
