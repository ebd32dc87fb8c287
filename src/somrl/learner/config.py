"""The learning system's configuration: every parameter, with its thesis source.

The six versions of Table 5.1 are two switches on one system::

                       individual    cooperative      (response learning, §4.1.3 / §4.3)
    fixed   (§4.1.1)       1              2
    direct  (§4.2.1)       3              4
    indexed (§4.2.3)       5              6

Parameters the thesis does not state are marked **ours**. Their defaults are the point a joint
search of every open parameter and reading chose against Tables 5.2-5.3 on the tasks' current
readings (``somrl calibrate``, search space somrl-space-4; docs/calibration.md): float arithmetic,
saturation 16.06 x the base eligibility, initial output weights within +-0.375 x base, L = 212,
W(1) = 6 falling linearly to 0 at trial 163, the staircase schedule, a firing every step,
sign(0) = +1, random SOMs. The numbers are whole (base 1000) so that ``arithmetic="integer"``
accepts them as they are; float results depend only on the ratios.

Which default is calibrated to what: every default is fitted on the one-trailer tasks
(``small-angles``, ``large-angles``; Tables 5.2-5.3); the two-trailer task has its own set on top
(:data:`somrl.tasks.truck.TWO_TRAILER_SET`), and the robot build its own fields (:data:`somrl.learner.presets.ROBOT_SET`). Four defaults
carry the truck's scale: L (``half_life``) and ``log_length`` are in its steps (a trial lasts about
330), and ``som_width_trials`` and ``coop_trials`` in its trials (runs of 500). A user's Gymnasium
environment gets its own from what it gives (:mod:`somrl.learner.env_defaults`: a probe of its episodes and
one rule). On another plant start from :func:`somrl.learner.presets.plant_scale`, which rescales those four to
the plant's trial and run lengths; the
cart-poles bring their own set (``task.learner_set``: :data:`somrl.tasks.cart_pole.POLE_SET`, L = 2
steps, with the thesis's critic), which :func:`somrl.learner.presets.configure` applies.
Rigs with two trailers get a second calibrated set on top (:data:`somrl.tasks.truck.TWO_TRAILER_SET`, the two-trailer
task's ``learner_set``, through :func:`somrl.learner.presets.configure`): the 16-bit integer build, which a study of Table 5.4
preferred.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar, Literal, get_args

from somrl.codes import (
    BASELINE_CODES,
    CRITIC_CODES,
    SIGN_ZERO_CODES,
    SOM_UPDATE_CODES,
    word_range,
)
from somrl.fields import check_choice, check_integer, check_number, describe_fields, is_number
from somrl.method import Method
from somrl.thesis import (  # Table 5.1, written once
    DIRECT,
    FIXED,
    INDEXED,
    PARTITIONS,
    RESPONSES,
    VERSIONS,
    thesis_values,
)

if TYPE_CHECKING:  # NumPy is imported where the kernel packing needs it, so that the CLI's help starts without it
    import numpy as np

    from somrl.learner.packing import KernelParams


__all__ = ["LearnerConfig", "PARTITIONS", "FIXED", "DIRECT", "INDEXED", "word_range", "checked_overrides", "best_units",
           "CRITIC_SETTINGS"]



# The readings' choices, written once: the field annotations, the validation below and the
# calibration space (somrl.calibrate.space) all take them from here.
Arithmetic = Literal["float", "integer"]
Overflow = Literal["saturate", "wrap"]
Decay = Literal["half-life", "exact"]
FireOn = Literal["every-step", "entry"]
SignZero = Literal["negative", "zero", "positive"]
WidthShape = Literal["linear", "exponential"]
SomInit = Literal["random", "grid"]
SomUpdate = Literal["joint", "alpha-first", "gamma-first"]
Schedule = Literal["staircase", "smooth"]
BoxDecoder = Literal["grid", "task"]
Critic = Literal["task", "relative", "measure"]
Baseline = Literal["mean", "exponential"]
Signal = Literal["binary", "graded"]
ARITHMETICS, OVERFLOWS, DECAYS, FIRE_ONS = get_args(Arithmetic), get_args(Overflow), get_args(Decay), get_args(FireOn)
SIGN_ZERO, WIDTH_SHAPES, SOM_INITS = get_args(SignZero), get_args(WidthShape), get_args(SomInit)
SOM_UPDATES, SCHEDULES, BOX_DECODERS = get_args(SomUpdate), get_args(Schedule), get_args(BoxDecoder)
CRITICS, BASELINES, SIGNALS = get_args(Critic), get_args(Baseline), get_args(Signal)
CRITIC_FIELDS = ("critic_baseline", "critic_trials", "critic_half_life", "critic_signal", "critic_scale")
"""The parameters of the critics that keep a baseline (``"relative"``, ``"measure"``): stored (``to_dict``)
only with one of them."""
WORD_SIZES = (16, 32)
assert set(SIGN_ZERO) == set(SIGN_ZERO_CODES) and set(SOM_UPDATES) == set(SOM_UPDATE_CODES)
assert set(CRITICS) == set(CRITIC_CODES) and set(BASELINES) == set(BASELINE_CODES)


def checked_overrides(fields: dict | None) -> dict:
    """Config fields to set on top of a chosen version and size: ``version`` and ``units`` are
    not among them (a command chooses those with its own options, and two values for one field
    must not be resolved silently)."""
    fields = dict(fields or {})
    chosen = ("version", "units")
    allowed = [f.name for f in dataclasses.fields(LearnerConfig) if f.name not in chosen]
    unknown = sorted(set(fields) - set(allowed) - set(chosen))
    if unknown:
        raise ValueError(f"set: unknown field(s) {unknown}; allowed: {', '.join(allowed)}")
    clash = sorted(set(fields) & set(chosen))
    if clash:
        raise ValueError(f"set: {' and '.join(clash)} cannot be overridden; they are chosen as "
                         f"the version and the size")
    return fields


def _int(name: str, value, lo: int, allowed: str) -> None:
    check_integer(name, value, allowed, lo=lo, plain=True)


def _pos(name: str, value, allowed: str = "a finite number > 0") -> None:
    check_number(name, value, allowed, lo=0, lo_open=True, plain=True)


def _choice(name: str, value, allowed: tuple) -> None:
    check_choice(name, value, allowed)


def _whole(name: str, value, hi: int, why: str) -> int:
    """An integer-system quantity: a whole number in [1, hi]."""
    if not is_number(value, plain=True) or int(value) != value:
        raise ValueError(f"{name}: must be a whole number with arithmetic='integer', got {value!r}")
    if not 1 <= value <= hi:
        raise ValueError(f"{name}: must lie in 1-{hi} ({why}), got {value!r}")
    return int(value)


def best_units(task, version: int) -> int:
    """The units per input where Tables 5.2-5.4 give ``version`` its best ultimate success rate on
    the task's case (the smallest such size; the task's own size, ``task.default_units``, for a task
    outside the tables): the size a version enters a comparison with, as published."""

    rates = {u: r for (c, u, v), r in thesis_values().items() if c == task.case and v == version}
    return task.default_units if not rates else max(sorted(rates), key=lambda u: rates[u])


CRITIC_SETTINGS = {"task-critic": "task", "relative-critic": "relative"}
"""The comparison's critic settings of Hougen's versions and the ``LearnerConfig.critic`` each sets."""


@dataclass(frozen=True)
class LearnerConfig(Method):
    """Every parameter of the learning system: Hougen's method (:class:`somrl.method.Method`).

    Attributes
    ----------
    version:
        1-6, Table 5.1 (see the module docstring). Partitioning = ``("fixed", "direct",
        "indexed")[(version - 1) // 2]``; cooperative response learning for even versions.
    units:
        eta, units per input dimension (§5.1: 2-10). The output network has eta**d units;
        a direct SOM has eta**d units, the indexed SOMs d maps of eta units.
    arithmetic:
        ``"float"`` (float64) or ``"integer"``: "all learning-system calculations are carried out
        using integer values" (§4, second paragraph; §4.1.3, §6.3.3). In integer systems every
        quantity is an integer and every division truncates toward zero (C semantics):
        inputs (quantised, ``input_resolution``), SOM weights (in input units), eligibilities,
        output weights; eq 6.2 is a right shift, eq 6.3, eq 4.3 (e divided by 1 + (T-1) div 10),
        eq 4.10 (beta as the divisor 2 + (T-1) div 10) and eq 4.6 (``som_update``) use integer
        division. The rules are the same code for both (:mod:`somrl.arithmetic`).
    input_resolution:
        **Ours** (integer systems only). Input units per degree: an input angle x reads as
        ``floor(x_deg * input_resolution)``, as an A/D converter reports it. The robot's 8-bit
        converter over a 180 deg arc gives 256/180 = 1.42 units per degree (Appendix B).
    word_size:
        **Ours** (integer systems only). Bits of the stored words (inputs, SOM weights,
        eligibilities, output weights): 32 (default) or 16 (the Handyboard's ``int``, §6.3.3).
        Products inside a rule are 64-bit. A configuration whose inputs, saturation or initial
        weights do not fit a word is refused.
    overflow:
        **Ours** (integer systems only). What an output weight does at the end of its word (eq 4.3
        lets rewarded weights grow; the saturating trace guards only the eligibility, §4.1.3):
        ``"saturate"`` (default): it stays at the word's limit, so nothing overflows;
        ``"wrap"``: two's-complement wrap-around, as the original C code would have done (a
        reproduction reading: the weight's sign, hence the action, flips).
    base_eligibility:
        **Ours.** Eligibility added when an output unit fires (§4.1.3 "base eligibility value").
        A whole number for integer systems (it sets the eligibility's resolution).
    saturation:
        **Ours.** Cap of the saturating trace (§4.1.3 "saturation value"), >= base.
    half_life:
        **Ours.** L, steps for the eligibility to fall by half (§6.3.3). Integer, as eq 6.3
        takes ``n mod L``.
    decay:
        ``"half-life"``: the thesis's lazy approximation, eq 6.2-6.3 (only the firing unit is
        touched per step); ``"exact"``: the exponential decay 2**(-n/L) it approximates
        (truncated to an integer in integer systems).
    fire_on:
        When a firing adds eligibility (the text says a unit fires when "selected by the
        winning unit"; it does not say whether staying in a region fires again):
        ``"every-step"`` (default, **ours**): each step the unit is selected;
        ``"entry"``: only on the step the selection moves to it from another unit.
    output_init:
        **Ours.** Initial output weights are uniform on [-output_init, output_init] (§4.1.3 "a
        random value"); integer systems draw each whole number of that range equally often.
    sign_zero:
        sign(0) in eq 4.3, where the text is silent: ``"negative"``: sign(0) = -1, so a
        zero weight (which acts "left", §4.1.3) learns as a negative one; ``"zero"``: the literal
        sign(0) = 0, so a weight that is exactly 0 stays 0 under eq 4.3 and only eq 4.10 moves it
        (exact zeros are rare in float systems and common in integer ones); ``"positive"``:
        sign(0) = +1 (default, the calibration's choice), as C code written ``w >= 0 ? ... : ...``
        would have it (a zero weight acts left but learns as a positive one).
    som_width_start:
        **Ours.** W(1), the SOM neighbourhood width on trial 1 (eq 4.5); ``None``: 2(eta - 1),
        the whole map (the largest width the text names, §4.2).
    som_width_trials:
        **Ours.** W(T) falls from ``som_width_start`` at T = 1 to 0 at T = ``som_width_trials``
        and stays 0 ("starts large and subsequently decreasing", §4.2); the neighbourhood holds
        the units within floor(W(T)/2) in lattice distance.
    som_width_shape:
        **Ours.** ``"linear"`` (default): W(T) = W(1) (1 - (T-1)/(som_width_trials-1));
        ``"exponential"``: W(T) = W(1) 2^(-5 (T-1)/(som_width_trials-1)) (W(1)/32 at the end), then 0.
    som_init:
        ``"random"`` (default): SOM weights uniformly random within the input bounds (Figure 4.9);
        ``"grid"``: the fixed partition's region centres (an ordered start, for comparison).
    som_update:
        **Ours** (integer systems only; the forms agree for floats). The order of the integer
        operations of eq 4.6's step alpha(T) gamma(t_final) (x - v) = 2 (x - v) / (T t_final):
        ``"joint"`` (default) ``2(x - v) div (T t_final)``; ``"alpha-first"``
        ``2((x - v) div T) div t_final``; ``"gamma-first"`` ``2((x - v) div t_final) div T``.
        (``(2(x - v) div t_final) div T`` is the joint form exactly: nested truncating divisions
        compose.) In integers a unit stops moving once the divisor exceeds 2|x - v|: the maps
        freeze after a number of trials set by ``input_resolution``.
    coop_width:
        Neighbourhood width of cooperative response learning, 2 (§4.3.1).
    coop_trials:
        Cooperation runs for trials T <= coop_trials, 250 (§4.3.1, §6.2.9), width 0 after.
    schedule:
        Float systems: ``"staircase"`` (default): sigma and beta with (T-1) div 10, the integer
        implementation of §4.1.3 ("dividing e by 1 for the first 10 trials, by 2 for the second
        10, ..."); ``"smooth"``: sigma(T) = 1/(1 + (T-1)/10) (eq 4.4), beta(T) = 1/(2 + (T-1)/10)
        (eq 4.11). Integer systems are the staircase by construction.
    log_length:
        States logged per trial for partition learning, 1000 (§6.2). Longer trials replay
        their first ``log_length`` states; gamma still uses the trial's length (eq 4.8).
    log_every:
        Log every ``log_every``-th state of a trial, its 1st, (1 + log_every)-th, ...: 1 in
        simulation; 5 on the robot, whose log "contained only a subsample of the inputs, saving
        only every fifth state, and was therefore only one-fifth as long" (§6.2; there
        ``log_length`` = 200).
    boxes:
        The fixed partition's boxes (versions 1 and 2; **ours**, for tasks beyond the thesis):
        ``"grid"`` (default), ``units`` equal intervals of each input's bounds (§4.1.1);
        ``"task"``, the task's own thresholds (``task.box_table``: the cart-pole's 162 boxes of
        Barto, Sutton & Anderson, 1983), read as the peers' ``boxes="task"`` read them
        (:func:`somrl.partition.boxes.threshold_region`: a point on a threshold is in the lower
        box). The lattice then has ``counts[i] + 1`` units along input i (3 x 3 x 6 x 3), over
        which cooperation's neighbourhoods (eq 4.5) are taken; ``units`` is unused.

    critic:
        Where eq 4.3's feedback f comes from. ``"task"`` (default, the thesis's rule): f = +1 when the
        task signals success and -1 on failure (§4.1.3), and f' of eq 4.6 is 1 on failure (§4.2.1).
        ``"relative"`` (**ours**): f = +1 when the trial succeeded *or* did better than a baseline of
        the recent trials, -1 otherwise, so that a task whose early trials all fail (a pole to
        balance) still tells good trials from bad ones; f' = 1 when f < 0. "Better" is the task's
        *measure* of a trial (``Task.measure``: a survival task's length in steps, the truck's
        nearness to the goal at the trial's end; through :meth:`somrl.Agent.end_trial`, whatever the
        caller passes, the episode's return by default). The signal stays one number at trial end;
        the critic keeps one number (an exponential baseline) or K (a mean). Sources: the thesis
        names critics "that provide more gradations" than success or failure (§2.1.3); BOXES
        compares each box's life-times with the global average (D. Michie and R. A. Chambers, 1968);
        REINFORCE subtracts a baseline of recent returns from the return (R. J. Williams, 1992).
        The first trial has no baseline: its f is the task's, and the baseline starts at its
        measure. A tie with the baseline is not better (f = -1; 0 with the graded signal).
        ``"measure"`` (**ours**): the relative critic without its success clause, f = +1 only when
        the trial's measure beats the baseline, a success included. On a goal task whose measure is
        the return (a goal reached in fewer steps returns more), once every trial reaches the goal
        ``"relative"`` says +1 to all of them and the policy freezes wherever it first got there;
        ``"measure"`` keeps telling a sooner arrival from a later one, as REINFORCE's baseline does
        (Williams, 1992). The baseline fields below are shared by both.
    critic_baseline:
        **Ours** (``critic="relative"`` or ``"measure"``). ``"mean"``: the mean of the last ``critic_trials`` measures
        (of all trials so far while there are fewer); ``"exponential"``: b <- b + (m - b)/D after
        each trial, D = 1/(1 - 2^(-1/H)), H = ``critic_half_life`` trials (a measure's weight halves
        every H trials; integer systems round D to a whole number >= 1). Each trial is compared
        with the baseline of the trials before it, then joins it.
    critic_trials:
        **Ours.** K, the trials the mean baseline averages (10).
    critic_half_life:
        **Ours.** H, the exponential baseline's half-life in trials (10).
    critic_signal:
        **Ours.** ``"binary"`` (default): f = +1 or -1, as eq 4.3 has it; ``"graded"``: f =
        clip((m - b)/``critic_scale``, -1, 1) for a trial without success (+1 with one), so that a
        trial a little better than the baseline moves the weights a little.
    critic_scale:
        **Ours.** The graded signal's scale, in the measure's units (steps, inches): a trial that
        beats the baseline by ``critic_scale`` or more gets f = +1 (a whole number in integer
        systems).

    Integer systems (``arithmetic="integer"``) read a trial's measure as a whole number,
    ``floor(measure)``, clamped to the word, and keep the baseline in words: the mean's K measures,
    compared exactly (a trial is better when K m > the sum of the K), or the exponential's one
    word, b + (m - b) div D.

    Fixed readings, not parameters: alpha(T) = 1/T (eq 4.7); gamma = min(1, 2/t_final) (eq 4.8,
    with the text's 0 <= gamma <= 1); with the task's critic f' = 1 on failure, 0 on success (§4.2.1),
    so a successful trial leaves the partition unchanged, and f = +1/-1 (eq 4.3); the SOM weights start uniformly
    random within the input bounds (Figure 4.9); eq 4.10 updates all units at once from the
    weights after eq 4.3; winners by Manhattan distance, ties to the lowest label (eq 4.1-4.2).
    Only the ratios of ``saturation`` and ``output_init`` to ``base_eligibility`` matter in float
    systems (eq 4.3 and eq 4.10 are linear in the weights); in integer systems the scale matters.
    """

    method: ClassVar[str] = "hougen"  # the result store's method name (somrl.peers.HOUGEN)
    label: ClassVar[str] = "Hougen"
    compiled: ClassVar[bool] = True  # a run is one compiled kernel (its first call loads it)
    settings: ClassVar[tuple[str, ...]] = ("published", "tuned", *CRITIC_SETTINGS)
    can_act: ClassVar[bool] = True  # somrl.learner.agent.Agent (somrl.peers.method_agent)

    version: int = 6
    units: int = 6
    arithmetic: Arithmetic = "float"
    input_resolution: float = 1.4
    word_size: int = 32
    overflow: Overflow = "saturate"
    base_eligibility: float = 1000
    saturation: float = 16058
    half_life: int = 212
    decay: Decay = "half-life"
    fire_on: FireOn = "every-step"
    output_init: float = 375
    sign_zero: SignZero = "positive"
    som_width_start: float | None = 6.0
    som_width_trials: int = 163
    som_width_shape: WidthShape = "linear"
    som_init: SomInit = "random"
    som_update: SomUpdate = "joint"
    coop_width: int = 2
    coop_trials: int = 250
    schedule: Schedule = "staircase"
    log_length: int = 1000
    log_every: int = 1
    boxes: BoxDecoder = "grid"
    critic: Critic = "task"
    critic_baseline: Baseline = "mean"
    critic_trials: int = 10
    critic_half_life: float = 10.0
    critic_signal: Signal = "binary"
    critic_scale: float = 1.0

    def __post_init__(self) -> None:
        check_choice("version", self.version, VERSIONS, "an integer 1-6 (Table 5.1)")
        _int("units", self.units, 2, "an integer >= 2")
        _choice("arithmetic", self.arithmetic, ARITHMETICS)
        _pos("input_resolution", self.input_resolution, "a finite number > 0 (input units per degree)")
        _choice("word_size", self.word_size, WORD_SIZES)
        _choice("overflow", self.overflow, OVERFLOWS)
        _pos("base_eligibility", self.base_eligibility)
        _pos("saturation", self.saturation)
        if self.saturation < self.base_eligibility:
            raise ValueError(
                f"saturation: must be >= base_eligibility ({self.base_eligibility}), got {self.saturation!r}"
            )
        _int("half_life", self.half_life, 1, "an integer >= 1 (steps)")
        _choice("decay", self.decay, DECAYS)
        _choice("fire_on", self.fire_on, FIRE_ONS)
        _pos("output_init", self.output_init)
        _choice("sign_zero", self.sign_zero, SIGN_ZERO)
        check_number("som_width_start", self.som_width_start, "a finite number >= 0 or None", lo=0, none=True,
                     plain=True)
        _int("som_width_trials", self.som_width_trials, 1, "an integer >= 1 (trials)")
        _choice("som_width_shape", self.som_width_shape, WIDTH_SHAPES)
        _choice("som_init", self.som_init, SOM_INITS)
        _choice("som_update", self.som_update, SOM_UPDATES)
        _int("coop_width", self.coop_width, 0, "an integer >= 0")
        _int("coop_trials", self.coop_trials, 0, "an integer >= 0 (trials)")
        _choice("schedule", self.schedule, SCHEDULES)
        _int("log_length", self.log_length, 1, "an integer >= 1 (states)")
        _int("log_every", self.log_every, 1, "an integer >= 1 (steps)")
        _choice("boxes", self.boxes, BOX_DECODERS)
        if self.boxes == "task" and self.partition != "fixed":
            raise ValueError(f"boxes: 'task' (a task's own thresholds) needs the fixed partition, versions 1 and 2; "
                             f"version {self.version} learns its partition, use boxes='grid'")
        _choice("critic", self.critic, CRITICS)
        _choice("critic_baseline", self.critic_baseline, BASELINES)
        _int("critic_trials", self.critic_trials, 1, "an integer >= 1 (trials)")
        _pos("critic_half_life", self.critic_half_life, "a finite number > 0 (trials)")
        _choice("critic_signal", self.critic_signal, SIGNALS)
        _pos("critic_scale", self.critic_scale, "a finite number > 0 (the measure's units)")
        if self.integer:
            self._check_integer()

    def _check_integer(self) -> None:
        """Integer systems: whole numbers that fit the word (the limits are named in the error)."""
        _lo, hi = word_range(self.word_size)
        bits = f"the largest {self.word_size}-bit word"
        _whole("base_eligibility", self.base_eligibility, hi, f"<= {hi}, {bits}")
        _whole("saturation", self.saturation, hi, f"<= {hi}, {bits}")
        _whole("output_init", self.output_init, hi, f"<= {hi}, {bits}")
        largest_input = math.floor(180.0 * self.input_resolution) + 1  # any angle in (-180, 180] deg
        if largest_input > hi:
            raise ValueError(f"input_resolution: 180 deg must read as at most {hi} units ({bits}); "
                             f"{self.input_resolution!r} units per degree gives {largest_input}")
        if self.critic_signal == "graded":
            _whole("critic_scale", self.critic_scale, hi, f"<= {hi}, {bits}")
        if self.schedule != "staircase":
            raise ValueError("schedule: integer systems divide by 1 + (T-1) div 10 (the staircase of §4.1.3); "
                             f"set schedule=staircase or arithmetic=float, got {self.schedule!r}")

    @property
    def integer(self) -> bool:
        return self.arithmetic == "integer"

    @property
    def has_baseline(self) -> bool:
        """Whether the critic keeps a baseline of recent measures (``"relative"``, ``"measure"``): it then
        needs each trial's measure, and the system stores the baseline."""
        return self.critic != "task"

    @property
    def critic_divisor(self) -> float | int:
        """The exponential baseline's divisor D = 1/(1 - 2^(-1/H)) (``critic_baseline``): b moves by
        (m - b)/D after each trial; a whole number >= 1 in integer systems."""
        exact = 1.0 / (1.0 - 2.0 ** (-1.0 / float(self.critic_half_life)))
        return max(1, round(exact)) if self.integer else exact

    @property
    def partition(self) -> str:
        return PARTITIONS[(self.version - 1) // 2]

    @property
    def response(self) -> str:
        return RESPONSES[(self.version - 1) % 2]

    @property
    def cooperative(self) -> bool:
        return self.version % 2 == 0

    def to_dict(self) -> dict:
        """Every field as plain data; it is part of a result store's key
        (:class:`somrl.store.CellRequest`). ``log_every`` and ``boxes`` were added after results were
        stored, so they appear only when they are not 1 (every state logged) and ``"grid"``, and
        stored keys stay what they were; so do the critic's fields, which appear only with a critic
        that keeps a baseline (``"relative"``, ``"measure"``; and then all of them)."""
        d = dataclasses.asdict(self)
        if d["log_every"] == 1:
            del d["log_every"]
        if d["boxes"] == "grid":  # added later too: stored keys stay what they were
            del d["boxes"]
        if d["critic"] == "task":  # added later too; its parameters are stored only when they are used
            for name in ("critic", *CRITIC_FIELDS):
                del d[name]
        return d

    # ---- a configuration for a task, and the entries of a comparison and a tuning (somrl.method.Method)
    @classmethod
    def for_task(cls, task, version: int | None = None, units: int | None = None, **fields) -> LearnerConfig:
        """The configuration on ``task`` (a :class:`somrl.tasks.Task` or ``None``): these defaults, then the
        task's own set (``task.learner_set``), then ``fields``; ``version`` and ``units`` ``None`` take the
        task's (``task.default_version``, ``task.default_units``), 6 and 6 without a task. The one layering
        of a request (:func:`somrl.learner.presets.configure` puts a build's fields under ``fields``)."""
        layers: dict = {}
        if task is not None:
            version = task.default_version if version is None else version
            units = task.default_units if units is None else units
            layers |= task.learner_set  # a two-trailer rig's TWO_TRAILER_SET, a cart-pole's POLE_SET
        layers |= fields
        return cls.from_dict(layers | {"version": 6 if version is None else version,
                                       "units": 6 if units is None else units})

    @classmethod
    def entries(cls) -> tuple[str, ...]:
        """Its entries are its versions, ``"v1"``-``"v6"`` (Table 5.1)."""
        return tuple(f"v{v}" for v in VERSIONS)

    @classmethod
    def entry_version(cls, entry: str) -> int:
        """The version of one of :meth:`entries` (``"v6"`` -> 6)."""
        if entry not in cls.entries():
            raise ValueError(f"methods: Hougen's entries are {', '.join(cls.entries())}, got {entry!r}")
        return int(entry[1:])

    def entry(self) -> str:
        """The entry this configuration enters under: its version (``"v6"``)."""
        return f"v{self.version}"

    @classmethod
    def published(cls, entry: str, task, setting: str = "published") -> LearnerConfig:
        """The version at the size where the thesis's table gives it its best rate on the task's case
        (:func:`best_units`), with the task's calibrated set; a critic setting (:data:`CRITIC_SETTINGS`)
        sets the critic."""
        v = cls.entry_version(entry)
        critic = {"critic": CRITIC_SETTINGS[setting]} if setting in CRITIC_SETTINGS else {}
        return cls.for_task(task, v, best_units(task, v), **critic)

    @classmethod
    def tuned(cls, entry: str, task, fields: dict) -> LearnerConfig:
        """The version with a tuned setting's ``fields`` (its ``units`` among them) on the task's calibrated set."""
        rest = dict(fields)
        return cls.for_task(task, cls.entry_version(entry), rest.pop("units"), **rest)

    # ---- what the engines ask of a method besides its data (somrl.method.Method)
    def cost(self, task, trials: int) -> float:
        """A relative cost of one run, to start the longest first (measured: a direct map's step
        costs about 1 + (its units)/100 times a fixed or indexed one's; 8 units on two trailers:
        512 units, 6x)."""
        per_step = 1.0 + (self.units ** task.n_inputs) / 100.0 if self.partition == "direct" else 1.0
        return trials * per_step

    def prepare(self, task) -> tuple:
        """What every run of a batch on ``task`` shares (:meth:`somrl.method.Method.prepare`): the kernel parameters and the task's arguments
        (:func:`somrl.learner.episodes.task_arguments`)."""
        from somrl.learner.episodes import task_arguments  # (episodes imports this module)

        p = self.task_params(task)
        return p, task_arguments(task, p)

    def compile_ahead(self, task, prepared: tuple, threads: int) -> None:
        """On an empty numba cache, the trial loop compiled here while a helper process compiles the trial's end
        and the run's start (:func:`somrl.learner.compiling.compile_on_two_cores`; changes no outcome)."""
        from somrl.learner.compiling import (
            compile_on_two_cores,  # NumPy and numba: kept out of the CLI's help
        )

        compile_on_two_cores(task, self, prepared, threads)

    def run_one(self, prepared: tuple, seed: int, run: int, trials: int, success_row, length_row):
        """Run ``run`` of a batch seeded with ``seed`` from
        :meth:`prepare`'s ``prepared`` (:func:`somrl.learner.episodes.run_one`); its outcomes go into
        the rows; returns the trained system."""
        from somrl.learner.episodes import run_one  # (episodes imports this module)

        p, targs = prepared
        return run_one(p, targs, seed, run, trials, success_row, length_row)

    def describe(self) -> str:
        """One line: the version, its size, and the fields set away from the thesis's calibration of
        that version (a task's own set, a tuned setting, a comparison's ``--set``), as the peers'
        descriptions show theirs; floats to 4 significant digits."""
        defaults = LearnerConfig(version=self.version, units=self.units, critic=self.critic).to_dict()
        shown = {k: v for k, v in self.to_dict().items()
                 if k not in ("version", "units", "critic", "boxes") and v != defaults.get(k)}
        critic = f", {self.critic} critic" if self.has_baseline else ""
        size = "the task's boxes" if self.boxes == "task" else f"{self.units} units/input"
        fields = describe_fields(shown)
        return f"version {self.version}, {size}{critic}" + (f" ({fields})" if fields else "")

    def box_table(self, task) -> tuple[np.ndarray, np.ndarray] | None:
        """The task's thresholds when ``boxes="task"``, else ``None`` (:func:`somrl.learner.packing.box_table`)."""
        from somrl.learner import packing  # NumPy: kept out of the CLI's help

        return packing.box_table(self, task)

    def task_params(self, task) -> KernelParams:
        """The configuration on ``task`` as the compiled kernels take it (:func:`somrl.learner.packing.task_params`)."""
        from somrl.learner import packing  # NumPy: kept out of the CLI's help

        return packing.task_params(self, task)

    def kernel_params(self, d: int, box_table: tuple[np.ndarray, np.ndarray] | None = None) -> KernelParams:
        """The configuration for input dimension ``d`` as the compiled kernels take it
        (:func:`somrl.learner.packing.kernel_params`)."""
        from somrl.learner import packing  # NumPy: kept out of the CLI's help

        return packing.kernel_params(self, d, box_table)



def __getattr__(name: str):
    # KernelParams lived here before somrl.learner.packing: numba's caches written then name it by this module
    if name == "KernelParams":
        from somrl.learner.packing import KernelParams

        return KernelParams
    raise AttributeError(f"module 'somrl.learner.config' has no attribute {name!r}")
