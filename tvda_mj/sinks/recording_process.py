"""The Rerun sink in a process of its own: recording.rrd written beside the simulation.

Opening a recording costs mostly the import of the rerun package (0.4-0.6 s of Python,
which holds the GIL), and sending the rows and the 3D scene ~0.035 ms a row.
`ForkedRerunSink` hands that work to a writer child of role "rrd"
(tvda_mj.sinks.recorder): the one `tvda run` prestarted at its very start, else one
forked now. The child opens a RerunSink with the same arguments (the model as its
SceneModel, all the 3D scene reads of it, so the child never imports MuJoCo) and
replays on it what the run hands over (tvda_mj.sinks.forked_sink): the recording's
content is the one a RerunSink of the run's own would write.

The run loop uses it only where a fork is safe (`can_fork`: Linux, no other thread
running, Rerun not started in this process) or a child was prestarted; otherwise it
opens a RerunSink in place. The child ignores SIGINT and SIGTERM: it ends when the
parent closes the channel, at the end of the run or when the parent dies, and keeps
every slot it was told of.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from tvda_mj.sinks.forked_sink import ForkedSink
from tvda_mj.sinks.recorder import WriterProcess, can_fork
from tvda_mj.sinks.scene_model import SceneModel

__all__ = ["ForkedRerunSink", "RecordingOpenError", "can_fork"]


class RecordingOpenError(RuntimeError):
    """The recording could not be opened (the child's RerunSink raised)."""


class ForkedRerunSink(ForkedSink):
    """A RerunSink (tvda_mj.sinks.recording) run by a writer child; used as one.

    Args:
        path, columns, **kwargs: RerunSink's arguments (a recording file; a live viewer
            is opened in place by the run loop, so that a bad URL fails before the run).
        process: the writer child to use (a prestarted one); None: fork one now.

    Raises:
        RecordingOpenError: the arguments do not fit the shared memory, or the child has
            gone before it was given them.
    """

    def __init__(self, path: Path | None, columns: Sequence[str], *,
                 process: WriterProcess | None = None, **kwargs: Any):
        if kwargs.get("model") is not None:  # what the scene reads: the child needs no MuJoCo
            kwargs = {**kwargs, "model": SceneModel.of(kwargs["model"])}
        super().__init__("rrd", path, columns, process=process,
                         wants_snapshots=kwargs.get("model") is not None,
                         open_error=RecordingOpenError, **kwargs)
