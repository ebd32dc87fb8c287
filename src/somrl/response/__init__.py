"""Response learning: saturating eligibility traces and cooperation (§4.1.3, §4.3, §6.3.3)."""

from somrl.response.kernels import cooperate, decay, fired_trace, learn_responses

__all__ = ["decay", "fired_trace", "learn_responses", "cooperate"]
