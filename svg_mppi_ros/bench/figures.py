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
"""Pictures of worlds, roadmaps and plans (matplotlib, no display needed)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use('Agg')

from matplotlib import cm, colorbar, colors  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
import matplotlib.patches as mpatches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from svg_mppi_ros.geometry import inflate_box, obstacle_corners  # noqa: E402
from svg_mppi_ros.planning.roadmap import NodeKind, Plan, PlannerSettings, RoadMap  # noqa: E402
from svg_mppi_ros.world import World  # noqa: E402

__all__ = ['draw_world', 'plot_plan', 'save_figure', 'save_plan_figure', 'save_run_animation',
           'save_run_figure']

_MASS_CMAP = plt.get_cmap('YlOrBr')
_COST_CMAP = plt.get_cmap('plasma')
_FORCE_CMAP = plt.get_cmap('viridis')      # dark at low force: visible on white
_STATIC = '0.25'
# A box the monitor marked immovable during a run (the GIF shows the belief change).
_MARKED = 'tab:red'


def _colour_bar(ax: plt.Axes, mappable, label: str, index: int) -> 'colorbar.Colorbar':
    """Add a labelled colour bar of its own to the right of ``ax`` (the ``index``-th)."""
    from mpl_toolkits.axes_grid1 import make_axes_locatable
    divider = getattr(ax, '_svg_divider', None) or make_axes_locatable(ax)
    ax._svg_divider = divider
    cax = divider.append_axes('right', size='1.6%', pad=0.12 if index == 0 else 0.55)
    bar = ax.figure.colorbar(mappable, cax=cax)
    bar.set_label(label, fontsize=7)
    bar.ax.tick_params(labelsize=6)
    return bar


def _legend_below(ax: plt.Axes, handles: list, columns: int = 5) -> None:
    """One legend entry per glyph, under the axes."""
    ax.legend(handles=handles, loc='upper center', bbox_to_anchor=(0.5, -0.13),
              ncol=columns, fontsize=7, frameon=False)


def draw_world(ax: plt.Axes, world: World, settings: PlannerSettings,
               show_margins: bool = True, label: bool = True, obstacles: bool = True) -> list:
    """
    Draw the room, the obstacles shaded by believed mass and their inflated margins.

    Static obstacles are dark grey; obstacles at or above the mass threshold are
    hatched (the planner will not push them). Returns the legend handles of what it
    drew, one per glyph.
    """
    b = world.bounds
    ax.add_patch(mpatches.Rectangle((b.x_min, b.y_min), b.width, b.height, fill=False,
                                    lw=1.0, ec='0.3', ls='--'))
    norm = colors.Normalize(vmin=0.0, vmax=max(settings.mass_threshold * 1.2, 1.0))
    for obstacle in world.obstacles if obstacles else ():
        corners = obstacle_corners(obstacle)
        if show_margins:
            ax.add_patch(mpatches.Polygon(inflate_box(corners, settings.safety_margin),
                                          closed=True, fill=False, lw=0.6, ec='0.55',
                                          ls=(0, (3, 2))))
        if obstacle.static or obstacle.mass is None:
            face, hatch = _STATIC, None
        else:
            face = _MASS_CMAP(norm(obstacle.mass))
            hatch = '//' if not obstacle.is_movable(settings.mass_threshold) else None
        ax.add_patch(mpatches.Polygon(corners, closed=True, fc=face, ec='0.1', lw=0.8,
                                      hatch=hatch))
        if label and not obstacle.static and obstacle.mass is not None:
            ax.text(obstacle.pose.x, obstacle.pose.y, f'{obstacle.mass:.0f}', ha='center',
                    va='center', fontsize=6, color='k')
    start = world.robot.start
    ax.add_patch(mpatches.Rectangle((start.x - world.robot.size[0] / 2,
                                     start.y - world.robot.size[1] / 2),
                                    world.robot.size[0], world.robot.size[1],
                                    angle=np.degrees(start.yaw), rotation_point='center',
                                    fill=False, ec='tab:blue', lw=1.2))
    ax.plot(*world.goal, marker='*', ms=14, color='tab:red', mec='k', zorder=6)
    pad = 0.3
    ax.set_xlim(b.x_min - pad, b.x_max + pad)
    ax.set_ylim(b.y_min - pad, b.y_max + pad)
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    bar = _colour_bar(ax, cm.ScalarMappable(norm=norm, cmap=_MASS_CMAP),
                      'believed box mass [kg] (pushed below the line)', 0)
    bar.ax.axhline(settings.mass_threshold, color='k', lw=1.0)
    handles = [Line2D([], [], color='0.3', lw=1.0, ls='--', label='room bounds'),
               mpatches.Patch(fc='none', ec='tab:blue', lw=1.2, label='robot at its start'),
               Line2D([], [], marker='*', ms=10, color='tab:red', mec='k', ls='',
                      label='goal')]
    if obstacles:
        handles += [
            mpatches.Patch(fc=_MASS_CMAP(0.4), ec='0.1', label='movable box (mass in kg)'),
            mpatches.Patch(fc=_MASS_CMAP(0.95), ec='0.1', hatch='//',
                           label=f'box of {settings.mass_threshold:g} kg or more'),
            mpatches.Patch(fc=_STATIC, ec='0.1', label='static obstacle (wall)')]
        if show_margins:
            handles.append(Line2D([], [], color='0.55', lw=0.8, ls=(0, (3, 2)),
                                  label=f'margin r = {settings.safety_margin:g} m'))
    return handles


def save_figure(fig: plt.Figure, path: str | Path) -> None:
    """Write ``fig`` to ``path`` (parent folders created) and release it."""
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(target)
    plt.close(fig)


def _face(obstacle, settings: PlannerSettings):
    """Fill colour of an obstacle: dark grey if static, else shaded by believed mass."""
    if obstacle.static or obstacle.mass is None:
        return _STATIC
    return _MASS_CMAP(min(1.0, obstacle.mass / (settings.mass_threshold * 1.2)))


def draw_roadmap(ax: plt.Axes, roadmap: RoadMap) -> list:
    """Draw the roadmap's edges and nodes, passage nodes by their cost; return handles."""
    handles = []
    if len(roadmap.edges):
        segs = roadmap.nodes[roadmap.edges]
        ax.add_collection(LineCollection(segs, colors='tab:gray', lw=0.35, alpha=0.6, zorder=2))
        handles.append(Line2D([], [], color='tab:gray', lw=0.6, alpha=0.8,
                              label=f'graph edge ({len(roadmap.edges)})'))
    free = roadmap.kinds == NodeKind.FREE
    size = 4 if free.sum() < 400 else 1
    ax.scatter(roadmap.nodes[free, 0], roadmap.nodes[free, 1], s=size, c='tab:gray', zorder=3)
    handles.append(Line2D([], [], marker='o', ms=3, color='tab:gray', ls='',
                          label=f'graph node ({int(free.sum())})'))
    passage = roadmap.kinds == NodeKind.PASSAGE
    if np.any(passage):
        costs = roadmap.costs[passage]
        points = ax.scatter(roadmap.nodes[passage, 0], roadmap.nodes[passage, 1], s=22,
                            c=costs, cmap=_COST_CMAP, vmin=0.0, vmax=max(costs.max(), 1.0),
                            edgecolors='k', linewidths=0.4, zorder=5, marker='D')
        _colour_bar(ax, points, 'passage node cost C_z (Eq. 2)', 1)
        handles.append(Line2D([], [], marker='D', ms=5, color=_COST_CMAP(0.6), mec='k',
                              ls='', label=f'passage node ({roadmap.passage_count}), '
                                           'coloured by cost'))
    return handles


