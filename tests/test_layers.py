"""The imports of the package point one way (docs/design.md#dependencies): every module
imports only from its own layer or lower ones, and io imports only the base layer."""

import ast
import pathlib

import pytest

import fricjam

ROOT = pathlib.Path(fricjam.__file__).parent

BASE, PHYSICS, ANALYSIS, IO, STAGES, PLOTS, CLI = range(7)
#: Layer of each module, by the longest matching name prefix.
LAYERS = {
    "fricjam": BASE, "fricjam._numeric": BASE, "fricjam.models": BASE, "fricjam.status": BASE,
    "fricjam.geometry": BASE, "fricjam.particles": BASE, "fricjam.progress": BASE,
    "fricjam.configuration": BASE, "fricjam.statistics": BASE,
    "fricjam.models.ga": PHYSICS, "fricjam.models.cs": PHYSICS, "fricjam.models.disks": PHYSICS,
    "fricjam.minimize": PHYSICS, "fricjam.protocol": PHYSICS, "fricjam.slide": PHYSICS,
    "fricjam.observables": PHYSICS,
    "fricjam.analysis": ANALYSIS, "fricjam.saddle": ANALYSIS,
    "fricjam.io": IO,
    "fricjam.stages": STAGES,
    "fricjam.plots": PLOTS,
    "fricjam.cli": CLI, "fricjam.__main__": CLI, "fricjam.api": CLI, "fricjam.records": CLI,
    "fricjam.cluster": BASE,
}


def layer(module: str) -> int:
    parts = module.split(".")
    for end in range(len(parts), 0, -1):
        name = ".".join(parts[:end])
        if name in LAYERS:
            return LAYERS[name]
    raise KeyError(f"no layer for {module}: add it to LAYERS")


def _module_name(path: pathlib.Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _type_checking_lines(tree) -> set[int]:
    lines = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            for child in ast.walk(node):
                if hasattr(child, "lineno"):
                    lines.add(child.lineno)
    return lines


def imports(path: pathlib.Path) -> set[str]:
    """The fricjam modules a source file imports, at run time (``TYPE_CHECKING`` blocks
    left out), as module names (``from . import io`` is ``fricjam.io``)."""
    module = _module_name(path)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    tree = ast.parse(path.read_text())
    skip = _type_checking_lines(tree)
    found = set()
    for node in ast.walk(tree):
        if getattr(node, "lineno", None) in skip:
            continue
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("fricjam"))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                source = ".".join(base + ([node.module] if node.module else []))
            else:
                source = node.module or ""
            if not source.startswith("fricjam"):
                continue
            if node.module is None:  # from . import io, twins: the names are modules
                found.update(f"{source}.{a.name}" for a in node.names)
            else:
                found.add(source)
    return found


SOURCES = sorted(ROOT.rglob("*.py"))


@pytest.mark.parametrize("path", SOURCES, ids=[_module_name(p) for p in SOURCES])
def test_no_module_imports_a_higher_layer(path):
    module = _module_name(path)
    own = layer(module)
    for target in imports(path):
        if target == "fricjam.__version__" or target.startswith(module + "."):
            continue
        allowed = layer(target) <= BASE if own == IO else layer(target) <= own
        assert allowed, f"{module} (layer {own}) imports {target} (layer {layer(target)})"


def test_the_checker_sees_lazy_and_relative_imports(tmp_path):
    stages = ROOT / "stages" / "contacts.py"
    found = imports(stages)
    assert "fricjam.io" in found and "fricjam.analysis" in found  # inside a function
    assert "fricjam.stages._common" in found
    assert layer("fricjam.models.ga") == PHYSICS and layer("fricjam.models") == BASE
