"""The learning system (§4): configuration, compiled operations, and the step-by-step agent.

The configuration (:mod:`somrl.learner.config`) is plain Python; the agent and the compiled
system load numba, so they are imported on first use (``somrl.learner.Agent``), not with the
package.
"""

from somrl.learner.config import LearnerConfig

__all__ = ["Agent", "LearnerConfig", "Outcomes", "run_agent", "save_system", "load_system"]


def __getattr__(name: str):
    if name in ("Agent", "Outcomes", "run_agent", "save_system", "load_system"):
        from somrl.learner import agent

        return getattr(agent, name)
    raise AttributeError(f"module 'somrl.learner' has no attribute {name!r}")
