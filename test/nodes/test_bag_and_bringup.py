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
"""Recorded topics (rosbag2 via rosbags) and the bring-up without ros2 launch."""

import json
import os
from pathlib import Path
import signal
import subprocess
import time

from nav_msgs.msg import Path as PathMsg
import numpy as np
import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
HALLWAY = REPO / 'config' / 'worlds' / 'hallway.yaml'


def path_points(msg):
    return np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses])


def svg_mppi(graph, name, *args):
    """Start the installed ``svg-mppi`` with ``args`` in the graph's domain."""
    return graph.start(name, executable='svg-mppi', args=args)


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_a_bag_of_mock_vicon_replayed_into_the_planner_gives_the_live_path(
        install, tmp_path, storage):
    from rosgraph import Graph, Probe
    from svg_mppi_ros.nodes import qos
    from svg_mppi_ros.world import load_world
    world = load_world(HALLWAY)
    topics = [world.robot.topic] + [o.topic for o in world.obstacles]
    bag = tmp_path / 'vicon_bag'

    live_dir = tmp_path / 'live'
    live_dir.mkdir()
    live = Graph(install, live_dir)
    probe = Probe(live.domain)
    try:
        probe.subscribe(PathMsg, '/svg_mppi/path', qos.LATCHED_PATH)
        recorder = svg_mppi(live, 'record', 'bag', 'record', str(bag), '--duration', '8',
                            '--storage', storage, '--world', str(HALLWAY), '--topics', *topics)
        live.wait_log('record', 'recording into', 30)
        live.start('mock_vicon', f'world_file:={HALLWAY}')
        live.start('global_planner', f'world_file:={HALLWAY}', 'plan_on_start:=true')
        probe.wait_for(lambda: probe.messages('/svg_mppi/path'), 60, 'the live path')
        assert recorder.wait(60) == 0
        counts = json.loads(live.log('record').strip().splitlines()[-1])['messages']
    finally:
        probe.close()
        live.stop()
    live_path = path_points(probe.messages('/svg_mppi/path')[-1][1])
    assert set(counts) == set(topics) and min(counts.values()) > 50   # 100 Hz for a few s
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['storage_identifier'] == storage
    assert sum(t['message_count'] for t in meta['topics_with_message_count']) == sum(
        counts.values())

    replay_dir = tmp_path / 'replay'
    replay_dir.mkdir()
    replay = Graph(install, replay_dir)
    probe = Probe(replay.domain)
    try:
        probe.subscribe(PathMsg, '/svg_mppi/path', qos.LATCHED_PATH)
        # Replayed without /clock, the poses carry the recording's stamps: ages count from
        # their arrival (stamp_source receipt), or every obstacle would be long unknown.
        replay.start('global_planner', f'world_file:={HALLWAY}', 'plan_on_start:=true',
                     'stamp_source:=receipt')
        replay.wait_log('global_planner', 'waiting for the first pose', 30)
        player = svg_mppi(replay, 'play', 'bag', 'play', str(bag))
        probe.wait_for(lambda: probe.messages('/svg_mppi/path'), 60, 'the replayed path')
        assert player.wait(60) == 0
        assert json.loads(replay.log('play').strip().splitlines()[-1])['published'] == sum(
            counts.values())
    finally:
        probe.close()
        replay.stop()
    replayed = path_points(probe.messages('/svg_mppi/path')[-1][1])
    assert replayed.shape == live_path.shape
    assert np.allclose(replayed, live_path, atol=1e-9)


