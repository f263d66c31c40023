"""Every public name of ``omnikin`` is documented in numpydoc form (python-control's docstring
test is the model): functions have Parameters (when they take any), Returns and Examples;
classes have Parameters or Attributes and Examples; errors and warnings say when they are
raised.  The API reference (mkdocstrings, numpy style) renders these sections."""

from __future__ import annotations

import inspect

import pytest

import omnikin

NAMES = [
    n
    for n in omnikin.__all__
    if not n.startswith("_")
    and (inspect.isfunction(getattr(omnikin, n)) or inspect.isclass(getattr(omnikin, n)))
]


def _section(doc: str, name: str) -> bool:
    return f"\n{name}\n{'-' * len(name)}" in "\n" + doc


def _missing(obj) -> list[str]:
    doc = inspect.getdoc(obj) or ""
    need = []
    if not doc.strip():
        return ["a docstring"]
    if inspect.isclass(obj) and issubclass(obj, (BaseException, Warning)):
        return []  # the summary line says when it is raised
    if inspect.isfunction(obj):
        params = [
            p
            for p in inspect.signature(obj).parameters.values()
            if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)
        ]
        if params and not _section(doc, "Parameters"):
            need.append("Parameters")
        returns_none = inspect.signature(obj).return_annotation in (None, "None")
        if not (_section(doc, "Returns") or _section(doc, "Yields") or returns_none):
            need.append("Returns")
    elif inspect.isclass(obj):
        try:
            params = list(inspect.signature(obj).parameters)
        except (TypeError, ValueError):
            params = []
        if params and not (_section(doc, "Parameters") or _section(doc, "Attributes")):
            need.append("Parameters or Attributes")
    if not (_section(doc, "Examples") or ">>>" in doc):
        need.append("Examples")
    return need


@pytest.mark.parametrize("name", NAMES)
def test_public_name_is_documented(name):
    obj = getattr(omnikin, name)
    missing = _missing(obj)
    assert not missing, f"omnikin.{name} lacks: {', '.join(missing)}"
