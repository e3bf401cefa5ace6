"""OpenSim ``.sto`` / ``.mot`` tables: read, validate, write.

The format (OpenSim Storage, version 1): a free-text name line, ``key=value`` header lines
(``version``, ``nRows``, ``nColumns``, ``inDegrees``, ...), ``endheader``, one tab-separated
line of column labels starting with ``time``, then one row per time. ``inDegrees=yes`` means
rotational coordinates are in degrees; :func:`read_table` can convert them to radians.
"""
from __future__ import annotations

import math
import os
import tempfile
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from paretoexo.errors import InputError


@dataclass
class Table:
    """A time table. ``data`` is (rows x columns) without the time column."""

    time: np.ndarray
    columns: list[str]
    data: np.ndarray
    name: str = ""
    header: dict[str, str] = field(default_factory=dict)
    in_degrees: bool = False
    source: str = "<memory>"

    def column(self, label: str) -> np.ndarray:
        """One column by label; a clear error names the file and the missing column."""
        try:
            return self.data[:, self.columns.index(label)]
        except ValueError:
            near = _close_labels(label, self.columns)
            hint = f" (did you mean {', '.join(near)}?)" if near else ""
            raise InputError(self.source, f"column '{label}'",
                             f"missing; expected a column named '{label}'{hint}") from None

    def require(self, labels) -> None:
        """Raise naming the first of ``labels`` that is absent."""
        for label in labels:
            self.column(label)

    def __contains__(self, label: str) -> bool:
        return label in self.columns


def _close_labels(label: str, labels: list[str]) -> list[str]:
    import difflib

    return difflib.get_close_matches(label, labels, n=3, cutoff=0.75)


#: Longest time span (s) a table may cover. The longest gait recording ParetoExo is fed is a
#: few minutes of treadmill walking; a span beyond ten minutes is a time column in
#: milliseconds (a 1 s cycle written as 1000-2000) or not a time at all. Callers that read
#: one gait cycle pass a tighter bound (``max_span_s``).
MAX_SPAN_S = 600.0

#: The values OpenSim writes for ``inDegrees``; anything else is ambiguous.
IN_DEGREES_VALUES = {"yes": True, "no": False}


def read_text_file(path, what: str) -> str:
    """The UTF-8 text of ``path``, after checking that it is a regular file (a folder or a
    FIFO would otherwise fail late or block the reader forever).

    ``what`` names the expected file in the messages (``"an OpenSim Storage file"``).
    Raises :class:`InputError` for a missing path, a folder, a device or pipe, a file that
    cannot be read, and bytes that are not UTF-8 text.
    """
    path = Path(path)
    if not path.exists():
        raise InputError(path, None, f"cannot be read (no such file); expected {what}")
    if not path.is_file():
        kind = "a folder" if path.is_dir() else "not a regular file (a pipe, socket or device)"
        raise InputError(path, None, f"is {kind}; expected {what}")
    try:
        payload = path.read_bytes()
    except OSError as exc:
        raise InputError(path, None, f"cannot be read ({exc.strerror}); expected {what}") from None
    try:
        return payload.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputError(path, None, f"is not a text file (byte {exc.start} is not UTF-8); "
                         f"expected {what}") from None


def read_toml(path, what: str) -> dict:
    """The TOML document in ``path`` (:func:`read_text_file`'s checks first); an
    :class:`InputError` naming the file for text that is not valid TOML."""
    import tomllib

    text = read_text_file(path, what)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(path, None, f"is not valid TOML: {exc}") from None
    except RecursionError:
        raise InputError(path, None, "is not valid TOML: arrays or tables nested too deeply") from None


def _parse_header(path, lines: list[str]) -> tuple[dict[str, str], int]:
    """``key=value`` pairs before ``endheader`` and the index of the ``endheader`` line."""
    header: dict[str, str] = {}
    for i, line in enumerate(lines):
        stripped = line.strip()
        if stripped.lower() == "endheader":
            return header, i
        if "=" in stripped:
            key, _, value = stripped.partition("=")
            header[key.strip()] = value.strip()
    raise InputError(path, "header", "no 'endheader' line; expected an OpenSim "
                     "Storage file (.sto/.mot) with a header ending in 'endheader'")


