"""The thesis's experiment end to end in simulation, through the real nodes and wire protocols.

1. **Record**: ``record_demonstration.launch sim:=true``: the live virtual subject drives the emulated
   arm through the Trigno emulator, the Trigno client and bento_trigno, and moves its glove hand and
   training wrist through the glove and Trigno emulators; rosbag records the demonstration.
2. **Check**: ``check_demonstration`` on the recording; a recording it refuses stops the experiment with
   its reasons.
3. **Learn**: ``train`` (offline) on the recording but for its last seconds, which are held out and
   scored as ``train --test`` does.
4. **Deploy**: ``deploy_trial.launch`` (``deploy.launch sim:=true`` with the subject as the user, a
   subject seed the demonstration did not use): EMG drives the elbow, the policy wrist and hand; the trial
   is recorded.
5. **Score**: the deployed error per joint beside reactive control and the policy on the learner's plant
   (:mod:`acrl_lfd.scoring.deployment`), the recorded rates and gaps, and a plot of the trajectories.

Every ROS process runs on a private master (:mod:`bento_common.launcher`) and is stopped on
success, on error and on Ctrl-C.
"""

from __future__ import annotations

import glob
import os
import time
from dataclasses import dataclass
from typing import Any, Callable

from acrl_lfd.agent.features import EmgDifferential
from acrl_lfd.agent.policy import Policy
from acrl_lfd.config import load_config
from acrl_lfd.demonstrations.bag_split import split_last
from acrl_lfd.demonstrations.check import CheckResult, check_demonstration, summarize_topics
from acrl_lfd.experiments.held_out import train_and_report
from acrl_lfd.scoring.deployment import TrialScore, read_trial, score_trial, trial_config
from acrl_lfd.scoring.deployment_plots import trial_trajectories
from acrl_lfd.scoring.reporting import write_json
from bento_common.launcher import Child, LaunchError, PrivateMaster, tail

#: the live subject's intended angles, what a deployment trial is scored against
INTENT_TOPIC = "/live_subject/intent"
#: the deployment trial's topics whose rates tell whether it ran as it should
TRIAL_TOPICS = ("/trigno/emg", "/bento/joint_states", "/live_subject/intent", "/acrl/hand/step")


class ExperimentError(RuntimeError):
    """A phase could not give what the next one needs; the message says why."""


@dataclass
class Settings:
    out: str
    record_seconds: float = 120.0
    held_out_seconds: float = 30.0
    deploy_seconds: float = 60.0
    seed: int = 1  # the subject's seed while demonstrating; deployment uses seed + 1
    preset: str = "study1"
    minutes: float = 45.0
    startup_timeout: float = 120.0  # [s] a launch may take to start before its recording begins

    def check(self) -> None:
        if not self.record_seconds > self.held_out_seconds >= 0:
            raise ValueError(f"the held-out {self.held_out_seconds:g} s must be less than the "
                             f"{self.record_seconds:g} s recorded")
        if not self.deploy_seconds > 0 or not self.minutes > 0:
            raise ValueError("the deployment and the simulated training time must be positive")


def chunks(prefix: str) -> list:
    """The closed chunks ``prefix_0.bag``, ``prefix_1.bag``, ... in order."""
    found = glob.glob(glob.escape(prefix) + "_*.bag")
    index = {p: p[len(prefix) + 1 : -4] for p in found}
    return sorted((p for p in found if index[p].isdigit()), key=lambda p: int(index[p]))


def remove_outputs(out: str) -> None:
    """The bags an earlier run left here (a new recording must not be read with an old one's chunks)."""
    for pattern in ("demonstration_*.bag*", "trial_*.bag*"):
        for path in glob.glob(os.path.join(glob.escape(out), pattern)):
            os.remove(path)


