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
"""Import pybullet without the banner it prints to stderr ("pybullet build time: ...")."""

from __future__ import annotations

import ctypes
import os
import sys
from types import ModuleType

__all__ = ['import_pybullet']


def import_pybullet() -> ModuleType:
    """
    Return the pybullet module, imported with the process's stderr silenced.

    pybullet prints its build time with C stdio when it is first imported, into every
    command's output (``--help`` included) and every node's log. File descriptor 2
    points to /dev/null for the import only, and C stdio is flushed before it is
    restored. An import error still reaches the user: it is raised after the restore.
    """
    if 'pybullet' in sys.modules:
        return sys.modules['pybullet']
    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (AttributeError, OSError, ValueError):     # no usable stderr: nothing to hide
        import pybullet
        return pybullet
    try:
        with open(os.devnull, 'wb') as null:
            os.dup2(null.fileno(), 2)
            try:
                import pybullet
            finally:
                try:
                    ctypes.CDLL(None).fflush(None)
                except (AttributeError, OSError):
                    pass
                os.dup2(saved, 2)
    finally:
        os.close(saved)
    return pybullet
