"""The compiled module of the topology-independent kernels (kernel/codegen.py's text), loaded once.

Generated from the description (kernel/equations.py) on first use, written under cache_dir() with
a name made of a hash of its text and compiled by numba on the first call of each function
(cache=True: later processes load the machine code from disk). An edit of the description, the
generator or kernel/noalias.py changes the text and so the file: a stale cache is never met.
"""

from __future__ import annotations

import functools
from types import ModuleType

from . import _cache  # noqa: F401  (keys any numba function of this package on all its files; the kernels are generated)
from .codegen import generic_source
from .generated import load_text


@functools.lru_cache(maxsize=1)
def kernels() -> ModuleType:
    """The generated module: rhs, rk4, rk4_variational, rhs_batch, rk4_batch, histories_<kind>."""
    return load_text(generic_source(), "kernels")
