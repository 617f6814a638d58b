"""Run dump.py with LIBERO (robosuite 1.4.1 + hf-libero 0.1.4) on MuJoCo 3.17.

Two API changes between MuJoCo 3.2.7 and 3.17 break robosuite 1.4.1; both are bridged here, in
memory, without editing anything installed:

1. robosuite 1.4.1's MjModel.get_joint_qpos_addr / get_joint_qvel_addr test the joint type with
`joint_type in (mjJNT_HINGE, mjJNT_SLIDE)`. Under MuJoCo 3.17 `jnt_type[i]` is a numpy integer,
which that tuple test no longer matches, so every hinge/slide joint trips the assert. This
wrapper replaces only those two methods, in memory, with versions that compare `int(joint_type)`
(same return values otherwise).
2. The controllers call `mujoco.mj_fullM(model, dst, data.qM)`; 3.17 has no `MjData.qM` and
   takes `mj_fullM(model, data, dst)`. The controller module's `mujoco` is swapped for a view of
   the real module whose mj_fullM takes the old argument order, and robosuite's MjData gets a
   `qM` property handing that call the raw MjData. The dense mass matrix is the same one.

Then it hands over to dump.py's main.

Used for the cross-version check only (is a Cerebra-vs-LIBERO gap MuJoCo 3.17 vs 3.2.7?):
  CEREBRA_REF_VENV=$HOME/.cache/cerebra-ref/venv317 CEREBRA_MUJOCO=3.17.0 \
    CEREBRA_REF_CONFIG=$HOME/.cache/cerebra-ref/libero-config317 tools/reference/setup_venv.sh
  LIBERO_CONFIG_PATH=$HOME/.cache/cerebra-ref/libero-config317 MUJOCO_GL=egl \
    $HOME/.cache/cerebra-ref/venv317/bin/python tools/reference/libero_on_mujoco317.py \
    --suite libero_90 --tasks 3 --rows 0,1 --out $HOME/.cache/cerebra-ref/dumps317
"""

import os
import sys

import mujoco
from robosuite.utils import binding_utils

_NDIM_QPOS = {int(mujoco.mjtJoint.mjJNT_FREE): 7, int(mujoco.mjtJoint.mjJNT_BALL): 4}
_NDIM_QVEL = {int(mujoco.mjtJoint.mjJNT_FREE): 6, int(mujoco.mjtJoint.mjJNT_BALL): 3}
_ONE_DIM = (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE))


def _addr(model, name, adr, table):
    jid = model.joint_name2id(name)
    jtype = int(model.jnt_type[jid])
    start = adr[jid]
    if jtype in table:
        return (start, start + table[jtype])
    assert jtype in _ONE_DIM, f"joint {name}: unknown type {jtype}"
    return start


def get_joint_qpos_addr(self, name):
    return _addr(self, name, self.jnt_qposadr, _NDIM_QPOS)


def get_joint_qvel_addr(self, name):
    return _addr(self, name, self.jnt_dofadr, _NDIM_QVEL)


binding_utils.MjModel.get_joint_qpos_addr = get_joint_qpos_addr
binding_utils.MjModel.get_joint_qvel_addr = get_joint_qvel_addr


class _MujocoOldFullM:
    """The mujoco module, except mj_fullM takes robosuite's (model, dst, data) order."""

    def __getattr__(self, name):
        return getattr(mujoco, name)

    @staticmethod
    def mj_fullM(model, dst, data):
        mujoco.mj_fullM(model, data, dst)


if not hasattr(mujoco.MjData, "qM"):
    from robosuite.controllers import base_controller

    binding_utils.MjData.qM = property(lambda self: self._data)
    base_controller.mujoco = _MujocoOldFullM()

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dump  # noqa: E402

if __name__ == "__main__":
    print(f"LIBERO on MuJoCo {mujoco.__version__} (joint-address patch applied)", file=sys.stderr)
    dump.main()