def _header_count(path, header: dict[str, str], key: str) -> int | None:
    """The whole number a ``nRows``/``nColumns`` header holds, None where it is absent."""
    if key not in header:
        return None
    text = header[key]
    if not text.isdigit():
        raise InputError(path, key, f"is '{text}'; expected a whole number (a count)")
    return int(text)


def _header_in_degrees(path, header: dict[str, str]) -> bool:
    """``inDegrees``: ``yes`` or ``no`` (any case); absent means radians, as in OpenSim."""
    text = header.get("inDegrees", "no")
    value = IN_DEGREES_VALUES.get(text.strip().lower())
    if value is None:
        raise InputError(path, "inDegrees", f"is '{text}'; expected 'yes' or 'no'")
    return value


def _column_labels(path, line: str) -> list[str]:
    labels = line.split("\t") if "\t" in line else line.split()
    labels = [lb.strip() for lb in labels if lb.strip() != ""]
    if not labels or labels[0].lower() != "time":
        raise InputError(path, "column labels",
                         f"first label is '{labels[0] if labels else ''}'; expected 'time'")
    dupes = sorted({lb for lb in labels if labels.count(lb) > 1})
    if dupes:
        raise InputError(path, f"column '{dupes[0]}'", "appears more than once")
    return labels


def _parse_rows(path, rows: list[str], labels: list[str]) -> np.ndarray:
    values = []
    for k, line in enumerate(rows):
        parts = line.split()
        if len(parts) != len(labels):
            raise InputError(path, f"row {k + 1}",
                             f"has {len(parts)} values; expected {len(labels)} (one per label)")
        try:
            values.append([float(p) for p in parts])
        except ValueError:
            c = next(i for i, p in enumerate(parts) if not _is_float(p))
            raise InputError(path, f"column '{labels[c]}'",
                             f"row {k + 1}: value '{parts[c]}' is not a number") from None
    return np.array(values, dtype=float).reshape(len(values), len(labels))


def _check_finite(path, values: np.ndarray, labels: list[str]) -> None:
    bad = np.argwhere(~np.isfinite(values))
    if bad.size:
        r, c = bad[0]
        raise InputError(path, f"column '{labels[c]}'",
                         f"row {r + 1} (time {values[r, 0]:g}) is not finite; expected a number")


def _check_time(path, time: np.ndarray, max_span_s: float | None) -> None:
    """Time strictly increases and spans at most ``max_span_s`` seconds."""
    steps = np.diff(time)
    if np.any(steps <= 0):
        k = int(np.argmax(steps <= 0))
        raise InputError(path, "time",
                         f"not increasing at row {k + 2} ({time[k]:g} s then {time[k + 1]:g} s)")
    span = float(time[-1] - time[0]) if len(time) else 0.0
    if max_span_s is not None and span > max_span_s:
        raise InputError(path, "time",
                         f"spans {span:g} s ({time[0]:g} to {time[-1]:g}); expected at most "
                         f"{max_span_s:g} s: is the time column in milliseconds?")


