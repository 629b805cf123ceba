"""numba's on-disk cache of the kernel, kept where only this user can write and robust to damage.

numba's on-disk cache keys a compiled function on the contents of its own source file only. The
integrators inline the right-hand side of rhs.py, so an edit of rhs.py alone would leave their
cached machine code stale (a mutation of the kernel would pass every test on a cache hit). This
locator keys every function of this package on the contents of all its source files, and is
tried before numba's own locators; importing this module (rhs.py does) installs it.

Where (kernel/cachedir.py, issue 20), for every cached function of the package (the kernel's, and
those of simulation/histories.py, testing.py, testing_orbits.py): its folder's __pycache__ when the tree is this user's and
no one else can write it, else a private per-user folder; a generated module (kernel/generated.py)
beside itself in its private folder. numba's index is a pickle, so code is never loaded from a
folder another user can write, and numba's own fallbacks (a user-wide folder, unchecked) are never
reached for these functions. Without any safe folder the functions compile in memory (numba's
caching off for them), instead of numba's "cannot cache function" at import. A cache entry that
cannot be read back (a truncated or corrupt index or data file) is discarded and rebuilt.
"""

from __future__ import annotations

import contextlib
import hashlib
import inspect
from pathlib import Path

from numba.core import caching, dispatcher

from . import cachedir

_KERNEL_DIR = Path(__file__).resolve().parent
_PACKAGE_DIR = _KERNEL_DIR.parent  # every cached function of the package (simulation/histories.py, testing.py too)


def _generated_folder(py_file: Path) -> bool:
    """A generated module's file: named batch_rk4_*.py in the folder cache_dir() gives."""
    if not py_file.name.startswith(cachedir.GENERATED_PREFIX):
        return False
    base = cachedir.user_dir()
    return base is not None and py_file.parent == base.resolve()


def _ours(py_file: str | Path) -> bool:
    p = Path(py_file).resolve()
    return p.is_relative_to(_PACKAGE_DIR) or _generated_folder(p)


class KernelCacheLocator(caching._CacheLocator):
    """The cache of a kernel function (module docstring): a checked folder, every kernel source in
    the stamp (a function of another module of the package, or of a generated module: its own
    file's text)."""

    def __init__(self, py_func, py_file: str, cache_path: Path | None) -> None:
        self._py_file = Path(py_file).resolve()
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = cache_path

    @property
    def disabled(self) -> bool:
        """No safe folder: the function is compiled in memory (numba's caching off)."""
        return self._cache_path is None

    def get_cache_path(self) -> str:
        return str(self._cache_path if self._cache_path is not None else self._py_file.parent)

    def ensure_cache_path(self) -> None:
        if self._cache_path is None or not cachedir.private(self._cache_path):
            raise OSError(f"kernel cache {self.get_cache_path()!r} is not a private folder")

    def get_source_stamp(self) -> bytes:
        h = hashlib.sha256()
        files = [self._py_file] if self._py_file.parent != _KERNEL_DIR else sorted(_KERNEL_DIR.glob("*.py"))
        for p in files:
            h.update(p.name.encode())
            h.update(p.read_bytes())
        return h.digest()

    def get_disambiguator(self) -> str:
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        if not _ours(py_file):
            return None
        return cls(py_func, py_file, cachedir.numba_dir(str(Path(py_file).resolve().parent)))


class _KernelFunctionCache(caching.FunctionCache):
    """FunctionCache whose entries that fail to load (a corrupt pickle, a truncated file, data of an
    incompatible build) are discarded: the function is compiled again and its entry rewritten."""

    def load_overload(self, sig, target_context):
        try:
            return super().load_overload(sig, target_context)
        except Exception:  # noqa: BLE001 - anything unreadable in a cache entry means: rebuild it
            self._discard()
            return None

    def _discard(self) -> None:
        index = Path(self._cache_file._index_path)
        with contextlib.suppress(OSError):
            index.unlink()
        stem = index.name[: -len(".nbi")] if index.name.endswith(".nbi") else index.stem
        for p in index.parent.glob(f"{stem}.*.nbc"):
            with contextlib.suppress(OSError):
                p.unlink()


_enable_caching = dispatcher.Dispatcher.enable_caching


def _kernel_enable_caching(self) -> None:
    """Dispatcher.enable_caching for the kernel's functions: the checked cache, or none at all."""
    try:
        py_file = inspect.getfile(self.py_func)
    except TypeError:
        py_file = ""
    if not py_file or not _ours(py_file):
        _enable_caching(self)
        return
    if cachedir.numba_dir(str(Path(py_file).resolve().parent)) is None:
        self._cache = caching.NullCache()  # compiled in memory, every process
        return
    self._cache = _KernelFunctionCache(self.py_func)


if KernelCacheLocator not in caching.CacheImpl._locator_classes:
    caching.CacheImpl._locator_classes.insert(0, KernelCacheLocator)
if dispatcher.Dispatcher.enable_caching is not _kernel_enable_caching:
    dispatcher.Dispatcher.enable_caching = _kernel_enable_caching  # type: ignore[method-assign]
