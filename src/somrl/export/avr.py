"""The exported C learner (:func:`somrl.export.export_c`) built for an 8-bit AVR microcontroller and run on an
emulated one: avr-gcc's build, avr-size's flash and RAM, and simavr's cycle-exact chip.

An AVR's ``int`` has 16 bits, as the Handyboard's Interactive C has it (§5.2, App. B): an ``int16_t`` sum or
product there is computed in 16 bits where a host computes it in 32, so a learner that agrees with Python on the
host can still differ on the robot. :func:`run_on_chip` plays a trace of a Python run's inputs and trial ends
into the emulated chip and reads back every action, every trial's end weights, the cycles each call took and
the deepest the stack went (``simavr_driver.c``, a host program against libsimavr; ``avr_harness.c``, the
chip's program: the learner behind a mailbox in RAM, as a robot's program would call it from its sensors).

The toolchain is Debian's ``gcc-avr``, ``avr-libc``, ``binutils-avr``, ``simavr`` and ``libsimavr-dev``
(:data:`PACKAGES`); :func:`toolchain_missing` names what is missing.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from somrl.env import make_env
from somrl.export.c import export_c
from somrl.files import cache_dir, write_atomic

__all__ = ["MCUS", "PACKAGES", "CLOCK_HZ", "Chip", "chip", "toolchain_missing", "build", "ChipRun", "run_on_chip",
           "PythonRun", "python_run", "ChipFit", "measure_chip"]

HERE = Path(__file__).resolve().parent

PACKAGES = ("gcc-avr", "avr-libc", "binutils-avr", "simavr", "libsimavr-dev")
"""Debian's packages of the toolchain (``apt-get install gcc-avr avr-libc binutils-avr simavr libsimavr-dev``)."""

CLOCK_HZ = 16_000_000
"""The clock of an Arduino's AVR (Uno: ATmega328P, Mega: ATmega2560) and of an ATmega1284P board: 16 MHz."""


@dataclass(frozen=True)
class Chip:
    """An AVR's name (avr-gcc's ``-mmcu``), its flash and its RAM in bytes (the datasheets')."""

    name: str
    flash: int
    ram: int
    board: str


MCUS = {
    "atmega328p": Chip("atmega328p", 32 * 1024, 2 * 1024, "Arduino Uno (its bootloader keeps 0.5 KB of the flash)"),
    "atmega2560": Chip("atmega2560", 256 * 1024, 8 * 1024, "Arduino Mega 2560"),
    "atmega1284p": Chip("atmega1284p", 128 * 1024, 16 * 1024, "boards such as the Mighty 1284P"),
}
"""The chips somrl sizes and runs the learner on."""


def chip(name: str) -> Chip:
    """The chip of that name; an unknown one is a one-line refusal naming the known ones."""
    try:
        return MCUS[name.lower()]
    except (KeyError, AttributeError):
        raise ValueError(f"mcu: unknown chip {name!r}; known: {', '.join(MCUS)}") from None


def toolchain_missing(emulator: bool = True) -> str | None:
    """None when the AVR toolchain (and with ``emulator`` simavr's library) is installed, else a line naming
    what is missing and the packages to install."""
    missing = [tool for tool in ("avr-gcc", "avr-size", "avr-nm") if shutil.which(tool) is None]
    if emulator:
        if shutil.which("cc") is None and shutil.which("gcc") is None:
            missing.append("a C compiler (cc)")
        if not Path("/usr/include/simavr/sim_avr.h").exists() and not Path("/usr/local/include/simavr/sim_avr.h").exists():
            missing.append("simavr's headers and library")
    if not missing:
        return None
    return (f"the AVR toolchain is not installed ({', '.join(missing)} missing); on Debian: apt-get install "
            f"{' '.join(PACKAGES)}")


class TooLarge(ValueError):
    """The build does not fit the chip: the linker refused it."""


@dataclass(frozen=True)
class Build:
    """An AVR build of the learner: its ELF file and its sizes (avr-size): ``flash`` (.text and .data),
    ``data`` (.data and .bss: the RAM the program's variables take, before the stack)."""

    elf: Path
    chip: Chip
    flash: int
    data: int


