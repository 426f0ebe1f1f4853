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
Copyright check in the manner of ament_copyright.

``ament_copyright`` is not published on PyPI, so this test applies its rule directly: every
source file starts with a copyright notice and the Apache-2.0 license notice that package.xml
declares, and the LICENSE file is present.
"""

from pathlib import Path
import re
import xml.etree.ElementTree as ET

import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTICE = re.compile(r"^# Copyright \d{4}(-\d{4})? .+$", re.M)
LICENSE_LINE = '# Licensed under the Apache License, Version 2.0 (the "License");'


def sources():
    for folder in ("ugv_ps_planner", "test", "bench"):
        yield from sorted((ROOT / folder).rglob("*.py"))
    yield ROOT / "setup.py"


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    assert ET.parse(ROOT / "package.xml").getroot().findtext("license") == "Apache-2.0"
    assert "Apache License" in (ROOT / "LICENSE").read_text()
    missing = []
    for path in sources():
        head = "\n".join(path.read_text(encoding="utf-8").splitlines()[:16])
        if not NOTICE.search(head) or LICENSE_LINE not in head:
            missing.append(str(path.relative_to(ROOT)))
    assert not missing, "files without the copyright and license notice: " + ", ".join(missing)
