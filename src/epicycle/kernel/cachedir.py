"""Where compiled kernel code is kept, safely (issue 20).

Compiled code is loaded from disk (numba's index is a pickle, a generated module is imported), so a
directory it comes from must be one that no other user can write: it is used only when it is a real
directory (not a symbolic link) owned by this process's user, not writable by its group or others,
and files can be created in it (a probe, since root ignores permission bits). A directory made here
is made with mode 0700.

* ``user_dir()``: the per-user cache: $EPICYCLE_KERNEL_DIR, else $XDG_CACHE_HOME/epicycle/kernels
  (~/.cache/epicycle/kernels), else epicycle-kernels-UID under the system's temporary directory;
  the first that is safe. When none is (a read-only home, another user's directory planted in the
  shared temporary folder), a private directory made for this process alone (mkdtemp, 0700),
  removed when it ends: the code is compiled afresh and never shared. None when nothing at all can
  be written.
* ``numba_dir(source_dir)``: where numba keeps the machine code of functions defined in
  ``source_dir``: its __pycache__ when the tree is safe (a developer's checkout), else a folder of
  ``user_dir()`` named by the tree's path; None (compile in memory, numba's caching off) without one.
* ``discard_corrupt(folder)``: remove generated modules whose text does not match the hash in their
  name (a truncated or altered file), and their compiled code, so that they are written again.
"""

from __future__ import annotations

import atexit
import contextlib
import functools
import hashlib
import os
import shutil
import stat
import tempfile
from pathlib import Path

GENERATED_PREFIX = "batch_rk4_"  # generated modules: GENERATED_PREFIX + sha256(text)[:20] + ".py"


def _uid() -> int:
    return os.geteuid() if hasattr(os, "geteuid") else -1


def is_safe(d: Path) -> bool:
    """``d`` is a directory (not a link) owned by this user, not writable by group or others, in
    which a file can be created."""
    try:
        st = os.lstat(d)
    except OSError:
        return False
    if not stat.S_ISDIR(st.st_mode):
        return False
    if os.name == "posix" and (st.st_uid != _uid() or st.st_mode & (stat.S_IWGRP | stat.S_IWOTH)):
        return False
    try:
        fd, probe = tempfile.mkstemp(prefix=".epicycle-probe-", dir=d)
        os.close(fd)
        os.unlink(probe)
    except OSError:
        return False
    return True


def private(d: Path) -> bool:
    """Make ``d`` (mode 0700; its missing parents with the default mode) when it does not exist;
    whether it is then safe (is_safe)."""
    with contextlib.suppress(OSError):
        if not os.path.lexists(d):
            d.parent.mkdir(parents=True, exist_ok=True)
            d.mkdir(mode=0o700)
    return is_safe(d)


def _candidates() -> list[Path]:
    env = os.environ.get("EPICYCLE_KERNEL_DIR")
    out = [Path(env)] if env else []
    try:
        home_cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
        out.append(home_cache / "epicycle" / "kernels")
    except RuntimeError:  # no home directory
        pass
    out.append(Path(tempfile.gettempdir()) / f"epicycle-kernels-{_uid()}")
    return out


_SCRATCH: list[Path] = []


def _scratch() -> Path | None:
    """A directory of this process alone (mkdtemp: 0700, a fresh name), removed at exit."""
    if not _SCRATCH:
        try:
            d = Path(tempfile.mkdtemp(prefix="epicycle-kernels-private-"))
        except OSError:
            return None
        _SCRATCH.append(d)
        atexit.register(shutil.rmtree, d, True)
    return _SCRATCH[0] if is_safe(_SCRATCH[0]) else None


@functools.lru_cache(maxsize=1)
def user_dir() -> Path | None:
    """The per-user kernel cache (module docstring), checked once per process."""
    for d in _candidates():
        if private(d):
            return d
    return _scratch()


@functools.lru_cache(maxsize=8)
def numba_dir(source_dir: str) -> Path | None:
    """Where numba caches the functions of the files in ``source_dir`` (module docstring)."""
    src = Path(source_dir)
    tree = src / "__pycache__"
    if is_safe(src) and private(tree):
        return tree
    base = user_dir()
    if base is None:
        return None
    d = base / "numba" / hashlib.sha256(str(src).encode()).hexdigest()[:16]
    return d if private(base / "numba") and private(d) else None


def discard_corrupt(folder: Path) -> None:
    """Remove every generated module of ``folder`` whose text is not the one its name hashes, with
    its compiled code in folder/__pycache__ (module docstring)."""
    for p in folder.glob(f"{GENERATED_PREFIX}*.py"):
        digest = p.stem[len(GENERATED_PREFIX):]
        try:
            ok = hashlib.sha256(p.read_bytes().decode("utf-8").encode()).hexdigest()[:20] == digest
        except (OSError, UnicodeDecodeError):
            ok = False
        if not ok:
            with contextlib.suppress(OSError):
                p.unlink()
            for q in (folder / "__pycache__").glob(f"{p.stem}.*"):
                with contextlib.suppress(OSError):
                    q.unlink()


@functools.lru_cache(maxsize=1)
def generated_dir() -> Path:
    """The folder of generated modules: ``user_dir()``, its corrupt modules discarded (once per
    process). OSError when nothing can be written anywhere."""
    d = user_dir()
    if d is None:
        raise OSError("no writable private directory for the generated kernels; set EPICYCLE_KERNEL_DIR "
                      "to a directory of your own")
    discard_corrupt(d)
    return d
