"""Load a :class:`sim_bridge.plant.description.RobotDescription` into PyBullet with ``loadURDF``.

The URDF is the description's ``bullet`` spelling, written once per text into a temporary
directory of this process (``loadURDF`` reads files only). Bullet reads the inertias from the
file; they are the ones it would compute from the shapes itself.

Two things differ from ``createMultiBody``, which built these robots before:

* revolute joints with limits would get Bullet joint-limit constraints; the description's
  ``bullet`` spelling writes them as continuous joints, so the joints stay free as before;
* the URDF importer gives each link's compound of shapes a collision margin of 1 mm where
  ``createMultiBody`` left 0. It only widens the broad-phase box of the link by 1 mm; the
  contacts come from the shapes inside, whose margins are the same. It cannot be set back:
  PyBullet's ``changeDynamics(collisionMargin=...)`` always applies to the base, whatever the
  link index (pybullet 3.2.7, ``b3ChangeDynamicsInfoSetCollisionMargin``).
"""

import atexit
import hashlib
import os
from pathlib import Path
import shutil
import tempfile
from typing import Dict, Optional, Sequence

import pybullet

from ..description import RobotDescription

_DIRECTORY: Optional[Path] = None
_WRITTEN: Dict[str, Path] = {}


def _remove_directory(path: Path, pid: int) -> None:
    # Forked workers inherit the handler; only the process that made the directory removes it.
    if os.getpid() == pid:
        shutil.rmtree(path, ignore_errors=True)


def urdf_file(text: str) -> Path:
    """A file holding ``text``, written once per process and text.

    :param text: a URDF document.
    :return: its path.
    """
    global _DIRECTORY
    key = hashlib.sha256(text.encode()).hexdigest()[:24]
    path = _WRITTEN.get(key)
    if path is not None and path.exists():
        return path
    if _DIRECTORY is None or not _DIRECTORY.exists():
        _DIRECTORY = Path(tempfile.mkdtemp(prefix='sim_bridge_urdf_'))
        atexit.register(_remove_directory, _DIRECTORY, os.getpid())
    path = _DIRECTORY / f'{key}.urdf'
    partial = path.with_suffix('.tmp')
    partial.write_text(text)
    partial.replace(path)
    _WRITTEN[key] = path
    return path


def load_robot(client, description: RobotDescription, base_position: Sequence[float],
               base_orientation: Sequence[float] = (0.0, 0.0, 0.0, 1.0),
               fixed_base: bool = False, self_collision: bool = False,
               visual: bool = False) -> int:
    """Load the robot; its joints are free (no motors, no limits), ready for torques.

    :param client: a ``BulletClient`` (or the ``pybullet`` module).
    :param description: the robot.
    :param base_position: world position of ``base_link``'s frame [m].
    :param base_orientation: its orientation (x, y, z, w).
    :param fixed_base: weld the base to the world.
    :param self_collision: collide non-adjacent links with each other.
    :param visual: load the visual shapes too (only useful with the GUI).
    :return: the body unique id.
    :raises RuntimeError: if PyBullet's joints are not the description's, in its order.
    """
    flags = pybullet.URDF_USE_INERTIA_FROM_FILE
    if self_collision:
        flags |= pybullet.URDF_USE_SELF_COLLISION | \
            pybullet.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT
    path = urdf_file(description.urdf('bullet', visuals=visual))
    body = client.loadURDF(str(path), list(base_position), list(base_orientation),
                           useFixedBase=bool(fixed_base), flags=flags)
    n = client.getNumJoints(body)
    names = [client.getJointInfo(body, j)[1].decode() for j in range(n)]
    if names != description.joint_names:
        raise RuntimeError(f'PyBullet loaded joints {names}, the description has '
                           f'{description.joint_names}')
    # PyBullet drives revolute joints with a velocity motor by default; it would hold the
    # joints rigidly and hide the spring, so switch it off before using TORQUE_CONTROL.
    client.setJointMotorControlArray(body, list(range(n)), pybullet.VELOCITY_CONTROL,
                                     forces=[0.0] * n)
    return body
