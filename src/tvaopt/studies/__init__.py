"""Config-driven studies: config schema -> validated spec -> tasks -> files -> report.

See :mod:`tvaopt.studies.config` for the common keys, :mod:`tvaopt.studies.kinds` for the
kinds and :mod:`tvaopt.studies.runner` for the run protocol (atomic study folders, resume).
"""

from tvaopt.studies.kinds import KINDS
from tvaopt.studies.report import write_report
from tvaopt.studies.runner import load_config, load_configs, run

__all__ = ["KINDS", "load_config", "load_configs", "run", "write_report"]
