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
"""Charts of the benchmarks: planners, Table I, the two protocols, MPPI update times, beliefs."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use('Agg')

from matplotlib import ticker  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from svg_mppi_ros.bench.figures import save_figure  # noqa: E402

__all__ = ['Belief', 'save_belief_figure', 'save_closed_loop_figure', 'save_mppi_bench_figure',
           'save_planner_bench_figure', 'save_protocols_figure']


def save_planner_bench_figure(path: str | Path, summary: dict) -> None:
    """Bar charts of success rate and mean planner time (with standard errors)."""
    names = list(summary['planners'])
    rows = [summary['planners'][n] for n in names]
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 3.4), dpi=110)
    x = np.arange(len(names))
    ax1.bar(x, [100 * r['success_rate'] for r in rows], color='tab:green')
    # No "passable" line: the share of rooms connected at r once the movable boxes are
    # gone is no bound (a push path may pass an immovable box closer than r), and a
    # planner above it looked like an error. It stays in summary.json.
    ax1.set_xticks(x, [n.upper() for n in names])
    ax1.set_ylabel('path planning success [%]')
    ax1.set_ylim(0, 105)
    ax2.bar(x, [1e3 * r['time_mean_s'] for r in rows],
            yerr=[1e3 * r['time_se_s'] for r in rows], color='tab:blue', capsize=4)
    ax2.set_xticks(x, [n.upper() for n in names])
    ax2.set_ylabel('planner time [ms] (mean ± SE)')
    ax2.set_yscale('log')
    n = rows[0]['n'] if rows else 0
    margin = summary.get('settings', {}).get('safety_margin')
    where = f', safety margin r = {margin:.2f} m' if margin is not None else ''
    fig.suptitle(f'Planner benchmark over {n} rooms{where}', fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)


def _value(row: dict | None, key: str | None) -> float:
    """Return a summary figure for a bar: 0 where there is none (no row, no successful run)."""
    v = None if row is None or key is None else row.get(key)
    return 0.0 if v is None or not np.isfinite(v) else v


def _table_i_panels(force_note: str) -> tuple:
    """Table I's three bar panels: (key, SE key, scale, the paper's key, axis label)."""
    return (('exec_success_rate', None, 100.0, 'exec_success', 'goal reached [%]'),
            ('exec_time_mean_s', 'exec_time_se_s', 1.0, 'exec_time_s',
             'execution time [s]\n(runs that reached the goal)'),
            ('force_kN_mean', 'force_kN_se', 1.0, 'force_kN',
             f'cumulative force [kN]{force_note}\n(runs that reached the goal)'))


def save_closed_loop_figure(path: str | Path, summary: dict) -> None:
    """
    Bars per method, ours beside the paper's Table I: success, time and force.

    Time and force are means (with SE) over the runs that reached the goal, as in the
    paper; each bar of ours is labelled with how many runs that is.
    """
    from svg_mppi_ros.bench.tables import PAPER_TABLE_I
    names = list(summary['methods'])
    rows = [summary['methods'][n] for n in names]
    x = np.arange(len(names))
    width = 0.38
    labels = [n.upper() for n in names]
    fig, axes = plt.subplots(1, 3, figsize=(11.5, 3.6), dpi=110)

    val = _value
    for ax, (key, se, scale, paper_key, label) in zip(axes, _table_i_panels('')):
        ours = [scale * val(r, key) for r in rows]
        errors = [val(r, se) for r in rows] if se else None
        bars = ax.bar(x - width / 2, ours, width, yerr=errors, capsize=3, color='tab:blue',
                      label='this implementation (2 CPU cores)')
        ax.bar(x + width / 2, [PAPER_TABLE_I.get(n, {}).get(paper_key, 0.0) for n in names],
               width, color='0.75', hatch='//', edgecolor='0.4', label='paper, Table I (GPU)')
        if se is None:          # the success panel: how many runs the other two average
            reached = [round(r['exec_success_rate'] * r['n']) for r in rows]
            for bar, k in zip(bars, reached):
                ax.annotate(f'{k}/{rows[0]["n"]}', (bar.get_x() + bar.get_width() / 2,
                                                    bar.get_height()),
                            ha='center', va='bottom', fontsize=6, xytext=(0, 1),
                            textcoords='offset points')
        ax.set_ylabel(label, fontsize=8)
        ax.set_xticks(x, labels, fontsize=7)
    axes[0].set_ylim(0, 110)
    axes[0].legend(fontsize=6, loc='upper left')
    n = rows[0]['n'] if rows else 0
    fig.suptitle(f'Table I: closed loop on {n} random rooms per method, ours beside the '
                 f"paper's (left: runs that reached the goal, which the other two average)",
                 fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)


def save_protocols_figure(path: str | Path, summaries: list[dict]) -> None:
    """
    Table I as bars: per method, ours under each protocol beside the paper's.

    Success over all runs; time and each protocol's own force over the runs that reached
    the goal (means with SE), as in the paper.
    """
    from svg_mppi_ros.bench.tables import PAPER_TABLE_I, PROTOCOL_LABELS
    names = list(dict.fromkeys(m for s in summaries for m in s['methods']))
    x = np.arange(len(names))
    groups = len(summaries) + 1
    width = 0.8 / groups
    colours = {'physical': 'tab:blue', 'paper': 'tab:orange'}
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8), dpi=110)

    val = _value
    for ax, (key, se, scale, paper_key, label) in zip(axes, _table_i_panels(", each protocol's")):
        for g, summary in enumerate(summaries):
            rows = [summary['methods'].get(n) for n in names]
            offset = (g - (groups - 1) / 2) * width
            protocol = str(summary['protocol'])
            bars = ax.bar(x + offset, [scale * val(r, key) for r in rows], width,
                          yerr=[val(r, se) for r in rows] if se else None, capsize=2,
                          color=colours.get(protocol, f'C{g + 2}'),
                          label=PROTOCOL_LABELS.get(protocol, protocol))
            if se is None:
                for bar, r in zip(bars, rows):
                    if r is not None:
                        ax.annotate(f'{round(r["exec_success_rate"] * r["n"])}/{r["n"]}',
                                    (bar.get_x() + bar.get_width() / 2, bar.get_height()),
                                    ha='center', va='bottom', fontsize=5, xytext=(0, 1),
                                    textcoords='offset points')
        offset = (groups - 1) / 2 * width
        ax.bar(x + offset, [PAPER_TABLE_I.get(n, {}).get(paper_key, 0.0) for n in names],
               width, color='0.75', hatch='//', edgecolor='0.4', label='paper, Table I (GPU)')
        ax.set_ylabel(label, fontsize=8)
        ax.set_xticks(x, [n.upper() for n in names], fontsize=7)
    axes[0].set_ylim(0, 110)
    axes[0].legend(fontsize=6, loc='upper left')
    rooms = ', '.join(str(s.get('rooms', '?')) for s in summaries)
    fig.suptitle(f"Table I under both protocols (rooms: {rooms}), beside the paper's",
                 fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)


def save_mppi_bench_figure(path: str | Path, summaries: dict[str, dict],
                           budget_ms: float = 64.0, period_ms: float = 80.0) -> None:
    """
    MPPI update time against K: median and p95 per benchmark, budget and period lines.

    :param summaries: label -> ``bench mppi`` summary; a summary run with anytime MPPI
        is drawn as one point per K limit at the K it reached (median), not as a curve.
    """
    fig, ax = plt.subplots(figsize=(6.4, 4.6), dpi=110)
    colours = plt.rcParams['axes.prop_cycle'].by_key()['color']
    handles = []
    for n, (label, summary) in enumerate(summaries.items()):
        rows = [r for r in summary['results'] if r.get('cycles')]
        if not rows:
            continue
        colour = colours[n % len(colours)]
        if summary.get('anytime'):
            k = [r['samples_median'] for r in rows]
            ax.plot(k, [r['update_ms_p95'] for r in rows], 'D', color=colour, ms=7)
            ax.plot(k, [r['update_ms_median'] for r in rows], 'd', color=colour, ms=6,
                    mfc='none')
            handles.append(Line2D([], [], color=colour, marker='D', ls='none',
                                  label=f'{label}: anytime, at the K it reached (p95 filled, '
                                  'median open)'))
            continue
        k = [r['K'] for r in rows]
        ax.plot(k, [r['update_ms_p95'] for r in rows], '-o', color=colour)
        ax.plot(k, [r['update_ms_median'] for r in rows], '--o', color=colour, mfc='none')
        handles.append(Line2D([], [], color=colour, marker='o',
                              label=f'{label}: fixed K (p95 solid, median dashed)'))
    ax.axhline(budget_ms, color='tab:red', ls=':', lw=1)
    ax.axhline(period_ms, color='0.3', ls='-', lw=0.8)
    handles += [Line2D([], [], color='tab:red', ls=':', label=f'update budget {budget_ms:g} ms'),
                Line2D([], [], color='0.3', ls='-', label=f'MPPI period {period_ms:g} ms')]
    ax.set_xscale('log', base=2)
    ax.set_yscale('log')
    ks = sorted({int(r['K']) for sm in summaries.values() for r in sm['results']}
                | {16, 32, 64, 128})
    ax.set_xticks(ks, [str(k) for k in ks])
    ax.xaxis.set_minor_locator(ticker.NullLocator())
    ax.yaxis.set_major_locator(ticker.FixedLocator([5, 10, 20, 40, 80, 160, 320, 640]))
    ax.yaxis.set_major_formatter(ticker.ScalarFormatter())
    ax.yaxis.set_minor_formatter(ticker.NullFormatter())
    ax.set_xlabel('samples K (anytime: the median K reached)')
    ax.set_ylabel('MPPI update time [ms]')
    ax.set_title('MPPI update time against K (T = 25, 2 physics workers)', fontsize=9)
    ax.legend(handles=handles, loc='upper center', bbox_to_anchor=(0.5, -0.16), ncol=1,
              fontsize=7, frameon=False)
    fig.tight_layout()
    save_figure(fig, path)


Belief = tuple[float, float, float, float]       # t [s], MAP, low, high [kg]


def save_belief_figure(path: str | Path, histories: dict[str, list[Belief]],
                       true_masses: dict[str, float | None], threshold: float,
                       marks: dict[str, float] | None = None, title: str = '',
                       recorded: dict[str, list[tuple[float, float]]] | None = None) -> None:
    """
    Draw each pushed box's mass belief against time: MAP, 90 % band, true mass.

    :param histories: per box, (t, MAP, low, high) whenever its belief changed [s, kg].
    :param true_masses: the line to compare with (``None``: not known, none drawn).
    :param marks: per box, when it was marked immovable (a vertical line).
    :param recorded: per box, (t, MAP) as a node published it (a bag), drawn as dots.
    """
    names = [n for n, h in histories.items() if h]
    fig, axes = plt.subplots(len(names) or 1, 1, figsize=(8.0, 1.9 * max(1, len(names)) + 0.4),
                             sharex=True, squeeze=False)
    for ax, name in zip(axes[:, 0], names):
        h = np.array(histories[name], float)
        ax.fill_between(h[:, 0], h[:, 2], h[:, 3], step='post', color='tab:blue', alpha=0.25,
                        lw=0, label='90 % interval')
        ax.step(h[:, 0], h[:, 1], where='post', color='tab:blue', lw=1.2, label='MAP')
        if recorded and recorded.get(name):
            r = np.array(recorded[name], float)
            ax.plot(r[:, 0], r[:, 1], '.', color='tab:orange', ms=3, label='published')
        true = true_masses.get(name)
        if true is not None:
            ax.axhline(true, color='k', lw=1.0, ls='--', label=f'true {true:g} kg')
        ax.axhline(threshold, color='tab:red', lw=0.8, ls=':', label=f'threshold {threshold:g} kg')
        if marks and name in marks:
            ax.axvline(marks[name], color='tab:red', lw=1.0, label='marked immovable')
        ax.set_yscale('log')
        ax.set_ylim(0.8, 1300)
        ax.set_ylabel(f'{name}\nmass [kg]', fontsize=8)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=6, loc='upper left', bbox_to_anchor=(1.01, 1.0), frameon=False)
    axes[-1, 0].set_xlabel('time [s]', fontsize=8)
    if title:
        axes[0, 0].set_title(title, fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)
