"""Where a sweep's results live: JSON files of finished cases, and the Parquet table.

* :class:`CaseStore`: one ``<root>/<hash>.json`` per finished task, holding the results of its
  cases (data only, no pickle), written atomically the moment the task's results reach the
  client, so a crash loses at most the cases that were running and a rerun loads every
  finished one instead of computing it. One file per task, not per case, keeps a 10,000-case
  1D sweep to a few dozen writes. A case that failed inside its own computation is a result
  like any other and is stored too; a case lost to the cluster (a worker killed too often) is
  not, so a rerun tries it again.
* :func:`write_table`: the table, one row per case of the design (:meth:`CaseResult.row`),
  written to a temporary name and renamed, so the file on disk is always a complete table.
"""

from __future__ import annotations

import hashlib
import json
import logging
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from chisel.studies.report.output import atomic_path, to_jsonable, write_text
from chisel.studies.sweep.case import CaseResult

log = logging.getLogger(__name__)


class CaseStore:
    """Finished cases on disk, by key; ``loaded`` counts the entries read in this run."""

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self.loaded = 0
        self._index: dict[str, dict[str, Any]] | None = None

    def _entries(self) -> dict[str, dict[str, Any]]:
        """Every stored case's data by key, read once (an unreadable file is skipped)."""
        if self._index is None:
            self._index = {}
            for path in sorted(self.root.glob("[!.]*.json")):  # not a temporary (.name)
                try:
                    data = json.loads(path.read_text())
                except ValueError as err:
                    log.warning("sweep cache file %s unreadable (%s); recomputing", path, err)
                    continue
                for entry in data if isinstance(data, list) else [data]:
                    if isinstance(entry, dict) and "key" in entry:
                        self._index[entry["key"]] = entry
        return self._index

    def keys(self) -> set[str]:
        """The keys of every stored case."""
        return set(self._entries())

    def load(self, key: str) -> CaseResult | None:
        """The stored result of ``key``, or None (also for an unreadable entry)."""
        data = self._entries().get(key)
        if data is None:
            return None
        try:
            result = CaseResult.from_dict(data)
        except (ValueError, TypeError, KeyError) as err:
            log.warning("sweep cache entry %s unreadable (%s); recomputing", key, err)
            return None
        self.loaded += 1
        return result

    def store(self, results: Sequence[CaseResult]) -> None:
        """Keep ``results`` (one task's) in one file named by the hash of their keys."""
        if not results:
            return
        name = hashlib.sha256(" ".join(r.key for r in results).encode()).hexdigest()[:20]
        data = [r.to_dict() for r in results]
        write_text(self.root / f"{name}.json", json.dumps(to_jsonable(data), allow_nan=False))
        self._entries().update({d["key"]: d for d in data})


def write_table(results: Iterable[CaseResult], path: str | Path, *, n_axial: int) -> Path:
    """Write ``results`` (sorted by design index) as a Parquet table at ``path``, atomically."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rows = [r.row(n_axial) for r in sorted(results, key=lambda r: r.index)]
    table = pa.Table.from_pylist(rows)
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)
    return Path(path)


def read_table(path: str | Path) -> list[dict]:
    """The rows of a sweep table (a test and report helper)."""
    import pyarrow.parquet as pq

    return pq.read_table(path).to_pylist()
