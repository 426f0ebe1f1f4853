# Copyright 2026 ugv_ps_planner developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
The package's dependency rule, checked in fresh interpreters and on the import graph.

* ``core`` imports neither CasADi nor rclpy;
* only ``ros`` imports rclpy or ROS message packages;
* ``sim`` never imports ``ros``;
* no two modules import each other, directly or in a cycle (lazy imports included);
* package.xml lists exactly the ROS packages that ``ros`` imports.
"""

import ast
from pathlib import Path
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "ugv_ps_planner"
ROS_MODULES = ("rclpy", "rosidl", "rcl_interfaces", "builtin_interfaces")


def package_modules(layer: str = ""):
    """Yield the dotted names of the package's modules (of one subpackage when given)."""
    base = PACKAGE / layer if layer else PACKAGE
    for path in sorted(base.rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        name = ".".join(rel.parts)
        yield name[: -len(".__init__")] if name.endswith(".__init__") else name


def loaded_after_import(names):
    """Import ``names`` in a fresh interpreter; return every module name it then holds."""
    code = (
        "import sys\n"
        f"for n in {list(names)!r}:\n"
        "    __import__(n)\n"
        "print('\\n'.join(sorted(sys.modules)))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=300, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    return set(proc.stdout.split())


def is_ros(name: str) -> bool:
    """Whether a module belongs to ROS: rclpy, message packages, rosidl."""
    top = name.split(".")[0]
    return top in ROS_MODULES or top.endswith("_msgs") or top.endswith("_srvs")


def test_core_imports_neither_casadi_nor_rclpy():
    loaded = loaded_after_import(package_modules("core"))
    assert "casadi" not in loaded
    assert not [m for m in loaded if is_ros(m)]


@pytest.mark.parametrize("layer", ["models", "obstacles", "ocp", "planning", "baselines", "sim",
                                   "cli"])
def test_only_ros_imports_rclpy_or_messages(layer):
    loaded = loaded_after_import(package_modules(layer))
    assert not [m for m in loaded if is_ros(m)], layer


def test_sim_never_imports_ros():
    loaded = loaded_after_import(package_modules("sim"))
    assert not [m for m in loaded if m.startswith("ugv_ps_planner.ros")]


def import_graph():
    """Map each module to the package modules it imports (top-level and lazy)."""
    names = set(package_modules())
    graph = {}
    for name in names:
        path = ROOT / (name.replace(".", "/") + ".py")
        if not path.exists():
            path = ROOT / name.replace(".", "/") / "__init__.py"
        package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
        edges = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[: len(package.split(".")) - node.level + 1]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                candidates = [target] + [f"{target}.{a.name}" for a in node.names]
            elif isinstance(node, ast.Import):
                candidates = [a.name for a in node.names]
            else:
                continue
            edges |= {c for c in candidates if c in names and c != name}
        graph[name] = edges
    return graph


def test_no_import_cycles():
    graph = import_graph()
    # A package's __init__ importing its own modules is not a cycle of responsibilities.
    for name, edges in graph.items():
        graph[name] = {e for e in edges if not name.startswith(e + ".")}
    seen, stack, cycles = set(), [], []

    def visit(node):
        if node in stack:
            cycles.append(stack[stack.index(node):] + [node])
            return
        if node in seen:
            return
        seen.add(node)
        stack.append(node)
        for nxt in sorted(graph.get(node, ())):
            visit(nxt)
        stack.pop()

    for name in sorted(graph):
        visit(name)
    assert not cycles, cycles[:3]


def test_package_xml_lists_exactly_the_imported_ros_packages():
    imported = set()
    for path in (PACKAGE / "ros").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and not node.level and node.module:
                imported.add(node.module.split(".")[0])
            elif isinstance(node, ast.Import):
                imported |= {a.name.split(".")[0] for a in node.names}
    ros_imported = {m for m in imported if is_ros(m)}
    root = ET.parse(ROOT / "package.xml").getroot()
    declared = {e.text for e in root.findall("exec_depend")}
    ros_declared = {d for d in declared if is_ros(d)}
    assert ros_declared == ros_imported
