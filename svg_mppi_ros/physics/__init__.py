# Copyright 2026 The svg_mppi_ros authors
# SPDX-License-Identifier: Apache-2.0
"""The planar pybullet model shared by the simulator and the rollouts."""
