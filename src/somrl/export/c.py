"""A dependency-free C99 implementation of the 16-bit learner, for a microcontroller.

:func:`export_c` writes ``somrl_learner.h`` and ``somrl_learner.c`` for one configuration: versions 1,
2, 3, 4, 5 and 6 (:data:`C_VERSIONS`: fixed, direct or indexed partitions, with or without cooperation),
by default only versions 1, 2, 5 and 6, the versions that ran on the Handyboard (§6.3.3;
``thesis_versions=False`` exports the others), integer arithmetic in 16-bit words, every parameter a
constant. There is no ``malloc``: the state is a handful of static arrays whose sizes ``somrl memory`` reports. The API:

* ``somrl_set_weights(output_weights, input_weights)``: start a run from given initial weights (e.g.
  the Python build's, or random ones: ``somrl_init_random(seed)`` fills them from a small LCG);
* ``int somrl_act(const int16_t x[SOMRL_D])``: one time step; ``x`` is the inputs in the system's
  units, as the A/D converters read them (``floor(angle_in_degrees * input_resolution)``; the bounds
  are ``SOMRL_IN_LO``/``SOMRL_IN_HI``); returns 1 (hard right) or 0 (hard left);
* ``somrl_end_trial(int success, int32_t measure)``: end-of-trial learning: the critic's f (the task's
  success or failure, or with ``critic="relative"`` the trial's ``measure`` -- a whole number, e.g.
  its length in steps -- against the recent trials', :mod:`somrl.response.critic`), eq 4.6, eq 4.3,
  eq 4.10. With the task's critic ``measure`` is ignored.

Each rule is the integer rule of the Python build (:mod:`somrl.arithmetic`: C division truncating
toward zero, shifts, words saturated or wrapped), written out once more in C: the tests compile the
file with ``-std=c99 -Wall -Wextra -Werror`` and check, trial by trial, that it chooses the Python
build's actions and ends every trial with its weights.
"""

from __future__ import annotations

from pathlib import Path

from somrl.codes import CRITIC_RELATIVE, CRITIC_TASK, SIGN_NEGATIVE, SIGN_POSITIVE, SOM_ALPHA_FIRST, SOM_JOINT
from somrl.files import write_atomic
from somrl.learner.config import DIRECT, FIXED, LearnerConfig
from somrl.learner.memory import memory_check, robot_version_check
from somrl.thesis import VERSIONS

__all__ = ["export_c", "C_VERSIONS"]

C_VERSIONS = tuple(VERSIONS)
"""The versions the C export implements: all six (fixed, direct and indexed partitions)."""

def _check(config: LearnerConfig) -> None:
    if not config.integer or config.word_size != 16:
        raise ValueError("arithmetic: the C export is the 16-bit integer build "
                         "(--set arithmetic=integer --set word_size=16)")
    if config.decay != "half-life":
        raise ValueError("decay: the C export uses the half-life approximation (eq 6.2-6.3), not 'exact'")
    if config.has_baseline and config.critic_trials > 65535:
        raise ValueError(f"critic_trials: the C export's mean baseline sums at most 65,535 16-bit measures in 32 "
                         f"bits, got {config.critic_trials}")


def _radius_table(p) -> list[int]:
    """floor(W(T)/2) for T = 1 .. the last trial with a nonzero width (eq 4.5), exactly as the Python
    build computes it, so the C file needs no floating point."""
    from somrl.lattice import radius_of_width
    from somrl.partition.som import som_width

    out = []
    T = 1
    while T < max(p.som_width_trials, 2):
        out.append(radius_of_width(som_width(T, p.som_width_start, p.som_width_trials, p.som_width_exponential)))
        T += 1
    return out or [0]


