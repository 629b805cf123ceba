"""keep_freed_memory (epicycle.workers): a large array freed and allocated again is reused from the
heap instead of being mapped and faulted in afresh (what every operating point of a heavy job did
with its saved states and mesh histories). Measured in fresh processes: the page faults of the
second allocation of a 16 MB array, hundreds by default, none with the setting."""

from __future__ import annotations

import subprocess
import sys

import pytest

SCRIPT = """
import resource, sys
import numpy as np
if sys.argv[1] == "keep":
    from epicycle.workers import keep_freed_memory
    assert keep_freed_memory()
def faults():
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt
a = np.ones(2_000_000)
del a
f0 = faults()
b = np.ones(2_000_000)
print(faults() - f0)
"""


def _faults(mode: str) -> int:
    out = subprocess.run([sys.executable, "-c", SCRIPT, mode], capture_output=True, text=True, check=True)
    return int(out.stdout.split()[-1])


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc's mallopt")
def test_freed_large_arrays_are_reused_without_page_faults() -> None:
    default, kept = _faults("default"), _faults("keep")
    if default < 50:  # pragma: no cover - e.g. transparent huge pages always on: few faults to save
        pytest.skip(f"the default allocation faulted only {default} times here")
    assert kept <= 10 < default  # mapped afresh by default (hundreds of faults here), reused when kept
