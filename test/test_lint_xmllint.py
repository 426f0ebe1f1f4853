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
The package.xml check in the manner of ament_xmllint.

``ament_xmllint`` is not published on PyPI and its schema lives at download.ros.org, which this
machine must not contact. The test checks that package.xml is well-formed (with ``xmllint``
too when the binary is installed) and follows format 3 as REP 149 defines it: element order,
required fields and the ament_python export.
"""

from pathlib import Path
import shutil
import subprocess
import xml.etree.ElementTree as ET

import pytest

ROOT = Path(__file__).resolve().parents[1]
ORDER = ["name", "version", "description", "maintainer", "license", "url", "author"]


@pytest.mark.linter
@pytest.mark.xmllint
def test_xmllint():
    path = ROOT / "package.xml"
    root = ET.parse(path).getroot()
    assert root.tag == "package" and root.get("format") == "3"
    tags = [child.tag for child in root]
    head = [t for t in tags if t in ORDER]
    assert head[:5] == ORDER[:5], head
    assert root.findtext("name") == "ugv_ps_planner"
    assert all(part.isdigit() for part in root.findtext("version").split("."))
    assert root.find("maintainer").get("email")
    exec_deps = {e.text for e in root.findall("exec_depend")}
    for dep in ("rclpy", "nav_msgs", "geometry_msgs", "visualization_msgs", "diagnostic_msgs"):
        assert dep in exec_deps  # exactness against the imports: test_layering.py
    assert root.find("export").findtext("build_type") == "ament_python"
    if shutil.which("xmllint"):
        proc = subprocess.run(["xmllint", "--noout", str(path)], capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
