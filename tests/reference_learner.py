"""A plain-Python reference of the learning system, written from the thesis (§4, §6.3.3).

It shares nothing with the compiled kernels but the draw order of the initial weights and the
conventions documented in ``LearnerConfig`` (which any two implementations must agree on to be
compared run by run). It is deliberately naive: winners and neighbourhoods are found by scanning
every unit with the thesis's formulas.

Both arithmetics: ``float`` uses Python floats; ``integer`` uses Python's unbounded ints, with
C's division (truncation toward zero) written out by hand, inputs read as
``floor(x * input_resolution * 180 / pi)`` and every stored word narrowed explicitly.
"""

from __future__ import annotations

import itertools
import math

import numpy as np


def cdiv(a: int, b: int) -> int:
    """C99 integer division: the quotient truncated toward zero."""
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b > 0) else -q


class ReferenceLearner:
    def __init__(self, cfg, bounds, seed):
        self.cfg = cfg
        self.integer = getattr(cfg, "arithmetic", "float") == "integer"
        self.d = len(bounds)
        self.eta = cfg.units
        self.partition = ["fixed", "direct", "indexed"][(cfg.version - 1) // 2]
        self.cooperative = cfg.version % 2 == 0
        if self.integer:
            self.scale = cfg.input_resolution * 180.0 / math.pi  # units per radian
            self.bounds = [(round(float(a) * self.scale), round(float(b) * self.scale)) for a, b in bounds]
            bits = cfg.word_size
            self.word = (-(2 ** (bits - 1)), 2 ** (bits - 1) - 1)
            self.base, self.sat, w0 = int(cfg.base_eligibility), int(cfg.saturation), int(cfg.output_init)
        else:
            self.bounds = [(float(a), float(b)) for a, b in bounds]
            self.base, self.sat, w0 = float(cfg.base_eligibility), float(cfg.saturation), float(cfg.output_init)
        # all labels (d-tuples, 0-based) in the thesis's label order
        self.labels = list(itertools.product(range(self.eta), repeat=self.d))
        rng = np.random.default_rng(seed)
        self.w = [self._uniform(rng.random(), -w0, w0) for _ in self.labels]
        centres = [[lo + self.div((2 * j + 1) * (hi - lo), 2 * self.eta) for j in range(self.eta)]
                   for lo, hi in self.bounds]
        grid = cfg.som_init == "grid"
        if self.partition == "fixed" or (grid and self.partition == "indexed"):
            self.v = centres
        elif grid:
            self.v = [[centres[i][lab[i]] for i in range(self.d)] for lab in self.labels]
        elif self.partition == "direct":
            self.v = [[self._uniform(rng.random(), lo, hi) for (lo, hi) in self.bounds] for _ in self.labels]
        else:
            self.v = [[self._uniform(rng.random(), lo, hi) for _ in range(self.eta)] for lo, hi in self.bounds]
        self.v0 = [list(row) for row in self.v]
        self.T = 0
        self.measures = []  # the relative critic's history: every trial's measure, in order
        self.feedback = []  # (f, scale, success) of every trial
        self.b = None  # the exponential baseline
        self._new_trial()

    # --------------------------------------------------------------- arithmetic
    def div(self, a, b):
        return cdiv(a, b) if self.integer else a / b

    def _uniform(self, u, lo, hi):
        if self.integer:
            n = hi - lo + 1
            return lo + min(int(u * n), n - 1)
        return lo + (hi - lo) * u

    def _narrow(self, w):
        """An output weight stored in a word: clamped, or wrapped in two's complement."""
        if not self.integer:
            return w
        lo, hi = self.word
        if self.cfg.overflow == "wrap":
            return (w - lo) % (hi - lo + 1) + lo
        return max(lo, min(hi, w))

    def _read(self, x):
        if self.integer:
            return [math.floor(float(a) * self.scale) for a in x]
        return [float(a) for a in x]

    def _new_trial(self):
        self.t = 0
        self.trace = {}  # unit -> (eligibility at last firing, time of last firing)
        self.log = []
        self.prev = None

    # --------------------------------------------------------------- classification
    def winner(self, x):
        """Eq 4.1-4.2: Manhattan distance over every unit; ties to the lowest label."""
        if self.partition == "direct":
            dists = [sum(abs(vi - xi) for vi, xi in zip(v, x)) for v in self.v]
            return min(range(len(dists)), key=lambda u: (dists[u], u))
        if self.partition == "fixed":
            # every unit of the product grid has weight vector (centre_1[c_1], ..., centre_d[c_d])
            dists = [sum(abs(self.v[i][lab[i]] - x[i]) for i in range(self.d)) for lab in self.labels]
            return min(range(len(dists)), key=lambda u: (dists[u], u))
        lab = []
        for i in range(self.d):
            dd = [abs(vj - x[i]) for vj in self.v[i]]
            lab.append(min(range(self.eta), key=lambda j: (dd[j], j)))
        return self.labels.index(tuple(lab))

    # --------------------------------------------------------------- eligibility
    def _decayed(self, e, n):
        L = self.cfg.half_life
        if self.cfg.decay == "exact":
            v = e * 0.5 ** (n / L)
            return int(v) if self.integer else v
        if self.integer:
            e_hat = e >> (n // L)  # eq 6.2: a shift
            return e_hat - cdiv(e_hat * (n % L), 2 * L)  # eq 6.3
        e_hat = e / 2 ** (n // L)  # eq 6.2
        return e_hat - e_hat * (n % L) / (2 * L)  # eq 6.3

    def act(self, obs):
        x = self._read(obs)
        s = self.winner(x)
        self.t += 1
        every = getattr(self.cfg, "log_every", 1)
        if self.partition != "fixed" and len(self.log) < self.cfg.log_length and (self.t - 1) % every == 0:
            self.log.append(x)  # the 1st, (1 + every)-th, ... state (§6.2: the robot's every fifth)
        entry_only = self.cfg.fire_on == "entry"
        if not (entry_only and s == self.prev):
            if s in self.trace:
                e, t0 = self.trace[s]
                e = self._decayed(e, self.t - t0)
            else:
                e = 0
            self.trace[s] = (min(e + self.base, self.sat), self.t)
        self.prev = s
        return 1 if self.w[s] > 0 else 0

    # --------------------------------------------------------------- end of trial
    @staticmethod
    def _lattice_distance(a, b):
        return max(abs(p - q) for p, q in zip(a, b))

    def _divisor(self, T, first):
        """1/sigma (first = 1, eq 4.4) and 1/beta (first = 2, eq 4.11); staircase: §4.1.3."""
        if self.integer or self.cfg.schedule == "staircase":
            return first + (T - 1) // 10
        return first + (T - 1) / 10

    def _som_step(self, diff, T, t_final):
        """alpha(T) gamma(t_final) diff with alpha = 1/T, gamma = min(1, 2/t_final) (eq 4.6-4.8)."""
        if t_final <= 2:
            return self.div(diff, T)
        form = self.cfg.som_update
        if form == "joint":
            return self.div(2 * diff, T * t_final)
        if form == "alpha-first":
            return self.div(2 * self.div(diff, T), t_final)
        return self.div(2 * self.div(diff, t_final), T)

    # --------------------------------------------------------------- the critic
    def _feedback(self, success, measure):
        """(f, scale): eq 4.3's feedback f/scale. The task's critic: +1/-1. The relative critic
        (LearnerConfig.critic): the trial against the mean of the last K measures or an exponential
        average (half-life H trials); the first trial gets the task's f; a tie is not better."""
        cfg = self.cfg
        if getattr(cfg, "critic", "task") == "task":
            return (1 if success else -1), 1
        if self.integer:
            lo, hi = self.word
            m = max(lo, min(hi, math.floor(measure)))
            scale = int(cfg.critic_scale)
        else:
            m, scale = float(measure), float(cfg.critic_scale)
        first = not self.measures
        if first:
            better, diff = False, 0
        elif cfg.critic_baseline == "mean":
            recent = self.measures[-cfg.critic_trials:]
            total = sum(recent)
            better = m * len(recent) > total
            diff = self.div(m * len(recent) - total, len(recent))
        else:
            better, diff = m > self.b, m - self.b
        self.measures.append(m)
        if cfg.critic_baseline == "exponential":
            D = 1.0 / (1.0 - 0.5 ** (1.0 / cfg.critic_half_life))
            if self.integer:
                D = max(1, round(D))
            self.b = m if first else self.b + self.div(m - self.b, D)
        if cfg.critic_signal == "binary":
            return (1 if success or better else -1), 1
        if success:
            return scale, scale
        if first:
            return -scale, scale
        return max(-scale, min(scale, diff)), scale

    def end_trial(self, success, measure=0.0):
        self.T += 1
        T, t_final, cfg = self.T, self.t, self.cfg
        f, scale = self._feedback(success, measure)
        self.feedback.append((f, scale, bool(success)))
        graded = getattr(cfg, "critic_signal", "binary") == "graded" and getattr(cfg, "critic", "task") != "task"
        if self.partition != "fixed" and f < 0 and t_final > 0:
            W0 = 2 * (self.eta - 1) if cfg.som_width_start is None else cfg.som_width_start
            if cfg.som_width_trials <= 1 or T >= cfg.som_width_trials:
                W = 0.0
            elif cfg.som_width_shape == "exponential":
                W = W0 * 0.5 ** (5 * (T - 1) / (cfg.som_width_trials - 1))
            else:
                W = W0 * (1 - (T - 1) / (cfg.som_width_trials - 1))
            for x in self.log:
                if self.partition == "direct":
                    s = self.winner(x)
                    for u, lab in enumerate(self.labels):
                        if self._lattice_distance(lab, self.labels[s]) <= W / 2:  # eq 4.5
                            self.v[u] = [vi + self._som_step(xi - vi, T, t_final) for vi, xi in zip(self.v[u], x)]
                else:
                    for i in range(self.d):
                        dd = [abs(vj - x[i]) for vj in self.v[i]]
                        c = min(range(self.eta), key=lambda j: (dd[j], j))
                        for j in range(self.eta):
                            if abs(j - c) <= W / 2:
                                self.v[i][j] += self._som_step(x[i] - self.v[i][j], T, t_final)
        for u, (e, t0) in self.trace.items():
            e = self._decayed(e, t_final - t0)
            step = self.div(e, self._divisor(T, 1))  # e sigma(T), eq 4.3-4.4
            step = self.div(step * f, scale) if graded else step * f
            w = self.w[u]
            if w == 0 and cfg.sign_zero == "zero":
                continue  # sign(0) = 0: the weight stays 0
            sign = 1 if w > 0 or (w == 0 and cfg.sign_zero == "positive") else -1
            self.w[u] = self._narrow(sign * (abs(w) + step))  # eq 4.3
        if self.cooperative and T <= cfg.coop_trials and cfg.coop_width >= 2:
            D = self._divisor(T, 2)  # beta = 1/D (eq 4.11)
            old = list(self.w)
            for i, lab in enumerate(self.labels):
                hood = [n for n, other in enumerate(self.labels)
                        if self._lattice_distance(lab, other) <= cfg.coop_width / 2]
                mean = self.div(sum(old[n] for n in hood), len(hood))
                self.w[i] = self.div((D - 1) * old[i] + mean, D)  # eq 4.10
        self._new_trial()