def read_table(path, *, to_radians: bool = False, rotational=None,
               check_time: bool = True, max_span_s: float | None = MAX_SPAN_S) -> Table:
    """Read an OpenSim ``.sto``/``.mot`` file (the Storage format of the module docstring).

    ``to_radians``: if the header says ``inDegrees=yes``, convert the columns in
    ``rotational`` (labels; default: every column but those ending in ``_tx``, ``_ty``,
    ``_tz`` and ``time``) from degrees to radians and mark the table as radians.
    ``check_time``: time must increase strictly and span at most ``max_span_s`` seconds
    (None: any span).
    Raises :class:`InputError` naming the file and the field for a path that is not a
    regular UTF-8 text file, a missing ``endheader``, ``nRows``/``nColumns`` that are not
    counts or disagree with the data, ``inDegrees`` other than yes/no, no data rows,
    non-numeric, NaN or infinite values (naming the column), duplicate labels and a time
    column that does not increase or spans too long.
    """
    path = Path(path)
    lines = read_text_file(path, "an OpenSim Storage file (.sto/.mot)").splitlines()
    header, end = _parse_header(path, lines)
    n_columns = _header_count(path, header, "nColumns")
    n_rows = _header_count(path, header, "nRows")
    in_deg = _header_in_degrees(path, header)
    body = [ln for ln in lines[end + 1:] if ln.strip()]
    if not body:
        raise InputError(path, "column labels", "missing after 'endheader'")
    labels = _column_labels(path, body[0])
    values = _parse_rows(path, body[1:], labels)
    if n_columns is not None and n_columns != len(labels):
        raise InputError(path, "nColumns",
                         f"header says {n_columns} but the file has {len(labels)} columns")
    if n_rows is not None and n_rows != len(values):
        raise InputError(path, "nRows",
                         f"header says {n_rows} but the file has {len(values)} rows")
    if not len(values):
        raise InputError(path, "rows", "none after the column labels; expected one row per time")
    _check_finite(path, values, labels)
    time = values[:, 0].copy()
    if check_time:
        _check_time(path, time, max_span_s)
    table = Table(time=time, columns=labels[1:], data=values[:, 1:], name=lines[0].strip(),
                  header=header, in_degrees=in_deg, source=str(path))
    if to_radians and in_deg:
        table = converted_to_radians(table, rotational)
    return table


