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
"""MPPI cost terms of the paper (Eq. 4-8) and one beyond it, one small class each."""

import importlib
import pkgutil

from svg_mppi_ros.mppi.critics.base import Critic, CriticData, CRITICS
from svg_mppi_ros.mppi.critics.clearance import PathClearanceCritic
from svg_mppi_ros.mppi.critics.control import ControlCritic
from svg_mppi_ros.mppi.critics.distance import WaypointDistanceCritic
from svg_mppi_ros.mppi.critics.force import ContactForceCritic
from svg_mppi_ros.mppi.critics.progress import ProgressCritic
from svg_mppi_ros.mppi.critics.rotation import RotationCritic

__all__ = ['CRITICS', 'ContactForceCritic', 'ControlCritic', 'Critic', 'CriticData',
           'PathClearanceCritic', 'ProgressCritic', 'RotationCritic', 'WaypointDistanceCritic']

# Every module here registers its critic on import (critics.base.register): a new
# critic's file is found without being named anywhere else.
for _module in pkgutil.iter_modules(__path__):
    importlib.import_module(f'{__name__}.{_module.name}')
