%YAML 1.1
# Excerpt of jazzy/distribution.yaml from https://github.com/ros/rosdistro, commit
# 0006cdad667d515a8328dae16964acbaf8fe1ad7, taken 2026-12-24: the header and the
# repositories below are copied verbatim (the others are left out). See README.md.
# see REP 143: http://ros.org/reps/rep-0143.html
---
release_platforms:
  debian:
  - bookworm
  rhel:
  - '9'
  ubuntu:
  - noble
repositories:
  ament_index:
    doc:
      type: git
      url: https://github.com/ament/ament_index.git
      version: jazzy
    release:
      packages:
      - ament_index_cpp
      - ament_index_python
      tags:
        release: release/jazzy/{package}/{version}
      url: https://github.com/ros2-gbp/ament_index-release.git
      version: 1.8.1-1
    source:
      test_pull_requests: true
      type: git
      url: https://github.com/ament/ament_index.git
      version: jazzy
    status: maintained
  ament_lint:
    doc:
      type: git
      url: https://github.com/ament/ament_lint.git
      version: jazzy
    release:
      packages:
      - ament_clang_format
      - ament_clang_tidy
      - ament_cmake_clang_format
      - ament_cmake_clang_tidy
      - ament_cmake_copyright
      - ament_cmake_cppcheck
      - ament_cmake_cpplint
      - ament_cmake_flake8
      - ament_cmake_lint_cmake
      - ament_cmake_mypy
      - ament_cmake_pclint
      - ament_cmake_pep257
      - ament_cmake_pycodestyle
      - ament_cmake_pyflakes
      - ament_cmake_uncrustify
      - ament_cmake_xmllint
      - ament_copyright
      - ament_cppcheck
      - ament_cpplint
      - ament_flake8
      - ament_lint
      - ament_lint_auto
      - ament_lint_cmake
      - ament_lint_common
      - ament_mypy
      - ament_pclint
      - ament_pep257
      - ament_pycodestyle
      - ament_pyflakes
      - ament_uncrustify
      - ament_xmllint
      tags:
        release: release/jazzy/{package}/{version}
      url: https://github.com/ros2-gbp/ament_lint-release.git
      version: 0.17.3-1
    source:
      test_pull_requests: true
      type: git
      url: https://github.com/ament/ament_lint.git
      version: jazzy
    status: developed
  common_interfaces:
    doc:
      type: git
      url: https://github.com/ros2/common_interfaces.git
      version: jazzy
    release:
      packages:
      - actionlib_msgs
      - common_interfaces
      - diagnostic_msgs
      - geometry_msgs
      - nav_msgs
      - sensor_msgs
      - sensor_msgs_py
      - shape_msgs
      - std_msgs
      - std_srvs
      - stereo_msgs
      - trajectory_msgs
      - visualization_msgs
      tags:
        release: release/jazzy/{package}/{version}
      url: https://github.com/ros2-gbp/common_interfaces-release.git
      version: 5.3.6-1
    source:
      test_pull_requests: true
      type: git
      url: https://github.com/ros2/common_interfaces.git
      version: jazzy
    status: maintained
  launch:
    doc:
      type: git
      url: https://github.com/ros2/launch.git
      version: jazzy
    release:
      packages:
      - launch
      - launch_pytest
      - launch_testing
      - launch_testing_ament_cmake
      - launch_xml
      - launch_yaml
      tags:
        release: release/jazzy/{package}/{version}
      url: https://github.com/ros2-gbp/launch-release.git
      version: 3.4.9-1
    source:
      test_pull_requests: true
      type: git
      url: https://github.com/ros2/launch.git
      version: jazzy
    status: developed
  launch_ros:
    doc:
      type: git
      url: https://github.com/ros2/launch_ros.git
      version: jazzy
    release:
      packages:
      - launch_ros
      - launch_testing_ros
      - ros2launch
      tags:
        release: release/jazzy/{package}/{version}
      url: https://github.com/ros2-gbp/launch_ros-release.git
      version: 0.26.10-1
    source:
      test_pull_requests: true
      type: git
      url: https://github.com/ros2/launch_ros.git
      version: jazzy
    status: maintained
  rcl_interfaces:
    doc:
      type: git
      url: https://github.com/ros2/rcl_interfaces.git
      version: jazzy
    release:
      packages:
      - action_msgs
      - builtin_interfaces
      - composition_interfaces
      - lifecycle_msgs
      - rcl_interfaces
      - rosgraph_msgs
      - service_msgs
      - statistics_msgs
      - test_msgs
      - type_description_interfaces
      tags:
        release: release/jazzy/{package}/{version}
      url: https://github.com/ros2-gbp/rcl_interfaces-release.git
      version: 2.0.3-1
    source:
      test_pull_requests: true
      type: git
      url: https://github.com/ros2/rcl_interfaces.git
      version: jazzy
    status: maintained
  rclpy:
    doc:
      type: git
      url: https://github.com/ros2/rclpy.git
      version: jazzy
    release:
      tags:
        release: release/jazzy/{package}/{version}
      url: https://github.com/ros2-gbp/rclpy-release.git
      version: 7.1.6-1
    source:
      test_pull_requests: true
      type: git
      url: https://github.com/ros2/rclpy.git
      version: jazzy
    status: maintained
type: distribution
version: 2
