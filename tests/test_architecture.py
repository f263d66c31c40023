"""The tree is the architecture (docs/architecture.md): who may import whom, what sits at the top
of the package, and what ``import omnikin`` loads."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

import omnikin

SRC = Path(__file__).resolve().parents[1] / "src" / "omnikin"

#: the only modules allowed loose at the top of the package (everything else lives in a package)
TOP_MODULES = {
    "__init__",
    "__main__",
    "_arrays",
    "_checks",
    "_display",
    "_reads",
    "budget",
    "errors",
    "files",
    "geometry",
}

#: package → packages it must never import (data flows one way)
FORBIDDEN = {
    "kinematics": {
        "simulation",
        "control",
        "targets",
        "planning",
        "sensing",
        "physics",
        "study",
        "web",
        "cli",
        "figures",
        "paper",
    },
    "geometry": {"simulation", "control", "cli"},
    "targets": {"simulation", "control", "cli", "web", "study", "paper"},
    "control": {"simulation", "cli", "web", "study", "paper", "figures"},
    # (SimulationResult.plot imports figures lazily: result -> plots is downstream)
    "simulation": {"cli", "web", "study", "paper"},
}


def _imports(path: Path) -> set[str]:
    """Top-level omnikin subpackage names a module imports (absolute or relative)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    rel = path.relative_to(SRC).with_suffix("")
    package = list(rel.parts[:-1]) if rel.name != "__init__" else list(rel.parts[:-1])
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - (node.level - 1)] if node.level > 1 else package
                names = base + (node.module.split(".") if node.module else [])
                if names:
                    found.add(names[0])
                elif node.level and not node.module:
                    found.update(alias.name for alias in node.names)
            elif node.module and node.module.startswith("omnikin."):
                found.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("omnikin."):
                    found.add(alias.name.split(".")[1])
    return found


def _modules():
    return sorted(p for p in SRC.rglob("*.py") if "data" not in p.relative_to(SRC).parts[:1])


def test_nothing_loose_at_the_top():
    loose = {p.stem for p in SRC.glob("*.py")} - TOP_MODULES
    assert not loose, f"modules at the top of src/omnikin: {sorted(loose)}; put them in a package"


def test_the_library_never_imports_the_cli():
    offenders = [
        str(p.relative_to(SRC))
        for p in _modules()
        if p.relative_to(SRC).parts[0] not in ("cli", "__main__.py") and "cli" in _imports(p)
    ]
    assert not offenders


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_data_flows_one_way(package):
    paths = (
        [SRC / f"{package}.py"]
        if (SRC / f"{package}.py").exists()
        else sorted((SRC / package).rglob("*.py"))
    )
    bad = {str(p.relative_to(SRC)): sorted(_imports(p) & FORBIDDEN[package]) for p in paths}
    assert not {k: v for k, v in bad.items() if v}


def test_import_omnikin_loads_only_the_package_itself():
    code = (
        "import sys, omnikin; "
        "print(sorted(m for m in sys.modules if m.startswith('omnikin')));"
        "print(sorted(m for m in ('yaml', 'matplotlib', 'sympy', 'control', 'scipy', 'numba')"
        " if m in sys.modules))"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], check=True, capture_output=True, text=True
    ).stdout.splitlines()
    assert out == ["['omnikin']", "[]"]


def test_dir_lists_the_public_api_and_no_internals():
    names = set(dir(omnikin))
    assert {"Robot", "simulate", "load_robot", "presets", "__version__"} <= names
    assert not names & {"budget", "files", "_checks", "_arrays", "importlib", "annotations"}
    for name in omnikin.__all__:
        assert getattr(omnikin, name) is not None


def test_unknown_attribute_is_an_attribute_error():
    with pytest.raises(AttributeError, match="has no attribute 'config'"):
        omnikin.config  # noqa: B018 - the old module path is gone (CHANGELOG 0.2.0)


def test_every_missing_extra_is_one_error_class():
    """Each optional extra's 'not installed' error is a MissingDependencyError (one except
    clause catches them all)."""
    from omnikin.errors import MissingDependencyError
    from omnikin.interop.mcap_log import McapUnavailableError
    from omnikin.physics.model import PhysicsUnavailableError
    from omnikin.planning.solver import PlanningUnavailableError
    from omnikin.study.cluster import ClusterUnavailableError
    from omnikin.web.app import WebUnavailableError

    for cls in (
        McapUnavailableError,
        PhysicsUnavailableError,
        PlanningUnavailableError,
        ClusterUnavailableError,
        WebUnavailableError,
    ):
        assert issubclass(cls, MissingDependencyError), cls
    others = [
        f"{p.relative_to(SRC)}: {line}"
        for p in SRC.rglob("*.py")
        for line in p.read_text(encoding="utf-8").splitlines()
        if line.startswith("class ")
        and "UnavailableError(" in line
        and "MissingDependencyError" not in line
    ]
    assert not others
