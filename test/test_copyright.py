# Copyright 2026 The svg_mppi_ros authors
# SPDX-License-Identifier: Apache-2.0
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
HEADER = ('# Copyright 2026 The svg_mppi_ros authors\n'
          '# SPDX-License-Identifier: Apache-2.0\n')


@pytest.mark.copyright
@pytest.mark.linter
def test_copyright():
    main = pytest.importorskip('ament_copyright.main').main
    rc = main(argv=['.', 'test'])
    assert rc == 0, 'Found errors'


def test_every_file_has_the_licence_header():
    files = sorted((REPO / 'svg_mppi_ros').rglob('*.py')) + sorted((REPO / 'test').rglob('*.py'))
    files.append(REPO / 'setup.py')
    missing = [str(f.relative_to(REPO)) for f in files
               if not f.read_text(encoding='utf-8').startswith(HEADER)]
    assert not missing, f'files without the licence header: {missing}'
