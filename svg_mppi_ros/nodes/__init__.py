# Copyright 2026 The svg_mppi_ros authors
# SPDX-License-Identifier: Apache-2.0
"""The ROS 2 nodes: thin wrappers turning messages into core calls and back."""
