# Copyright 2026 The svg_mppi_ros authors
# SPDX-License-Identifier: Apache-2.0
"""SVG-MPPI: pushing through clutter with movability awareness (ROS-free core)."""

__version__ = '0.1.0'