def _is_float(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def is_translational(label: str) -> bool:
    """OpenSim naming: translational coordinates end in ``_tx``, ``_ty``, ``_tz``."""
    return label.endswith(("_tx", "_ty", "_tz"))


def converted_to_radians(table: Table, rotational=None) -> Table:
    """A copy of ``table`` with rotational columns in radians (``inDegrees=no``)."""
    cols = [c for c in table.columns if not is_translational(c)] if rotational is None \
        else list(rotational)
    data = table.data.copy()
    for c in cols:
        data[:, table.columns.index(c)] *= math.pi / 180.0
    header = dict(table.header, inDegrees="no")
    return Table(table.time.copy(), list(table.columns), data, table.name, header,
                 False, table.source)


def write_table(path, table: Table | None = None, *, time=None, columns=None, data=None,
                name: str | None = None, in_degrees: bool | None = None,
                extra_header: dict[str, str] | None = None, durable: bool = True) -> Path:
    """Write an OpenSim Storage file atomically (a temporary file, then a rename;
    ``durable`` as :func:`atomic_write_bytes` takes it).

    Give either a :class:`Table` or ``time``, ``columns`` and ``data``. Raises
    :class:`InputError` naming ``path`` and the column before anything is written where
    the file could not be read back as these columns: a data shape that disagrees with the
    time and the labels, a label that is empty, holds whitespace or repeats, and a header
    key or value that would break the header. Values are written as given (NaN as ``nan``),
    so that a bad table can be written and :func:`read_table` names its column.
    """
    path = Path(path)
    if table is None:
        table = Table(np.asarray(time, float), list(columns), np.asarray(data, float),
                      name or path.stem, {}, bool(in_degrees))
    if in_degrees is None:
        in_degrees = table.in_degrees
    time, data = _checked_payload(path, table)
    lines = [_header_text(path, "name", name or table.name or path.stem), "version=1",
             f"nRows={len(time)}", f"nColumns={len(table.columns) + 1}",
             f"inDegrees={'yes' if in_degrees else 'no'}"]
    for key, value in (extra_header or {}).items():
        lines.append(f"{_header_text(path, 'header key', key)}="
                     f"{_header_text(path, f'header {key}', value)}")
    lines.append("endheader")
    lines.append("\t".join(["time", *table.columns]))
    row = "\t".join(["%.12g"] * (len(table.columns) + 1))    # printf: as f"{v:.12g}" writes
    lines += [row % tuple(values) for values in np.column_stack([time, data]).tolist()]
    return atomic_write_text(path, "\n".join(lines) + "\n", durable=durable)


def _checked_payload(path, table: Table) -> tuple[np.ndarray, np.ndarray]:
    """The time and data of ``table`` as floats, checked as :func:`write_table` says."""
    time = np.asarray(table.time, float).reshape(-1)
    labels = [str(c) for c in table.columns]
    data = np.asarray(table.data, float)
    if data.size != len(time) * len(labels):
        raise InputError(path, "data", f"has {data.size} values; expected {len(time)} rows x "
                         f"{len(labels)} columns")
    data = data.reshape(len(time), len(labels))
    for label in labels:
        if not label or label != "".join(label.split()):
            raise InputError(path, f"column {label!r}", "a label must be non-empty and "
                             "hold no whitespace (labels are tab-separated)")
    _column_labels(path, "\t".join(["time", *labels]))
    return time, data


def _header_text(path, field_name: str, value) -> str:
    text = str(value)
    if "\n" in text or "\r" in text or (field_name == "header key" and "=" in text):
        raise InputError(path, field_name, f"{text!r} would break the header: no line breaks"
                         + (" or '='" if field_name == "header key" else ""))
    return text


def sha256_file(path) -> str:
    """Hex sha256 of a file's bytes (provenance and cache keys)."""
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def atomic_write_text(path, text: str, durable: bool = True) -> Path:
    """Write ``text`` to ``path`` so that readers never see a half-written file
    (:func:`atomic_write_bytes`)."""
    return atomic_write_bytes(path, text.encode(), durable)


def _read_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: The process umask, read once at import: os.umask can only be read by setting it, which is
#: not safe while worker threads create files.
_UMASK = _read_umask()


def atomic_write_bytes(path, payload: bytes, durable: bool = True) -> Path:
    """Write ``payload`` to a temporary file beside ``path``, fsync it, then rename it over
    ``path``: readers see the old file or the new one, never a half-written one.

    ``durable=False`` skips the fsync (about a millisecond a file here): the rename still
    makes the file whole or absent to any process, and a writer of many files makes them
    durable together with one :func:`sync_filesystem` (a study's staging folder before its
    swap, the simulation cache after a batch, whose entries are also checked on reading)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)   # mkstemp's 0600 would hide results from others
        with os.fdopen(fd, "wb") as fh:
            fh.write(payload)
            fh.flush()
            if durable:
                os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def sync_filesystem(path) -> None:
    """Flush every written file of the filesystem that holds ``path`` to its disk: one
    ``syncfs(2)`` on Linux (``os.sync`` elsewhere), the durability of many
    ``atomic_write_bytes(..., durable=False)`` files at the cost of one call."""
    syncfs = _syncfs()
    if syncfs is None:
        os.sync()
        return
    fd = os.open(path, os.O_RDONLY)
    try:
        if syncfs(fd) != 0:
            os.sync()
    finally:
        os.close(fd)


@lru_cache(maxsize=1)
def _syncfs():
    """libc's ``syncfs``, or None where the system has none."""
    import ctypes

    try:
        return ctypes.CDLL(None, use_errno=True).syncfs
    except (OSError, AttributeError):
        return None


def npz_bytes(arrays: dict, level: int = 1) -> bytes:
    """``arrays`` as the bytes of a compressed ``.npz`` that :func:`numpy.load` reads (no
    pickles), deflated at ``level``: 1 writes in about half the time of
    :func:`numpy.savez_compressed`'s default for a few per cent more bytes."""
    import io
    import zipfile

    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED, compresslevel=level) as archive:
        for name, value in arrays.items():
            with archive.open(f"{name}.npy", "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, np.asanyarray(value), allow_pickle=False)
    return buf.getvalue()
