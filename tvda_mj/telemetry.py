"""Telemetry sinks: CSV file and Rerun recording. Sinks only observe.

Both take rows of floats whose first column is time_s and write them in blocks
as they come (close() writes the rest), so a run that stops early keeps
everything logged so far and a long run does not grow in memory. Rerun gets
every channel as a scalar entity `telemetry/<channel>` on the `sim_time`
timeline (simulation seconds), sent in columns every `chunk_rows` rows, and,
when given the model, the 3D scene (tvda_mj.rerun_scene: geometry once, body
poses and tyre forces at the telemetry rate) and a layout for the scenario.
"""

from __future__ import annotations

import io
import queue
import threading
import warnings
from pathlib import Path
from typing import Sequence

import numpy as np

TIMELINE = "sim_time"
SPIN_SLOWDOWN = 50.0
"""Default of --spin-slowdown: the 3D view draws spinning members this many times slower."""
ENTITY_ROOT = "telemetry"


def repr_rows(rows: np.ndarray) -> str:
    """CSV text of rows: each value as repr() writes it, the shortest text that reads back
    to the same double."""
    return "".join(",".join(map(repr, r)) + "\n" for r in rows.tolist())


class CsvSink:
    """telemetry.csv: a header line, then one row per logged instant.

    Floats are written as repr() writes them, the shortest text that reads back to the
    same double, so equal runs give byte-identical files. That text costs ~0.5 us a
    value (~40 us a row of the car), so write() only copies the row into a block of
    `block_rows`, and a writer thread formats full blocks and appends them in order,
    on the other core while the simulation runs in MuJoCo and the compiled step (which
    leave the GIL). close() hands over the rest and waits: the file is complete once
    it returns.
    """

    def __init__(self, path: Path, columns: Sequence[str], *, block_rows: int = 256):
        self.path = path
        self._file: io.BufferedWriter = open(path, "wb")
        self._file.write((",".join(columns) + "\n").encode())
        self._width, self._block_rows = len(columns), block_rows
        self._block = np.empty((block_rows, self._width))
        self._n = 0
        self._error: BaseException | None = None
        self._blocks: queue.SimpleQueue[np.ndarray | None] = queue.SimpleQueue()
        self._writer = threading.Thread(target=self._write_blocks, name="tvda-csv", daemon=True)
        self._writer.start()

    def write(self, row: np.ndarray) -> None:
        """Append one row."""
        self._block[self._n] = row
        self._n += 1
        if self._n == self._block_rows:
            self._blocks.put(self._block)
            self._block, self._n = np.empty((self._block_rows, self._width)), 0

    def _write_blocks(self) -> None:
        while (block := self._blocks.get()) is not None:
            if self._error is not None:
                continue  # after a failed write, no later rows: the file ends where it failed
            try:
                self._file.write(repr_rows(block).encode())
            except BaseException as err:  # noqa: BLE001 - raised again by close()
                self._error = err

    def close(self) -> None:
        """Write the rows left, wait for the writer and close; raises the writer's error."""
        if self._file.closed:
            return
        try:
            if self._n:
                self._blocks.put(self._block[: self._n])
                self._n = 0
            self._blocks.put(None)
            self._writer.join()
        finally:
            self._file.close()
        if self._error is not None:
            raise self._error


def read_telemetry(path: Path) -> tuple[list[str], np.ndarray]:
    """A telemetry.csv as CsvSink wrote it: the column names (time_s first) and the rows
    (n, columns; n may be 0).

    Raises:
        ValueError: one line, for a header that does not start with time_s and name a
            channel, unreadable rows, or rows whose width is not the header's.
    """
    with open(path, encoding="utf-8") as f:
        header = f.readline().strip().split(",")
        if header[0] != "time_s" or len(header) < 2:
            raise ValueError(f"{path}: not a telemetry file (the header must start with time_s "
                             "and name at least one channel)")
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # "input contained no data"
                table = np.loadtxt(f, delimiter=",", ndmin=2)
        except ValueError as err:
            raise ValueError(f"{path}: unreadable telemetry ({err})".splitlines()[0]) from None
    if table.size == 0:
        table = np.zeros((0, len(header)))
    if table.shape[1] != len(header):
        raise ValueError(f"{path}: rows have {table.shape[1]} values, the header names "
                         f"{len(header)} columns")
    return header, table


class RerunSink:
    """recording.rrd (and optionally a live viewer) via a Rerun RecordingStream."""

    def __init__(self, path: Path | None, columns: Sequence[str], *, recording_name: str,
                 spawn: bool = False, connect_url: str | None = None, chunk_rows: int = 1000,
                 model=None, kind: str | None = None, spin_slowdown: float = SPIN_SLOWDOWN,
                 tire_forces: bool = False):
        """tire_forces: also draw the car's tyre forces (a model with tvda_mj's wheels)."""
        import rerun as rr  # imported here: the CSV-only path needs no viewer stack

        self._rr = rr
        self.columns = list(columns)
        self.rec = rr.RecordingStream(application_id="tvda_mj", recording_id=recording_name)
        sinks = []
        if path is not None:
            sinks.append(rr.FileSink(str(path)))
        if spawn:
            rr.spawn(connect=False, recording=self.rec)
            sinks.append(rr.GrpcSink())
        if connect_url is not None:
            sinks.append(rr.GrpcSink(connect_url))
        self.rec.set_sinks(*sinks)
        self._chunk_rows = chunk_rows
        self._rows: list[np.ndarray] = []
        self.scene = self._tires = None
        if model is not None:
            from .rerun_scene import SceneLogger, TireForceProbe, blueprint

            self.scene = SceneLogger(model, self.rec, spin_slowdown=spin_slowdown)
            self.scene.log_geometry()
            if kind is not None:
                self.rec.send_blueprint(blueprint(kind, self.columns[1:]))
            if tire_forces:
                self._tires = TireForceProbe(model)

    def observe(self, t_s: float, data) -> None:
        """Record the 3D scene (body poses, tyre forces) at t_s."""
        if self.scene is None:
            return
        self.scene.record(t_s, data)
        if self._tires is not None:
            self.scene.record_tire_forces(t_s, *self._tires.read(data), self._tires.static_load_N)

    def write(self, row: np.ndarray) -> None:
        """Buffer one row; send a column chunk when the buffer is full."""
        self._rows.append(row.copy())
        if len(self._rows) >= self._chunk_rows:
            self.flush()

    def flush(self) -> None:
        """Send the buffered rows as one column chunk per channel."""
        if not self._rows:
            return
        rr = self._rr
        block = np.vstack(self._rows)
        self._rows.clear()
        times = rr.TimeColumn(TIMELINE, duration=block[:, 0])
        for j, name in enumerate(self.columns[1:], start=1):
            rr.send_columns(f"{ENTITY_ROOT}/{name}", indexes=[times],
                            columns=rr.Scalars.columns(scalars=block[:, j]), recording=self.rec)

    def close(self) -> None:
        """Send what is left and flush the recording to its sinks."""
        if self.scene is not None:
            self.scene.flush()
        self.flush()
        self.rec.flush()
        self.rec.disconnect()
