"""On-disk cache of computed arrays (reduced bodies, bearing stiffness maps) keyed by a SHA-256 of everything
that determines them.

Entry = ``<key>.npz`` (the arrays) + ``<key>.json`` (format version, package versions,
SHA-256 of the npz bytes). A missing, truncated, corrupt or stale entry is reported (warning),
removed and rebuilt, never used. Files are written to a temporary name and renamed (atomic on
POSIX), so an interrupted run leaves no half entry.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import tempfile
import warnings
import zipfile
from pathlib import Path
from typing import Any, Callable

import numpy as np

from .reduced_body import ReducedBody

FORMAT_VERSION = 2


def cache_dir() -> Path:
    """``$MBS_GEARBOX_CACHE`` or ``~/.cache/mbs_gearbox``."""
    return Path(os.environ.get("MBS_GEARBOX_CACHE", Path.home() / ".cache" / "mbs_gearbox"))


def package_versions() -> dict[str, str]:
    import exudyn
    import ngsolve

    from ..version import __version__

    return {
        "exudyn": exudyn.__version__,
        "ngsolve": ngsolve.__version__,
        "mbs_gearbox": __version__,
        "format": str(FORMAT_VERSION),
    }


def _canonical(obj: Any) -> Any:
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {
            "__type__": type(obj).__name__,
            **{f.name: _canonical(getattr(obj, f.name)) for f in dataclasses.fields(obj)},
        }
    if isinstance(obj, dict):
        return {str(k): _canonical(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    if isinstance(obj, (list, tuple)):
        return [_canonical(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return {
            "__array__": hashlib.sha256(np.ascontiguousarray(obj).tobytes()).hexdigest(),
            "shape": list(obj.shape),
            "dtype": str(obj.dtype),
        }
    if isinstance(obj, (np.floating, float)):
        return repr(float(obj))
    if isinstance(obj, (np.integer, int, bool, str)) or obj is None:
        return obj
    raise TypeError(f"cache key: cannot hash value of type {type(obj).__name__}")


def cache_key(**parts: Any) -> str:
    """SHA-256 of the canonical JSON of ``parts`` plus the package versions."""
    payload = json.dumps({"parts": _canonical(parts), "versions": package_versions()}, sort_keys=True)
    return hashlib.sha256(payload.encode()).hexdigest()


def _atomic_write(path: Path, data: bytes) -> None:
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def save_arrays(arrays: dict[str, np.ndarray], key: str, directory: Path | None = None) -> Path:
    """Write ``arrays`` as cache entry ``key``; returns the npz path."""
    import io

    directory = Path(directory or cache_dir())
    directory.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    data = buf.getvalue()
    npz = directory / f"{key}.npz"
    _atomic_write(npz, data)
    meta = {"key": key, "sha256": hashlib.sha256(data).hexdigest(), "versions": package_versions()}
    _atomic_write(directory / f"{key}.json", json.dumps(meta).encode())  # written last: marks complete
    return npz


def save_body(body: ReducedBody, key: str, directory: Path | None = None) -> Path:
    """Write ``body`` as cache entry ``key``; returns the npz path."""
    return save_arrays(body.to_arrays(), key, directory)


class CacheEntryInvalid(Exception):
    """A cache entry exists but must not be used (reason in the message)."""


def load_arrays(key: str, directory: Path | None = None) -> dict[str, np.ndarray] | None:
    """Cached arrays or None if absent; raises :class:`CacheEntryInvalid` if present but bad."""
    directory = Path(directory or cache_dir())
    npz, js = directory / f"{key}.npz", directory / f"{key}.json"
    if not js.exists() and not npz.exists():
        return None
    try:
        meta = json.loads(js.read_text())
        data = npz.read_bytes()
    except (OSError, ValueError) as err:
        raise CacheEntryInvalid(f"unreadable entry {key[:12]}: {err}") from err
    if not isinstance(meta, dict):
        raise CacheEntryInvalid(f"unreadable entry {key[:12]}: its JSON is a {type(meta).__name__}, not an object")
    if meta.get("versions") != package_versions():
        raise CacheEntryInvalid(f"stale entry {key[:12]}: versions {meta.get('versions')} != {package_versions()}")
    if hashlib.sha256(data).hexdigest() != meta.get("sha256"):
        raise CacheEntryInvalid(f"corrupt entry {key[:12]}: checksum mismatch ({len(data)} bytes)")
    import io

    try:
        with np.load(io.BytesIO(data), allow_pickle=False) as arrays:
            return {k: arrays[k] for k in arrays.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as err:
        raise CacheEntryInvalid(f"unreadable entry {key[:12]}: {type(err).__name__}: {err}") from err


def load_body(key: str, directory: Path | None = None) -> ReducedBody | None:
    """Cached body or None if absent; raises :class:`CacheEntryInvalid` if present but bad."""
    arrays = load_arrays(key, directory)
    if arrays is None:
        return None
    try:
        return ReducedBody.from_arrays(arrays)
    except (ValueError, KeyError) as err:
        # the checksum matched the JSON, yet the arrays do not make a body (an entry of another format)
        raise CacheEntryInvalid(f"unreadable entry {key[:12]}: {type(err).__name__}: {err}") from err


def _cached(key: str, load: Callable[[], Any], build: Callable[[], Any], save: Callable[[Any], Any], directory: Path):
    try:
        got = load()
        if got is not None:
            return got, True
    except CacheEntryInvalid as err:
        warnings.warn(f"mbs_gearbox cache: {err}; rebuilding", RuntimeWarning, stacklevel=3)
        for suffix in (".json", ".npz"):
            (directory / f"{key}{suffix}").unlink(missing_ok=True)
    got = build()
    save(got)
    return got, False


def cached_arrays(
    key: str, build: Callable[[], dict[str, np.ndarray]], directory: Path | None = None
) -> tuple[dict[str, np.ndarray], bool]:
    """Load entry ``key`` or build, store and return its arrays; second value True on a cache hit.

    Examples
    --------
    >>> import tempfile
    >>> d = Path(tempfile.mkdtemp())
    >>> k = cache_key(what="example", n=3)
    >>> cached_arrays(k, lambda: {"x": np.arange(3.0)}, d)[1], cached_arrays(k, lambda: {}, d)
    (False, ({'x': array([0., 1., 2.])}, True))
    """
    directory = Path(directory or cache_dir())
    return _cached(key, lambda: load_arrays(key, directory), build, lambda a: save_arrays(a, key, directory), directory)


def cached_body(key: str, build: Callable[[], ReducedBody], directory: Path | None = None) -> tuple[ReducedBody, bool]:
    """Load entry ``key`` or build, store and return it; second value True on a cache hit."""
    directory = Path(directory or cache_dir())
    return _cached(key, lambda: load_body(key, directory), build, lambda b: save_body(b, key, directory), directory)
