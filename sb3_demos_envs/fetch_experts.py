"""Scripted experts for the gymnasium-robotics Fetch tasks (Reach, Push, PickAndPlace), NumPy only.

They act from the Dict observation alone, with SB3's ``predict`` protocol, on one observation or
a batch (every array with a leading batch axis), so they serve as demonstrators, residual bases
and DAgger experts like :class:`sb3_demos_envs.IKExpert`. Nothing here imports
gymnasium-robotics (or SB3, or torch): the observation layout is all they need.

Fetch observation (``observation`` key), metres: ``grip_pos`` 0:3; for the object tasks
``object_pos`` 3:6, ``object_rel_pos`` 6:9, ``gripper_state`` 9:11 (finger joint positions),
then rotations and velocities. Action: ``(dx, dy, dz, gripper)`` in [-1, 1]; a unit of motion is
5 cm of gripper target per step, the gripper opens at +1 and closes at -1.

Each expert is a stateless feedback law (the phase is read from the geometry, so a batch of
episodes in different phases is one vectorised call):

* Reach: ``clip(gain * (goal - grip))``, gripper idle.
* Push: the gripper must push from the side opposite the goal. Away from that side it rises
  first if it is low beside the object, travels ``travel_height`` above the object to the point
  ``push_offset`` behind it (on the goal-object line), descends, then pushes with a gentler gain,
  aiming where the gripper must be when the object reaches the goal and correcting sideways
  onto the line; it stops once the object is within ``stop_distance`` of the goal, so the
  object does not slide past it. Fingers closed, a solid pusher.
* PickAndPlace: over the object with the gripper open, down, close on it; with the object
  between the fingers (finger opening between ``grasp_width`` bounds), carry it to the goal
  (which may be in the air). A missed grasp reopens and tries again.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sb3_demos_envs.scripted_expert import ScriptedExpert

FETCH_EXPERT_IDS: tuple[str, ...] = ("FetchReach", "FetchPush", "FetchPickAndPlace")


def _parts(observation: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if not isinstance(observation, dict) or not {"observation", "desired_goal"} <= set(observation):
        raise TypeError("Fetch experts act on the Fetch envs' Dict observation (keys observation, desired_goal, ...)")
    obs = np.asarray(observation["observation"], dtype=np.float64)
    goal = np.asarray(observation["desired_goal"], dtype=np.float64)
    return obs, obs[..., 0:3], goal


def _action(motion: np.ndarray, gripper: np.ndarray | float) -> np.ndarray:
    action = np.empty((*motion.shape[:-1], 4), dtype=np.float32)
    action[..., :3] = np.clip(motion, -1.0, 1.0)
    action[..., 3] = gripper
    return action


class FetchReachExpert(ScriptedExpert):
    """Proportional control of the gripper to the goal (FetchReach).

    :param gain: proportional gain (action units per metre of error)
    """

    def __init__(self, gain: float = 10.0) -> None:
        self.gain = float(gain)

    def act(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        """The expert's action for a Fetch Dict observation, with or without a batch axis.

        :param observation: the env's Dict observation
        :return: the action(s) in [-1, 1], float32
        """
        _, grip, goal = _parts(observation)
        return _action(self.gain * (goal - grip), 0.0)


class FetchPushExpert(ScriptedExpert):
    """Push the object from the side opposite the goal (FetchPush); see the module docstring.

    :param gain: proportional gain while moving to the pushing position
    :param push_gain: proportional gain while pushing (lower: the object slides on)
    :param push_offset: distance behind the object's centre where a push starts (m)
    :param travel_height: height above the object while moving around it (m)
    :param stop_distance: object-goal distance at which the gripper stops (m)
    """

    def __init__(
        self,
        gain: float = 10.0,
        push_gain: float = 6.0,
        push_offset: float = 0.05,
        travel_height: float = 0.1,
        stop_distance: float = 0.015,
    ) -> None:
        self.gain = float(gain)
        self.push_gain = float(push_gain)
        self.push_offset = float(push_offset)
        self.travel_height = float(travel_height)
        self.stop_distance = float(stop_distance)

    def act(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        """The expert's action for a Fetch Dict observation, with or without a batch axis.

        :param observation: the env's Dict observation
        :return: the action(s) in [-1, 1], float32
        """
        obs, grip, goal = _parts(observation)
        obj = obs[..., 3:6]
        to_goal = goal[..., :2] - obj[..., :2]
        distance = np.linalg.norm(to_goal, axis=-1)
        direction = to_goal / np.maximum(distance, 1e-6)[..., None]
        offset = grip[..., :2] - obj[..., :2]
        behind = -(offset * direction).sum(axis=-1)  # how far the gripper is behind the object
        sideways = np.abs(offset[..., 0] * direction[..., 1] - offset[..., 1] * direction[..., 0])
        low = np.abs(grip[..., 2] - obj[..., 2]) < 0.02
        pushing = (behind > 0.015) & (behind < 0.08) & (sideways < 0.02) & low

        start = obj[..., :2] - direction * self.push_offset
        at_start = np.linalg.norm(grip[..., :2] - start, axis=-1) < 0.02
        rise_first = low & (np.linalg.norm(offset, axis=-1) < 0.07) & ~pushing
        target = np.empty_like(grip)
        target[..., :2] = np.where(rise_first[..., None], grip[..., :2], start)
        target[..., 2] = np.where(at_start, obj[..., 2], obj[..., 2] + self.travel_height)

        on_line = obj[..., :2] - direction * behind[..., None]
        push_target = goal[..., :2] - direction * behind[..., None] + (on_line - grip[..., :2])
        target[..., :2] = np.where(pushing[..., None], push_target, target[..., :2])
        target[..., 2] = np.where(pushing, obj[..., 2], target[..., 2])
        gain = np.where(pushing, self.push_gain, self.gain)[..., None]
        motion = np.where((distance < self.stop_distance)[..., None], 0.0, gain * (target - grip))
        return _action(motion, -1.0)


class FetchPickAndPlaceExpert(ScriptedExpert):
    """Grasp the object from above and carry it to the goal (FetchPickAndPlace); see the module docstring.

    :param gain: proportional gain
    :param travel_height: height above the object while moving over it (m)
    :param grasp_width: finger opening (sum of both fingers, m) between which the object is held
    """

    def __init__(
        self, gain: float = 10.0, travel_height: float = 0.05, grasp_width: tuple[float, float] = (0.02, 0.07)
    ) -> None:
        self.gain = float(gain)
        self.travel_height = float(travel_height)
        self.grasp_width = (float(grasp_width[0]), float(grasp_width[1]))

    def act(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        """The expert's action for a Fetch Dict observation, with or without a batch axis.

        :param observation: the env's Dict observation
        :return: the action(s) in [-1, 1], float32
        """
        obs, grip, goal = _parts(observation)
        obj = obs[..., 3:6]
        fingers = obs[..., 9:11].sum(axis=-1)
        relative = obj - grip
        above = np.linalg.norm(relative[..., :2], axis=-1) < 0.01
        at_object = above & (np.abs(relative[..., 2]) < 0.01)
        holding = (
            (np.linalg.norm(relative, axis=-1) < 0.03) & (fingers > self.grasp_width[0]) & (fingers < self.grasp_width[1])
        )
        target = obj.copy()
        target[..., 2] = np.where(above, obj[..., 2], obj[..., 2] + self.travel_height)
        gripper = np.ones(grip.shape[:-1])
        target = np.where(at_object[..., None], grip, target)  # at the object: stay and close
        gripper = np.where(at_object, -1.0, gripper)
        target = np.where(holding[..., None], goal, target)
        gripper = np.where(holding, -1.0, gripper)
        return _action(self.gain * (target - grip), gripper)


def make_fetch_expert(env_id: str, **kwargs: Any) -> ScriptedExpert:
    """The scripted expert of a Fetch env id (any version, with or without a ``module:`` prefix).

    :param env_id: ``FetchReach-v4``, ``FetchPush-v4``, ``FetchPickAndPlace-v4``, ...
    :param kwargs: keyword arguments of the expert's class
    :return: the expert
    """
    name = env_id.rsplit(":", 1)[-1].split("-")[0].removesuffix("Dense")
    classes = {"FetchReach": FetchReachExpert, "FetchPush": FetchPushExpert, "FetchPickAndPlace": FetchPickAndPlaceExpert}
    if name not in classes:
        raise ValueError(f"no scripted Fetch expert for {env_id!r}; there are experts for {', '.join(FETCH_EXPERT_IDS)}")
    return classes[name](**kwargs)
