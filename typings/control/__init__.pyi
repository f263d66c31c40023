# A partial stub of python-control (checked against control 0.10.2): the names omnikin uses.
# python-control ships no type information (no py.typed) and its functions take *args/**kwargs;
# without a stub, a type checker that does not see the package in its environment resolves
# `import control` to omnikin's own `control` subpackage and reports `ss`, `lqr` and `dlqr` as
# unknown.  Anything not listed here is typed Any through the module's and the class's
# __getattr__ (typeshed's convention for an incomplete stub).  Used only by the type checker
# (pyrightconfig.json "stubPath").

from typing import Any

import numpy as np

def __getattr__(name: str) -> Any: ...

class StateSpace:
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    dt: Any
    ninputs: int
    nstates: int
    noutputs: int
    def __getattr__(self, name: str) -> Any: ...

def ss(*args: Any, **kwargs: Any) -> StateSpace: ...
def lqr(*args: Any, **kwargs: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...
def dlqr(*args: Any, **kwargs: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...
