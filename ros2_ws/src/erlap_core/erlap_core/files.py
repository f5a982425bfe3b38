"""Small files a run leaves, written so that a reader (or a restart after kill -9) sees the old one or the new."""

from __future__ import annotations

import json
from pathlib import Path


def write_json(path: Path, value, indent: int = 2) -> None:
    """``value`` as JSON at ``path``, atomically; sequences json does not know (array.array) as lists."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f'.{path.name}.tmp')
    tmp.write_text(json.dumps(value, indent=indent, default=list) + '\n')
    tmp.replace(path)