def test_bag_play_keeps_the_original_timing(install, tmp_path):
    """Half a second of 100 Hz poses replayed at rate 0.5 takes about a second."""
    from rosgraph import Graph
    graph = Graph(install, tmp_path)
    bag = tmp_path / 'bag'
    try:
        graph.start('mock_vicon', f'world_file:={HALLWAY}')
        recorder = svg_mppi(graph, 'record', 'bag', 'record', str(bag), '--duration', '3',
                            '--topics', '/vicon/dingo')
        assert recorder.wait(60) == 0
        meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
        recorded = meta['duration']['nanoseconds'] * 1e-9
        assert recorded > 1.0
        t0 = time.monotonic()
        player = svg_mppi(graph, 'play', 'bag', 'play', str(bag), '--rate', '2.0')
        assert player.wait(60) == 0
        elapsed = time.monotonic() - t0
    finally:
        graph.stop()
    print(f'bag of {recorded:.1f} s played at rate 2 in {elapsed:.1f} s')
    # At rate 2 the bag's span takes half as long, plus start-up (imports, 0.5 s matching).
    assert recorded / 2 <= elapsed <= recorded / 2 + 8.0, (recorded, elapsed)


def test_bag_errors_name_the_path(install, tmp_path, graph):
    missing = svg_mppi(graph, 'play', 'bag', 'play', str(tmp_path / 'nowhere'))
    assert missing.wait(60) == 2
    assert 'nowhere: not a rosbag2 folder' in graph.log('play')
    existing = tmp_path / 'taken'
    existing.mkdir()
    again = svg_mppi(graph, 'record', 'bag', 'record', str(existing), '--duration', '1')
    assert again.wait(60) == 2
    assert 'taken' in graph.log('record') and 'exists already' in graph.log('record')


def test_bringup_starts_every_node_and_stops_them_on_ctrl_c(install, graph):
    graph.env['AMENT_PREFIX_PATH'] = str(install.prefix)
    proc = svg_mppi(graph, 'bringup', 'bringup', '--sim', '--world', 'hallway.yaml')
    log = graph.wait_log('bringup', '/cmd_vel: tracking', 90)
    # It started the colcon-installed executables with the package's params file.
    assert 'params ' in log and 'svg_mppi.yaml' in log
    for name in ('mock_vicon', 'global_planner', 'controller', 'movability_monitor'):
        graph.wait_log('bringup', f'[{name}] [INFO]', 30)
    proc.send_signal(signal.SIGINT)
    try:
        code = proc.wait(60)
    except subprocess.TimeoutExpired:
        raise AssertionError('bringup did not stop in 60 s:\n' + graph.log('bringup')[-3000:])
    assert code == 0, graph.log('bringup')[-3000:]
    summary = json.loads(graph.log('bringup').strip().splitlines()[-1])
    assert set(summary['exit_codes']) == {'mock_vicon', 'global_planner', 'controller',
                                          'movability_monitor'}
    assert all(code == 0 for code in summary['exit_codes'].values()), \
        f"{summary['exit_codes']}\n" + graph.log('bringup')[-3000:]
    for name, pid in summary['pids'].items():
        with pytest.raises(ProcessLookupError):   # reaped: nothing left running
            os.kill(pid, 0)


def _bag_with(path, connections):
    """Write a bag: (topic, msgtype, msgdef or None, [cdr bytes]) per connection."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import get_typestore, Stores
    store = get_typestore(Stores.ROS2_JAZZY)
    writer = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    for topic, msgtype, msgdef, messages in connections:
        if msgdef is None:
            conn = writer.add_connection(topic, msgtype, typestore=store)
        else:
            conn = writer.add_connection(topic, msgtype, msgdef=msgdef,
                                         rihs01='RIHS01_' + '0' * 64)
        for k, data in enumerate(messages):
            writer.write(conn, 1_000_000_000 + k * 10_000_000, data)
    writer.close()


def _pose_cdr(x, y):
    from rosbags.typesys import get_typestore, Stores
    store = get_typestore(Stores.ROS2_JAZZY)
    T = store.types
    msg = T['geometry_msgs/msg/PoseStamped'](
        header=T['std_msgs/msg/Header'](stamp=T['builtin_interfaces/msg/Time'](sec=1, nanosec=0),
                                        frame_id='map'),
        pose=T['geometry_msgs/msg/Pose'](
            position=T['geometry_msgs/msg/Point'](x=x, y=y, z=0.0),
            orientation=T['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0)))
    return bytes(store.serialize_cdr(msg, 'geometry_msgs/msg/PoseStamped'))


def _hallway_bag(path, **replace):
    """Write a bag of the hallway world's bodies (``replace``: other connections per topic)."""
    topics = {'/vicon/dingo': [_pose_cdr(-3.0 + 0.1 * k, 1.5) for k in range(20)],
              '/vicon/movable1': [_pose_cdr(1.2, 2.725)],
              '/vicon/movable2': [_pose_cdr(1.6, 1.105)],
              '/vicon/movable3': [_pose_cdr(1.4, 2.015)]}
    connections = [(t, 'geometry_msgs/msg/PoseStamped', None, m) for t, m in topics.items()
                   if t not in replace]
    _bag_with(path, connections + list(replace.values()))


