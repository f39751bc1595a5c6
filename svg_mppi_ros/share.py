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
"""Where the package's config/ is (colcon install or source tree), and world files in it."""

from __future__ import annotations

from pathlib import Path

__all__ = ['package_share', 'resolve_world_file']


def package_share() -> list[Path]:
    """Return the folders that may hold the package's config/: its share, or the source."""
    here = Path(__file__).resolve()
    # colcon install: <prefix>/lib/pythonX.Y/site-packages/svg_mppi_ros/share.py
    share = here.parents[4] / 'share' / 'svg_mppi_ros' if len(here.parents) > 4 else None
    source = here.parents[1]
    return [p for p in (share, source) if p is not None and (p / 'config').is_dir()]


def resolve_world_file(path: str | Path) -> Path:
    """
    Find a world file: as given, else under the package's ``config/worlds`` or ``config``.

    So ``hallway.yaml`` works from any folder, for the nodes and the ``svg-mppi``
    commands alike; a missing file is returned as given (the loader names it).
    """
    given = Path(path).expanduser()
    if given.exists() or given.is_absolute():
        return given
    for root in package_share():
        for candidate in (root / 'config' / 'worlds' / given, root / 'config' / given,
                          root / given):
            if candidate.exists():
                return candidate
    return given
