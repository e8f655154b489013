"""The project's model document is the target of every model citation, and exists.

Citations are "docs/model.md sec. N" (also "sec. N, M", "sec. N-M", "(sec. N-M ...") and the
ambiguity numbers "A<N>".  Each cited section must be a heading of docs/model.md and each
A-number a row of its sec. 10 table; nothing may point a reader outside the repository.
"""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "model.md"
_CITE = re.compile(r"docs/model\.md`?\s*\(?\s*sec\.\s*([0-9][0-9,\s\-/]*)")
_AMB = re.compile(r"\bA(1[0-9]|[1-9])\b")


def _tracked_text_files() -> list[Path]:
    try:
        out = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout
        names = out.split()
    except (OSError, subprocess.CalledProcessError):  # not a checkout: walk the tree
        names = [str(p.relative_to(ROOT)) for p in ROOT.rglob("*") if p.is_file() and ".git" not in p.parts]
    keep = (".py", ".toml", ".md", ".html", ".json", ".txt", ".cfg")
    return [ROOT / n for n in names if n.endswith(keep) and (ROOT / n).is_file()]


def _sections() -> set[int]:
    return {int(m) for m in re.findall(r"^## (\d+)\.", DOC.read_text("utf-8"), flags=re.M)}


def _numbers(spec: str) -> set[int]:
    """'2-8' -> {2..8}; '11, 14' -> {11, 14}; '11/14' -> {11, 14}."""
    out: set[int] = set()
    for part in re.split(r"[,/\s]+", spec.strip()):
        if not part:
            continue
        if "-" in part:
            a, _, b = part.partition("-")
            if a.isdigit() and b.isdigit():
                out |= set(range(int(a), int(b) + 1))
            elif a.isdigit():
                out.add(int(a))
        elif part.isdigit():
            out.add(int(part))
    return out


def test_document_has_sections_1_to_16() -> None:
    assert _sections() == set(range(1, 17))


def test_every_cited_section_exists() -> None:
    have = _sections()
    cited: dict[int, list[str]] = {}
    for path in _tracked_text_files():
        for m in _CITE.finditer(path.read_text("utf-8", errors="replace")):
            for n in _numbers(m.group(1)):
                cited.setdefault(n, []).append(path.name)
    assert cited, "no citation of docs/model.md found: the pattern or the tree is wrong"
    missing = {n: files for n, files in cited.items() if n not in have}
    assert not missing, f"cited sections missing from docs/model.md: {missing}"


def test_every_cited_ambiguity_is_in_the_table() -> None:
    text = DOC.read_text("utf-8")
    table = set(re.findall(r"^\| A(\d+) \|", text, flags=re.M))
    assert table == {str(i) for i in range(1, 20)}
    for path in _tracked_text_files():
        if path.suffix not in (".py", ".toml"):
            continue
        for m in _AMB.finditer(path.read_text("utf-8", errors="replace")):
            assert m.group(1) in table, f"{path.name} cites A{m.group(1)}, not in docs/model.md sec. 10"


@pytest.mark.parametrize("needle", ["shared/", "MODEL.md"])
def test_nothing_points_outside_the_repository(needle: str) -> None:
    hits = [p.name for p in _tracked_text_files()
            if p.name != "test_docs.py" and needle in p.read_text("utf-8", errors="replace")]
    assert not hits, f"{needle!r} found in {hits}"


def _leaf_commands(group, path=()):
    import click

    for name, cmd in sorted(group.commands.items()):
        if isinstance(cmd, click.Group):
            yield from _leaf_commands(cmd, (*path, name))
        else:
            yield (*path, name), cmd


def test_the_readme_command_table_lists_every_command_and_option():
    # each command's row (its first cell) names every option it takes, so the table is the
    # whole command line; a row may cover several commands of one group ("trim {cruise,...}")
    import re

    from petrel_ctrl.cli import main

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    # the command table's rows (three columns: command, what it does, what it writes)
    rows = [r.split(" | ")[0] for r in readme.splitlines()
            if r.startswith("| `petrel-ctrl ") and len(r.split(" | ")) >= 3]
    missing = []
    for path, cmd in _leaf_commands(main):
        words = " ".join(path)
        # a command may have a row per use (tune pid, and tune pid --robust): their cells together
        row = " ".join(r for r in rows if re.search(rf"`petrel-ctrl {re.escape(words)}[ `\\]", r)
                       or (len(path) > 1 and re.search(rf"`petrel-ctrl {re.escape(path[0])} \{{", r))) or None
        if row is not None and path[0] == "linearize":  # it takes the trim's options, listed there
            row += next((r for r in rows if r.startswith("| `petrel-ctrl trim {")), "")
        if row is None:
            missing.append(f"{words}: no row")
            continue
        for p in cmd.params:
            for opt in getattr(p, "opts", []):
                if opt.startswith("--") and opt != "--help" and opt not in row:
                    missing.append(f"{words}: {opt}")
    assert not missing, missing


def test_the_tests_index_names_every_test_folder():
    # tests/README.md's table names each folder of tests (mirroring the package), and every
    # test file lives in one of them
    tests = Path(__file__).resolve().parents[1]
    text = (tests / "README.md").read_text()
    listed = set(re.findall(r"^\| `([a-z_/]+)/` \|", text, flags=re.M))
    folders = {p.parent.relative_to(tests).as_posix() for p in tests.rglob("test_*.py")}
    assert "." not in folders, sorted(p.name for p in tests.glob("test_*.py"))  # none left at the root
    assert folders == listed, (sorted(folders - listed), sorted(listed - folders))