class SimExperiment:
    """The phases, in order, on one private master; ``say`` prints progress."""

    def __init__(self, settings: Settings, say: Callable[[str], None]) -> None:
        settings.check()
        self.settings = settings
        self.say = say
        self.out = os.path.abspath(settings.out)
        self.logs = os.path.join(self.out, "logs")
        self.config = load_config("lfd.yaml", None, {"training": {
            "preset": settings.preset, "runs": 1, "duration_minutes": settings.minutes}})
        self.timing: dict[str, float] = {}
        self.master: PrivateMaster | None = None

    # -- phases -------------------------------------------------------------------------------------------

    def run(self) -> dict[str, Any]:
        started = time.monotonic()
        os.makedirs(self.out, exist_ok=True)
        remove_outputs(self.out)
        self.master = PrivateMaster(self.logs)
        try:
            self.say(f"private ROS master on port {self.master.port} (logs in {self.logs})")
            self.master.start()
            demonstration = self.timed("record", self.record)
            check = self.check(demonstration)
            train_bag, held_out_bag = self.split(demonstration)
            summary = self.timed("train", lambda: self.train(train_bag, held_out_bag))
            policy_path = summary["policies"][0]
            trial = self.timed("deploy", lambda: self.deploy(policy_path))
        finally:
            self.master.stop()
        score, trial_topics = self.score(policy_path, trial)
        plot = trial_trajectories(score, self.config["plant"]["update_period"],
                                  os.path.join(self.out, "deployment.png"),
                                  title=f"Deployed {os.path.basename(policy_path)} on the emulated arm, "
                                        f"the virtual subject (seed {self.settings.seed + 1}) as the user")
        self.timing["total"] = time.monotonic() - started
        result = {
            "settings": vars(self.settings),
            "demonstration": {"bags": demonstration, "check": check_summary(check)},
            "train": summary,
            "deployment": {"bags": trial, "topics": topic_summary(trial_topics, check.max_gap),
                           "score": score.to_dict(), "seed": self.settings.seed + 1},
            "plots": [*summary["plots"], plot],
            "wall_seconds": dict(self.timing),
        }
        result["files"] = [write_json(result, os.path.join(self.out, "experiment.json"))]
        result["check_lines"] = check.lines()
        result["score_table"] = score_table(score)
        return result

    def timed(self, name: str, phase: Callable[[], Any]) -> Any:
        began = time.monotonic()
        try:
            return phase()
        finally:
            self.timing[name] = time.monotonic() - began

    def launch_and_wait(self, name: str, launch_file: str, args: dict, seconds: float) -> Child:
        """Run a launch that ends by itself after recording ``seconds``; raise on any sign of failure."""
        assert self.master is not None
        child = self.master.launch(name, "acrl_lfd", launch_file, args)

        def failed() -> None:
            problems = child.failures()
            if problems:
                raise ExperimentError(f"{name}: " + "\n  ".join(problems[:8])
                                      + f"\n(the whole output is in {child.log_path})")

        try:
            child.wait(seconds + self.settings.startup_timeout, check=failed)
        except LaunchError as error:
            raise ExperimentError(str(error)) from None
        failed()
        return child

    def record(self) -> list:
        seconds = self.settings.record_seconds
        prefix = os.path.join(self.out, "demonstration")
        self.say(f"record: record_demonstration.launch sim:=true for {seconds:.0f} s "
                 f"(the virtual subject, seed {self.settings.seed}, demonstrates)")
        child = self.launch_and_wait("record", "record_demonstration.launch", {
            "sim": "true", "free_ports": "true", "bag": prefix + ".bag", "duration": f"{seconds:g}",
            "seed": self.settings.seed, "output": "screen"}, seconds)
        return self.closed_chunks(prefix, child)

    def closed_chunks(self, prefix: str, child: Child) -> list:
        found = chunks(prefix)
        if not found or glob.glob(glob.escape(prefix) + "_*.bag.active"):
            raise ExperimentError(f"{child.name}: no closed recording {prefix}_*.bag; its log, "
                                  f"{child.log_path}, ends:\n{tail(child.log_path)}")
        return found

    def check(self, bags: list) -> CheckResult:
        result = check_demonstration(bags, self.config)
        if not result.usable:
            raise ExperimentError("check_demonstration refuses the recording:\n" + "\n".join(result.lines()))
        self.say(f"check: usable by train, {result.duration:.1f} s of aligned learning data")
        return result

    def split(self, bags: list) -> tuple:
        held_out = self.settings.held_out_seconds
        if held_out <= 0:
            return bags, None
        train_bag = os.path.join(self.out, "demonstration_train.bag")
        test_bag = os.path.join(self.out, "demonstration_held_out.bag")
        split = split_last(bags, held_out, train_bag, test_bag)
        self.say(f"split: the first {split.seconds[0]:.1f} s to learn from, the last "
                 f"{split.seconds[1]:.1f} s held out")
        return [train_bag], test_bag

    def train(self, train_bags: list, test_bag: str | None) -> dict[str, Any]:
        self.say(f"train: {self.settings.preset}, 1 run of {self.settings.minutes:g} simulated minutes")
        out = os.path.join(self.out, "train")
        return train_and_report(train_bags, test_bag, out, self.config, 1, quiet=True)

    def deploy(self, policy_path: str) -> list:
        seconds = self.settings.deploy_seconds
        prefix = os.path.join(self.out, "trial")
        self.say(f"deploy: deploy.launch sim:=true for {seconds:.0f} s (the subject, seed "
                 f"{self.settings.seed + 1}, is the user; the policy drives wrist and hand)")
        link = os.path.join(os.path.expanduser("~"), ".ros", f"ttyBENTO_experiment_{os.getpid()}")
        child = self.launch_and_wait("deploy", "deploy_trial.launch", {
            "policy": policy_path, "bag": prefix + ".bag", "duration": f"{seconds:g}",
            "seed": self.settings.seed + 1, "sim_link": link, "free_ports": "true"}, seconds)
        return self.closed_chunks(prefix, child)

    def score(self, policy_path: str, trial: list) -> tuple:
        policy = Policy.load(policy_path)
        meta = policy.metadata
        config = trial_config(meta["config"], INTENT_TOPIC)
        data = read_trial(trial, config, EmgDifferential.from_settings(meta["emg"]))
        topics, _notes = summarize_topics(trial)
        return score_trial(data, policy), topics


