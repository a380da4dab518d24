"""Slots of shared memory that carry a run's sink calls to its recorder process.

A slot is one logged instant as the run loop hands it to a sink: a telemetry row
(`write`) and/or the pose snapshot of the same instant (`observe`). The slots of a ring
live in float64 memory shared by the parent and the recorder child
(tvda_mj.sinks.recorder) and are used in turn (slot i of the run in ring place
i % capacity). A slot is laid out as

    [has_row, has_snapshot, t_s, row (n_columns), snapshot fields (SNAPSHOT_FIELDS order)]

with the snapshot fields that the plant fills (the bench has no tyre fields) each
flattened; `layout` is what both sides need to agree on. Values are copied, never
converted: a row or a snapshot comes back byte for byte.
"""

from __future__ import annotations

import dataclasses
from typing import Iterator

import numpy as np

from tvda_mj.plants.snapshot import PoseSnapshot

SNAPSHOT_FIELDS = tuple(f.name for f in dataclasses.fields(PoseSnapshot))
"""The fields of a PoseSnapshot, in the order a slot holds them."""

_HEAD = 3  # has_row, has_snapshot, t_s


def snapshot_shapes(snapshot: PoseSnapshot | None) -> dict[str, tuple[int, ...] | None]:
    """Each snapshot field's shape (None: the plant leaves it out); all None without one."""
    return {name: None if snapshot is None or getattr(snapshot, name) is None
            else tuple(getattr(snapshot, name).shape) for name in SNAPSHOT_FIELDS}


class SlotRing:
    """A ring of slots in `buffer` from byte `offset` on.

    Args:
        buffer: the shared memory (an mmap).
        offset: where the ring starts, bytes (a multiple of 8).
        n_columns: values of a telemetry row.
        shapes: snapshot_shapes of the snapshots it carries.
    """

    def __init__(self, buffer, offset: int, n_columns: int,
                 shapes: dict[str, tuple[int, ...] | None]):
        self.n_columns = n_columns
        self.shapes = dict(shapes)
        self._fields: list[tuple[str, int, int, tuple[int, ...]]] = []
        start = _HEAD + n_columns
        for name in SNAPSHOT_FIELDS:
            shape = self.shapes.get(name)
            if shape is not None:
                size = int(np.prod(shape))
                self._fields.append((name, start, start + size, shape))
                start += size
        self.slot_values = start
        self.capacity = (len(buffer) - offset) // (8 * start)
        if self.capacity < 2:
            raise ValueError(f"the recorder's shared memory holds {self.capacity} slots of "
                             f"{8 * start} bytes after {offset} bytes of arguments; needs 2")
        self._slots = np.frombuffer(buffer, dtype=np.float64, count=self.capacity * start,
                                    offset=offset).reshape(self.capacity, start)

    def clear(self, i: int) -> None:
        """Slot i empty (neither row nor snapshot yet)."""
        self._slots[i % self.capacity, :2] = 0.0

    def put_row(self, i: int, row: np.ndarray) -> None:
        """The row of slot i (copied)."""
        slot = self._slots[i % self.capacity]
        slot[0] = 1.0
        slot[_HEAD:_HEAD + self.n_columns] = row

    def has_snapshot(self, i: int) -> bool:
        """Whether slot i holds its snapshot already."""
        return bool(self._slots[i % self.capacity, 1])

    def put_snapshot(self, i: int, t_s: float, snapshot: PoseSnapshot) -> None:
        """The snapshot of slot i at time t_s (copied); its fields must match the layout."""
        if snapshot_shapes(snapshot) != self.shapes:
            raise ValueError(f"snapshot fields {snapshot_shapes(snapshot)} do not match the "
                             f"recording's layout {self.shapes}")
        slot = self._slots[i % self.capacity]
        for name, a, b, _ in self._fields:
            slot[a:b] = getattr(snapshot, name).reshape(-1)
        self.mark_snapshot(i, t_s)

    def snapshot_views(self, i: int) -> PoseSnapshot:
        """Slot i's snapshot fields as arrays of the shared memory itself: a plant's
        snapshot(out=...) writes into them, no copy; then mark_snapshot."""
        slot = self._slots[i % self.capacity]
        views = dict.fromkeys(SNAPSHOT_FIELDS)
        for name, a, b, shape in self._fields:
            views[name] = slot[a:b].reshape(shape)
        return PoseSnapshot(**views)

    def mark_snapshot(self, i: int, t_s: float) -> None:
        """Slot i holds its snapshot (written into snapshot_views), at time t_s."""
        slot = self._slots[i % self.capacity]
        slot[1] = 1.0
        slot[2] = t_s

    def batches(self, start: int, stop: int) -> Iterator[tuple[np.ndarray | None, np.ndarray,
                                                              dict[str, np.ndarray | None]]]:
        """Slots start .. stop - 1 in blocks (split where the ring wraps around), each as
        the calls of its slots made together: (rows (k, n_columns) or None, snapshot times
        (k,), each snapshot field stacked (k, ...) or None), all copies; where the block's
        slots do not all hold the same calls (a row and/or a snapshot), one batch a slot."""
        i = start
        while i < stop:
            first = i % self.capacity
            k = min(stop - i, self.capacity - first)
            block = self._slots[first:first + k]
            uniform = (block[:, 0] == block[0, 0]).all() and (block[:, 1] == block[0, 1]).all()
            if not uniform:
                block, k = block[:1], 1
            rows = block[:, _HEAD:_HEAD + self.n_columns].copy() if block[0, 0] else None
            fields = dict.fromkeys(SNAPSHOT_FIELDS)
            if block[0, 1]:
                for name, a, b, shape in self._fields:
                    fields[name] = block[:, a:b].reshape((k, *shape)).copy()
            yield rows, block[:, 2].copy(), fields if block[0, 1] else None
            i += k

    def calls(self, i: int) -> Iterator[tuple[bool, float, np.ndarray | PoseSnapshot]]:
        """The sink calls of slot i, in order, as (is_row, t_s, row or PoseSnapshot); each
        array a copy (the slot is reused once the child has consumed it)."""
        slot = self._slots[i % self.capacity]
        if slot[0]:
            yield True, 0.0, slot[_HEAD:_HEAD + self.n_columns].copy()
        if slot[1]:
            values = dict.fromkeys(SNAPSHOT_FIELDS)
            for name, a, b, shape in self._fields:
                values[name] = slot[a:b].reshape(shape).copy()
            yield False, float(slot[2]), PoseSnapshot(**values)
