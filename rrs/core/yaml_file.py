"""The toolkit's one YAML reader: a file in, plain data out, errors with file, line and column.

Robot files, seed boxes, task registries and the ROS 2 import mapping are all read through
:func:`read_yaml` (YAML is a superset of JSON, so a ``.json`` file reads too). PyYAML's
``safe_load`` builds only plain data: a file can never execute code.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rrs.core._optional import require
from rrs.core.errors import ConfigError

__all__ = ["parse_yaml", "read_yaml"]


def parse_yaml(text: str, *, source: str) -> Any:
    """Parse YAML ``text``; ``source`` names it in errors (``file:line:column: problem``)."""
    yaml = require("yaml")
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{source}:{mark.line + 1}:{mark.column + 1}" if mark is not None else source
        problem = getattr(exc, "problem", None) or str(exc)
        context = getattr(exc, "context", None)
        detail = f"{problem} ({context})" if context else problem
        raise ConfigError(f"{where}: not valid YAML: {detail}") from exc


def read_yaml(path: str | Path) -> Any:
    """Read and parse the YAML (or JSON) file ``path``.

    Raises:
        ConfigError: The file is missing or unreadable, or not valid YAML (with its line and
            column).
    """
    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"{p} does not exist")
    try:
        text = p.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{p} cannot be read: {exc}") from exc
    return parse_yaml(text, source=str(p))
