"""The atomic writers, under their old name: they live in :mod:`mission.files` (a bottom module that
every layer may import); this module keeps ``mission.reporting.files`` working for callers."""

from ..files import (
    OUTPUTS_LOG,
    atomic_write,
    discard_partial_files,
    log_outputs_in,
    logged_outputs,
    os_error_fix,
    record_output,
    save_figure,
    stop_logging,
    write_csv,
    write_text,
)

__all__ = [
    "atomic_write",
    "write_text",
    "write_csv",
    "save_figure",
    "discard_partial_files",
    "OUTPUTS_LOG",
    "log_outputs_in",
    "stop_logging",
    "record_output",
    "logged_outputs",
    "os_error_fix",
]
