"""Every example in the README and docs/ runs: each Python block and each shell command, in the document's order,
in a fresh folder per document (so examples of different documents never share a file name).

Sybil (https://sybil.readthedocs.io) reads the documents: its Markdown lexers find the fenced blocks and the
comments, its code-block parser hands each ``python`` and ``bash`` block to an evaluator of ours, the Python blocks
of a document sharing one namespace. Sybil rather than pytest-markdown-docs, because Sybil takes a parser for another language
(the shell blocks are half of the examples) and directives in HTML comments, which stay invisible on GitHub.
The documents run one test each, their examples in order, since a later example uses an earlier one's files.

The rules (docs/contributing.md says the same to writers):

- ``somrl ...`` runs in this process (``somrl.cli.main``), with ``> FILE`` as its stdout; it must exit 0.
- A comment ``<!-- test: --runs 2 --trials 20 -->`` before a block cuts its commands' counts: each option is
  set, on every ``somrl`` command of the block that takes it, to the value given (added where the command does
  not give it; an option without a value, ``--quick``, is a flag, added). ``<!-- test: "trials=500" -> "trials=20" -->`` replaces text in the next block (Python too);
  ``;`` separates several.
- ``python benchmarks/...`` is long: it is not run, and its line must say its measured time in its comment
  (``# 25 min on 2 cores``).
- ``pip install`` and the README's set-up lines are not run here (CI runs the set-up lines themselves), nor
  is a command that names a cluster of the reader's own (``--scheduler tcp://...``).
- The AVR toolchain's commands (``avr-gcc``, ``somrl memory --mcu``) run where it is installed, as in CI.
- Any other command (``cc``, ``size``) runs in a shell.
"""

from __future__ import annotations

import contextlib
import io
import re
import shlex
import shutil
import subprocess
from pathlib import Path

import pytest
from sybil import Region, Sybil
from sybil.parsers.markdown import CodeBlockParser
from sybil.parsers.markdown.lexers import DirectiveInHTMLCommentLexer

from somrl.export.avr import toolchain_missing as avr_toolchain_missing

ROOT = Path(__file__).resolve().parents[1]
# docs/plants.md runs in tests/test_plant_tutorial.py, in a process of its own: its plant registers itself and
# compiles new loops, which this process's registry and cache must not keep
DOCUMENTS = ["README.md", *sorted(str(p.relative_to(ROOT)) for p in (ROOT / "docs").glob("*.md")
                                  if p.name != "plants.md")]
MEASURED = re.compile(r"#.*\b\d+(\.\d+)?\s*(s|min|h|hours?|minutes?)\b")
NOT_RUN = ("pip install", "python3 -m venv", "python -m pytest")
AVR_MISSING = avr_toolchain_missing()


class CutParser:
    """``<!-- test: ... -->``: what the next block runs with (its counts cut, or its text replaced)."""

    def __init__(self):
        self.lexer = DirectiveInHTMLCommentLexer(directive="test")

    def __call__(self, document):
        for lexed in self.lexer(document):
            yield Region(lexed.start, lexed.end, lexed.lexemes["arguments"], self.evaluate)

    @staticmethod
    def evaluate(example):
        options, replacements = {}, []
        for part in example.parsed.split(";"):
            part = part.strip()
            if "->" in part:
                old, new = (s.strip().strip('"') for s in part.split("->"))
                replacements.append((old, new))
            elif part:
                words = shlex.split(part)
                assert words[0].startswith("--"), part
                for i, w in enumerate(words):
                    if w.startswith("--"):  # an option, with the value after it, or a flag
                        value = words[i + 1] if i + 1 < len(words) and not words[i + 1].startswith("--") else None
                        options[w] = value
        example.namespace["_cut"] = (options, replacements)


def _take_cut(namespace):
    return namespace.pop("_cut", ({}, []))


def _replaced(text: str, replacements) -> str:
    for old, new in replacements:
        assert old in text, f"the test directive replaces {old!r}, which the next block does not have"
        text = text.replace(old, new)
    return text


def run_python(example):
    """A Python block, with the text replacements of a test directive, in the document's namespace."""
    _, replacements = _take_cut(example.namespace)
    source = _replaced(example.parsed, replacements)
    exec(compile(source, example.path, "exec", dont_inherit=True), example.namespace)  # noqa: S102 (the docs' own code)


