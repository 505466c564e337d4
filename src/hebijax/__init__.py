"""hebijax: HEBI modular legged robots in MJX and the SAC-X learner of Hafner et al. (CoRL 2020)."""

__version__ = "0.1.0"