def plot_plan(world: World, roadmap: RoadMap, plan: Plan | None, settings: PlannerSettings,
              title: str = '') -> plt.Figure:
    """Return a figure of the world, the roadmap and the plan's path and waypoints."""
    aspect = world.bounds.height / max(world.bounds.width, 1e-9)
    fig, ax = plt.subplots(figsize=(10, max(3.0, 10 * aspect) + 1.6), dpi=110)
    handles = draw_world(ax, world, settings)
    handles += draw_roadmap(ax, roadmap)
    if plan is not None:
        line, = ax.plot(plan.path[:, 0], plan.path[:, 1], color='tab:green', lw=2.2,
                        zorder=7, label=f'path ({plan.length_m:.2f} m, cost {plan.cost:.2f})')
        dots = ax.scatter(plan.waypoints[:, 0], plan.waypoints[:, 1], s=14, color='white',
                          edgecolors='tab:green', zorder=8,
                          label=f'{len(plan.waypoints)} waypoints')
        handles += [line, dots]
    else:
        why = roadmap.reason or 'no path in the roadmap'
        ax.text(0.5, 0.5, f'no path: {why}', transform=ax.transAxes, ha='center',
                color='tab:red', fontsize=11, bbox={'fc': 'white', 'alpha': 0.8})
    _legend_below(ax, handles)
    ax.set_title(title or f'{world.name}: {roadmap.planner}', fontsize=9)
    fig.tight_layout()
    return fig