def _options_of(words: list[str]) -> set[str]:
    """The options the somrl command ``words`` takes (its click command's)."""
    import typer.main

    from somrl.cli.app import app

    command = typer.main.get_command(app)
    for w in words:
        sub = getattr(command, "commands", {}).get(w)
        if sub is None:
            break
        command = sub
    return {o for p in command.params for o in getattr(p, "opts", []) if o.startswith("--")}


def _cut(words: list[str], options: dict) -> list[str]:
    takes = _options_of(words)
    out = list(words)
    for opt, value in options.items():
        if opt not in takes:
            continue
        kept, i = [], 0
        while i < len(out):
            if out[i] == opt:
                i += 2
            elif out[i].startswith(opt + "="):
                i += 1
            else:
                kept.append(out[i])
                i += 1
        out = kept + ([opt] if value is None else [opt, value])
    return out


def _run_somrl(words: list[str], stdout: str | None) -> None:
    from somrl.cli import main

    sink, errors = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(errors):
        code = main(words)
    if stdout is not None:
        Path(stdout).parent.mkdir(parents=True, exist_ok=True)
        Path(stdout).write_text(sink.getvalue())
    assert code == 0, f"somrl {' '.join(words)} exited {code}: {errors.getvalue()[-500:]}"


def run_shell(example):
    options, replacements = _take_cut(example.namespace)
    text = _replaced(example.parsed, replacements).replace("\\\n", " ")
    for line in text.splitlines():
        command = line.split(" #")[0].strip()
        if not command or command.startswith("#"):
            continue
        if command.startswith(NOT_RUN) or "--scheduler tcp://" in command:
            continue
        if (command.startswith("avr-") or "--mcu" in command) and AVR_MISSING:
            continue  # the AVR toolchain's commands, where it is installed (tests/test_avr.py says what is missing)
        if command.startswith("python benchmarks/"):
            assert MEASURED.search(line), f"a long command shows its measured time in its comment: {line.strip()}"
            continue
        for part in command.split("&&"):
            part = part.strip()
            if part.startswith("somrl "):
                words = shlex.split(part)[1:]
                stdout = None
                if ">" in words:
                    stdout = words[words.index(">") + 1]
                    words = words[:words.index(">")]
                _run_somrl(_cut(words, options), stdout)
            else:
                r = subprocess.run(part, shell=True, capture_output=True, text=True)
                assert r.returncode == 0, f"{part}: {r.stdout}{r.stderr}"


SYBIL = Sybil(parsers=[CutParser(), CodeBlockParser(language="python", evaluator=run_python),
                       CodeBlockParser(language="bash", evaluator=run_shell)])


@pytest.mark.parametrize("document", DOCUMENTS)
def test_the_examples_run(document, tmp_path, monkeypatch):
    """Each example of ``document``, in order, in a folder of its own (the repository's docs/ copied in, for the
    examples that read its files)."""
    shutil.copytree(ROOT / "docs", tmp_path / "docs", ignore=shutil.ignore_patterns("*.png", "*.gif", "*.svg"))
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    parsed = SYBIL.parse(ROOT / document)
    for example in parsed:
        example.evaluate()


def _run_document(path):
    for example in SYBIL.parse(path):
        example.evaluate()


def test_the_rules_can_fail_and_cut(tmp_path, monkeypatch):
    """A failing command, a failing Python block, a stale replacement and a long command without its time each
    fail the document; a cut sets the option on the commands that take it."""
    import json

    monkeypatch.chdir(tmp_path)
    bad = {
        "exit": "```bash\nsomrl train --runs 0\n```\n",
        "python": "```python\nraise RuntimeError('no')\n```\n",
        "stale": '<!-- test: "runs=5" -> "runs=1" -->\n```python\nx = 1\n```\n',
        "untimed": "```bash\npython benchmarks/ab.py\n```\n",
        "shell": "```bash\nfalse\n```\n",
    }
    for name, text in bad.items():
        (tmp_path / f"{name}.md").write_text(text)
        with pytest.raises((AssertionError, RuntimeError)):
            _run_document(tmp_path / f"{name}.md")
    (tmp_path / "cut.md").write_text("<!-- test: --runs 1 --trials 3 --save-nothing 1 -->\n```bash\n"
                                     "somrl train --runs 500 --trials=400 --json > out/t.json  # cut\n"
                                     "python benchmarks/ab.py   # 4 min on 2 cores\n```\n")
    _run_document(tmp_path / "cut.md")
    data = json.loads((tmp_path / "out" / "t.json").read_text())
    assert data["runs"] == 1 and data["trials"] == 3