def check_summary(check: CheckResult) -> dict[str, Any]:
    return {"usable": check.usable, "seconds": check.duration, "notes": check.notes,
            "topics": topic_summary(check.topics, check.max_gap)}


def topic_summary(topics: dict, max_gap: float) -> dict[str, Any]:
    """Per topic: messages, rate [Hz], gaps longer than ``max_gap`` and the longest silence [s]."""
    return {name: {"messages": t.count, "rate": t.rate, "gaps": len(t.gaps(max_gap)),
                   "longest_silence": t.longest_silence} for name, t in sorted(topics.items())}


def score_table(score: TrialScore) -> str:
    lines = [f"{'joint':<16} {'deployed [rad]':>14} {'plant [rad]':>12} {'reactive [rad]':>14} {'ratio':>7}"]
    for j, joint in enumerate(score.joints):
        ratio = score.to_dict()["joints"][joint]["deployed_to_reactive"]
        lines.append(f"{joint:<16} {score.deployed[j]:14.4f} {score.predicted[j]:12.4f} "
                     f"{score.reactive[j]:14.4f} {'-' if ratio is None else format(ratio, '.2f'):>7}")
    return "\n".join(lines)


def report(result: dict[str, Any]) -> str:
    """What the experiment prints at the end: the recording, learning and deployment, the files."""
    settings, train, deployment = result["settings"], result["train"], result["deployment"]
    lines = ["", f"Demonstration: {settings['record_seconds']:g} s recorded through the emulated hardware "
             "(check_demonstration):", *("  " + line for line in result["check_lines"]), ""]
    held = settings["held_out_seconds"]
    lines.append(f"Learning: train, {train['preset']}, 1 run of {train['simulated_minutes']:.0f} simulated "
                 f"minutes on {train['demonstration_seconds']:.0f} s of the demonstration"
                 + (f", its last {held:g} s held out:" if held > 0 else ":"))
    header = f"  {'joint':<16} {'training [rad]':>14}"
    if train["test"]:
        header += f" {'held-out [rad]':>14} {'reactive [rad]':>14} {'ratio':>7}"
    lines.append(header)
    for joint in train["joints"]:
        row = f"  {joint:<16} {train['train'][joint]['median'][-1]:14.4f}"
        test = train["test"].get(joint)
        if test is not None:
            ratio = test["ratio_to_reactive"]
            row += (f" {test['final']['median']:14.4f} {test['reactive']:14.4f} "
                    f"{'-' if ratio is None else format(ratio, '.2f'):>7}")
        lines.append(row)
    score = deployment["score"]
    lines += ["", f"Deployment: {score['seconds']:.0f} s on the emulated arm, the subject (seed "
              f"{deployment['seed']}, curls it never demonstrated) as the user; error against its intended "
              "angles (deployed: the arm; plant: the same policy on the learner's plant; ratio: deployed / "
              "reactive):"]
    lines += ["  " + line for line in result["score_table"].splitlines()]
    lines.append("  rates [Hz] (gaps over the alignment's max_gap, longest silence [s]): " + ", ".join(
        f"{topic} {t['rate']:.1f} ({t['gaps']}, {t['longest_silence']:.2f})"
        for topic, t in deployment["topics"].items() if topic in TRIAL_TOPICS))
    lines += ["", "Plots:", *("  " + path for path in result["plots"]), "Results: " + result["files"][0]]
    wall = result["wall_seconds"]
    lines.append(f"Done in {wall['total']:.0f} s (record {wall['record']:.0f} s, train "
                 f"{wall['train']:.0f} s, deploy {wall['deploy']:.0f} s).")
    return "\n".join(lines)
