"""A lock file held by another process, as :mod:`chisel.geometry.locks` writes them."""

from __future__ import annotations

import json
import socket
from pathlib import Path


def write_lock(path: Path, pid: int, command: str) -> None:
    """Write the lock ``path`` as held by ``pid`` on this host, running ``command``."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"pid": pid, "host": socket.gethostname(),
                                "started": "2026-01-01T00:00:00Z", "command": command}))
