"""The output folder of a study: a manifest, one file per finished chunk, the final table.

Layout::

    OUT/manifest.json            the study's fingerprint, the file's SHA-256, the SHA-256 of each
                                 file the study read, counts, table format
    OUT/chunks/<chunk id>.parquet  (or .csv) one per finished chunk, written atomically
    OUT/results.parquet          (or .csv) every case, in case order, after the last chunk

A chunk file exists only complete (temporary name, fsync, rename), so a study killed at any
moment resumes by skipping the chunks whose files exist.  A folder whose manifest has another
fingerprint belongs to another study (or an edited one) and is refused: results are never mixed.
The fingerprint covers the content of every file the study read (scenario, robot, recorded path),
so a file edited between an interruption and the resume is refused by name.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
from pathlib import Path

import numpy as np

from ..errors import ConfigError, install_hint
from ..files import atomic_path, atomic_write_text, json_text
from .execute import INTEGER_COLUMNS, STRING_COLUMNS, table_columns
from .._checks import show

__all__ = ["FORMATS", "StudyStore", "open_store", "pyarrow_available", "read_table", "write_table"]

#: Table formats: ``auto`` is Parquet when pyarrow imports, else CSV.
FORMATS = ("auto", "parquet", "csv")
MANIFEST = "manifest.json"
_MANIFEST_MAX = 1_000_000


def pyarrow_available() -> bool:
    try:
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        return False
    return True


def _typed(columns: dict, names) -> dict[str, np.ndarray]:
    out = {}
    for name in names:
        values = columns[name]
        if name in STRING_COLUMNS:
            if isinstance(values, np.ndarray) and values.dtype == object:
                out[name] = values  # chunk_table's and read_table's text (pyarrow checks it)
                continue
            out[name] = np.empty(len(values), dtype=object)
            out[name][:] = [v if isinstance(v, str) else str(v) for v in values]
        elif name in INTEGER_COLUMNS:
            out[name] = np.asarray(values, dtype=np.int64)
        else:
            out[name] = np.asarray(values, dtype=float)
    return out


def write_table(path, columns: dict, names, fmt: str) -> Path:
    """Write a table atomically as Parquet or CSV (floats exactly: Parquet doubles, or the
    shortest round-trip text)."""
    cols = _typed(columns, names)
    if fmt == "parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.table(
            {
                k: (pa.array(v, type=pa.string()) if k in STRING_COLUMNS else pa.array(v))
                for k, v in cols.items()
            }
        )
        with atomic_path(path) as tmp:
            pq.write_table(table, str(tmp))
        return Path(path)
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(list(names))
    n = len(cols[names[0]]) if names else 0
    for i in range(n):
        w.writerow(
            [
                cols[k][i]
                if k in STRING_COLUMNS
                else (int(cols[k][i]) if k in INTEGER_COLUMNS else repr(float(cols[k][i])))
                for k in names
            ]
        )
    atomic_write_text(path, buf.getvalue())
    return Path(path)


def read_table(path, names=None) -> dict[str, np.ndarray]:
    """Read a table written by :func:`write_table` (format from the suffix)."""
    p = Path(path)
    try:
        if p.suffix == ".parquet":
            import pyarrow.parquet as pq

            table = pq.read_table(str(p))
            raw = {
                k: (
                    table.column(k).to_pylist()
                    if k in STRING_COLUMNS
                    else table.column(k).to_numpy()
                )
                for k in table.column_names
            }
        else:
            with p.open(newline="", encoding="utf-8") as fh:
                rows = list(csv.reader(fh))
            header, body = rows[0], rows[1:]
            raw: dict[str, list[str] | list[int] | list[float]]
            raw = {k: [r[j] for r in body] for j, k in enumerate(header)}
            for k in raw:
                if k in INTEGER_COLUMNS:
                    raw[k] = [int(v) for v in raw[k]]
                elif k not in STRING_COLUMNS:
                    raw[k] = [float(v) for v in raw[k]]
    except ImportError:
        raise ConfigError(
            f"{p}: reading Parquet needs pyarrow ({install_hint('cluster')})"
        ) from None
    except (OSError, ValueError, IndexError, KeyError) as exc:
        raise ConfigError(
            f"{p}: not a study table ({type(exc).__name__}); delete it to have the chunk run again"
        ) from None
    names = list(raw) if names is None else list(names)
    missing = [k for k in names if k not in raw]
    if missing:
        raise ConfigError(f"{p}: not a table of this study (no column {missing[0]!r})")
    return _typed(raw, names)


class StudyStore:
    """The output folder of one study (see the module docstring)."""

    def __init__(self, out: Path, study, fmt: str) -> None:
        self._written: dict[str, dict] = {}  # chunk id -> the table this process wrote
        self.out = Path(out)
        self.study = study
        self.format = fmt
        self.columns = table_columns(study)
        self.suffix = ".parquet" if fmt == "parquet" else ".csv"

    @property
    def chunk_dir(self) -> Path:
        return self.out / "chunks"

    def chunk_path(self, chunk) -> Path:
        return self.chunk_dir / f"{chunk.id}{self.suffix}"

    @property
    def results_path(self) -> Path:
        return self.out / f"results{self.suffix}"

    def done(self) -> set[str]:
        """Ids of the study's chunks whose files exist (complete by construction)."""
        if not self.chunk_dir.is_dir():
            return set()
        have = {
            p.stem
            for p in self.chunk_dir.iterdir()
            if p.suffix == self.suffix and not p.name.startswith(".")
        }
        return {c.id for c in self.study.chunks} & have

    def write_chunk(self, chunk, columns: dict) -> Path:
        cases = [int(i) for i in columns["case"]]
        if cases != list(chunk.cases):
            raise ConfigError(
                f"chunk {chunk.id}: the table holds cases {cases[:5]}..., not the "
                f"chunk's {list(chunk.cases)[:5]}..."
            )
        path = write_table(self.chunk_path(chunk), columns, self.columns, self.format)
        # what the file now holds (both formats round-trip every value exactly): the final
        # table needs no second read of it
        self._written[chunk.id] = _typed(columns, self.columns)
        return path

    def read_chunk(self, chunk) -> dict[str, np.ndarray]:
        return read_table(self.chunk_path(chunk), self.columns)

    def assemble(self) -> dict[str, np.ndarray]:
        """Every case's row, in case order, from the chunk files (all must exist; those this
        store wrote are taken as written)."""
        parts = [self._written.get(c.id) or self.read_chunk(c) for c in self.study.chunks]
        table = {k: np.concatenate([p[k] for p in parts]) for k in self.columns}
        order = np.argsort(table["case"], kind="stable")
        table = {k: v[order] for k, v in table.items()}
        if table["case"].tolist() != list(range(self.study.n_cases)):
            raise ConfigError(f"{self.out}: the chunk files do not hold every case once")
        return table


