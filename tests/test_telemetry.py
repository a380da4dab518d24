"""recording.rrd carries the same channels and values as telemetry.csv."""

from __future__ import annotations

import json
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
import rerun.chunk

REPO = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs")
    proc = subprocess.run([sys.executable, "-m", "tvda_mj", "run",
                           str(REPO / "scenarios/torque_split.toml"), "--out", str(out),
                           "--set", "scenario.duration_s=3.5",
                           "--set", "scenario.summary_times_s=[3.5]"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    return out / "torque_split"


def read_rrd(path: Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    times, values = defaultdict(list), defaultdict(list)
    for chunk in rerun.chunk.RrdReader(path).stream():
        if not chunk.entity_path.startswith("/telemetry/"):
            continue
        batch = chunk.to_record_batch()
        name = chunk.entity_path.removeprefix("/telemetry/")
        times[name].append(np.asarray(batch.column("sim_time").cast("int64")) * 1e-9)
        values[name].append(np.array([v[0] for v in batch.column("Scalars:scalars").to_pylist()]))
    return {n: (np.concatenate(times[n]), np.concatenate(values[n])) for n in times}


def test_recording_holds_every_csv_channel_with_the_same_values(run_dir):
    """Each telemetry.csv column is a scalar entity telemetry/<name> on sim_time, equal values."""
    csv = np.genfromtxt(run_dir / "telemetry.csv", delimiter=",", names=True)
    rrd = read_rrd(run_dir / "recording.rrd")
    assert set(rrd) == set(csv.dtype.names) - {"time_s"}
    for name, (t, v) in rrd.items():
        order = np.argsort(t, kind="stable")
        assert np.allclose(t[order], csv["time_s"], rtol=0, atol=1e-9), name
        assert np.array_equal(v[order], csv[name]), name


def test_csv_sink_writes_every_row_in_order_and_reads_back_exactly(tmp_path):
    """Rows spread over several writer blocks and a partial last one: all of them, in order,
    each value the same double after a round trip through the text (repr)."""
    from tvda_mj.sinks.csv_file import CsvSink

    rng = np.random.default_rng(7)
    rows = rng.normal(size=(1000, 5)) * 10.0 ** rng.integers(-8, 12, size=(1000, 5))
    rows[3] = [0.0, -0.0, np.inf, -np.inf, 1e300]
    sink = CsvSink(tmp_path / "t.csv", ["a", "b", "c", "d", "e"], block_rows=64)
    for row in rows:
        sink.write(row)
    sink.close()
    text = (tmp_path / "t.csv").read_text().splitlines()
    assert text[0] == "a,b,c,d,e" and len(text) == 1001
    back = np.array([[float(x) for x in line.split(",")] for line in text[1:]])
    assert np.array_equal(back, rows)
    assert text[1:] == [",".join(map(repr, r)) for r in rows.tolist()]


def test_csv_sink_reports_a_failed_write_at_close(tmp_path):
    """An error in the writer thread (a full disk) is raised by close(), not lost."""
    import errno

    from tvda_mj.sinks.csv_file import CsvSink

    class FullDisk:
        closed = False

        def write(self, data):
            raise OSError(errno.ENOSPC, "No space left on device")

        def close(self):
            self.closed = True

    sink = CsvSink(tmp_path / "t.csv", ["a"], block_rows=2)
    sink._file.close()
    sink._file = FullDisk()
    for x in range(5):
        sink.write(np.array([float(x)]))
    with pytest.raises(OSError, match="No space left"):
        sink.close()


def _content(path: Path) -> dict:
    """A recording's content: per (entity, static) its rows (every component's values),
    sorted; without what differs between two recordings of the same run by design (the
    recording's start time, the blueprint's random ids)."""
    import re

    from rerun.chunk import RrdReader

    uuid = re.compile(r"[0-9a-f]{8}(-[0-9a-f]{4}){3}-[0-9a-f]{12}|\[(\d+, ){15}\d+\]")
    reader = RrdReader(path)
    out: dict = {}
    for store in (None, *reader.blueprints()):
        for chunk in reader.stream() if store is None else reader.stream(store=store):
            batch = chunk.to_record_batch()
            names = [n for n in batch.schema.names
                     if not n.startswith("rerun.") and n not in ("log_time", "log_tick",
                                                                 "RecordingInfo:start_time")]
            columns = {}
            for n in names:
                column = batch.column(n)
                if str(column.type).startswith(("duration", "timestamp")):
                    column = column.cast("int64")
                columns[n] = column.to_pylist()
            key = (store is not None, uuid.sub("U", chunk.entity_path), chunk.is_static)
            for i in range(batch.num_rows):
                out.setdefault(key, []).append(tuple(sorted(
                    (n, uuid.sub("U", repr(v[i]))) for n, v in columns.items()
                    if v[i] is not None)))
    return {k: sorted(v) for k, v in out.items()}


def test_forked_recorder_records_what_a_recording_opened_in_place_records(run_dir, tmp_path):
    """`tvda run` (the recorder is forked) and run() with the RerunSink opened in place:
    the same entities, rows and values, the 3D scene and the blueprint included."""
    from tvda_mj.config.scenario import load_scenario
    from tvda_mj.run.loop import RunOptions, run
    from tvda_mj.sinks.recording_process import can_fork

    assert not can_fork()  # rerun is imported by this module: in place in any case
    scenario = load_scenario(REPO / "scenarios/torque_split.toml",
                             ["scenario.duration_s=3.5", "scenario.summary_times_s=[3.5]"])
    result = run(scenario, RunOptions(out_dir=tmp_path, progress=False))
    assert result.status == "ok"
    forked, in_place = _content(run_dir / "recording.rrd"), _content(result.run_dir /
                                                                    "recording.rrd")
    assert any(k[1].startswith("/scene/") for k in forked)  # the scene is in it
    assert forked == in_place


def test_the_cars_recording_from_its_writer_process_is_the_one_made_in_place(tmp_path):
    """The car for 12 s (1201 rows: past a 1000-row chunk; replayed in blocks) through
    `tvda run`, against run() with the RerunSink in place: the same rows, poses, tyre
    arrows and CG path strips."""
    from tvda_mj.config.scenario import load_scenario
    from tvda_mj.run.loop import RunOptions, run

    overrides = ["scenario.duration_s=12.0", "scenario.summary_times_s=[12.0]"]
    proc = subprocess.run([sys.executable, "-m", "tvda_mj", "run",
                           str(REPO / "scenarios/mu_split_tv_torque.toml"), "--out",
                           str(tmp_path / "forked")] + [a for o in overrides for a in ("--set", o)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    scenario = load_scenario(REPO / "scenarios/mu_split_tv_torque.toml", overrides)
    result = run(scenario, RunOptions(out_dir=tmp_path / "in_place", progress=False))
    summary = json.loads((tmp_path / "forked" / scenario.name / "summary.json").read_text())
    assert summary["writers"] == {"telemetry.csv": "process", "recording.rrd": "process"}
    assert result.summary["writers"] == {"telemetry.csv": "thread", "recording.rrd": "in place"}
    forked = _content(tmp_path / "forked" / scenario.name / "recording.rrd")
    in_place = _content(result.run_dir / "recording.rrd")
    assert {k[1] for k in forked} >= {"/scene/path", "/scene/tire_forces"}
    assert forked == in_place


def test_wall_breakdown_parts_are_exclusive_and_add_up_to_wall_s(run_dir):
    import json

    summary = json.loads((run_dir / "summary.json").read_text())
    parts = summary["wall_breakdown_s"]
    from tvda_mj.run.loop import WALL_PARTS

    assert set(parts) == set(WALL_PARTS) >= {"build", "open", "steps", "logging", "close"}
    assert all(v >= 0 for k, v in parts.items() if k != "other")
    assert abs(sum(parts.values()) - summary["wall_s"]) <= 1e-9 * summary["wall_s"]


def test_a_recorder_that_cannot_open_says_why_at_close(tmp_path):
    """The forked child's RerunSink raises (here: an argument it does not take) before any
    Rerun call: close() raises RecordingOpenError with the reason, the child is reaped."""
    from tvda_mj.sinks.recording_process import ForkedRerunSink, RecordingOpenError

    sink = ForkedRerunSink(tmp_path / "r.rrd", ["time_s", "a"], recording_name="x",
                           no_such_argument=1)
    sink.write(np.array([0.0, 1.0]))
    with pytest.raises(RecordingOpenError, match="no_such_argument"):
        sink.close()
    assert not (tmp_path / "r.rrd").exists()


def test_a_recording_that_cannot_open_stops_the_run_with_nothing_written(tmp_path, monkeypatch):
    """As a bad --connect URL: a ScenarioError naming the recording, no run directory."""
    import tvda_mj.run.loop as loop
    from tvda_mj.config.scenario import ScenarioError, load_scenario
    from tvda_mj.sinks.recording_process import RecordingOpenError

    class Unopenable:
        wants_snapshots = False

        def __init__(self, *args, **kwargs):
            pass

        def write(self, row):
            pass

        def close(self):
            raise RecordingOpenError("disk on fire")

    monkeypatch.setattr(loop, "can_fork", lambda: True)
    monkeypatch.setattr(loop, "ForkedRerunSink", Unopenable)
    scenario = load_scenario(REPO / "scenarios/torque_split.toml",
                             ["scenario.duration_s=0.2", "scenario.summary_times_s=[0.2]"])
    with pytest.raises(ScenarioError, match=r"recording\.rrd\): disk on fire"):
        loop.run(scenario, loop.RunOptions(out_dir=tmp_path, progress=False,
                                           recorder_process=True))
    assert list(tmp_path.iterdir()) == []


def test_a_failure_before_the_steps_reaps_the_forked_recorder(tmp_path, monkeypatch):
    """telemetry.csv cannot be opened after the recorder was forked: the run raises that
    error itself, the recorder child is reaped (no zombie) and no run directory stays."""
    import os

    import tvda_mj.run.loop as loop
    from tvda_mj.config.scenario import load_scenario
    from tvda_mj.sinks.recording_process import ForkedRerunSink

    forked: list[int] = []

    class Recorded(ForkedRerunSink):  # fails in the child before any Rerun call
        def __init__(self, path, columns, **kwargs):
            super().__init__(path, columns, **kwargs, no_such_argument=1)
            forked.append(self._process.pid)

    def unwritable(path, columns):
        raise OSError("disk full")

    monkeypatch.setattr(loop, "can_fork", lambda: True)
    monkeypatch.setattr(loop, "ForkedRerunSink", Recorded)
    monkeypatch.setattr(loop, "CsvSink", unwritable)
    scenario = load_scenario(REPO / "scenarios/torque_split.toml",
                             ["scenario.duration_s=0.2", "scenario.summary_times_s=[0.2]"])
    with pytest.raises(OSError, match="^disk full$"):
        loop.run(scenario, loop.RunOptions(out_dir=tmp_path, progress=False, rerun=True,
                                           recorder_process=True))
    assert len(forked) == 1
    with pytest.raises(ChildProcessError):
        os.waitpid(forked[0], os.WNOHANG)
    assert list(tmp_path.iterdir()) == []


def test_recorder_slots_carry_rows_and_the_cars_snapshots_bit_for_bit():
    """What the parent puts into the shared slots comes back (SlotRing.calls) as the same
    calls in the same order, every array byte-identical (tyre fields included), also where
    the ring has wrapped around and for a slot with a row only."""
    import dataclasses
    import mmap

    from conftest import vehicle_scenario
    from tvda_mj.plants.vehicle import VehiclePlant
    from tvda_mj.sinks.slot_ring import SlotRing, snapshot_shapes

    plant = VehiclePlant(vehicle_scenario(duration_s=0.2, initial_speed_kmh=30.0))
    row = np.zeros(len(plant.channels))
    ring = SlotRing(mmap.mmap(-1, 1 << 14), 64, len(row), snapshot_shapes(plant.snapshot()))
    assert 2 <= ring.capacity < 7  # the slots below wrap around
    sent, back = [], []
    for i in range(7):
        plant.advance_steps(10 * i, 10)
        plant.read(row)
        ring.clear(i)
        ring.put_row(i, row)
        calls = [(True, 0.0, row.copy())]
        if i != 3:
            t_s = 0.01 * (i + 1)
            ring.put_snapshot(i, t_s, plant.snapshot())
            calls.append((False, t_s, plant.snapshot()))
        sent += calls
        back += list(ring.calls(i))
    assert [(c[0], c[1]) for c in back] == [(c[0], c[1]) for c in sent]
    for (is_row, _, want), (_, _, got) in zip(sent, back):
        if is_row:
            assert got.tobytes() == want.tobytes()
        else:
            assert want.tire_forces is not None
            for f in dataclasses.fields(want):
                assert np.asarray(getattr(got, f.name)).tobytes() == \
                    np.asarray(getattr(want, f.name)).tobytes(), f.name


@pytest.mark.parametrize("plant_kind", ["vehicle", "rig"])
def test_a_snapshot_written_in_place_is_the_snapshot_copied(plant_kind):
    """plant.snapshot(out=...) into a shared slot's own arrays (how a writer process gets
    its poses) reads back from the slot with the bytes plant.snapshot() copies."""
    import dataclasses
    import mmap

    from conftest import rig_scenario, vehicle_scenario
    from tvda_mj.plants.rig import RigPlant
    from tvda_mj.plants.vehicle import VehiclePlant
    from tvda_mj.sinks.slot_ring import SlotRing, snapshot_shapes

    plant = (VehiclePlant(vehicle_scenario(duration_s=0.2, initial_speed_kmh=30.0))
             if plant_kind == "vehicle" else RigPlant(rig_scenario()))
    plant.advance_steps(0, 20)
    copied = plant.snapshot()
    ring = SlotRing(mmap.mmap(-1, 1 << 16), 64, 3, snapshot_shapes(copied))
    ring.clear(1)
    plant.snapshot(ring.snapshot_views(1))
    ring.mark_snapshot(1, 0.02)
    (is_row, t_s, got), = ring.calls(1)  # as the child reads it
    assert not is_row and t_s == 0.02
    for f in dataclasses.fields(copied):
        want = getattr(copied, f.name)
        assert (want is None) == (getattr(got, f.name) is None), f.name
        if want is not None:
            assert getattr(got, f.name).tobytes() == want.tobytes(), f.name


def test_recorder_slot_batches_are_the_slots_calls_in_order():
    """SlotRing.batches (how a writer process replays what it was told of) gives the rows
    and snapshots SlotRing.calls gives slot by slot, in order, byte for byte: across the
    ring's wrap-around, and a slot a slot where they differ (one without its snapshot)."""
    import mmap

    from conftest import vehicle_scenario
    from tvda_mj.plants.vehicle import VehiclePlant
    from tvda_mj.sinks.slot_ring import SlotRing, snapshot_shapes

    plant = VehiclePlant(vehicle_scenario(duration_s=0.2, initial_speed_kmh=30.0))
    row = np.zeros(len(plant.channels))
    ring = SlotRing(mmap.mmap(-1, 1 << 15), 64, len(row), snapshot_shapes(plant.snapshot()))
    first = ring.capacity - 3  # the slots below wrap around
    for i in range(first, first + ring.capacity):
        plant.advance_steps(0, 5)
        plant.read(row)
        ring.clear(i)
        ring.put_row(i, row)
        if i != first + 4:
            ring.put_snapshot(i, 0.001 * i, plant.snapshot())
    per_slot = [c for i in range(first, first + ring.capacity) for c in ring.calls(i)]
    batched = []
    for rows, times, fields in ring.batches(first, first + ring.capacity):
        k = len(times)
        batched += [("row", rows[j].tobytes()) for j in range(k)] if rows is not None else []
        if fields is not None:
            batched += [("snapshot", float(times[j]),
                         b"".join(fields[n][j].tobytes() for n in sorted(fields)
                                  if fields[n] is not None)) for j in range(k)]
    expected = [("row", item.tobytes()) if is_row else
                ("snapshot", t_s, b"".join(getattr(item, n).tobytes() for n in
                                           sorted(snapshot_shapes(item))
                                           if getattr(item, n) is not None))
                for is_row, t_s, item in per_slot]
    # a batch gives its rows, then its snapshots: each kind in the slots' order
    assert [b for b in batched if b[0] == "row"] == [e for e in expected if e[0] == "row"]
    assert [b for b in batched if b[0] != "row"] == [e for e in expected if e[0] != "row"]
    assert len(batched) == len(expected) == 2 * ring.capacity - 1
