"""What the learn and deploy launch tests share: fixture paths, a policy trained for them, a launch run as a
user runs it (``roslaunch`` in a child process on the test's roscore), and recorders of the arm."""

from __future__ import annotations

import os
import tempfile
import time

import numpy as np
import rospy
from sensor_msgs.msg import JointState

from acrl_lfd.msg import LearnerStep
from bento_common.launcher import Child
from bento_common.waiting import Inbox

BAGS = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "..",
                                     "tests", "bags"))
JOINTS = ["wrist_rotation", "wrist_flexion", "hand"]
ELBOW = "elbow_flexion"


def fixture(name: str) -> str:
    path = os.path.join(BAGS, name)
    assert os.path.isfile(path), f"fixture bag {path} is missing (see tests/bags/README.md)"
    return path


def scratch(prefix: str) -> str:
    return tempfile.mkdtemp(prefix=prefix)


def begin(node: str, policy: str) -> tuple:
    """Starts the test's node on the test's master; returns the fixture policy the launch starts from and
    a scratch folder for what the test writes."""
    rospy.init_node(node)
    return fixture(policy), scratch(node + "_")


def roslaunch(launch_file: str, **args: object) -> Child:
    """``roslaunch acrl_lfd <file> args...`` on the test's master, as a user runs it; ``stop()`` sends SIGINT
    like Ctrl-C, ``output()`` is what it printed."""
    log_path = os.path.join(scratch("launch_log_"), "roslaunch.log")
    argv = ["roslaunch", "--wait", "acrl_lfd", launch_file, *(f"{k}:={v}" for k, v in args.items())]
    return Child(launch_file, argv, log_path, dict(os.environ))


def sim_link(name: str) -> str:
    return os.path.join(os.path.expanduser("~"), ".ros", f"ttyBENTO_{name}_{os.getpid()}")


class Arm:
    """The arm's joint states and the learner's steps, as they come."""

    def __init__(self) -> None:
        self.states = Inbox()
        self.steps = {j: Inbox() for j in JOINTS}
        self.subscribers = [rospy.Subscriber("/bento/joint_states", JointState, self.states, queue_size=100)]
        self.subscribers += [rospy.Subscriber(f"/acrl/{j}/step", LearnerStep, self.steps[j], queue_size=500)
                             for j in JOINTS]

    def angles(self, msg: JointState, names: list) -> np.ndarray:
        return np.array([msg.position[list(msg.name).index(n)] for n in names])

    def wait_states(self, timeout: float = 60.0) -> JointState:
        return self.states.wait_message(lambda m: ELBOW in m.name, "/bento/joint_states", timeout)

    def close(self) -> None:
        for subscriber in self.subscribers:
            subscriber.unregister()


def step_rate(steps: list) -> float:
    stamps = np.array([m.header.stamp.to_sec() for m in steps])
    return (len(stamps) - 1) / (stamps[-1] - stamps[0])


def tracking_error(steps: list) -> float:
    return float(np.mean([abs(m.target - m.angle) for m in steps]))


def monotonic() -> float:
    return time.monotonic()


def predicted_error(policy_path: str, bag: str, seconds: float, start: object = None) -> np.ndarray:
    """What `evaluate` predicts for the policy on the first ``seconds`` of ``bag``: per-joint mean error of
    its mean action on the simulated joints (the same functions `evaluate` runs, on that stretch), the
    joints starting at ``start`` (default: the first target)."""
    from acrl_lfd.agent.features import EmgDifferential, Normalizer
    from acrl_lfd.agent.policy import Policy
    from acrl_lfd.demonstrations.dataset import load_dataset
    from acrl_lfd.training.loop import play_policy
    from acrl_lfd.training.problem import build_problem

    policy = Policy.load(policy_path)
    meta = policy.metadata
    data = load_dataset([bag], meta["config"], EmgDifferential.from_settings(meta["emg"]))
    keep = data.time < seconds
    for name in ("time", "emg_differential", "elbow_angle", "elbow_velocity", "targets"):
        setattr(data, name, getattr(data, name)[keep])
    limits = {j: tuple(meta["joint_limits"][j]) for j in policy.joints}
    problem = build_problem(meta["config"], meta["preset"], {}, data, data, Normalizer(meta["normalization"]),
                            limits)
    angles = play_policy(problem, policy.coder, policy.learners, problem.test_signals, problem.test_targets,
                         start=start)
    return np.abs(problem.test_targets - angles).mean(axis=0)


def predicted_from_steps(policy_path: str, bag: str, steps: dict) -> np.ndarray:
    """What `evaluate`'s simulation predicts for the policy given exactly the inputs it had on the arm: the
    states' (s_1, theta_e, dtheta_e) and the targets of its LearnerSteps, the joints starting where the
    arm had them. The difference to the deployed error is then the arm's alone (servo, latency)."""
    from acrl_lfd.agent.features import EmgDifferential, Normalizer
    from acrl_lfd.agent.policy import Policy
    from acrl_lfd.demonstrations.dataset import load_dataset
    from acrl_lfd.training.loop import play_policy
    from acrl_lfd.training.problem import build_problem

    policy = Policy.load(policy_path)
    meta = policy.metadata
    data = load_dataset([bag], meta["config"], EmgDifferential.from_settings(meta["emg"]))
    limits = {j: tuple(meta["joint_limits"][j]) for j in policy.joints}
    problem = build_problem(meta["config"], meta["preset"], {}, data, None, Normalizer(meta["normalization"]),
                            limits)
    n = min(len(steps[j]) for j in policy.joints)
    signals = np.array([m.state[:3] for m in steps[policy.joints[0]][:n]])
    targets = np.array([[steps[j][k].target for j in policy.joints] for k in range(n)])
    start = [steps[j][0].angle for j in policy.joints]
    angles = play_policy(problem, policy.coder, policy.learners, signals, targets, start=start)
    return np.abs(targets - angles).mean(axis=0)
