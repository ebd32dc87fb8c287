"""The exported learner on an emulated AVR: its flash, RAM and cycles per step and per trial's end, for each
version and size, on the robot task's 150 trials (the Python 16-bit build's trace, replayed in simavr).

    python benchmarks/avr_cycles.py [--units 4 6 8 10] [--mcu atmega1284p]     # about 3 min on 2 cores

Prints a markdown table (docs/robot.md has it): flash and RAM (the program's data and the stack's deepest) of
the build for ``--mcu``, whether it fits an ATmega328P (Arduino Uno: 2 KB of RAM, 32 KB of flash), the mean and
the longest step and trial's end in cycles, and the steps a second a 16 MHz chip sustains at the longest step.
Needs Debian's gcc-avr, avr-libc, binutils-avr, simavr and libsimavr-dev.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path


def one(job):
    version, units, mcu = job
    from somrl.export import avr
    from somrl.learner import LearnerConfig
    from somrl.learner.presets import ROBOT_SET
    from somrl.tasks import TASKS
    task = TASKS["robot"]
    cfg = LearnerConfig(version=version, units=units, **ROBOT_SET)
    py = avr.python_run(cfg, task, task.trials, seed=3, env_seed=5)  # the tests' run
    trace, actions, out_w = py.trace, py.actions, py.out_w
    with tempfile.TemporaryDirectory() as tmp:
        b = avr.build(tmp, cfg, task.input_bounds, mcu)
        run = avr.run_on_chip(b, trace)
        uno = avr.MCUS["atmega328p"]
        ram = b.data + run.stack
        try:
            small = avr.build(Path(tmp) / "uno", cfg, task.input_bounds, "atmega328p")
            fits = small.flash <= uno.flash and small.data + run.stack <= uno.ram
        except avr.TooLarge:
            fits = False
    same = bool((run.actions == actions).all() and all((a == b).all() for a, b in zip(run.out_w, out_w)))
    return (version, units, b.flash, ram, b.data, run.stack, fits, run.act_cycles.mean(), run.act_cycles.max(),
            run.end_cycles.mean(), run.end_cycles.max(), same)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--units", type=int, nargs="+", default=[4, 6, 8, 10])
    ap.add_argument("--versions", type=int, nargs="+", default=[1, 2, 3, 4, 5, 6])
    ap.add_argument("--mcu", default="atmega1284p")
    args = ap.parse_args()
    from somrl.export import avr

    missing = avr.toolchain_missing()
    if missing:
        sys.exit(f"avr_cycles: {missing}")
    start = time.perf_counter()
    jobs = [(v, u, args.mcu) for v in args.versions for u in args.units]
    with ProcessPoolExecutor(2) as pool:
        rows = list(pool.map(one, jobs))
    hz = avr.CLOCK_HZ
    print(f"robot task, 150 trials, the ROBOT_SET 16-bit build on an emulated {args.mcu} at {hz / 1e6:g} MHz (simavr)\n")
    print("| version | units | flash B | RAM B (data + stack) | fits an ATmega328P | step, cycles: mean / longest | "
          "steps/s at the longest | trial's end, cycles: mean / longest | longest trial's end | equal to Python |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for v, u, flash, ram, data, stack, fits, am, ax, em, ex, same in rows:
        print(f"| {v} | {u} | {flash:,} | {ram:,} ({data:,} + {stack}) | {'yes' if fits else 'no'} | {am:,.0f} / {ax:,} | "
              f"{hz / ax:,.0f} | {em:,.0f} / {ex:,} | {1e3 * ex / hz:,.1f} ms | {'yes' if same else 'NO'} |")
    print(f"\n{len(rows)} builds in {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