def test_bag_plot_takes_a_bare_world_name_from_any_folder(tmp_path, capsys, monkeypatch):
    from svg_mppi_ros import cli
    _hallway_bag(tmp_path / 'run')
    monkeypatch.chdir(tmp_path)
    code = cli.main(['bag', 'plot', 'run', '--world', 'hallway.yaml', '--png', 'run.png'])
    out, err = capsys.readouterr()
    assert code == 0, err
    summary = json.loads(out)
    assert summary['cumulative_force_kN'] is None       # not observable from topics: null
    assert (tmp_path / 'run.png').stat().st_size > 10_000


def test_bag_plot_refuses_a_world_whose_bodies_the_bag_lacks(tmp_path, capsys):
    from svg_mppi_ros import cli
    _hallway_bag(tmp_path / 'run')
    code = cli.main(['bag', 'plot', str(tmp_path / 'run'), '--world', 'replan.yaml',
                     '--png', str(tmp_path / 'run.png')])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1, err
    assert 'no poses of' in err[0] and 'another world' in err[0]
    assert not (tmp_path / 'run.png').exists()


def test_bag_plot_skips_topics_of_an_unexpected_or_unknown_type(tmp_path, capsys):
    from svg_mppi_ros import cli
    from rosbags.typesys import get_typestore, Stores
    store = get_typestore(Stores.ROS2_JAZZY)
    text = bytes(store.serialize_cdr(store.types['std_msgs/msg/String'](data='hello'),
                                     'std_msgs/msg/String'))
    bag = tmp_path / 'odd'
    _hallway_bag(bag, **{
        '/vicon/movable1': ('/vicon/movable1', 'vicon_receiver/msg/Position',    # unknown
                            'string data\n', [text]),
        '/vicon/movable2': ('/vicon/movable2', 'std_msgs/msg/String', None, [text])})  # wrong
    code = cli.main(['bag', 'plot', str(bag), '--world', str(HALLWAY),
                     '--png', str(tmp_path / 'run.png')])
    err = capsys.readouterr().err
    assert 'Traceback' not in err and 'KeyError' not in err
    assert '/vicon/movable1 holds vicon_receiver/msg/Position, expected' in err
    assert '/vicon/movable2 holds std_msgs/msg/String' in err
    # Skipped, those two boxes are not in the bag: refused, naming them.
    assert code == 2 and 'no poses of box_a, box_b' in err


def test_bag_plot_of_a_bag_without_the_robot_is_one_line_exit_2(tmp_path, capsys):
    from svg_mppi_ros import cli
    bag = tmp_path / 'norobot'
    _hallway_bag(bag, **{'/vicon/dingo': ('/vicon/other', 'geometry_msgs/msg/PoseStamped',
                                          None, [_pose_cdr(1.2, 2.7)])})
    code = cli.main(['bag', 'plot', str(bag), '--world', str(HALLWAY),
                     '--png', str(tmp_path / 'run.png')])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and 'no poses of dingo' in err[0]


def test_bag_record_warns_of_a_topic_nothing_published(install, graph, tmp_path):
    recorder = svg_mppi(graph, 'record', 'bag', 'record', str(tmp_path / 'empty'),
                        '--duration', '1', '--topics', '/no_such_topic')
    assert recorder.wait(60) == 0
    assert 'warning: no messages on /no_such_topic' in graph.log('record')
