"""The exported learner on an emulated 16-bit-int AVR (simavr): every action and every trial's end weights equal
to the Python 16-bit build's, on the robot task's 150 trials; the chip's sizes and cycles."""

import numpy as np
import pytest

from somrl.export import avr
from somrl.learner import LearnerConfig
from somrl.learner.presets import ROBOT_SET
from somrl.tasks import TASKS

MISSING = avr.toolchain_missing()
needs_toolchain = pytest.mark.skipif(MISSING is not None, reason=MISSING or "")


CASES = ([(v, {}) for v in range(1, 7)] + [(v, {"overflow": "wrap"}) for v in range(1, 7)]
         + [(6, {"critic": "relative", "critic_trials": 3})])


@needs_toolchain
@pytest.mark.parametrize("version, extra", CASES, ids=[f"v{v}-{'-'.join(f'{k}={x}' for k, x in e.items()) or 'robot'}"
                                                     for v, e in CASES])
def test_the_chip_acts_and_learns_as_the_python_16_bit_build(tmp_path, version, extra):
    task = TASKS["robot"]
    cfg = LearnerConfig(version=version, units=8, **(ROBOT_SET | extra))
    py = avr.python_run(cfg, task, task.trials, seed=3, env_seed=5)
    trace, actions, out_w, in_w, baseline = py.trace, py.actions, py.out_w, py.in_w, py.baseline
    b = avr.build(tmp_path, cfg, task.input_bounds, "atmega1284p")
    run = avr.run_on_chip(b, trace)
    np.testing.assert_array_equal(run.actions, actions)
    assert len(run.out_w) == task.trials == 150
    for k in range(task.trials):
        np.testing.assert_array_equal(run.out_w[k], out_w[k], err_msg=f"trial {k}: output weights")
        np.testing.assert_array_equal(run.in_w[k], in_w[k], err_msg=f"trial {k}: input weights")
        np.testing.assert_array_equal(run.baseline[k][:baseline[k].size], baseline[k], err_msg=f"trial {k}: baseline")
    assert run.act_cycles.min() > 0 and run.end_cycles.min() > 0 and run.stack > 0


@needs_toolchain
@pytest.mark.parametrize("mcu", ["atmega328p", "atmega2560", "atmega1284p"])
def test_memory_mcu_gives_the_chips_flash_ram_and_cycles(mcu, capsys):
    from somrl.cli import main

    assert main(["memory", "--learner-version", "6", "--units", "8", "--task", "robot", "--mcu", mcu, "--json"]) == 0
    import json

    c = json.loads(capsys.readouterr().out)["chip"]
    assert c["mcu"] == mcu and c["fits"] and 0 < c["flash"] < c["flash_limit"] and c["ram"] == c["data"] + c["stack"]
    assert 1000 < c["data"] < 2048 and 0 < c["stack"] < 200  # the learner's arrays, the harness's mailbox
    assert c["act_cycles_max"] >= c["act_cycles_mean"] > 0 and c["end_trial_cycles_max"] > c["act_cycles_max"]
    assert main(["memory", "--learner-version", "6", "--units", "8", "--task", "robot", "--mcu", mcu]) == 0
    assert f"on the {mcu} (" in capsys.readouterr().out


@needs_toolchain
def test_a_build_that_does_not_fit_says_by_how_much(capsys):
    from somrl.cli import main

    assert main(["memory", "--learner-version", "6", "--units", "10", "--task", "robot", "--mcu", "atmega328p"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("somrl: error: mcu: version 6 at 10 units does not fit the atmega328p: RAM by ")
    assert "\n" not in err


def test_memory_mcu_bad_input_is_one_line_exit_2(capsys, monkeypatch):
    from somrl.cli import main

    assert main(["memory", "--mcu", "atmega8"]) == 2
    assert capsys.readouterr().err.strip() == ("somrl: error: mcu: unknown chip 'atmega8'; known: atmega328p, "
                                               "atmega2560, atmega1284p")
    monkeypatch.setattr(avr, "toolchain_missing", lambda emulator=True: "the AVR toolchain is not installed (avr-gcc "
                        "missing); on Debian: apt-get install gcc-avr avr-libc binutils-avr simavr libsimavr-dev")
    assert main(["memory", "--mcu", "atmega328p"]) == 2
    assert "apt-get install gcc-avr" in capsys.readouterr().err


def test_a_missing_toolchain_is_named_with_its_packages(monkeypatch):
    import shutil

    monkeypatch.setattr(shutil, "which", lambda name: None)
    said = avr.toolchain_missing()
    assert said.startswith("the AVR toolchain is not installed (avr-gcc, avr-size, avr-nm")
    assert said.endswith("apt-get install gcc-avr avr-libc binutils-avr simavr libsimavr-dev")


@needs_toolchain
@pytest.mark.parametrize("mcu", ["atmega328p", "atmega2560", "atmega1284p"])
def test_the_boards_program_builds_without_a_warning(tmp_path, mcu):
    """docs/robot.md's program for a board (the A/D inputs, the steering pin, the bumper, the serial port) builds
    for each chip with -Wall -Wextra -Wconversion -Werror, and fits the Uno."""
    task = TASKS["robot"]
    cfg = LearnerConfig(version=6, units=8, **ROBOT_SET)
    b = avr.build(tmp_path, cfg, task.input_bounds, mcu, board=True)
    assert b.flash < avr.MCUS["atmega328p"].flash and b.data < avr.MCUS["atmega328p"].ram