def _manifest(study, fmt: str) -> dict:
    try:  # the file's bytes, for the record (the fingerprint is what must match)
        digest = hashlib.sha256(Path(study.source).read_bytes()).hexdigest()
    except OSError:
        digest = None
    return {
        "omnikin_study": 1,
        "name": study.name,
        "source": study.source,
        "source_sha256": digest,
        "fingerprint": study.fingerprint,
        "inputs": [{"file": name, "sha256": digest} for name, digest in study.inputs],
        "plant": study.plant,
        "n_cases": study.n_cases,
        "n_chunks": len(study.chunks),
        "chunk_size": study.chunk_size,
        "format": fmt,
    }


def _changed_input(manifest: dict, study):
    """The name of a file the study read whose content differs from the one recorded in the
    folder's manifest (same name, another SHA-256), or ``None``."""
    from .._checks import printable

    then = manifest.get("inputs")
    if not isinstance(then, list):
        return None
    old = {e.get("file"): e.get("sha256") for e in then if isinstance(e, dict)}
    for name, digest in study.inputs:
        if name in old and old[name] != digest:
            return printable(name)
    return None


def open_store(out, study, fmt: str = "auto", *, create: bool = True) -> StudyStore:
    """The folder ``out`` for ``study``: a new one (manifest written when ``create``), or one
    this study began (same fingerprint; its format is kept).  Refuses a folder written by
    another study and a non-empty folder that is not a study folder."""
    if fmt not in FORMATS:
        raise ConfigError(f"format = {show(fmt)}: must be one of {', '.join(FORMATS)}")
    base = Path(out)
    if base.exists() and not base.is_dir():
        raise ConfigError(f"--out {base}: not a folder")
    mpath = base / MANIFEST
    if mpath.is_file():
        try:
            if mpath.stat().st_size > _MANIFEST_MAX:
                raise ValueError("too large")
            data = json.loads(mpath.read_text(encoding="utf-8"))
            if not isinstance(data, dict) or data.get("omnikin_study") != 1:
                raise ValueError("not a study manifest")
        except (OSError, ValueError, UnicodeDecodeError):
            raise ConfigError(
                f"--out {base}: {MANIFEST} is not an omnikin study manifest; use another folder"
            ) from None
        if data.get("fingerprint") != study.fingerprint:
            changed = _changed_input(data, study)
            if changed is not None:
                raise ConfigError(
                    f"--out {base}: {changed} changed since this folder's results were computed "
                    f"(this study reads it): resuming would mix results of the old and the new "
                    f"file; restore the file, or use another --out folder"
                )
            raise ConfigError(
                f"--out {base}: holds results of another study ({data.get('name')!r} from "
                f"{data.get('source')!r}, fingerprint {str(data.get('fingerprint'))[:12]}); "
                f"this study ({study.name!r}, fingerprint {study.fingerprint[:12]}) does not mix "
                f"its results with them: use another --out folder"
            )
        kept = data.get("format")
        if kept not in ("parquet", "csv"):
            raise ConfigError(f"--out {base}: {MANIFEST} names no table format")
        if fmt not in ("auto", kept):
            raise ConfigError(
                f"--out {base}: this study's chunks are {kept} files; resume with "
                f"--format {kept} (or auto)"
            )
        if kept == "parquet" and not pyarrow_available():
            raise ConfigError(
                f"--out {base}: the chunks are Parquet files, which need pyarrow "
                f"({install_hint('cluster')})"
            )
        return StudyStore(base, study, kept)
    if base.is_dir() and any(base.iterdir()):
        raise ConfigError(
            f"--out {base}: not empty and not a study folder (no {MANIFEST}); "
            f"use a new or empty folder"
        )
    if fmt == "auto":
        fmt = "parquet" if pyarrow_available() else "csv"
    elif fmt == "parquet" and not pyarrow_available():
        raise ConfigError(f"--format parquet needs pyarrow ({install_hint('cluster')})")
    store = StudyStore(base, study, fmt)
    if create:
        base.mkdir(parents=True, exist_ok=True)
        atomic_write_text(mpath, json_text(_manifest(study, fmt)))
    return store
