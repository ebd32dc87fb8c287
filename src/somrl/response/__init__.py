"""Response learning: saturating eligibility traces and cooperation (§4.1.3, §4.3, §6.3.3)."""

from somrl.response.kernels import beta, cooperate, decay, fired_trace, learn_responses, sigma

__all__ = ["decay", "fired_trace", "sigma", "beta", "learn_responses", "cooperate"]
