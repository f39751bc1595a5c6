# Copyright 2026 The svg_mppi_ros authors
# SPDX-License-Identifier: Apache-2.0
from pathlib import Path

from ament_pep257.main import main
import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.linter
@pytest.mark.pep257
def test_pep257():
    rc = main(argv=[str(REPO / 'svg_mppi_ros'), str(REPO / 'test')])
    assert rc == 0, 'Found code style errors / warnings'
