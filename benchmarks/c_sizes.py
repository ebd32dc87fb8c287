"""Object sizes of the C export: each version compiled with the system C compiler, measured by `size`.

    python benchmarks/c_sizes.py --units 8 --task robot

Prints a markdown table (text = code, bss = static state). Versions 3 and 4 are exported with the
memory check off (they did not fit the Handyboard, §5.2).
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import tempfile
from pathlib import Path

from somrl.export import export_c
from somrl.learner.config import LearnerConfig
from somrl.learner.presets import ROBOT_SET
from somrl.tasks import get_task


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--units", type=int, default=8)
    p.add_argument("--task", default="robot")
    p.add_argument("--flags", default="-std=c99 -Os")
    args = p.parse_args()
    cc, size = shutil.which("cc") or shutil.which("gcc"), shutil.which("size")
    if cc is None or size is None:
        raise SystemExit("needs a C compiler (cc or gcc) and binutils' size")
    task = get_task(args.task)
    version_line = subprocess.run([cc, "--version"], capture_output=True, text=True).stdout.splitlines()[0]
    print(f"{version_line}; {args.flags}; {args.units} units per input on {task.name}")
    print("| version | text (code) | bss (state) | total |\n|---|---|---|---|")
    for v in range(1, 7):
        with tempfile.TemporaryDirectory() as tmp:
            cfg = LearnerConfig(version=v, units=args.units, **ROBOT_SET)
            export_c(tmp, cfg, task.input_bounds, check_memory=False, thesis_versions=False)
            obj = Path(tmp) / "l.o"
            subprocess.run([cc, *args.flags.split(), "-c", "somrl_learner.c", "-o", str(obj)], cwd=tmp, check=True)
            text, data, bss = (int(x) for x in subprocess.run([size, str(obj)], capture_output=True, text=True)
                               .stdout.splitlines()[1].split()[:3])
        print(f"| {v} | {text:,} B | {bss + data:,} B | {text + data + bss:,} B |")


if __name__ == "__main__":
    main()
