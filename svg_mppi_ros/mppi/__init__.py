# Copyright 2026 The svg_mppi_ros authors
# SPDX-License-Identifier: Apache-2.0
"""MPPI with contact-force minimisation: sampling, rollouts, critics, optimizer."""