def build(directory, config, bounds, mcu: str = "atmega1284p", thesis_versions: bool = False,
          board: bool = False) -> Build:
    """Export ``config`` on ``bounds`` as C (:func:`somrl.export.export_c`, the memory check left to the chip),
    add the harness (``avr_harness.c``: the emulator's mailbox, or with ``board`` a board's A/D inputs, steering
    pin, goal bumper and serial port), and build it for ``mcu`` with avr-gcc (``-Os``, C99, ``-Wall -Wextra
    -Wconversion -Werror``)."""
    target = chip(mcu)
    missing = toolchain_missing(emulator=False)
    if missing:
        raise ValueError(f"toolchain: {missing}")
    directory = Path(directory)
    export_c(directory, config, bounds, check_memory=False, thesis_versions=thesis_versions)
    shutil.copyfile(HERE / "avr_harness.c", directory / "avr_harness.c")
    elf = directory / f"somrl-{target.name}.elf"
    out = subprocess.run(["avr-gcc", f"-mmcu={target.name}", f"-DF_CPU={CLOCK_HZ}UL", *(["-DSOMRL_BOARD"] if board else []),
                          "-Os", "-std=c99", "-Wall",
                          "-Wextra", "-Wconversion", "-Werror", "-o", str(elf), "avr_harness.c", "somrl_learner.c"],
                         cwd=directory, capture_output=True, text=True)
    if out.returncode != 0:
        if "is not within region" in out.stderr:
            raise TooLarge(f"the learner does not fit the {target.name}'s memory (the linker's refusal)")
        raise RuntimeError(f"avr-gcc for {target.name} failed: {out.stderr.strip()[-2000:]}")
    sections = _sections(elf)
    return Build(elf, target, sections.get(".text", 0) + sections.get(".data", 0),
                 sections.get(".data", 0) + sections.get(".bss", 0))


def _sections(elf: Path) -> dict[str, int]:
    out = subprocess.run(["avr-size", "-A", str(elf)], capture_output=True, text=True, check=True).stdout
    sizes = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            sizes[parts[0]] = int(parts[1])
    return sizes


def _symbols(elf: Path) -> dict[str, int]:
    """Data-space addresses of the ELF's symbols (avr-nm's, less the 0x800000 the AVR tools add to RAM)."""
    out = subprocess.run(["avr-nm", str(elf)], capture_output=True, text=True, check=True).stdout
    symbols = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 3:
            symbols[parts[2]] = int(parts[0], 16) & 0xFFFF
    return symbols


def _driver() -> Path:
    """The host driver, compiled once per user into the cache (against this machine's libsimavr)."""
    cache = cache_dir()
    source = HERE / "simavr_driver.c"
    exe = cache / f"somrl_simavr-{int(source.stat().st_mtime)}"
    if exe.exists():
        return exe
    cache.mkdir(parents=True, exist_ok=True)
    cc = shutil.which("cc") or shutil.which("gcc")
    with tempfile.TemporaryDirectory(dir=cache) as tmp:
        built = Path(tmp) / "somrl_simavr"
        out = subprocess.run([cc, "-O2", "-o", str(built), str(source), "-lsimavr"], capture_output=True, text=True)
        if out.returncode != 0:
            raise RuntimeError(f"the simavr driver did not build: {out.stderr.strip()[-2000:]}")
        os.replace(built, exe)
    return exe


@dataclass
class ChipRun:
    """What the emulated chip answered: each step's action and cycles, each trial end's cycles and weights,
    and the deepest the stack went (bytes)."""

    actions: np.ndarray
    act_cycles: np.ndarray
    end_cycles: np.ndarray
    out_w: list[np.ndarray]
    in_w: list[np.ndarray]
    baseline: list[np.ndarray]
    stack: int


