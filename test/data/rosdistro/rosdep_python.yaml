# Excerpt of rosdep/python.yaml from https://github.com/ros/rosdistro, commit
# 000730dc5f916eb05b15d3f183bd1c17bf1b4722, taken 2026-12-24: every entry below is copied
# verbatim, in the file's (alphabetical) order. The block from python3-pyaudio to
# python3-pyclipper is contiguous, so a key that would sort inside it (python3-pybullet)
# is absent from rosdistro, not only from this excerpt. See README.md.
python3-hypothesis:
  debian: [python3-hypothesis]
  fedora: [python3-hypothesis]
  gentoo: [dev-python/hypothesis]
  ubuntu: [python3-hypothesis]
python3-matplotlib:
  alpine: [py3-matplotlib]
  arch: [python-matplotlib]
  debian: [python3-matplotlib]
  fedora: [python3-matplotlib]
  gentoo: [dev-python/matplotlib]
  nixos: [python3Packages.matplotlib]
  openembedded: [python3-matplotlib@meta-python]
  opensuse: [python3-matplotlib]
  osx:
    pip:
      depends: [pkg-config, freetype, libpng12-dev]
      packages: [matplotlib]
  rhel:
    '*': ['python%{python3_pkgversion}-matplotlib']
    '7': null
  slackware: [python3-matplotlib]
  ubuntu: [python3-matplotlib]
python3-networkx:
  debian: [python3-networkx]
  fedora: [python3-networkx]
  nixos: [python3Packages.networkx]
  ubuntu: [python3-networkx]
python3-numpy:
  alpine: [py3-numpy]
  arch: [python-numpy]
  debian: [python3-numpy]
  fedora: [python3-numpy]
  gentoo: [dev-python/numpy]
  nixos: [python3Packages.numpy]
  openembedded: [python3-numpy@openembedded-core]
  opensuse: [python3-numpy]
  rhel: ['python%{python3_pkgversion}-numpy']
  ubuntu: [python3-numpy]
python3-pyaudio:
  arch: [python-pyaudio]
  debian: [python3-pyaudio]
  fedora: [python3-pyaudio]
  gentoo: [dev-python/pyaudio]
  nixos: [python3Packages.pyaudio]
  opensuse: [python3-PyAudio]
  osx:
    pip:
      packages: [pyaudio]
  ubuntu: [python3-pyaudio]
python3-pybullet-pip:
  debian:
    pip:
      packages: [pybullet]
  fedora:
    pip:
      packages: [pybullet]
  osx:
    pip:
      packages: [pybullet]
  ubuntu:
    pip:
      packages: [pybullet]
python3-pyclipper:
  debian: [python3-pyclipper]
  fedora: [python3-pyclipper]
  nixos: [python3Packages.pyclipper]
  ubuntu: [python3-pyclipper]
python3-pytest:
  alpine: [py3-pytest]
  arch: [python-pytest]
  debian: [python3-pytest]
  fedora: [python3-pytest]
  gentoo: [dev-python/pytest]
  nixos: [pythonPackages.pytest]
  openembedded: [python3-pytest@meta-python]
  opensuse: [python3-pytest]
  osx:
    pip:
      packages: [pytest]
  rhel: ['python%{python3_pkgversion}-pytest']
  ubuntu: [python3-pytest]
python3-scipy:
  arch: [python-scipy]
  debian: [python3-scipy]
  fedora: [python3-scipy]
  freebsd: [py37-scipy]
  gentoo: [sci-libs/scipy]
  macports: [py37-scipy]
  nixos: [python3Packages.scipy]
  opensuse: [python3-scipy]
  osx:
    pip:
      depends: [gfortran]
      packages: [scipy]
  rhel: ['python%{python3_pkgversion}-scipy']
  ubuntu: [python3-scipy]
python3-shapely:
  arch: [python-shapely]
  debian: [python3-shapely]
  fedora: [python3-shapely]
  gentoo: [sci-libs/Shapely]
  nixos: [python3Packages.shapely]
  osx:
    pip:
      packages: [shapely]
  rhel: [python3-shapely]
  ubuntu: [python3-shapely]
python3-yaml:
  alpine: [py3-yaml]
  arch: [python-yaml]
  debian: [python3-yaml]
  fedora: [python3-PyYAML]
  gentoo: [dev-python/pyyaml]
  nixos: [python3Packages.pyyaml]
  openembedded: [python3-pyyaml@meta-python]
  opensuse: [python3-PyYAML]
  osx:
    pip:
      packages: [pyyaml]
  rhel: ['python%{python3_pkgversion}-yaml']
  ubuntu: [python3-yaml]
