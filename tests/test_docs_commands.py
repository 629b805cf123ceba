"""Every ``epicycle ...`` command of docs/getting_started.md and docs/guide/*.md runs as written
(issue 22 item 4): each fenced command line is run in-process, in order, in one scratch folder
(the pages build on each other: my_set.toml, out/bif, out/resp), and must exit 0.

A command that would take a minute or more runs with fewer speeds or a shorter record (OVERRIDES,
the documented command on the left); the page says so next to the command. A command that needs a
running Dask cluster at a placeholder address is left out (SKIPPED). About 4 minutes: slow."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from epicycle.cli import main

DOCS = Path(__file__).resolve().parents[1] / "docs"
PAGES = [DOCS / "getting_started.md", *sorted((DOCS / "guide").glob("*.md"))]

# the documented command (comment and [optional] parts removed) -> what the test runs (the same flags, smaller ranges)
OVERRIDES = {
    "epicycle bifurcation --speeds 500:6000:25 --out out/bif":
        "epicycle bifurcation --speeds 3000:5500:1250 --record 8 --out out/bif",
    "epicycle response --speeds 500:6000:125 --out out/resp":
        "epicycle response --speeds 3000:5500:1250 --record 4 --out out/resp",
    "epicycle sweep --grid speed_rpm=500:6000:50 --grid floating.all=1,0.8,0.6 --out out/sweep":
        "epicycle sweep --grid speed_rpm=2000:4000:2000 --grid floating.all=1,0.6 --record 8 --out out/sweep",
    "epicycle stability --speeds 3201:5069:267 --floating all=0.6":
        "epicycle stability --speeds 3201:5069:1868 --floating all=0.6",
    "epicycle stability --chart --speeds 1000:6000:10 --fluctuations 0.05:0.4:0.05 --damping-scale 0":
        "epicycle stability --chart --speeds 1000:6000:500 --fluctuations 0.05:0.4:0.15 --damping-scale 0",
}
SKIPPED = {"epicycle sweep --grid speed_rpm=500:6000:10 --grid floating.all=1,0.9,0.8,0.7,0.6 --out out/sweep "
           "--scheduler tcp://HEAD:8786"}


def doc_commands() -> list[tuple[str, int, str]]:
    """(page, line, command) of every fenced ``epicycle`` line: continuations joined, the comment and
    the [optional] parts dropped."""
    found = []
    for page in PAGES:
        fence, pending, start = None, "", 0
        for number, line in enumerate(page.read_text(encoding="utf-8").splitlines(), 1):
            stripped = line.strip()
            if stripped.startswith("```"):
                fence = None if fence is not None else stripped[3:].strip()
                continue
            if fence not in ("", "bash", "console", "sh") or fence is None:
                continue
            if pending:
                text = pending + " " + stripped
            elif stripped.startswith("epicycle "):
                text, start = stripped, number
            else:
                continue
            if text.endswith("\\"):
                pending = text[:-1].rstrip()
                continue
            pending = ""
            text = re.sub(r"\s+#.*$", "", text)
            text = re.sub(r"\s*\[[^]]*\]", "", text)
            found.append((page.relative_to(DOCS.parent).as_posix(), start, " ".join(text.split())))
    return found


def test_the_overrides_are_documented_commands():
    commands = {c for _, _, c in doc_commands()}
    assert set(OVERRIDES) <= commands and SKIPPED <= commands, (set(OVERRIDES) | SKIPPED) - commands


def run(command: str, capsys) -> tuple[int, str, str]:
    argv = shlex.split(command)[1:]
    target = None
    if ">" in argv:
        i = argv.index(">")
        target, argv = argv[i + 1], argv[:i]
    capsys.readouterr()
    try:
        rc = main(argv)
    except SystemExit as exc:
        rc = int(exc.code or 0)
    cap = capsys.readouterr()
    if target is not None and rc == 0:
        Path(target).write_text(cap.out, encoding="utf-8")
    return rc, cap.out, cap.err


@pytest.mark.slow
def test_every_documented_command_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    failed = []
    for page, line, command in doc_commands():
        if command in SKIPPED:
            continue
        rc, _, err = run(OVERRIDES.get(command, command), capsys)
        if rc != 0:
            failed.append(f"{page}:{line}: {command}: exit {rc}: {err.strip()}")
    assert not failed, "\n".join(failed)
