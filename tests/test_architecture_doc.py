"""docs/architecture.md's source tree names every module of the package, and nothing that is not there."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "somrl"


def _tree() -> str:
    text = (ROOT / "docs" / "architecture.md").read_text()
    return re.search(r"```\nsrc/somrl/\n(.*?)```", text, flags=re.DOTALL).group(1)


def documented() -> set[str]:
    """Every module the tree names, as a path under the package: a name on a folder's lines is that folder's
    module, or of a folder inside it that the lines name (``plants/ (... acrobot_v1.py ...)``)."""
    found, folder = set(), None
    for line in _tree().splitlines():
        if re.match(r"^\S", line):  # tests/, benchmarks/: outside the package
            folder = None
            continue
        top = re.match(r"^  (\w+)(/|\.py)", line)
        if top:
            folder = top.group(1) if top.group(2) == "/" else None
            if top.group(2) == ".py":
                found.add(top.group(1) + ".py")
                continue
        if folder is None:
            continue
        for name in re.findall(r"\b(\w+\.py)\b", line):
            inside = sorted(str(p.relative_to(PACKAGE)) for p in (PACKAGE / folder).rglob(name))
            found.add(inside[0] if inside else f"{folder}/{name}")
    return found


def actual() -> set[str]:
    return {str(p.relative_to(PACKAGE)) for p in PACKAGE.rglob("*.py")
            if "__pycache__" not in p.parts and p.name not in ("__init__.py", "__main__.py")}


def test_the_source_tree_in_the_docs_is_the_package():
    doc, files = documented(), actual()
    assert not files - doc, f"modules the tree in docs/architecture.md does not name: {sorted(files - doc)}"
    assert not doc - files, f"modules docs/architecture.md names that do not exist: {sorted(doc - files)}"