def run_on_chip(b: Build, trace: str, timeout: float = 600.0) -> ChipRun:
    """Play ``trace`` (``simavr_driver.c``'s lines: the initial weights, each step's inputs, each trial's end)
    into the emulated chip of ``b``, clocked at :data:`CLOCK_HZ`."""
    sym = _symbols(b.elf)
    need = ("mail_ready", "mail_cmd", "mail_x", "mail_action", "mail_success", "mail_measure", "somrl_out_w", "somrl_in_w",
            "somrl_baseline", "_end")
    missing = [n for n in need if n not in sym]
    if missing:
        raise RuntimeError(f"{b.elf}: no symbol {', '.join(missing)}")
    header = (b.elf.parent / "somrl_learner.h").read_text()
    defines = {ln.split()[1]: ln.split()[2] for ln in header.splitlines() if ln.startswith("#define SOMRL_")
               and len(ln.split()) >= 3}
    n_out = int(defines["SOMRL_N_UNITS"])
    n_in = int(defines["SOMRL_IN_ROWS"]) * int(defines["SOMRL_IN_COLS"])
    n_base = int(defines["SOMRL_CRITIC_WORDS"])
    addresses = ",".join(str(v) for v in (*(sym[n] for n in need), n_out, n_in, n_base))
    done = subprocess.run([str(_driver()), str(b.elf), b.chip.name, str(CLOCK_HZ), addresses], input=trace,
                          capture_output=True, text=True, timeout=timeout)
    if done.returncode != 0:
        raise RuntimeError(f"simavr: {done.stderr.strip()[-500:]}")
    actions, act_cycles, end_cycles, outs, ins, bases, stack = [], [], [], [], [], [], 0
    for line in done.stdout.splitlines():
        kind, _, rest = line.partition(" ")
        if kind not in ("a", "e", "w", "i", "b", "s"):  # simavr's own messages (its loader's)
            continue
        values = [int(v) for v in rest.split()]
        if kind == "a":
            actions.append(values[0])
            act_cycles.append(values[1])
        elif kind == "e":
            end_cycles.append(values[0])
        elif kind == "w":
            outs.append(np.array(values, dtype=np.int64))
        elif kind == "i":
            ins.append(np.array(values, dtype=np.int64))
        elif kind == "b":
            bases.append(np.array(values, dtype=np.int64))
        elif kind == "s":
            stack = values[0]
    return ChipRun(np.array(actions), np.array(act_cycles), np.array(end_cycles), outs, ins, bases, stack)


def write_trace(path, lines: list[str]) -> None:
    """A trace for :func:`run_on_chip`, written atomically (to look at, or to replay by hand)."""
    write_atomic(path, ("\n".join(lines) + "\n").encode())


@dataclass(frozen=True)
class ChipFit:
    """The learner built for a chip and run on it: flash and RAM (the program's data, and with the stack the
    deepest it went in the run), against the chip's; the cycles of a step and of a trial's end (mean and most)."""

    chip: Chip
    flash: int
    data: int
    stack: int | None
    act_cycles: tuple[float, int] | None
    end_cycles: tuple[float, int] | None

    @property
    def ram(self) -> int:
        return self.data + (self.stack or 0)

    @property
    def fits(self) -> bool:
        return self.flash <= self.chip.flash and self.ram <= self.chip.ram

    def shortfall(self) -> str:
        """By how much it does not fit (empty when it fits)."""
        over = []
        if self.ram > self.chip.ram:
            over.append(f"RAM by {self.ram - self.chip.ram:,} B ({self.ram:,} of {self.chip.ram:,} B)")
        if self.flash > self.chip.flash:
            over.append(f"flash by {self.flash - self.chip.flash:,} B ({self.flash:,} of {self.chip.flash:,} B)")
        return " and ".join(over)

    def rate_hz(self) -> float | None:
        """Steps per second the chip sustains at :data:`CLOCK_HZ`, at the longest step."""
        return None if self.act_cycles is None else CLOCK_HZ / self.act_cycles[1]

    def to_dict(self) -> dict:
        return {"mcu": self.chip.name, "flash": self.flash, "flash_limit": self.chip.flash, "data": self.data,
                "stack": self.stack, "ram": self.ram, "ram_limit": self.chip.ram, "fits": self.fits,
                "act_cycles_mean": None if self.act_cycles is None else self.act_cycles[0],
                "act_cycles_max": None if self.act_cycles is None else self.act_cycles[1],
                "end_trial_cycles_mean": None if self.end_cycles is None else self.end_cycles[0],
                "end_trial_cycles_max": None if self.end_cycles is None else self.end_cycles[1],
                "clock_hz": CLOCK_HZ, "steps_per_second_at_the_longest_step": self.rate_hz()}


