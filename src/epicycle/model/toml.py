"""TOML text of a gear set: load and save with the strict schema of schema.py.

A written file loads back to an equal GearSet (round trip; a stiffness table read from a CSV is
written with its samples inline, so the text loads again without the file). ``dumps(gs, comments=True)`` writes
the same tables with the unit and meaning of every key as a comment (schema.KEY_DOCS).
"""

from __future__ import annotations

import os
import tomllib

import tomli_w

from ..errors import ModelError
from ..files import read_text, write_atomic
from ..limits import MAX_MODEL_FILE_BYTES
from ..stiffness import model_for
from ..stiffness.table import FileScope
from .gearset import GearSet
from .schema import key_doc, to_dict

_HEADER = (
    "# epicycle gear set. Units: SI (m, kg, kg m^2, N/m, N m/rad, N m, s) unless the comment says\n"
    "# otherwise; keys ending in _deg are degrees, speed_rpm is r/min. [-]: dimensionless.\n"
)
_COMMENT_COLUMN = 36
_LINE = 100


def dumps(gs: GearSet, comments: bool = False) -> str:
    """The TOML text of a gear set.

    Parameters
    ----------
    gs : GearSet
        The gear set.
    comments : bool
        Write the unit and meaning of every key as a comment.

    Returns
    -------
    str
        The TOML text; ``loads`` reads it back to the same set.
    """
    data = to_dict(gs)
    return _commented(data) if comments else tomli_w.dumps(data)


def _value(v: object) -> str:
    if isinstance(v, list):
        items = [_value(x) for x in v]
        text = "[" + ", ".join(items) + "]"
        if len(text) <= _LINE:
            return text
        rows, row = [], ""
        for item in items:
            if row and len(row) + len(item) + 2 > _LINE - 4:
                rows.append(row)
                row = ""
            row += item + ", "
        rows.append(row)
        return "[\n" + "".join(f"    {r.rstrip()}\n" for r in rows) + "]"
    return tomli_w.dumps({"v": v})[4:-1]


def _pairs(entry: dict, table: str, model: type | None = None) -> list[str]:
    lines = []
    for k, v in entry.items():
        if isinstance(v, dict):
            continue
        text = f"{k} = {_value(v)}"
        doc = key_doc(table, k, model)
        if doc:
            text = f"{text:<{_COMMENT_COLUMN}s}  # {doc}" if "\n" not in text else f"# {k}: {doc}\n{text}"
        lines.append(text)
    return lines


def _commented(data: dict) -> str:
    lines = [_HEADER.rstrip("\n")]
    lines += _pairs({k: data[k] for k in ("name", "description")}, "")
    op = dict(data["operating"])
    torques = op.pop("torques", {})
    lines += ["", "[operating]", *_pairs(op, "operating")]
    if torques:
        lines += ["", "[operating.torques]",
                  *(f"{f'{k} = {_value(v)}':<{_COMMENT_COLUMN}s}  # [N m] torque applied to {k}, CCW positive"
                    for k, v in torques.items())]
    lines += ["", "[options]", *_pairs(data["options"], "options")]
    for table in ("bodies", "gears", "meshes", "supports", "errors"):
        for name, entry in data.get(table, {}).items():
            lines += ["", f"[{table}.{name}]", *_pairs(entry, table)]
            for k, sub in entry.items():
                if isinstance(sub, dict):  # a mesh-stiffness model's own table
                    model = model_for(sub.get("kind"), f"{table}.{name}.{k}")
                    lines += [f"[{table}.{name}.{k}]", *_pairs(sub, "stiffness", model)]
    return "\n".join(lines) + "\n"


def loads(text: str, folder: str | os.PathLike[str] | None = None, allow_outside_files: bool = False) -> GearSet:
    """A gear set from TOML text; syntax errors become one-line ModelErrors.

    Parameters
    ----------
    text : str
        The TOML text.
    folder : str or os.PathLike, optional
        The folder that relative file paths in it (a stiffness table's ``file``) start from
        (None: the current folder).
    allow_outside_files : bool
        Also read files outside that folder (an absolute path, ``..``); refused otherwise.

    Returns
    -------
    GearSet
        The validated set.
    """
    try:
        data = tomllib.loads(text)
        return GearSet.from_dict(data, FileScope(None if folder is None else str(folder), allow_outside_files))
    except tomllib.TOMLDecodeError as exc:
        raise ModelError(f"TOML syntax: {exc}") from None
    except RecursionError:  # a model is a few tables deep; thousands of brackets are no model
        raise ModelError("TOML: arrays or tables nested too deeply") from None


def load(path: str | os.PathLike[str], allow_outside_files: bool = False) -> GearSet:
    """Read a gear set from a TOML file.

    Parameters
    ----------
    path : str or os.PathLike
        A regular UTF-8 file of at most MAX_MODEL_FILE_BYTES; the files it names (a stiffness
        table's CSV) are read relative to its folder, and only inside it.
    allow_outside_files : bool
        Also read files outside its folder (an absolute path, ``..``).

    Returns
    -------
    GearSet
        The validated set (a bad key or value is a one-line ModelError).
    """
    text = read_text(path, "model file", MAX_MODEL_FILE_BYTES, error=ModelError)
    return loads(text, folder=os.path.dirname(os.path.abspath(path)), allow_outside_files=allow_outside_files)


def save(gs: GearSet, path: str | os.PathLike[str]) -> None:
    """Write a gear set as TOML, atomically (io.atomic_path: temporary file, then rename).

    Parameters
    ----------
    gs : GearSet
        The gear set.
    path : str or os.PathLike
        The file to write.
    """
    write_atomic(path, dumps(gs).encode("utf-8"))
