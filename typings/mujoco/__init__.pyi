# A partial stub of the MuJoCo Python bindings (checked against mujoco 4.2): the names omnikin
# uses, with the types the bindings' own docstrings give.  The bindings are compiled (pybind11)
# and ship no stubs, so a type checker sees none of these names; anything not listed here is
# typed Any through the module's and the classes' __getattr__ (typeshed's convention for an
# incomplete stub).  Used only by the type checker (pyrightconfig.json "stubPath").

from collections.abc import Mapping
from enum import IntEnum
from typing import Any, SupportsIndex, SupportsInt

import numpy as np
import numpy.typing as npt

def __getattr__(name: str) -> Any: ...

class MjOption:
    timestep: float
    def __getattr__(self, name: str) -> Any: ...

class MjModel:
    nu: int
    nv: int
    opt: MjOption
    jnt_type: npt.NDArray[np.int32]
    jnt_qposadr: npt.NDArray[np.int32]
    jnt_dofadr: npt.NDArray[np.int32]
    geom_type: npt.NDArray[np.int32]
    actuator_gainprm: npt.NDArray[np.float64]
    actuator_biasprm: npt.NDArray[np.float64]
    @staticmethod
    def from_xml_string(xml: str, assets: Mapping[str, bytes] | None = None) -> MjModel: ...
    def __getattr__(self, name: str) -> Any: ...

class MjWarningStat:
    lastinfo: int
    number: int

class _MjWarningStatList:
    def __getitem__(self, index: SupportsIndex) -> MjWarningStat: ...
    def __len__(self) -> int: ...

class MjData:
    time: float
    qpos: npt.NDArray[np.float64]
    qvel: npt.NDArray[np.float64]
    ctrl: npt.NDArray[np.float64]
    warning: _MjWarningStatList
    def __init__(self, model: MjModel) -> None: ...
    def __getattr__(self, name: str) -> Any: ...

class mjtWarning(IntEnum):
    mjWARN_BADQACC = ...

class mjtJoint(IntEnum):
    mjJNT_FREE = ...
    mjJNT_BALL = ...
    mjJNT_SLIDE = ...
    mjJNT_HINGE = ...

class mjtGeom(IntEnum):
    mjGEOM_ELLIPSOID = ...

class mjtObj(IntEnum):
    mjOBJ_JOINT = ...

def mj_step(m: MjModel, d: MjData, nstep: SupportsInt | SupportsIndex = 1) -> None: ...
def mj_forward(m: MjModel, d: MjData) -> None: ...
def mj_resetData(m: MjModel, d: MjData) -> None: ...
def mj_name2id(m: MjModel, type: SupportsInt | SupportsIndex, name: str) -> int: ...
def mj_fullM(m: MjModel, d: MjData, dst: npt.NDArray[np.float64]) -> None: ...
