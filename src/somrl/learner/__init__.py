"""The learning system (§4): configuration, compiled operations, and the step-by-step agent."""

from somrl.learner.agent import Agent, Outcomes, load_system, run_agent, save_system
from somrl.learner.config import LearnerConfig

__all__ = ["Agent", "LearnerConfig", "Outcomes", "run_agent", "save_system", "load_system"]
