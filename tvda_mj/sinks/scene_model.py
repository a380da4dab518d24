"""What the 3D scene needs of a compiled MjModel, as plain arrays: no MuJoCo to use it.

`SceneModel.of(model)` copies out of an MjModel the fields that tvda_mj.sinks.scene
reads (geoms, meshes, materials, the body tree, the hinges), with MuJoCo's field names,
the geom types as names ("box", "cylinder", ...) and the spinning bodies found. The
recorder process of `tvda run` (tvda_mj.sinks.recorder) gets this instead of the
MjModel, so it never imports MuJoCo (0.07-0.1 s of its start); it pickles small.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    import mujoco

_ARRAYS = ("geom_group", "geom_matid", "geom_rgba", "geom_bodyid", "geom_size", "geom_dataid",
           "geom_pos", "geom_quat", "mat_rgba", "mesh_vertadr", "mesh_vertnum", "mesh_faceadr",
           "mesh_facenum", "mesh_vert", "mesh_face", "body_parentid", "body_jntadr",
           "body_quat", "jnt_qposadr", "jnt_dofadr", "jnt_axis", "jnt_pos", "qpos0")
"""MjModel fields copied as they are."""


@dataclass(frozen=True)
class SceneModel:
    """The scene's part of a compiled model (MjModel names and units; see `of`).

    Attributes:
        nbody, ngeom: counts.
        body_names, geom_names: each body's and geom's name ("" when unnamed).
        geom_kind: each geom's type, MuJoCo's mjtGeom name without "mjGEOM_", lower case.
        spinning: the spinning bodies (exactly one joint, an unlimited hinge), ascending.
        timestep: the model's timestep, s.
        geom_group ... qpos0: the MjModel arrays of the same name (_ARRAYS).
    """

    nbody: int
    ngeom: int
    body_names: tuple[str, ...]
    geom_names: tuple[str, ...]
    geom_kind: tuple[str, ...]
    spinning: tuple[int, ...]
    timestep: float
    geom_group: np.ndarray
    geom_matid: np.ndarray
    geom_rgba: np.ndarray
    geom_bodyid: np.ndarray
    geom_size: np.ndarray
    geom_dataid: np.ndarray
    geom_pos: np.ndarray
    geom_quat: np.ndarray
    mat_rgba: np.ndarray
    mesh_vertadr: np.ndarray
    mesh_vertnum: np.ndarray
    mesh_faceadr: np.ndarray
    mesh_facenum: np.ndarray
    mesh_vert: np.ndarray
    mesh_face: np.ndarray
    body_parentid: np.ndarray
    body_jntadr: np.ndarray
    body_quat: np.ndarray
    jnt_qposadr: np.ndarray
    jnt_dofadr: np.ndarray
    jnt_axis: np.ndarray
    jnt_pos: np.ndarray
    qpos0: np.ndarray

    @classmethod
    def of(cls, model: mujoco.MjModel | SceneModel) -> SceneModel:
        """The scene's fields of a compiled model (copied), or the SceneModel itself."""
        if isinstance(model, SceneModel):
            return model
        import mujoco

        kind = tuple(mujoco.mjtGeom(int(t)).name.removeprefix("mjGEOM_").lower()
                     for t in model.geom_type)
        hinge = mujoco.mjtJoint.mjJNT_HINGE
        spinning = tuple(b for b in range(1, model.nbody) if model.body_jntnum[b] == 1
                         and model.jnt_type[model.body_jntadr[b]] == hinge
                         and not model.jnt_limited[model.body_jntadr[b]])
        return cls(nbody=int(model.nbody), ngeom=int(model.ngeom),
                   body_names=tuple(model.body(b).name for b in range(model.nbody)),
                   geom_names=tuple(model.geom(g).name for g in range(model.ngeom)),
                   geom_kind=kind, spinning=spinning, timestep=float(model.opt.timestep),
                   **{name: np.array(getattr(model, name)) for name in _ARRAYS})

    def body_id(self, name: str) -> int:
        """The id of the body with this name; -1 if there is none (as mj_name2id)."""
        try:
            return self.body_names.index(name)
        except ValueError:
            return -1


assert {f.name for f in fields(SceneModel)} >= set(_ARRAYS)
