"""The interface of a mesh-stiffness model, and the registry that picks one by its TOML ``kind``.

A model gives the stiffness of one mesh over one mesh cycle as a function of the cycle angle

    phi = w_mesh t + gamma     [rad, period 2 pi],

where gamma is the mesh's phase (phase_deg, or from the tooth counts: gears/phasing.py) and
phi / (2 pi) is the position of a contact ahead of the pitch point along the path of contact, in
base pitches (phi = 0: a contact at the pitch point). The compiled kernel never sees a model: it
reads the table of k(t) the simulation builds from ``waveform`` on its time grid, so adding a
model changes nothing in the kernel.

The ``geometry`` argument is what the assembly knows of the mesh: a stiffness.context.MeshContext
(the involute mesh at its centre distance with its driver, face width, materials) for every mesh
whose two gears have teeth and a module, None for a lumped mesh. Models given by their values
(harmonic, table) ignore it; models derived from the tooth geometry set ``needs_geometry`` and
the gear set refuses them on a mesh without the data.

To add a model: one file in this package with a frozen dataclass deriving from StiffnessModel,
decorated with ``@register``, a ``kind`` class variable, its parameters as fields (they are its
TOML schema, checked against their annotations like every other table) with their units in
``FIELD_DOCS``, ``validate`` for their ranges, and ``waveform``/``mean_stiffness``; then import
the file in ``__init__.py``.
"""

from __future__ import annotations

import dataclasses
import math
import os
from abc import ABC, abstractmethod
from typing import Any, ClassVar

import numpy as np

from ..errors import ModelError
from .context import mesh_context

_REGISTRY: dict[str, type[StiffnessModel]] = {}
KINDS: tuple[str, ...] = ()

PEAK_SAMPLES = 4096  # cycle angles at which ``peak_stiffness`` and ``first_harmonic`` evaluate a waveform by default


@dataclasses.dataclass(frozen=True)
class StiffnessModel(ABC):
    """A mesh-stiffness waveform over one mesh cycle [N/m] (see module docstring)."""

    kind: ClassVar[str] = ""
    needs_geometry: ClassVar[bool] = False  # True: refused on a mesh whose gears lack teeth, module, face width
    FIELD_DOCS: ClassVar[dict[str, str]] = {}  # field -> "[unit] meaning", written as TOML comments

    @classmethod
    def read_files(cls, data: dict[str, Any], key: str, folder: str | os.PathLike[str] | Any | None) -> dict[str, Any]:
        """The model's TOML table ``data`` (without kind) with the files it names read in, paths
        relative to ``folder`` (the TOML file's, or a table.FileScope; None: the current folder),
        only inside it unless the scope allows more. Default: no files.
        Override it when a parameter may come from a file (table.py)."""
        return data

    def validate(self, key: str) -> None:  # noqa: B027 - a default that accepts everything
        """Raise ModelError naming ``key``.FIELD when a parameter is out of its range (a Mesh calls
        it with its own key, meshes.NAME.stiffness). Override it when the model has parameters."""

    @abstractmethod
    def waveform(self, phi: np.ndarray, geometry: Any = None) -> np.ndarray:
        """k [N/m] at the cycle angles phi [rad] (any shape); geometry: the mesh's gear data, for
        models derived from the tooth geometry (None for models given by their values)."""

    @abstractmethod
    def mean_stiffness(self, geometry: Any = None) -> float:
        """The mean stiffness k_m over one cycle [N/m] (static solution, modal analysis, damping)."""

    def peak_stiffness(self, geometry: Any = None) -> float:
        """The largest stiffness over the cycle [N/m] (the time-step rule uses it)."""
        return float(np.max(self.waveform(_cycle(), geometry)))

    def first_harmonic(self, geometry: Any = None) -> float:
        """v of the first harmonic k_m (1 + v cos(phi - phi_1)) of the waveform (relative)."""
        k = self.waveform(_cycle(), geometry)
        c = np.fft.rfft(k) / k.size
        return float(2.0 * abs(c[1]) / c[0].real) if c[0].real > 0 else 0.0

    def pair_stiffness(self, u: np.ndarray, geometry: Any = None) -> np.ndarray:
        """The stiffness [N/m] of one tooth pair at pair positions u [base pitches from the pitch point]
        (the tip-relief solution needs it). Default: the mesh stiffness shared equally by the n(u)
        pairs in contact, K(u) / n(u), n from the mesh cycle of ``geometry`` (a MeshContext)."""
        cycle = mesh_context(geometry, self.kind, face_width=False).mesh.cycle
        u = np.asarray(u, dtype=float)
        return np.asarray(self.waveform(2.0 * math.pi * u, geometry) / np.maximum(cycle.pairs(u), 1), dtype=float)

    def to_dict(self) -> dict[str, Any]:
        """The TOML table of this model: kind and its parameters (those at their default left out)."""
        out: dict[str, Any] = {"kind": self.kind}
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if v is None or (f.default is not dataclasses.MISSING and v == f.default and type(v) is type(f.default)):
                continue
            out[f.name] = list(v) if isinstance(v, tuple) else v
        return out


def _cycle() -> np.ndarray:
    return np.arange(PEAK_SAMPLES) * (2.0 * math.pi / PEAK_SAMPLES)


def register(cls: type[StiffnessModel]) -> type[StiffnessModel]:
    """Class decorator: make a model available under its ``kind``."""
    global KINDS
    if not cls.kind or cls.kind in _REGISTRY:
        raise ValueError(f"stiffness model {cls.__name__}: kind {cls.kind!r} is empty or taken")
    _REGISTRY[cls.kind] = cls
    KINDS = tuple(_REGISTRY)
    return cls


def model_for(kind: object, key: str) -> type[StiffnessModel]:
    """The model class of ``kind`` (``key``: where it was given, for the message)."""
    if not isinstance(kind, str) or kind not in _REGISTRY:
        raise ModelError(f"{key}.kind = {kind!r}: one of {', '.join(_REGISTRY)}")
    return _REGISTRY[kind]
