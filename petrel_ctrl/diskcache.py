"""Designs kept on disk across processes, so a second ``sim``, ``review``, ``mission`` or
``report`` of the same design starts at once (a glide PID design is seconds of margin
checks; every command used to tune it again).

The store is :class:`joblib.Memory` in ``$PETREL_CTRL_CACHE`` (default
``$XDG_CACHE_HOME/petrel-ctrl``, else ``~/.cache/petrel-ctrl``); ``PETREL_CTRL_CACHE=off``
turns it off.  An entry is keyed by everything the design reads: the function, its
arguments (the whole parameter set, field by field, with the file it came from), and the
code version, a hash of every source file of the package and the versions of the numerical
libraries it calls.  A change to any of them is a new entry, never a stale design.  The
folder is safe to delete at any time (a deleted or unreadable entry is designed again).
"""

from __future__ import annotations

import functools
import hashlib
import importlib.metadata
import os
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

__all__ = ["ENV", "cache_dir", "code_version", "persistent"]

#: the environment variable naming the cache folder ("off", "0", "no" or "" turn it off)
ENV = "PETREL_CTRL_CACHE"
_OFF = {"", "0", "off", "no", "false", "none"}
#: the libraries whose numerics a design depends on (their versions are in the key)
_LIBRARIES = ("casadi", "control", "numpy", "scipy", "osqp", "daqp")

F = TypeVar("F", bound=Callable[..., Any])


def cache_dir() -> Path | None:
    """The cache folder, or None when ``$PETREL_CTRL_CACHE`` turns the cache off."""
    value = os.environ.get(ENV)
    if value is not None:
        return None if value.strip().lower() in _OFF else Path(value).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "petrel-ctrl"


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """A hash of the package's source files and of the numerical libraries' versions
    (an edited module, or an upgraded python-control, makes every design new)."""
    h = hashlib.sha256()
    root = Path(__file__).parent
    for p in sorted(root.rglob("*.py")):
        h.update(p.relative_to(root).as_posix().encode())
        h.update(p.read_bytes())
    for lib in _LIBRARIES:
        try:
            h.update(f"{lib}=={importlib.metadata.version(lib)}".encode())
        except importlib.metadata.PackageNotFoundError:
            h.update(f"{lib} absent".encode())
    return h.hexdigest()[:20]


def _usable(folder: Path | None) -> Path | None:
    """``folder`` made if need be, or None (with one warning naming it) if it cannot be written."""
    if folder is None:
        return None
    try:
        folder.mkdir(parents=True, exist_ok=True)
        if os.access(folder, os.W_OK):
            return folder
        why = "not writable"
    except OSError as exc:
        why = exc.strerror or str(exc)
    if str(folder) not in _WARNED:
        _WARNED.add(str(folder))
        warnings.warn(f"design cache {folder} ({ENV}): {why}; designing without it", stacklevel=3)
    return None


_WARNED: set[str] = set()


def _call(code: str, name: str, func: Callable[..., Any], args: tuple[Any, ...]) -> Any:
    # what joblib hashes is (code, name, args); func is ignored (its module and name are in
    # ``name``, its code in ``code``)
    return func(*args)


def persistent(func: F) -> F:
    """``func`` (positional arguments that pickle, a result that pickles) memoised on disk.

    With the cache off it is ``func``.  An unreadable entry is logged and computed again;
    a failure to write the folder (read-only, full) leaves the result computed and
    unstored (joblib warns).
    """
    name = f"{func.__module__}.{func.__qualname__}"

    @functools.wraps(func)
    def wrapper(*args: Any) -> Any:
        folder = _usable(cache_dir())
        if folder is None:
            return func(*args)
        import joblib

        memory = joblib.Memory(folder, verbose=0)
        return memory.cache(_call, ignore=["func"])(code_version(), name, func, args)

    return wrapper  # type: ignore[return-value]
