#!/usr/bin/env python3
"""Write the shipped Foxglove layout, foxglove/shape_compliance.json, with foxglove-sdk's
layout classes (so that the file is in the form Foxglove reads).

    python tools/foxglove_layout.py           # rewrite the file
    python tools/foxglove_layout.py --check   # exit 1 when the file is stale

The layout: a 3D view of the robot (its description and TF) and of every body's ground-truth
pose, beside plots of sigma_d, F_sigma (per shape parameter, the first nine) and the joint
efforts (18 joints).
"""

import argparse
import json
from pathlib import Path
import sys

import foxglove.layouts as fl

LAYOUT = Path(__file__).resolve().parent.parent / 'foxglove' / 'shape_compliance.json'
SHAPE_STATE = '/shape_controller/shape_state'
SHAPE_PARAMETERS = 9
JOINTS = 18


def _plot(title: str, topic_field: str, count: int, label: str) -> fl.PlotPanel:
    return fl.PlotPanel(title=title, config=fl.PlotConfig(paths=[
        fl.PlotSeries(value=f'{topic_field}[{i}]', label=f'{label}{i + 1}',
                      timestamp_method='headerStamp')
        for i in range(count)]))


def layout() -> fl.Layout:
    """The layout."""
    three_d = fl.ThreeDeePanel(title='robot and bodies', config=fl.ThreeDeeConfig(
        follow_tf='base_link', follow_mode='follow-position',
        topics={
            '/robot_description': fl.BaseRendererUrdfTopicSettings(visible=True),
            '/sim/body_poses': fl.BaseRendererPosesTopicSettings(
                visible=True, type='axis', axis_scale=0.5),
        }))
    plots = fl.SplitContainer(direction='column', items=[
        fl.SplitItem(proportion=1, content=_plot(
            'sigma_d (desired shape)', f'{SHAPE_STATE}.desired', SHAPE_PARAMETERS, 'sigma_d ')),
        fl.SplitItem(proportion=1, content=_plot(
            'F_sigma (shape force) [N m]', f'{SHAPE_STATE}.shape_force', SHAPE_PARAMETERS,
            'F ')),
        fl.SplitItem(proportion=1, content=_plot(
            'joint efforts [N m]', '/joint_states.effort', JOINTS, 'joint ')),
    ])
    return fl.Layout(content=fl.SplitContainer(direction='row', items=[
        fl.SplitItem(proportion=1, content=three_d),
        fl.SplitItem(proportion=1, content=plots),
    ]))


def text() -> str:
    """The layout file's text: indented JSON."""
    return json.dumps(json.loads(layout().to_json()), indent=2, sort_keys=True) + '\n'


def main() -> int:
    """Write or check the file."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--check', action='store_true', help='exit 1 when the file is stale')
    args = parser.parse_args()
    want = text()
    if args.check:
        have = LAYOUT.read_text(encoding='utf-8') if LAYOUT.exists() else ''
        if have != want:
            print(f'{LAYOUT} is stale: run python tools/foxglove_layout.py', file=sys.stderr)
            return 1
        return 0
    LAYOUT.parent.mkdir(parents=True, exist_ok=True)
    LAYOUT.write_text(want, encoding='utf-8')
    print(f'{LAYOUT}: written')
    return 0


if __name__ == '__main__':
    sys.exit(main())
