# Copyright 2026 The svg_mppi_ros authors
# SPDX-License-Identifier: Apache-2.0
"""MPPI cost terms of the paper (Eq. 4-8) and one beyond it, one small class each."""

from svg_mppi_ros.mppi.critics.base import Critic, CriticData
from svg_mppi_ros.mppi.critics.clearance import PathClearanceCritic
from svg_mppi_ros.mppi.critics.control import ControlCritic
from svg_mppi_ros.mppi.critics.distance import WaypointDistanceCritic
from svg_mppi_ros.mppi.critics.force import ContactForceCritic
from svg_mppi_ros.mppi.critics.progress import ProgressCritic
from svg_mppi_ros.mppi.critics.rotation import RotationCritic

__all__ = ['ContactForceCritic', 'ControlCritic', 'Critic', 'CriticData',
           'PathClearanceCritic', 'ProgressCritic', 'RotationCritic', 'WaypointDistanceCritic']
