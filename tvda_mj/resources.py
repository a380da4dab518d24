"""Where the shipped files are: the MJCF models, the paper's scenarios and the tyre files.

`mjcf/` and `scenarios/` stay at the repository's top level (the product card's
layout); pyproject.toml maps them into the package as `tvda_mj.mjcf` and
`tvda_mj.scenarios`, so a wheel carries them and `importlib.resources` finds
them wherever the package is installed (a wheel, an editable install). A
checkout run without installing falls back to the repository's folders. The tyre
property files live inside the package (tvda_mj/data/tires, the package
`tvda_mj.data.tires` of pyproject.toml) and are found the same way.
"""

from __future__ import annotations

import importlib.resources
from pathlib import Path

VERSION = "0.1.0"
"""tvda_mj's version: pyproject.toml reads it from here (one place), the run markers write
it (tvda_mj.run.rundir) without asking importlib.metadata (10-25 ms a run)."""

_REPOSITORY = Path(__file__).resolve().parent.parent


def _shipped(package: str, folder: str) -> Path:
    try:
        found = importlib.resources.files(f"tvda_mj.{package}")
    except ModuleNotFoundError:
        found = None
    if found is not None:
        # a namespace package may span several folders; the files are in the one holding them
        for candidate in getattr(found, "_paths", [found]):
            path = Path(str(candidate))
            if path.is_dir() and any(path.iterdir()):
                return path
    return _REPOSITORY / folder


def mjcf_dir() -> Path:
    """The folder of axle.xml, rig.xml, vehicle.xml and scene.xml."""
    return _shipped("mjcf", "mjcf")


def scenarios_dir() -> Path:
    """The folder of the paper's scenario files (*.toml)."""
    return _shipped("scenarios", "scenarios")


def tires_dir() -> Path:
    """The folder of the shipped tyre property files (*.tir) and their licenses."""
    return _shipped("data.tires", "tvda_mj/data/tires")