def save_plan_figure(path: str | Path, world: World, roadmap: RoadMap, plan: Plan | None,
                     settings: PlannerSettings, title: str = '') -> None:
    """Write :func:`plot_plan` to ``path`` (PNG)."""
    save_figure(plot_plan(world, roadmap, plan, settings, title), path)


def _marked(result) -> dict[str, float]:
    """Return the obstacles the monitor named during a run, with when it first did [s]."""
    marks: dict[str, float] = {}
    for event in getattr(result, 'events', ()) or ():
        if event.obstacle:
            marks.setdefault(event.obstacle, event.t)
    return marks


def save_run_figure(path: str | Path, world: World, result, settings: PlannerSettings) -> None:
    """
    Draw a closed-loop run as the paper's Fig. 3 and 5 do.

    Obstacles at their start poses (dashed outline) and end poses (filled; outlined in red
    where the monitor marked them immovable), every planned path (the first solid,
    replans dotted), and the executed trajectory, coloured by the contact force on the
    robot where the result has it (where the force went).
    """
    from svg_mppi_ros.geometry import box_corners
    aspect = world.bounds.height / max(world.bounds.width, 1e-9)
    fig, ax = plt.subplots(figsize=(10, max(3.0, 10 * aspect) + 1.6), dpi=110)
    handles = draw_world(ax, world, settings, obstacles=False)
    marks = _marked(result)
    for o, start, end in zip(world.obstacles, result.obstacles_start, result.obstacles_end):
        w, h = o.size[0], o.size[1]
        ax.add_patch(mpatches.Polygon(box_corners(*start, w, h), closed=True, fill=False,
                                      ec='0.4', ls='--', lw=0.8))
        marked = o.name in marks
        ax.add_patch(mpatches.Polygon(box_corners(*end, w, h), closed=True,
                                      fc=_face(o, settings), ec=_MARKED if marked else '0.1',
                                      lw=2.0 if marked else 0.8, alpha=0.9))
    handles += [mpatches.Patch(fc=_MASS_CMAP(0.4), ec='0.1',
                               label='box at the end (shade: believed mass)'),
                mpatches.Patch(fc='none', ec='0.4', ls='--', label='box at the start')]
    if marks:
        handles.append(mpatches.Patch(fc='none', ec=_MARKED, lw=2.0,
                                      label='marked immovable by the monitor'))
    for k, planned in enumerate(result.paths):
        line, = ax.plot(planned[:, 0], planned[:, 1], color='tab:green', lw=1.6,
                        ls='-' if k == 0 else ':',
                        label='first plan' if k == 0 else 'replans' if k == 1 else None)
        if k < 2:
            handles.append(line)
    traj = result.trajectory
    forces = getattr(result, 'forces', None)
    if forces is not None and len(forces) == len(traj) - 1 and len(forces):
        segments = np.stack([traj[:-1, :2], traj[1:, :2]], axis=1)
        lines = LineCollection(segments, cmap=_FORCE_CMAP, norm=plt.Normalize(0.0, 220.0),
                               lw=2.4)
        lines.set_array(np.asarray(forces, float))
        ax.add_collection(lines)
        _colour_bar(ax, lines, 'robot path: contact force on the robot [N]', 1)
        handles.append(Line2D([], [], color=_FORCE_CMAP(0.5), lw=2.4,
                              label='robot path (colour: contact force)'))
    else:
        line, = ax.plot(traj[:, 0], traj[:, 1], color='tab:blue', lw=2.0,
                        label='robot path (no force recorded)')
        handles.append(line)
    _legend_below(ax, handles)
    state = 'reached' if result.reached else result.reason
    force = ('' if not np.isfinite(result.cumulative_force_kN)
             else f'{result.cumulative_force_kN:.1f} kN, ')
    ax.set_title(f'{world.name}: {result.method}, {state} in {result.exec_time_s:.1f} s, '
                 f'{force}{result.replans} replan{"" if result.replans == 1 else "s"}',
                 fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)