def export_c(directory: str | Path, config: LearnerConfig, bounds, check_memory: bool = True,
             thesis_versions: bool = True) -> list[Path]:
    """Write the C files for ``config`` on inputs with ``bounds`` (radians, ``(d, 2)``) into
    ``directory``. ``check_memory``: refuse what would not fit the Handyboard (:func:`memory_check`);
    ``thesis_versions``: refuse the versions the thesis did not run on it (:func:`robot_version_check`)."""
    import numpy as np

    from somrl.learner.system import baseline_length, system_bounds

    _check(config)
    bounds = np.asarray(bounds, dtype=np.float64)
    d = bounds.shape[0]
    if thesis_versions:
        robot_version_check(config.version)
    if check_memory:
        memory_check(config, d)
    p = config.kernel_params(d)
    lo, hi = system_bounds(p, bounds[:, 0], bounds[:, 1])
    radii = _radius_table(p)
    consts = {
        "D": d, "ETA": p.eta, "N_UNITS": p.n_units, "LEARNED": int(p.partition.code != FIXED), "DIRECT": int(p.partition.code == DIRECT),
        "IN_ROWS": int(p.n_units if p.partition.code == DIRECT else d), "IN_COLS": int(d if p.partition.code == DIRECT else p.eta),
        "COOPERATIVE": int(p.cooperative), "BASE": int(p.base), "SATURATION": int(p.saturation),
        "HALF_LIFE": p.half_life, "FIRE_ON_ENTRY": int(p.fire_on_entry), "SIGN_ZERO": p.sign_zero,
        "SIGN_NEGATIVE": SIGN_NEGATIVE, "SIGN_POSITIVE": SIGN_POSITIVE, "SOM_JOINT": SOM_JOINT,
        "SOM_ALPHA_FIRST": SOM_ALPHA_FIRST,
        "SOM_UPDATE": p.som_update, "WORD_LO": p.word_lo, "WORD_HI": p.word_hi, "WRAP": int(p.wrap),
        "COOP_RADIUS": _coop_radius(p), "COOP_TRIALS": p.coop_trials, "LOG_LENGTH": p.log_length,
        "LOG_EVERY": p.log_every, "OUTPUT_INIT": int(p.output_init), "N_RADII": len(radii),
        "CRITIC": int(p.critic != CRITIC_TASK), "CRITIC_SUCCESS_WINS": int(p.critic == CRITIC_RELATIVE),
        "CRITIC_EXPONENTIAL": int(p.critic_exponential),
        "CRITIC_WORDS": baseline_length(p), "CRITIC_DIVISOR": int(p.critic_divisor) if p.critic_exponential else 1,
        "CRITIC_GRADED": int(p.critic_graded), "CRITIC_SCALE": int(p.critic_scale) if p.critic_graded else 1,
    }
    header = _HEADER.format(
        version=config.version, units=config.units, d=d,
        defines="\n".join(f"#define SOMRL_{k} {v}" for k, v in consts.items()),
        in_lo=", ".join(str(int(v)) for v in lo), in_hi=", ".join(str(int(v)) for v in hi),
        config=config.to_dict())
    source = _SOURCE.replace("@RADII@", ", ".join(str(r) for r in radii))
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    paths = [directory / "somrl_learner.h", directory / "somrl_learner.c"]
    write_atomic(paths[0], header.encode())
    write_atomic(paths[1], source.encode())
    return paths


def _coop_radius(p) -> int:
    from somrl.lattice import radius_of_width

    return radius_of_width(float(p.coop_width))


_HEADER = """/* somrl: the 16-bit integer learner of Hougen's thesis, version {version}, {units} units per input,
 * {d} inputs. Generated by `somrl export-c`; every parameter is a constant below.
 * Configuration: {config}
 */
#ifndef SOMRL_LEARNER_H
#define SOMRL_LEARNER_H

#include <stdint.h>

{defines}

/* input bounds in the system's units (A/D counts), per input */
#define SOMRL_IN_LO {{{in_lo}}}
#define SOMRL_IN_HI {{{in_hi}}}

void somrl_set_weights(const int16_t output_weights[SOMRL_N_UNITS],
                       const int16_t input_weights[SOMRL_IN_ROWS * SOMRL_IN_COLS]);
void somrl_init_random(uint16_t seed);
int somrl_act(const int16_t x[SOMRL_D]);
void somrl_end_trial(int success, int32_t measure);  /* measure: the trial's, a whole number (ignored
                                                        unless SOMRL_CRITIC: the relative critic) */

/* the state, readable by the robot's program */
extern int16_t somrl_out_w[SOMRL_N_UNITS];   /* output weights: action = right if > 0 (section 4.1.3) */
extern int16_t somrl_in_w[SOMRL_IN_ROWS][SOMRL_IN_COLS]; /* input weights: per input, its region centres
                                                          or 1-D SOM (D x ETA); a direct map: per unit (N_UNITS x D) */
extern int16_t somrl_elig[SOMRL_N_UNITS];    /* eligibility at the last firing */
extern uint16_t somrl_trials_done;
extern int16_t somrl_baseline[SOMRL_CRITIC_WORDS]; /* the relative critic's memory: the last K measures, or
                                                     the exponential baseline (unused with the task's critic) */
extern uint32_t somrl_trials_measured;

#endif
"""

