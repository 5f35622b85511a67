"""A kinematic chain of a robot read from its URDF: limits, forward kinematics, Jacobians.

Any URDF loads (pinocchio, Carpentier et al. 2019); by default the iCub of the thesis,
``iCubGazeboV2_5`` from the ``icub-models`` package, resolved from the installed
package (install the ``robot`` extra). A *chain* is the path of joints from a base
link to a tip link, ``"BASE:TIP"``; every other joint of the robot is locked at its
reference posture (zero, clipped into its limits). The iCub's default chain,
``root_link:r_hand``, is the torso and the right arm: 3 + 7 = 10 revolute joints.

An optional *tool* is a rigid offset from the tip (m, in the tip's frame), such as
the hook of the fishing rod held in the hand (Sec. 8.4); :meth:`Robot.forward` and
:meth:`Robot.jacobian` are those of the tool point. Positions and Jacobians are
expressed in the base link's frame (the iCub's ``root_link``: ``x`` backwards, ``y``
to the robot's right, ``z`` up; metres and radians).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from mplearn._errors import MplearnTypeError, MplearnValueError
from mplearn._typing import ArrayLike, PathLike

__all__ = ["DEFAULT_VELOCITY_LIMIT", "ICUB", "ICUB_CHAIN", "Robot", "robot_names"]

#: The robot model of the thesis (the iCub, version 2.5, as in the simulator).
ICUB = "iCubGazeboV2_5"
#: Torso and right arm (Sec. 3.6 and 8.4: the teacher guides the right arm).
ICUB_CHAIN = "root_link:r_hand"
#: Joint speed limit (rad/s, 100 deg/s) where a URDF gives none or a simulator's
#: placeholder (the iCub's URDFs say 50000 rad/s).
DEFAULT_VELOCITY_LIMIT = float(np.deg2rad(100.0))
_PLACEHOLDER_SPEED = 100.0      # rad/s: no arm joint moves this fast


def _pinocchio():
    from mplearn._extras import require_extra
    require_extra("robot", "mplearn.robot", "pinocchio")
    import pinocchio
    return pinocchio


def robot_names() -> list[str]:
    """The robot models that ``icub-models`` installs (empty when it is missing)."""
    try:
        import icub_models
    except ImportError:                   # pragma: no cover - the robot extra is missing
        return []
    return sorted(icub_models.get_robot_names())


def _resolve(urdf) -> tuple[Path, str]:
    """A URDF file and a name for it from a path or an ``icub-models`` robot name."""
    if urdf is None:
        urdf = ICUB
    if isinstance(urdf, str) and urdf in robot_names():
        import icub_models
        return Path(icub_models.get_model_file(urdf)), urdf
    if not isinstance(urdf, (str, Path)):
        raise MplearnTypeError(f"urdf must be a file path or a robot name, got {type(urdf).__name__}")
    path = Path(urdf)
    if not path.is_file():
        known = ", ".join(robot_names()) or "none: install mplearn[robot]"
        raise MplearnValueError(f"urdf: no such file {str(urdf)!r} and no such robot model (known: {known})")
    return path, path.stem


def _parse_chain(chain) -> tuple[str | None, str | None]:
    if chain is None:
        return None, None
    if isinstance(chain, str):
        parts = chain.split(":")
        if len(parts) != 2 or not all(parts):
            raise MplearnValueError(f"chain must be 'BASE:TIP' (two link names), got {chain!r}")
        return parts[0], parts[1]
    base, tip = chain
    return str(base), str(tip)


class Robot:
    """One kinematic chain of a URDF robot with an optional tool (see the module notes).

    Parameters
    ----------
    urdf : str or Path, optional
        A URDF file, or the name of an ``icub-models`` robot; default ``"iCubGazeboV2_5"``.
    chain : str or (str, str), optional
        ``"BASE:TIP"`` link names. Default: the iCub's torso and right arm
        (``root_link:r_hand``) for an iCub model, else the root link to the link
        with the most joints above it (the last such link in the file).
    tool : array-like, shape (3,), optional
        The tool point in the tip link's frame (m); default the tip's origin.
    velocity_limit : float or array-like, shape (n_joints,), optional
        Joint speed limits (rad/s); default the URDF's, where it gives a real one,
        else :data:`DEFAULT_VELOCITY_LIMIT`.

    Attributes
    ----------
    name : str
        The model (``"iCubGazeboV2_5"``) or the URDF file's stem.
    base, tip : str
    joint_names : list of str, length n_joints
    lower, upper, velocity : ndarray, shape (n_joints,)
        Position limits (rad or m) and speed limits (per second).
    """

    def __init__(self, urdf: PathLike | None = None, chain: str | tuple[str, str] | None = None, *,
                 tool: ArrayLike | None = None, velocity_limit: float | ArrayLike | None = None):
        pin = _pinocchio()
        self.urdf, self.name = _resolve(urdf)
        base, tip = _parse_chain(chain)
        try:
            full = pin.buildModelFromUrdf(str(self.urdf))
        except (RuntimeError, ValueError) as error:
            raise MplearnValueError(f"urdf: {self.urdf.name} is not a readable URDF ({error})") from None
        if base is None:
            base, tip = _default_chain(full, self.name)
        for role, link in (("base", base), ("tip", tip)):
            if not full.existFrame(link):
                links = sorted({f.name for f in full.frames if f.type == pin.FrameType.BODY})
                raise MplearnValueError(f"chain: the URDF has no link {link!r} ({role}); it has {len(links)} links, "
                                        f"e.g. {', '.join(links[:12])}")
        tip_joint = full.frames[full.getFrameId(tip)].parentJoint
        base_joint = full.frames[full.getFrameId(base)].parentJoint
        above_tip = list(full.supports[tip_joint])
        if base_joint not in above_tip:
            raise MplearnValueError(f"chain: {base!r} is not on the path from the root to {tip!r}")
        joints = [j for j in above_tip if j not in full.supports[base_joint]]
        if not joints:
            raise MplearnValueError(f"chain: no joint moves between {base!r} and {tip!r}")
        for j in joints:
            if full.joints[j].nq != 1 or full.joints[j].nv != 1:
                raise MplearnValueError(f"chain: joint {full.names[j]!r} is not revolute or prismatic "
                                        "(continuous and multi-DoF joints are not supported)")
        reference = np.clip(pin.neutral(full), full.lowerPositionLimit, full.upperPositionLimit)
        locked = [j for j in range(1, full.njoints) if j not in joints]
        self.model_ = pin.buildReducedModel(full, locked, reference) if locked else full
        self.base, self.tip = base, tip
        self.joint_names = [self.model_.names[j] for j in range(1, self.model_.njoints)]
        self.lower = np.array(self.model_.lowerPositionLimit, dtype=float)
        self.upper = np.array(self.model_.upperPositionLimit, dtype=float)
        if np.any(self.lower >= self.upper) or not np.all(np.isfinite(self.lower + self.upper)):
            raise MplearnValueError("urdf: every joint of the chain needs finite limits lower < upper")
        urdf_speed = np.array(self.model_.velocityLimit, dtype=float)
        if velocity_limit is None:
            real = (urdf_speed > 0) & (urdf_speed < _PLACEHOLDER_SPEED)
            self.velocity = np.where(real, urdf_speed, DEFAULT_VELOCITY_LIMIT)
        else:
            self.velocity = np.broadcast_to(np.asarray(velocity_limit, dtype=float), self.lower.shape).copy()
            if not np.all(np.isfinite(self.velocity)) or np.any(self.velocity <= 0):
                raise MplearnValueError(f"velocity_limit must be positive, got {velocity_limit}")
        self.tool = np.zeros(3) if tool is None else np.asarray(tool, dtype=float)
        if self.tool.shape != (3,) or not np.all(np.isfinite(self.tool)):
            raise MplearnValueError(f"tool must be a finite offset of shape (3,) in metres, got {self.tool.shape}")
        tip_frame = self.model_.frames[self.model_.getFrameId(tip)]
        placement = tip_frame.placement * pin.SE3(np.eye(3), self.tool)
        self._tool = self.model_.addFrame(pin.Frame("mplearn_tool", tip_frame.parentJoint,
                                                    self.model_.getFrameId(tip), placement,
                                                    pin.FrameType.OP_FRAME))
        self.data_ = self.model_.createData()
        pin.framesForwardKinematics(self.model_, self.data_, self.middle)
        self._base_inv = self.data_.oMf[self.model_.getFrameId(base)].inverse()

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, chain={self.chain!r}, n_joints={self.n_joints})"

    @property
    def chain(self) -> str:
        return f"{self.base}:{self.tip}"

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    @property
    def middle(self) -> np.ndarray:
        """The middle of every joint's range, shape (n_joints,)."""
        return 0.5 * (self.lower + self.upper)

    def check_joints(self, q: ArrayLike, name: str = "q") -> np.ndarray:
        """``q`` as a finite float array of shape (..., n_joints); else ValueError."""
        q = np.asarray(q, dtype=float)
        if q.ndim == 0 or q.shape[-1] != self.n_joints:
            raise MplearnValueError(f"{name} must have shape (..., {self.n_joints}) for the chain {self.chain}, "
                                    f"got {q.shape}")
        if not np.all(np.isfinite(q)):
            raise MplearnValueError(f"{name} contains NaN or infinite values")
        return q

    def limit_margin(self, q: ArrayLike) -> np.ndarray:
        """Distance of each joint to its nearer limit (negative outside), shape of ``q``."""
        q = self.check_joints(q)
        return np.minimum(q - self.lower, self.upper - q)

    def _placement(self, q, frame):
        """``base_M_frame`` of one configuration (pinocchio SE3)."""
        pin = _pinocchio()
        pin.forwardKinematics(self.model_, self.data_, q)
        return self._base_inv * pin.updateFramePlacement(self.model_, self.data_, frame)

    def pose(self, q: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Position and orientation of the tool for joint angles ``q``.

        Parameters
        ----------
        q : array-like, shape (..., n_joints)

        Returns
        -------
        position : ndarray, shape (..., 3)
            Tool point in the base frame (m).
        rotation : ndarray, shape (..., 3, 3)
            The tip link's orientation in the base frame.
        """
        q = self.check_joints(q)
        flat = q.reshape(-1, self.n_joints)
        position, rotation = np.empty((len(flat), 3)), np.empty((len(flat), 3, 3))
        for i, qi in enumerate(flat):
            placement = self._placement(qi, self._tool)
            position[i], rotation[i] = placement.translation, placement.rotation
        return position.reshape(q.shape[:-1] + (3,)), rotation.reshape(q.shape[:-1] + (3, 3))

    def forward(self, q: ArrayLike) -> np.ndarray:
        """Tool position in the base frame (m), shape (..., 3)."""
        return self.pose(q)[0]

    def kinematics(self, q: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pose and Jacobian of the tool at one configuration.

        Parameters
        ----------
        q : ndarray, shape (n_joints,)

        Returns
        -------
        position : ndarray, shape (3,)
        rotation : ndarray, shape (3, 3)
        jacobian : ndarray, shape (6, n_joints)
            Linear (rows 0-2) and angular (rows 3-5) velocity of the tool point per
            joint velocity, both in the base frame's axes.
        """
        pin = _pinocchio()
        pin.computeJointJacobians(self.model_, self.data_, q)
        placement = self._base_inv * pin.updateFramePlacement(self.model_, self.data_, self._tool)
        J = pin.getFrameJacobian(self.model_, self.data_, self._tool, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        R = self._base_inv.rotation
        return placement.translation, placement.rotation, np.vstack([R @ J[:3], R @ J[3:]])

    def jacobian(self, q: ArrayLike) -> np.ndarray:
        """The tool's Jacobian (see :meth:`kinematics`), shape (..., 6, n_joints)."""
        q = self.check_joints(q)
        flat = q.reshape(-1, self.n_joints)
        out = np.stack([self.kinematics(qi)[2] for qi in flat])
        return out.reshape(q.shape[:-1] + (6, self.n_joints))

    def link_points(self, q: ArrayLike) -> np.ndarray:
        """Origins of the chain's joints, then the tip and the tool (for drawing the links).

        Parameters
        ----------
        q : array-like, shape (n_joints,)

        Returns
        -------
        ndarray, shape (n_joints + 2, 3)
            In the base frame (m).
        """
        pin = _pinocchio()
        q = self.check_joints(q)
        pin.forwardKinematics(self.model_, self.data_, q)
        pin.updateFramePlacements(self.model_, self.data_)
        points = [(self._base_inv * self.data_.oMi[j]).translation for j in range(1, self.model_.njoints)]
        for frame in (self.model_.getFrameId(self.tip), self._tool):
            points.append((self._base_inv * self.data_.oMf[frame]).translation)
        return np.array(points)

    def visual_meshes(self, cell: float = 0.006) -> Callable[[ArrayLike], np.ndarray] | None:
        """The robot's visual meshes, coarsened, as a function of ``q`` (for drawing).

        Parameters
        ----------
        cell : float, default 0.006
            Vertices closer than about ``cell`` metres are merged (vertex clustering),
            so that matplotlib can draw the whole robot.

        Returns
        -------
        callable or None
            ``triangles(q) -> ndarray, shape (n_triangles, 3, 3)`` in the base frame, or
            None when none of the URDF's meshes is an STL file that can be found.
        """
        from mplearn.robot._meshes import visual_meshes
        pin = _pinocchio()
        meshes = [(self.model_.getFrameId(link), vertices, faces)
                  for link, vertices, faces in visual_meshes(self.urdf, cell) if self.model_.existFrame(link)]
        if not meshes:
            return None

        def triangles(q):
            q = self.check_joints(q)
            pin.forwardKinematics(self.model_, self.data_, q)
            out = []
            for frame, vertices, faces in meshes:
                placement = self._base_inv * pin.updateFramePlacement(self.model_, self.data_, frame)
                out.append((vertices @ placement.rotation.T + placement.translation)[faces])
            return np.concatenate(out)

        return triangles


def _default_chain(model, name: str) -> tuple[str, str]:
    """The iCub's torso and right arm, or the root link to the deepest link."""
    if name in robot_names():
        base, tip = ICUB_CHAIN.split(":")
        return base, tip
    import pinocchio as pin
    bodies = [f for f in model.frames if f.type == pin.FrameType.BODY]
    # the last of the deepest links: fixed links (a hand, a tool) follow their parent
    deepest = max(enumerate(bodies), key=lambda item: (len(model.supports[item[1].parentJoint]), item[0]))[1]
    return bodies[0].name, deepest.name