def save_run_animation(path: str | Path, world: World, result, settings: PlannerSettings,
                       frame_step_s: float = 0.8, dt: float = 0.08) -> None:
    """Write a GIF of a run: obstacles, robot and its trail, one frame per ``frame_step_s``."""
    from matplotlib.animation import FuncAnimation, PillowWriter
    from svg_mppi_ros.geometry import box_corners
    traj = result.trajectory
    poses = result.obstacle_trajectory
    if poses is None:
        raise ValueError('the run has no obstacle trajectory to animate')
    every = max(1, int(round(frame_step_s / dt)))
    frames = list(range(0, len(traj), every))
    if frames[-1] != len(traj) - 1:
        frames.append(len(traj) - 1)
    aspect = world.bounds.height / max(world.bounds.width, 1e-9)
    fig, ax = plt.subplots(figsize=(8, max(2.5, 8 * aspect) + 0.6), dpi=80)
    draw_world(ax, world, settings, obstacles=False)
    for planned in result.paths:
        ax.plot(planned[:, 0], planned[:, 1], color='tab:green', lw=1.0, ls=':')
    boxes = []
    for o in world.obstacles:
        patch = mpatches.Polygon(np.zeros((4, 2)), closed=True, fc=_face(o, settings),
                                 ec='0.1', lw=0.8)
        ax.add_patch(patch)
        boxes.append((o, patch))
    robot = mpatches.Polygon(np.zeros((4, 2)), closed=True, fc='tab:blue', ec='k', alpha=0.8)
    ax.add_patch(robot)
    trail, = ax.plot([], [], color='tab:blue', lw=1.5)
    title = ax.set_title('', fontsize=9)

    marks = _marked(result)
    caption = ax.text(0.01, 0.02, '', transform=ax.transAxes, fontsize=8, color=_MARKED,
                      va='bottom', bbox={'fc': 'white', 'alpha': 0.8, 'lw': 0})

    def draw(k: int):
        t = k * dt
        for j, (o, patch) in enumerate(boxes):
            patch.set_xy(box_corners(*poses[k, j], o.size[0], o.size[1]))
            if o.name in marks and t >= marks[o.name]:     # the belief changed: immovable
                patch.set_facecolor(_MARKED)
                patch.set_hatch('//')
        said = [f'{name} marked immovable at t = {when:.1f} s'
                for name, when in marks.items() if t >= when]
        caption.set_text('; '.join(said))
        robot.set_xy(box_corners(*traj[k], world.robot.size[0], world.robot.size[1]))
        trail.set_data(traj[:k + 1, 0], traj[:k + 1, 1])
        title.set_text(f'{world.name}: {result.method}, t = {t:.1f} s')
        return [robot, trail, title, caption] + [p for _, p in boxes]

    animation = FuncAnimation(fig, draw, frames=frames, blit=False)
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    animation.save(str(target), writer=PillowWriter(fps=int(round(1.0 / frame_step_s * 4))))
    plt.close(fig)