_SOURCE = r"""/* somrl: the 16-bit integer learner (see somrl_learner.h). C99, static memory only, no floating point. */
#include "somrl_learner.h"

int16_t somrl_out_w[SOMRL_N_UNITS];
int16_t somrl_in_w[SOMRL_IN_ROWS][SOMRL_IN_COLS];
int16_t somrl_elig[SOMRL_N_UNITS];
uint16_t somrl_trials_done;
int16_t somrl_baseline[SOMRL_CRITIC_WORDS];
uint32_t somrl_trials_measured;

static int16_t last_t[SOMRL_N_UNITS];    /* step of the unit's last firing this trial, -1 if none */
static int16_t fired[SOMRL_N_UNITS];     /* units fired this trial, in order of first firing */
static int16_t n_fired, step, prev_unit;
#if SOMRL_LEARNED
static int16_t state_log[SOMRL_LOG_LENGTH][SOMRL_D];
static int16_t n_log;
#endif
#if SOMRL_COOPERATIVE
static int16_t coop_copy[SOMRL_N_UNITS];
#endif
#if SOMRL_LEARNED
static const int16_t som_radius[SOMRL_N_RADII] = {@RADII@};  /* floor(W(T)/2), T = 1.. (eq 4.5) */
#endif

static int16_t narrow(int32_t v)  /* the word: saturate, or wrap as a C int would */
{
#if SOMRL_WRAP
    int32_t span = (int32_t)SOMRL_WORD_HI - SOMRL_WORD_LO + 1;
    int32_t r = (v - SOMRL_WORD_LO) % span;
    if (r < 0) r += span;
    return (int16_t)(r + SOMRL_WORD_LO);
#else
    if (v > SOMRL_WORD_HI) return SOMRL_WORD_HI;
    if (v < SOMRL_WORD_LO) return SOMRL_WORD_LO;
    return (int16_t)v;
#endif
}

static int32_t decay(int32_t e, int32_t n)  /* eq 6.2-6.3: e / 2^(n div L), minus the linear rest */
{
    int32_t k, e1;
    if (n <= 0) return e;
    if (n < SOMRL_HALF_LIFE) return e - (e * n) / (2 * SOMRL_HALF_LIFE);
    k = n / SOMRL_HALF_LIFE;
    e1 = k >= 31 ? 0 : e >> k;
    return e1 - (e1 * (n - k * SOMRL_HALF_LIFE)) / (2 * SOMRL_HALF_LIFE);
}

#if !SOMRL_DIRECT
static int nearest_1d(const int16_t *w, int16_t x)  /* eq 4.2 per input: ties to the lowest index */
{
    int j, c = 0;
    int32_t best = w[0] > x ? (int32_t)w[0] - x : (int32_t)x - w[0];
    for (j = 1; j < SOMRL_ETA; j++) {
        int32_t dist = w[j] > x ? (int32_t)w[j] - x : (int32_t)x - w[j];
        if (dist < best) { best = dist; c = j; }
    }
    return c;
}
#endif

#if SOMRL_DIRECT
static int nearest_unit(const int16_t x[SOMRL_D])  /* eq 4.1-4.2: Manhattan distance, ties to the lowest label */
{
    int u, i, c = 0;
    int32_t best = -1;
    for (u = 0; u < SOMRL_N_UNITS; u++) {
        int32_t dist = 0;
        for (i = 0; i < SOMRL_D && (best < 0 || dist < best); i++)
            dist += somrl_in_w[u][i] > x[i] ? (int32_t)somrl_in_w[u][i] - x[i] : (int32_t)x[i] - somrl_in_w[u][i];
        if (best < 0 || dist < best) { best = dist; c = u; }
    }
    return c;
}
#endif
#if SOMRL_DIRECT || SOMRL_COOPERATIVE
/* N_u (eq 4.5): the lattice box of half-side r around unit u, edge-clipped, walked in label order */
static void hood_start(int u, int r, int lo[SOMRL_D], int hi[SOMRL_D], int cur[SOMRL_D])
{
    for (int i = SOMRL_D - 1; i >= 0; i--) {
        int c = u % SOMRL_ETA;
        u /= SOMRL_ETA;
        lo[i] = c - r < 0 ? 0 : c - r;
        hi[i] = c + r > SOMRL_ETA - 1 ? SOMRL_ETA - 1 : c + r;
        cur[i] = lo[i];
    }
}
static int hood_unit(const int cur[SOMRL_D])
{
    int u = 0;
    for (int i = 0; i < SOMRL_D; i++) u = u * SOMRL_ETA + cur[i];
    return u;
}
static int hood_next(const int lo[SOMRL_D], const int hi[SOMRL_D], int cur[SOMRL_D])  /* 0 after the last */
{
    for (int i = SOMRL_D - 1; i >= 0; i--) {
        if (cur[i] < hi[i]) { cur[i]++; return 1; }
        cur[i] = lo[i];
    }
    return 0;
}
#endif
static void reset_trial(void)
{
    int u;
    for (u = 0; u < SOMRL_N_UNITS; u++) { last_t[u] = -1; }
    n_fired = 0; step = 0; prev_unit = -1;
#if SOMRL_LEARNED
    n_log = 0;
#endif
}

void somrl_set_weights(const int16_t output_weights[SOMRL_N_UNITS],
                       const int16_t input_weights[SOMRL_IN_ROWS * SOMRL_IN_COLS])
{
    int u, i, j;
    for (u = 0; u < SOMRL_N_UNITS; u++) { somrl_out_w[u] = output_weights[u]; somrl_elig[u] = 0; }
    for (i = 0; i < SOMRL_IN_ROWS; i++)
        for (j = 0; j < SOMRL_IN_COLS; j++) somrl_in_w[i][j] = input_weights[i * SOMRL_IN_COLS + j];
    somrl_trials_done = 0;
    for (u = 0; u < SOMRL_CRITIC_WORDS; u++) somrl_baseline[u] = 0;
    somrl_trials_measured = 0;
    reset_trial();
}

void somrl_init_random(uint16_t seed)  /* output weights uniform-ish in [-init, init]; partitions as in 4.1.1 */
{
    static const int16_t lo[SOMRL_D] = SOMRL_IN_LO, hi[SOMRL_D] = SOMRL_IN_HI;
    int16_t out[SOMRL_N_UNITS], in[SOMRL_IN_ROWS * SOMRL_IN_COLS];
    uint32_t s = seed;
    int u, i, j;
    for (u = 0; u < SOMRL_N_UNITS; u++) {
        s = s * 1103515245u + 12345u;
        out[u] = (int16_t)((int32_t)((s >> 16) % (2u * SOMRL_OUTPUT_INIT + 1u)) - SOMRL_OUTPUT_INIT);
    }
#if SOMRL_DIRECT  /* every unit's weight vector uniform within the bounds (Figure 4.9) */
    for (u = 0; u < SOMRL_N_UNITS; u++)
        for (i = 0; i < SOMRL_D; i++) {
            int32_t span = (int32_t)hi[i] - lo[i];
            s = s * 1103515245u + 12345u;
            in[u * SOMRL_D + i] = (int16_t)(lo[i] + (int32_t)((s >> 16) % (uint32_t)(span + 1)));
        }
    (void)j;
#else
    for (i = 0; i < SOMRL_D; i++)
        for (j = 0; j < SOMRL_ETA; j++) {
            int32_t span = (int32_t)hi[i] - lo[i];
#if SOMRL_LEARNED
            s = s * 1103515245u + 12345u;
            in[i * SOMRL_ETA + j] = (int16_t)(lo[i] + (int32_t)((s >> 16) % (uint32_t)(span + 1)));
#else
            in[i * SOMRL_ETA + j] = (int16_t)(lo[i] + ((2 * j + 1) * span) / (2 * SOMRL_ETA));
#endif
        }
#endif
    somrl_set_weights(out, in);
}

int somrl_act(const int16_t x[SOMRL_D])  /* one step: classify (eq 4.1-4.2), log, fire, respond */
{
    int i, unit = 0;
    int16_t t;
#if SOMRL_DIRECT
    unit = nearest_unit(x);
#else
    for (i = 0; i < SOMRL_D; i++) unit = unit * SOMRL_ETA + nearest_1d(somrl_in_w[i], x[i]);
#endif
    t = (int16_t)(step + 1);
    step = t;
#if SOMRL_LEARNED
    if (n_log < SOMRL_LOG_LENGTH && (t - 1) % SOMRL_LOG_EVERY == 0) {
        for (i = 0; i < SOMRL_D; i++) state_log[n_log][i] = x[i];
        n_log++;
    }
#endif
    if (!(SOMRL_FIRE_ON_ENTRY && unit == prev_unit)) {
        int32_t e;
        int16_t last = last_t[unit];
        if (last < 0) { fired[n_fired++] = (int16_t)unit; e = 0; }
        else e = decay(somrl_elig[unit], (int32_t)t - last);
        e += SOMRL_BASE;
        if (e > SOMRL_SATURATION) e = SOMRL_SATURATION;
        somrl_elig[unit] = (int16_t)e;
        last_t[unit] = t;
    }
    prev_unit = (int16_t)unit;
    return somrl_out_w[unit] > 0 ? 1 : 0;
}

#if SOMRL_LEARNED
static int32_t som_step(int32_t diff, int32_t T, int32_t t_final)  /* eq 4.6-4.8 in integers */
{
    if (t_final <= 2) return diff / T;
#if SOMRL_SOM_UPDATE == SOMRL_SOM_JOINT
    return (2 * diff) / (T * t_final);
#elif SOMRL_SOM_UPDATE == SOMRL_SOM_ALPHA_FIRST
    return (2 * (diff / T)) / t_final;
#else
    return (2 * (diff / t_final)) / T;
#endif
}
#endif

/* The critic's feedback f / *scale (somrl.response.critic): the task's success or failure; or the
 * trial's measure against the mean of the last CRITIC_WORDS measures (exactly: better when
 * count m > their sum) or against the exponential baseline b, which then moves by (m - b) / DIVISOR.
 * A success counts of itself (f = +1) unless SOMRL_CRITIC_SUCCESS_WINS is 0 (the measure critic), but on
 * the first trial, which gets the task's f; a tie is not better. */
static int32_t critic_feedback(int success, int32_t measure, int32_t *scale)
{
#if SOMRL_CRITIC
    int32_t m = measure > SOMRL_WORD_HI ? SOMRL_WORD_HI : (measure < SOMRL_WORD_LO ? SOMRL_WORD_LO : measure);
    int32_t diff = 0;
    int better = 0;
    uint32_t n = somrl_trials_measured;
#if SOMRL_CRITIC_EXPONENTIAL
    int32_t b = somrl_baseline[0];
#endif
    if (n > 0) {
#if SOMRL_CRITIC_EXPONENTIAL
        better = m > b;
        diff = m - b;
#else
        int32_t count = n < SOMRL_CRITIC_WORDS ? (int32_t)n : SOMRL_CRITIC_WORDS, total = 0;
        uint32_t oldest = n < SOMRL_CRITIC_WORDS ? 0 : n % SOMRL_CRITIC_WORDS;
        for (int32_t j = 0; j < count; j++) total += somrl_baseline[(oldest + (uint32_t)j) % SOMRL_CRITIC_WORDS];
        better = m * count > total;
        diff = (m * count - total) / count;
#endif
    }
#if SOMRL_CRITIC_EXPONENTIAL  /* the trial joins the baseline */
    somrl_baseline[0] = (int16_t)(n == 0 ? m : b + (m - b) / SOMRL_CRITIC_DIVISOR);
#else
    somrl_baseline[n % SOMRL_CRITIC_WORDS] = (int16_t)m;
#endif
    somrl_trials_measured = n + 1;
    success = success && (SOMRL_CRITIC_SUCCESS_WINS || n == 0);
#if SOMRL_CRITIC_GRADED
    (void)better;
    *scale = SOMRL_CRITIC_SCALE;
    if (success) return SOMRL_CRITIC_SCALE;
    if (n == 0) return -SOMRL_CRITIC_SCALE;
    return diff > SOMRL_CRITIC_SCALE ? SOMRL_CRITIC_SCALE : (diff < -SOMRL_CRITIC_SCALE ? -SOMRL_CRITIC_SCALE : diff);
#else
    (void)diff;
    *scale = 1;
    return success || better ? 1 : -1;
#endif
#else
    (void)measure;
    *scale = 1;
    return success ? 1 : -1;
#endif
}

void somrl_end_trial(int success, int32_t measure)
{
    int32_t T = (int32_t)somrl_trials_done + 1, t_final = step, f_scale;
    int32_t f = critic_feedback(success, measure, &f_scale);
#if SOMRL_LEARNED  /* eq 4.6 over the logged states when f < 0 (f' = 0 otherwise; with the task's critic, on failures) */
    if (f < 0 && t_final > 0) {
        int r = T <= SOMRL_N_RADII ? som_radius[T - 1] : 0;
#if SOMRL_DIRECT  /* the winner's lattice neighbourhood N_s(T) (eq 4.5) */
        for (int k = 0; k < n_log; k++) {
            int lo[SOMRL_D], hi[SOMRL_D], cur[SOMRL_D];
            hood_start(nearest_unit(state_log[k]), r, lo, hi, cur);
            do {
                int u = hood_unit(cur);
                for (int i = 0; i < SOMRL_D; i++)
                    somrl_in_w[u][i] = (int16_t)(somrl_in_w[u][i]
                                                 + som_step((int32_t)state_log[k][i] - somrl_in_w[u][i], T, t_final));
            } while (hood_next(lo, hi, cur));
        }
#else
        for (int k = 0; k < n_log; k++)
            for (int i = 0; i < SOMRL_D; i++) {
                int c = nearest_1d(somrl_in_w[i], state_log[k][i]);
                int j0 = c - r < 0 ? 0 : c - r, j1 = c + r > SOMRL_ETA - 1 ? SOMRL_ETA - 1 : c + r;
                for (int j = j0; j <= j1; j++)
                    somrl_in_w[i][j] = (int16_t)(somrl_in_w[i][j]
                                                 + som_step((int32_t)state_log[k][i] - somrl_in_w[i][j], T, t_final));
            }
#endif
    }
#endif
    for (int k = 0; k < n_fired; k++) {  /* eq 4.3 for the units that fired; sigma as the divisor 1 + (T-1) div 10 */
        int u = fired[k];
        int32_t e = decay(somrl_elig[u], t_final - last_t[u]);
        int32_t stepw = e / (1 + (T - 1) / 10);
        stepw = SOMRL_CRITIC_GRADED ? (stepw * f) / f_scale : stepw * f;
        int32_t w = somrl_out_w[u];
        if (w > 0 || (w == 0 && SOMRL_SIGN_ZERO == SOMRL_SIGN_POSITIVE)) somrl_out_w[u] = narrow(w + stepw);
        else if (w < 0 || SOMRL_SIGN_ZERO == SOMRL_SIGN_NEGATIVE) somrl_out_w[u] = narrow(w - stepw);
        somrl_elig[u] = 0;
    }
#if SOMRL_COOPERATIVE  /* eq 4.10 with beta = 1 / (2 + (T-1) div 10), synchronous, edge-clipped */
    if (T <= SOMRL_COOP_TRIALS && SOMRL_COOP_RADIUS > 0) {
        for (int u = 0; u < SOMRL_N_UNITS; u++) coop_copy[u] = somrl_out_w[u];
        for (int u = 0; u < SOMRL_N_UNITS; u++) {
            int lo[SOMRL_D], hi[SOMRL_D], cur[SOMRL_D];
            int32_t acc = 0, m = 0, den = 2 + (T - 1) / 10;
            hood_start(u, SOMRL_COOP_RADIUS, lo, hi, cur);
            do {  /* every unit of the neighbourhood */
                acc += coop_copy[hood_unit(cur)];
                m++;
            } while (hood_next(lo, hi, cur));
            somrl_out_w[u] = (int16_t)(((den - 1) * coop_copy[u] + acc / m) / den);
        }
    }
#endif
    somrl_trials_done = (uint16_t)T;
    reset_trial();
}
"""
