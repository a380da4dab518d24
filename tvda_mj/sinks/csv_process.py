"""telemetry.csv written by a process of its own: the CSV sink of `tvda run`.

Formatting every value as repr() writes it costs ~40 us a row of the car. CsvSink's
writer thread does that beside the steps, but holds the run's GIL while it does, long
enough to slow the steps by a quarter. `ForkedCsvSink` hands the rows to a writer child
of role "csv" (tvda_mj.sinks.recorder; prestarted by the console script) that formats
them with CsvFile: the same bytes (tvda_mj.sinks.forked_sink for how the rows get there).
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from tvda_mj.sinks.csv_file import header
from tvda_mj.sinks.forked_sink import ForkedSink
from tvda_mj.sinks.recorder import WriterProcess


class ForkedCsvSink(ForkedSink):
    """A CsvSink whose rows a writer process formats and writes (CsvFile; `process`, else a
    fork). The file and its header are made here, so that a path that cannot be written
    fails at once, as for CsvSink; a later failure of the child is close()'s error.
    close() returns once the file is complete."""

    def __init__(self, path: Path, columns: Sequence[str], process: WriterProcess | None = None):
        with open(path, "wb") as f:
            f.write(header(columns))
        super().__init__("csv", path, columns, process=process)
