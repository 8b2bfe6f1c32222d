"""What one run recorded, in either mode, and how fast mode records it."""

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence

import numpy as np
import yaml

from shape_compliance.params.files import plain


class ShortRecording(ValueError):
    """A run recorded too little for an analysis; the message is one line naming the run."""


@dataclass
class Trace:
    """What one run recorded, in either mode (arrays, one row per sample).

    Controller samples (every control tick): ``t``, ``nominal`` (sigma_0), ``desired``
    (sigma_d), ``external`` (J^T tau_ext), ``shape_force`` (F_sigma), ``phase``.
    Pose samples (``pose_t``): ``positions`` (samples, bodies, 3) [m] and ``orientations``
    (samples, bodies, 4) quaternions (x, y, z, w) of every body, head first.
    """

    names: List[str]
    t: np.ndarray
    nominal: np.ndarray
    desired: np.ndarray
    external: np.ndarray
    shape_force: np.ndarray
    phase: np.ndarray
    pose_t: np.ndarray
    positions: np.ndarray
    orientations: np.ndarray
    meta: Dict[str, Any] = field(default_factory=dict)

    @property
    def source(self) -> str:
        """What the trace was read from: its bag, else its run's label, for messages."""
        return str(self.meta.get('bag') or self.meta.get('label') or 'trace')

    def require(self, what: str, control: int = 0, poses: int = 0) -> None:
        """Raise :class:`ShortRecording` unless the trace holds enough samples for `what`.

        :param what: the analysis, for the message (``'fig10 metric'``).
        :param control: controller samples (ShapeState) it needs at least.
        :param poses: pose samples (body poses) it needs at least.
        :raises ShortRecording: naming the source and each kind of sample that is short.
        """
        short = [f'{have} {kind} sample{"" if have == 1 else "s"} (needs {need})'
                 for kind, have, need in (('controller', int(np.size(self.t)), control),
                                          ('pose', int(np.size(self.pose_t)), poses))
                 if have < need]
        if short:
            raise ShortRecording(f'{self.source}: {what}: only {" and ".join(short)}')

    def save(self, path: Path) -> Path:
        """Write the trace as a compressed .npz (meta as YAML text).

        :param path: file to write.
        :return: `path`.
        """
        np.savez_compressed(path, names=np.asarray(self.names), t=self.t, nominal=self.nominal,
                            desired=self.desired, external=self.external,
                            shape_force=self.shape_force, phase=self.phase,
                            pose_t=self.pose_t, positions=self.positions.astype(np.float32),
                            orientations=self.orientations.astype(np.float32),
                            meta=np.asarray(yaml.safe_dump(plain(self.meta))))
        return Path(path)

    @classmethod
    def load(cls, path: Path) -> 'Trace':
        """Read a trace written by :meth:`save`.

        :param path: the .npz file.
        :return: the trace.
        """
        with np.load(path) as data:
            arrays = {k: data[k] for k in data.files}
        meta = yaml.safe_load(str(arrays.pop('meta')))
        names = [str(n) for n in arrays.pop('names')]
        arrays = {k: np.asarray(v, dtype=float) for k, v in arrays.items()}
        return cls(names=names, meta=meta or {}, **arrays)


class TraceRecorder:
    """Collects a :class:`Trace` tick by tick (fast mode)."""

    def __init__(self, names: Sequence[str]) -> None:
        """Start an empty recording.

        :param names: names of the shape parameters.
        """
        self.names = list(names)
        self.rows: Dict[str, List[Any]] = {k: [] for k in (
            't', 'nominal', 'desired', 'external', 'shape_force', 'phase')}
        self.pose_rows: Dict[str, List[Any]] = {'pose_t': [], 'positions': [],
                                                'orientations': []}

    def control(self, t: float, out) -> None:
        """Record one control tick.

        :param t: tick time [s].
        :param out: the controller's ControlOutput.
        """
        rows = self.rows
        rows['t'].append(t)
        rows['nominal'].append(np.array(out.nominal, dtype=float))
        rows['desired'].append(np.array(out.desired, dtype=float))
        rows['external'].append(np.array(out.external_force, dtype=float))
        rows['shape_force'].append(np.array(out.shape_force, dtype=float))
        rows['phase'].append(float(out.phase))

    def pose(self, t: float, positions: np.ndarray, orientations: np.ndarray) -> None:
        """Record one pose sample of every body.

        :param t: sample time [s].
        :param positions: (bodies, 3) [m].
        :param orientations: (bodies, 4) quaternions.
        """
        self.pose_rows['pose_t'].append(t)
        self.pose_rows['positions'].append(np.array(positions, dtype=float))
        self.pose_rows['orientations'].append(np.array(orientations, dtype=float))

    def trace(self, meta: Optional[Dict[str, Any]] = None) -> Trace:
        """The recording so far as a :class:`Trace`.

        :param meta: run description to attach.
        :return: the trace.
        """
        arrays = {k: np.asarray(v, dtype=float) for k, v in self.rows.items()}
        poses = {k: np.asarray(v, dtype=float) for k, v in self.pose_rows.items()}
        if poses['positions'].size == 0:
            poses['positions'] = np.zeros((0, 0, 3))
            poses['orientations'] = np.zeros((0, 0, 4))
        return Trace(names=self.names, meta=dict(meta or {}), **arrays, **poses)


def truncate(trace: Trace, t_end: float) -> Trace:
    """The part of a trace before `t_end` (pose samples up to and including it).

    :param trace: the trace.
    :param t_end: end time [s].
    :return: a new trace with meta['duration'] = t_end.
    """
    keep = trace.t < t_end
    pkeep = trace.pose_t <= t_end
    meta = dict(trace.meta, duration=float(t_end))
    return Trace(names=list(trace.names), t=trace.t[keep], nominal=trace.nominal[keep],
                 desired=trace.desired[keep], external=trace.external[keep],
                 shape_force=trace.shape_force[keep], phase=trace.phase[keep],
                 pose_t=trace.pose_t[pkeep], positions=trace.positions[pkeep],
                 orientations=trace.orientations[pkeep], meta=meta)
