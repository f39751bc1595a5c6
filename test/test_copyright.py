# Copyright 2026 The svg_mppi_ros authors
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
"""Licence headers as ament_copyright (``colcon test`` on the robot) judges them."""

import hashlib
import os
from pathlib import Path
import re

import pytest

REPO = Path(__file__).resolve().parents[1]

# What ament_copyright's Apache-2.0 template asks of a source file's first comment block,
# after the copyright line (compared with all runs of whitespace reduced to one space).
APACHE_HEADER = """
Licensed under the Apache License, Version 2.0 (the "License");
you may not use this file except in compliance with the License.
You may obtain a copy of the License at

    http://www.apache.org/licenses/LICENSE-2.0

Unless required by applicable law or agreed to in writing, software
distributed under the License is distributed on an "AS IS" BASIS,
WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
See the License for the specific language governing permissions and
limitations under the License.
"""
# ament_copyright's CONTRIBUTING.md template for Apache-2.0 (a repository root needs one).
APACHE_CONTRIBUTING = """
Any contribution that you make to this repository will
be under the Apache 2 License, as dictated by that
[license](http://www.apache.org/licenses/LICENSE-2.0.html):

~~~
5. Submission of Contributions. Unless You explicitly state otherwise,
   any Contribution intentionally submitted for inclusion in the Work
   by You to the Licensor shall be under the terms and conditions of
   this License, without any additional terms or conditions.
   Notwithstanding the above, nothing herein shall supersede or modify
   the terms of any separate license agreement you may have executed
   with Licensor regarding such Contributions.
~~~
"""
# sha256 of the Apache License 2.0 text (apache.org/licenses/LICENSE-2.0.txt) with all
# whitespace runs reduced to one space: LICENSE must be that text, unchanged.
APACHE_LICENSE_SHA256 = '0ffddef9e48f8a09aed5caf2d44f7ba1c1be2d9b8e0a6f693b1635b2d5566645'
COPYRIGHT = re.compile(r'^\s*copyright(?:\s+\(c\))?\s+\d{4}(?:-\d{4})?(?:,\s*\d{4})*,?\s+\S',
                       re.IGNORECASE)


def flat(text):
    return ' '.join(text.split())


def checked_files(root):
    """Return the .py files ament_copyright checks: none under '.' or '_' folders, no setup.py."""
    found = []
    for folder, dirs, files in os.walk(root):
        dirs[:] = sorted(d for d in dirs if d[0] not in '._' and d not in (
            'build', 'install', 'log'))
        for name in sorted(files):
            if name == 'setup.py' and os.path.exists(os.path.join(folder, 'package.xml')):
                continue
            if name.endswith('.py'):
                found.append(Path(folder) / name)
    return found


def header_problem(text):
    """Return why ament_copyright would refuse this file's header, or None."""
    lines = text.splitlines()
    k = 0
    while k < len(lines) and (lines[k].startswith('#!') or 'coding' in lines[k][:30]
                              or not lines[k].strip()):
        k += 1
    block = []
    while k < len(lines) and lines[k].startswith('#'):
        block.append(lines[k][2:] if lines[k].startswith('# ') else lines[k][1:])
        k += 1
    if not block:
        return 'no comment block at the top'
    copyright_at = next((i for i, line in enumerate(block) if COPYRIGHT.match(line)), None)
    if copyright_at is None:
        return 'could not find copyright notice'
    if flat(APACHE_HEADER) not in flat('\n'.join(block[copyright_at + 1:])):
        return 'license=<unknown> (the Apache-2.0 header text is not in the first comment block)'
    return None


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    main = pytest.importorskip('ament_copyright.main').main
    rc = main(argv=['.', 'test'])
    assert rc == 0, 'Found errors'


def test_every_source_file_has_the_header_ament_copyright_accepts():
    files = checked_files(REPO)
    assert len(files) > 50 and REPO / 'launch' / 'sim.launch.py' in files
    problems = {str(f.relative_to(REPO)): header_problem(f.read_text(encoding='utf-8'))
                for f in files}
    assert not {f: p for f, p in problems.items() if p}


def test_the_check_refuses_an_spdx_only_header():
    # What every file had before: ament_copyright reports license=<unknown> for it.
    spdx = '# Copyright 2026 The svg_mppi_ros authors\n# SPDX-License-Identifier: Apache-2.0\n'
    assert 'license=<unknown>' in header_problem(spdx + '"""Doc."""\n')
    assert header_problem('"""No comment at all."""\n') == 'no comment block at the top'
    good = (REPO / 'svg_mppi_ros' / 'world' / 'model.py').read_text(encoding='utf-8')
    assert header_problem(good) is None
    assert header_problem(good.replace('Copyright 2026', 'Written in 2026')).startswith(
        'could not find')


def test_repository_root_has_the_licence_and_contributing_files():
    # ament_copyright checks both in a repository root (a clone into src/ is one).
    licence = (REPO / 'LICENSE').read_text(encoding='utf-8')
    assert hashlib.sha256(flat(licence).encode()).hexdigest() == APACHE_LICENSE_SHA256
    contributing = (REPO / 'CONTRIBUTING.md').read_text(encoding='utf-8')
    assert flat(APACHE_CONTRIBUTING) in flat(contributing)
