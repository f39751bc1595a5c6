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
"""The package's layout: no module imports itself back, however indirectly."""

import ast
from pathlib import Path

import networkx as nx

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / 'svg_mppi_ros'


def module_name(path: Path, root: Path = REPO) -> str:
    parts = list(path.relative_to(root).with_suffix('').parts)
    return '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)


def resolve(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    """Return the absolute module an ``import from`` names (relative ones included)."""
    if not node.level:
        return node.module or ''
    parts = module.split('.')
    package = parts[:len(parts) - node.level + (1 if is_package else 0)]
    return '.'.join(package + ([node.module] if node.module else []))


def import_graph(package: Path = PACKAGE) -> nx.DiGraph:
    """Every import in the package, at module level or inside a function (not TYPE_CHECKING)."""
    root = package.parent
    modules = {module_name(p, root): p for p in package.rglob('*.py')}
    graph = nx.DiGraph()
    for module, path in modules.items():
        graph.add_node(module)
        tree = ast.parse(path.read_text(encoding='utf-8'))
        skipped = {id(n) for block in ast.walk(tree) if isinstance(block, ast.If)
                   and 'TYPE_CHECKING' in ast.unparse(block.test)
                   for n in ast.walk(block)}
        for node in ast.walk(tree):
            if id(node) in skipped:
                continue
            if isinstance(node, ast.Import):
                named, targets = [], [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = resolve(module, path.name == '__init__.py', node)
                named, targets = [base], [f'{base}.{a.name}' for a in node.names]
            else:
                continue
            for target in targets:
                # Importing a.b.c runs a/__init__ and a/b/__init__ first (already running
                # when the importer is inside them).
                parts = target.split('.')
                named += ['.'.join(parts[:k]) for k in range(1, len(parts) + 1)
                          if not module.startswith('.'.join(parts[:k]) + '.')]
            for name in named:       # what ``from X import n`` reads X for, X included
                if name in modules and name != module:
                    graph.add_edge(module, name)
    return graph


def test_no_module_imports_itself_back():
    graph = import_graph()
    assert 'svg_mppi_ros.world.model' in graph and graph.number_of_edges() > 100
    # The world-file parser imports geometry; geometry only reads a box's fields.
    assert graph.has_edge('svg_mppi_ros.world.file', 'svg_mppi_ros.geometry')
    assert not graph.has_edge('svg_mppi_ros.geometry', 'svg_mppi_ros.world')
    cycles = [sorted(c) for c in nx.strongly_connected_components(graph) if len(c) > 1]
    assert cycles == [], cycles


def test_the_checker_sees_a_cycle_through_a_package_and_a_function(tmp_path):
    # The check must be able to fail: a imports b inside a function, b reads a name of
    # the package p, whose __init__ imports a (relatively).
    package = tmp_path / 'p'
    package.mkdir()
    (package / '__init__.py').write_text('from . import a\n')
    (package / 'a.py').write_text('def f():\n    from p.b import g\n    return g\n')
    (package / 'b.py').write_text('from p import a\n\ndef g():\n    return a\n')
    graph = import_graph(package)
    assert [sorted(c) for c in nx.strongly_connected_components(graph) if len(c) > 1] == [
        ['p', 'p.a', 'p.b']]


def test_no_module_is_over_500_lines():
    sizes = {str(p.relative_to(REPO)): len(p.read_text(encoding='utf-8').splitlines())
             for p in PACKAGE.rglob('*.py')}
    assert len(sizes) > 50
    assert {p: n for p, n in sizes.items() if n > 500} == {}


def test_nodes_holds_only_what_needs_rclpy():
    # Each module of nodes/ (and graph/) imports rclpy or a message package, itself or
    # through a sibling that does; what needs neither belongs in the core.
    graph = import_graph()
    ros = ('rclpy', 'geometry_msgs', 'nav_msgs', 'std_msgs', 'std_srvs', 'diagnostic_msgs',
           'visualization_msgs', 'builtin_interfaces', 'rosgraph_msgs')
    layer = [m for m in graph if m.split('.')[1:2] in (['nodes'], ['graph'])
             and not m.endswith(('.nodes', '.graph'))]
    assert 'svg_mppi_ros.nodes.controller' in layer

    def imports_ros(module):
        path = PACKAGE.joinpath(*module.split('.')[1:]).with_suffix('.py')
        tree = ast.parse(path.read_text(encoding='utf-8'))
        names = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
        names += [n.module or '' for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
        return any(name.split('.')[0] in ros for name in names)

    direct = {m for m in layer if imports_ros(m)}
    needs = {m for m in layer if m in direct or any(
        d in direct for d in nx.descendants(graph, m))}
    # The ROS interface without rclpy of its own: what ros2 run starts (it takes the stop
    # signals before rclpy loads, then imports the node by name), and the topic names.
    interface = {'svg_mppi_ros.nodes.process', 'svg_mppi_ros.nodes.topics'}
    assert set(layer) - needs == interface


def test_settings_say_what_and_why_in_their_fields_not_a_long_docstring():
    # Each setting's meaning, unit and range is on its field (svg_mppi_ros/settings.py);
    # the class docstring says what the whole is for, in at most 12 lines.
    from dataclasses import fields
    from svg_mppi_ros.monitoring.estimation import EstimationSettings
    from svg_mppi_ros.monitoring.monitor import MonitorSettings
    from svg_mppi_ros.monitoring.replanning import ReplanSettings
    from svg_mppi_ros.mppi.anytime import AnytimeSettings
    from svg_mppi_ros.mppi.controller import ControllerSettings
    from svg_mppi_ros.mppi.optimizer import MPPISettings
    from svg_mppi_ros.planning import PlannerSettings
    from svg_mppi_ros.settings import specs_of
    from svg_mppi_ros.simulation.runs import RunSettings
    for cls in (EstimationSettings, MonitorSettings, AnytimeSettings, MPPISettings,
                PlannerSettings, RunSettings, ControllerSettings, ReplanSettings):
        assert len((cls.__doc__ or '').strip().splitlines()) <= 12, cls.__name__
        described = specs_of(cls)
        scalar = [f.name for f in fields(cls) if f.type in ('float', 'int', 'bool', 'str')
                  or f.type in ('float | None', 'int | None')]
        # A number or a switch without a description is a setting nobody can look up;
        # the two of ReplanSettings are the planner's, described there.
        missing = [n for n in scalar if n not in described
                   and (cls, n) not in {(ReplanSettings, 'safety_margin'),
                                        (ReplanSettings, 'node_cost_scale')}]
        assert missing == [], (cls.__name__, missing)


def test_code_carries_no_dates_or_rooms_of_its_history():
    # History (when a default changed, which room showed it) belongs in
    # docs/decisions.md and CHANGELOG.md, not in the code.
    import re
    pattern = re.compile(r'20\d\d-\d\d-\d\d|random_\d+|random rooms? \d+|before 20\d\d')
    found = []
    for path in PACKAGE.rglob('*.py'):
        for k, line in enumerate(path.read_text(encoding='utf-8').splitlines(), 1):
            if pattern.search(line) and 'Copyright' not in line:
                found.append(f'{path.relative_to(REPO)}:{k}: {line.strip()}')
    assert found == []


def test_the_robots_nodes_never_load_the_mujoco_world():
    # MuJoCo is the 'sim' extra: the planner, the controller and the monitor run without it
    # (mock_vicon loads it only when asked for: world_engine mujoco).
    graph = import_graph()
    for node in ('global_planner', 'controller', 'movability_monitor'):
        reached = nx.descendants(graph, f'svg_mppi_ros.nodes.{node}')
        assert 'svg_mppi_ros.simulation.mujoco_world' not in reached, node
