# Copyright 2026 The svg_mppi_ros authors
# SPDX-License-Identifier: Apache-2.0
"""Benchmarks, their statistics and pictures (the only place that plots)."""