@dataclass
class PythonRun:
    """The Python 16-bit build's run on a task, as the chip is to replay it: the trace (:func:`run_on_chip`'s
    lines: the initial weights, each step's inputs in A/D counts, each trial's end), each step's action, and
    each trial's end output weights, input weights and critic words."""

    trace: str
    actions: np.ndarray
    out_w: list[np.ndarray]
    in_w: list[np.ndarray]
    baseline: list[np.ndarray]


def python_run(config, task, trials: int, seed: int = 0, env_seed: int = 1) -> PythonRun:
    """``trials`` trials of the Python 16-bit build of ``config`` on ``task`` (the learner seeded with ``seed``,
    the starts with ``env_seed``), recorded for the chip (:class:`PythonRun`)."""
    from somrl.learner import Agent

    agent = Agent(config=config, bounds=task.input_bounds, seed=seed)
    s = agent.system
    scale = config.kernel_params(task.n_inputs).input_scale
    lines = ["w " + " ".join(map(str, s.out_w.tolist())), "i " + " ".join(map(str, s.in_w.ravel().tolist()))]
    actions, out_w, in_w, baseline = [], [], [], []
    env = make_env(task)
    obs, _ = env.reset(seed=env_seed)
    for _ in range(trials):
        while True:
            x = np.asarray(obs, dtype=np.float64)
            lines.append("a " + " ".join(map(str, np.floor(x * scale).astype(np.int64).tolist())))  # the A/D's reading
            a = agent.act(x)
            actions.append(a)
            obs, _, terminated, truncated, info = env.step(a)
            if terminated or truncated:
                break
        ok, measure = bool(info["is_success"]), int(np.floor(info["measure"]))  # a whole number, as on the robot
        agent.end_trial(ok, measure)
        lines.append(f"e {int(ok)} {measure}")
        out_w.append(s.out_w.copy())
        in_w.append(s.in_w.ravel().copy())
        baseline.append(s.baseline.copy())
        obs, _ = env.reset()
    return PythonRun("\n".join(lines) + "\n", np.array(actions), out_w, in_w, baseline)


def measure_chip(config, task, mcu: str, trials: int = 10, seed: int = 0) -> ChipFit:
    """Build ``config`` for ``mcu`` and, where simavr is installed, run ``trials`` trials of the Python 16-bit
    build's trace on ``task`` in it (a sample for the stack's depth and the cycles; the whole run's are the
    tests' and docs/robot.md's). Needs the AVR toolchain (:func:`toolchain_missing`)."""
    target = chip(mcu)
    with tempfile.TemporaryDirectory(prefix="somrl-avr-") as tmp:
        try:
            b = build(tmp, config, task.input_bounds, target.name, thesis_versions=False)
        except TooLarge:  # the linker refuses data beyond the chip's RAM: sized on the largest chip instead
            larger = max(MCUS.values(), key=lambda c: c.ram)
            b = build(tmp, config, task.input_bounds, larger.name, thesis_versions=False)
            return ChipFit(target, b.flash, b.data, None, None, None)
        if toolchain_missing(emulator=True) is not None or b.data > target.ram:
            return ChipFit(target, b.flash, b.data, None, None, None)
        run = run_on_chip(b, python_run(config, task, trials, seed, seed + 1).trace)
    return ChipFit(target, b.flash, b.data, run.stack, (float(run.act_cycles.mean()), int(run.act_cycles.max())),
                   (float(run.end_cycles.mean()), int(run.end_cycles.max())))
