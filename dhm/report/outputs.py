"""The four outputs of one assessment, written into a folder.

Used by ``dhm-assess FILE`` and by each job of a study, so both folders hold the same files.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from dhm.assessment_data import Assessment

#: The files every assessment folder holds.
ASSESSMENT_FILES: tuple[str, ...] = ("summary.json", "timeseries.csv", "report.pdf",
                                     "recording.rrd")


def write_assessment_outputs(a: Assessment, folder: Path,
                             extra_text: Mapping[str, str] | None = None) -> None:
    """Write :data:`ASSESSMENT_FILES` (and ``extra_text``, name to content) into ``folder``.

    Raises:
        OutputError: A file cannot be written.
    """
    from dhm.output import write_files
    from dhm.report.pdf import write_assessment_pdf
    from dhm.report.recording import write_recording
    from dhm.report.summary import summary_text, timeseries_text

    write_files(folder, {"summary.json": summary_text(a), "timeseries.csv": timeseries_text(a),
                         **(extra_text or {})})
    write_assessment_pdf(a, folder / "report.pdf")
    write_recording(a, folder / "recording.rrd")
